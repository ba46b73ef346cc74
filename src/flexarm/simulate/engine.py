r"""The closed loop of an N-mode open-loop model, propagated exactly mode by mode.

Shared by the modal engine (exact residues) and the product engine (the paper's
truncated products); see ``docs/simulation.md`` §1-§3 for the derivation.

State ``X = (u_c, eta_1..eta_N, eta_1'..eta_N')`` in dimensionless time
``t_hat = t/T``, plant input ``u = u_c + d`` (the root moment EI v_xx(0,t)), and

* plant: ``eta_m'' + omega_m^2 eta_m = omega_m^2 u``, outputs
  ``o = G_o(0) u + sum_m A^o_m (u - eta_m)``;
* controller (Eq. 28): ``u_c' = k_I l (y_d - y)``.

With the closed-loop modes of :mod:`~flexarm.simulate.secular` (root p, right
eigenvector v, left eigenvector w, ``rho = w_u``) every signal is
``sum_j weight_j Re(C_j c_j(t))`` plus a feedthrough of d, where

* ``c_j = w_j^T X`` obeys ``c_j' = p_j c_j + k_I l rho_j y_d + p_j rho_j d``
  (propagated exactly by :mod:`~flexarm.simulate.propagate`);
* ``C_j = C v_j = G_{o,N}(p_j)`` for a root of F (the N-mode transfer function at
  the pole, summed term by term), ``-A^o_n`` for a decoupled pole ``j omega_n``;
* derivatives follow from ``c' = p c + ...``; the sums of the input terms over all
  modes are known in closed form from the expansion ``1/F(s) = 1/s - c0/s^2 +
  c0^2/s^3 + ...`` (``c0 = k_I(1 + sum b_m)``): e.g.
  ``theta' = sum C^theta_j p_j c_j + k_I l D_theta y_d - c0 D_theta d + D_theta d'`` and
  ``u'' = sum p_j^2 c_j - k_I l c0 y_d + k_I l y_d' + c0^2 d - c0 d' + d''``
  (``D_o = G_{o,N}(infinity)``).

The static tail correction adds ``sum_{m>N} A^tau_m/omega_m^2 * u''`` to the joint
torque: the low-frequency part of the modes left out, O(1/N) for tau because its
residues grow like m^2 (for the other outputs the same term is O(N^-3) or smaller and
is not applied), with the coherent start-up of those modes subtracted so that the
correction vanishes at t = 0 (:func:`_tail_transient`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .openloop import OUTPUT_KEYS, OpenLoopModel
from .propagate import exp_grid, mode_parts
from .secular import closed_loop_modes

__all__ = ["InitialModal", "closed_loop_response"]

_BLOCK_ELEMENTS = 1_500_000  # modes x times per block (memory bound ~ 24 MB per complex array)


@dataclass(frozen=True)
class InitialModal:
    """Initial state in the modal coordinates of an :class:`OpenLoopModel`.

    ``u_c``: integrator (controller output) [N m]; ``eta``: (N,) [N m];
    ``eta_dot``: (N,) derivative in dimensionless time [N m].
    ``mismatch``: ``u(0) - (root moment of the initial shape)`` [N m]; nonzero means
    the initial state violates the boundary condition u = -EI w_xx(0).
    """

    u_c: float
    eta: np.ndarray
    eta_dot: np.ndarray
    mismatch: float = 0.0


def _blocks(M, nt):
    size = max(8, _BLOCK_ELEMENTS // max(nt, 1))
    return [slice(i, min(i + size, M)) for i in range(0, M, size)]


def _tail_transient(plant: OpenLoopModel, ki: float, th) -> np.ndarray:
    r"""Coherent start-up of the modes beyond N, normalised to 1 at t = 0.

    A mode m > N driven quasi-statically has ``u - eta_m ~ u''/omega_m^2``; starting at
    rest it also carries the transient ``-(u''(0)/omega_m^2) Re e^{p_m t}`` (asymptotic
    closed-loop pole ``p_m = j omega_m - k_I b_m/2``), which cancels the quasi-static
    part at t = 0 and dephases within a few ``1/(omega_{N+1} - omega_N)``. Evaluated with
    the modes N+1..2N (weights ``1/omega_m`` of the torque residues) on that window.
    """
    N, k = plant.N, plant.k
    if plant.tail_modes is not None:  # a real arm: its modes N+1..2N
        w, b = (np.asarray(a, dtype=float) for a in plant.tail_modes)
    else:
        m = np.arange(N + 1, 2 * N + 1, dtype=float)
        w = (m * np.pi) ** 2
        b = 2.0 * (1.0 - k + k * (-1.0) ** m)
    pm = 1j * w - 0.5 * ki * b
    g = np.zeros(th.size)
    window = th <= 40.0 / ((2 * N + 1) * np.pi**2)
    if np.any(window):
        wt = (1.0 / w) / np.sum(1.0 / w)
        g[window] = (wt @ np.exp(pm[:, None] * th[window][None, :])).real
    return g


def closed_loop_response(plant: OpenLoopModel, ki: float, t, reference, *, disturbance=None,
                         initial: InitialModal | None = None, states: bool = False,
                         tail_correction: bool = True, progress=None) -> dict:
    """Exact response of the N-mode closed loop.

    Parameters
    ----------
    plant : OpenLoopModel
    ki : float
        Integral gain k_I >= 0 (Eq. 28; 0 = open loop).
    t : ndarray
        Physical output times [s], increasing, ``t[0] = 0``.
    reference, disturbance : Reference
        y_d(t) [N] and the input disturbance d(t) [N m] (None: zero).
    initial : InitialModal, optional
        Default: rest.
    states : bool
        Also return the modal states ``eta`` and ``eta_dot`` (nt, N) and the beam energy.
    tail_correction : bool
        Add the static tail correction (modal engine only; the product engine has none).
    progress : callable, optional
        ``progress(fraction)`` after each block of modes.

    Returns
    -------
    dict of ndarrays (SI units): ``t, lambda, y, y_d, u, tau, shear, theta, theta_dot,
    theta_ddot, vxx0`` (nt,), ``v`` (nt, nx) if the plant has positions, and ``modes``
    (the :class:`~flexarm.simulate.secular.ClosedLoopModes`).
    """
    arm = plant.arm
    T, l, EI = arm.T, arm.length, arm.EI
    t = np.asarray(t, dtype=float)
    th = t / T
    N = plant.N
    kb = plant.kb(ki)
    cl = closed_loop_modes(plant.mode, kb, ki, plant.omega_values)
    p, rho, weight, near, dec = cl.p, cl.rho, cl.weight, cl.near, cl.decoupled
    M = p.size
    reg = ~dec
    beta = ki * l * rho
    dlt = p * rho
    c0 = cl.c0
    omega = plant.omega
    keys = OUTPUT_KEYS
    A = np.stack([plant.residues[k] for k in keys], axis=1)  # (N, nk)
    dc = np.array([plant.dc[k] for k in keys])
    D = np.array([plant.feedthrough[k] for k in keys])
    has_x = plant.x is not None
    if initial is None:
        initial = InitialModal(0.0, np.zeros(N), np.zeros(N))
    eta0 = np.asarray(initial.eta, dtype=float)
    nu0 = np.asarray(initial.eta_dot, dtype=float)

    # ---- per-mode coefficients (closed form, blocks of roots x all open-loop modes)
    C = np.empty((M, len(keys)), dtype=complex)
    Cw = np.empty((M, plant.x.size), dtype=complex) if has_x else None
    cinit = np.empty(M, dtype=complex)
    for blk in _blocks(M, N):
        q = cl.s2_plus_omega2(blk)
        rows_dec = np.nonzero(dec[blk])[0]
        q[rows_dec, near[blk][rows_dec]] = 1.0  # decoupled pole: its own mode is treated below
        pb = p[blk]
        R = (pb * pb)[:, None] / q
        C[blk] = dc[None, :] + R @ A
        if has_x:
            Cw[blk] = plant.dc_w[None, :] + R @ plant.residues_w.T
        cinit[blk] = rho[blk] * (initial.u_c + ((kb * (pb[:, None] * eta0 + nu0)) / q).sum(axis=1))
    if np.any(dec):
        nd = near[dec]
        C[dec] = -A[nd]
        if has_x:
            Cw[dec] = -plant.residues_w[:, nd].T
        cinit[dec] += eta0[nd] / 2 + nu0[nd] / (2j * omega[nd])
    Cu = reg.astype(float)
    ith = keys.index("theta")

    # ---- rows of the output matrix: keys..., u, theta_dot_hat, u_dd_hat, w(x)..., [eta, eta_dot]
    rows = [C.T, Cu[None, :], (C[:, ith] * p)[None, :], (Cu * p * p)[None, :]]
    if has_x:
        rows.append(Cw.T)
    if states:
        V = np.zeros((N, M), dtype=complex)  # eta components of the right eigenvectors
        for blk in _blocks(M, N):
            q = cl.s2_plus_omega2(blk)
            rows_dec = np.nonzero(dec[blk])[0]
            q[rows_dec, near[blk][rows_dec]] = 1.0
            V[:, blk] = (omega**2 / q).T
        V[:, dec] = 0.0
        V[near[dec], np.nonzero(dec)[0]] = 1.0
        rows += [V, V * p[None, :]]
    coef = np.concatenate(rows, axis=0) * weight[None, :]
    out = np.zeros((coef.shape[0], t.size))
    blocks = _blocks(M, t.size)
    for n, blk in enumerate(blocks):
        # Z = cinit E + beta Y + delta D with Y, D = s E - W Ez + dense + sparse: never formed, only coef @ Z
        pb = p[blk]
        cb = coef[:, blk]
        E = exp_grid(pb, th)
        a = cinit[blk].copy()
        acc = np.zeros((coef.shape[0], t.size), dtype=complex)
        for src, gain in ((reference, beta[blk]), (disturbance, dlt[blk])):
            if src is None:
                continue
            parts = mode_parts(pb, src, th, T, E)
            a += gain * parts.s
            if parts.W.shape[1]:
                acc -= (cb @ (gain[:, None] * parts.W)) @ parts.Ez
            if parts.dense is not None:
                acc += cb @ (gain[:, None] * parts.dense)
            if parts.rows.size:
                contrib = cb[:, parts.rows] * (gain[parts.rows] * parts.vals)[None, :]
                np.add.at(acc.T, parts.cols, contrib.T)
        acc += (cb * a[None, :]) @ E
        out += acc.real
        if progress is not None:
            progress((n + 1) / len(blocks))

    nk = len(keys)
    yd = reference(t) if reference is not None else np.zeros(t.size)
    yd1 = reference.derivative(t, 1) * T if reference is not None else np.zeros(t.size)
    if disturbance is not None:
        d0, d1, d2 = disturbance(t), disturbance.derivative(t, 1) * T, disturbance.derivative(t, 2) * T**2
    else:
        d0 = d1 = d2 = np.zeros(t.size)
    res = {key: out[i] + D[i] * d0 for i, key in enumerate(keys)}
    u = out[nk] + d0
    D_th = plant.feedthrough["theta"]
    theta_dot_hat = out[nk + 1] + ki * l * D_th * yd - c0 * D_th * d0 + D_th * d1
    udd_hat = out[nk + 2] - ki * l * c0 * yd + ki * l * yd1 + c0 * c0 * d0 - c0 * d1 + d2
    if tail_correction and plant.tail.get("tau", 0.0) != 0.0:
        res["tau"] = res["tau"] + plant.tail["tau"] * (udd_hat - udd_hat[0] * _tail_transient(plant, ki, th))
    result = {"t": t, "lambda": res["lambda"], "y": res["y"], "y_d": yd, "u": u, "tau": res["tau"],
              "shear": res["shear"], "theta": res["theta"], "theta_dot": theta_dot_hat / T,
              "theta_ddot": (res["tau"] - u) / arm.hub_inertia, "vxx0": u / EI, "u_ddot": udd_hat / T**2}
    row = nk + 3
    if has_x:
        nx = plant.x.size
        wx = out[row:row + nx].T + (plant.dc_w + plant.residues_w.sum(axis=1))[None, :] * d0[:, None]
        result["v"] = plant.x[None, :] * result["theta"][:, None] - wx
        row += nx
    if states:
        eta = out[row:row + N].T
        eta_dot = out[row + N:row + 2 * N].T
        result["eta"], result["eta_dot"] = eta, eta_dot
    if states and plant.omega_values is None:
        # beam energy: w = sum q_m sin(m pi x/l), q_m = 2 l^2 eta_m/(EI m^3 pi^3) (docs/simulation.md §5)
        mpi = plant.mode * np.pi
        qm = 2 * l**2 * eta / (EI * mpi**3)
        qd = 2 * l**2 * eta_dot / (EI * mpi**3) / T
        result["energy"] = 0.25 * l * (arm.rho * (qd**2).sum(axis=1) + EI * ((mpi / l) ** 4 * qm**2).sum(axis=1))
    result["modes"] = cl
    return result
