r"""Initial states: rest, the closed-loop steady state, the Fig. 6 perturbations, any beam state.

The beam deflection is ``w(x) = sum_m q_m sin(m pi x/l)`` with
``q_m = 2 l^2 eta_m/(EI m^3 pi^3)`` (the modal coordinates of the engines;
``docs/simulation.md`` §1), so the static shape of a root moment U is ``eta_m = U``
for every m. Projections:
``eta_m = (EI m^3 pi^3/l^3) int_0^l w(x) sin(m pi x/l) dx``.

**Fig. 6 readings** (``docs/simulation.md`` §6) of "theta(0) - theta_ss = Delta_theta, link
otherwise at steady state":

``"input-step"``
    The offset as an input step: ``w(x,0) = w_ss + Delta_theta phi(x)``,
    ``phi = x - 3x^2/(2l) + x^3/(2l^2)``, zero velocities, integrator unchanged.
    phi is the static shape of the root moment ``3 EI/l`` (``eta_m += 3 EI Delta_theta/l``
    for all m) while the controller keeps ``u(0) = u_ss``: the initial state violates
    the boundary condition ``u = -EI w_xx(0)``. lambda, y, the root shear and tau then
    have no pointwise limit as N grows (their modal terms do not decay); theta and u do.
``"bumpless"``
    The same shape, at rest, with the integrator initialised to its root moment
    (``u_c(0) = u_ss + 3 EI Delta_theta/l``): the arm held at the offset angle and
    handed to the controller. Equal to the steady state of contact force
    ``lambda_ss + 3 EI Delta_theta/l^2`` with the set-point unchanged. lambda, y, shear,
    u, theta converge; tau does not (the control error jumps at t = 0 and the
    joint-torque residues of the response grow like the mode frequency).
``"smooth"``
    ``w(x,0) = w_ss + Delta_theta psi(x)`` with psi a combination of the first two
    pinned-pinned modes chosen so that ``psi'(0) = 1`` while the root moment and the
    controlled output y keep their steady values; integrator unchanged. The initial
    state is compatible with the closed loop to all orders that matter and every
    output converges like N^-3.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..model.arm import Arm
from ..validation import InputError, check_finite
from .engine import InitialModal

__all__ = ["READINGS", "InitialState", "fig6_shape", "modal_initial", "phi_shape"]

READINGS = ("input-step", "bumpless", "smooth")


@dataclass(frozen=True)
class InitialState:
    """A user-given initial state.

    Parameters
    ----------
    u : float, optional
        Integrator state as the controller output [N m] (default: the root moment of
        the shape ``w``, i.e. a compatible start).
    w : callable, optional
        Neutral-axis position ``w(x)`` [m] at t = 0 (vectorised in x [m]); must vanish at
        x = 0 and x = l. Default: straight (w = 0).
    w_t : callable, optional
        Velocity ``w_t(x)`` [m/s] at t = 0. Default: zero.
    """

    u: float | None = None
    w: Callable | None = None
    w_t: Callable | None = None


def phi_shape(x, l):
    """The input-step Fig. 6 perturbation phi(x) = x - 3x^2/(2l) + x^3/(2l^2) (phi'(0) = 1)."""
    x = np.asarray(x, dtype=float)
    return x - 1.5 * x**2 / l + 0.5 * x**3 / l**2


def _smooth_coefficients(k: float, l: float):
    """(modes, c) with psi = sum c_j sin(m_j pi x/l), psi'(0) = 1 and no change of y (Eq. 18)."""
    for pair in ((1, 2), (1, 3), (2, 3)):
        m = np.array(pair, dtype=float)
        K = m * np.pi / l
        # y-change of sin(m pi x/l): k EI psi'''(l) + (k - 1)(-EI psi'''(0)) ~ K^3 [(k - 1) - k (-1)^m]
        g = K**3 * ((k - 1) - k * (-1.0) ** m)
        Amat = np.array([K, g])
        if abs(np.linalg.det(Amat)) > 1e-9 * np.abs(Amat).max() ** 2:
            return np.array(pair), np.linalg.solve(Amat, [1.0, 0.0])
    raise InputError(f"no smooth Fig. 6 shape exists for k = {k:g}")  # pragma: no cover


def fig6_shape(x, arm: Arm, k: float, reading: str = "input-step"):
    """The perturbation shape per unit Delta_theta of a reading, at positions x [m]."""
    x = np.asarray(x, dtype=float)
    if reading in ("input-step", "bumpless"):
        return phi_shape(x, arm.length)
    m, c = _smooth_coefficients(k, arm.length)
    return sum(cj * np.sin(mj * np.pi * x / arm.length) for mj, cj in zip(m, c, strict=True))


def _project(func, arm: Arm, N: int, name: str):
    """eta_m of a shape w(x): (EI m^3 pi^3/l^3) int_0^l w sin(m pi x/l) dx (composite Gauss-Legendre)."""
    l = arm.length
    g, wts = np.polynomial.legendre.leggauss(16)
    panels = max(8, (N + 1) // 2)
    edges = np.linspace(0.0, l, panels + 1)
    half = np.diff(edges) / 2
    xs = (edges[:-1, None] + half[:, None] * (g[None, :] + 1)).ravel()
    ws = (half[:, None] * wts[None, :]).ravel()
    try:
        vals = np.broadcast_to(np.asarray(func(xs), dtype=float), xs.shape)
    except Exception as e:  # a user callable
        raise InputError(f"initial {name}(x) could not be evaluated: {e}") from None
    if not np.all(np.isfinite(vals)):
        raise InputError(f"initial {name}(x) is not finite on [0, l]")
    m = np.arange(1, N + 1)
    S = np.sin(np.outer(m, xs) * np.pi / l)
    return arm.EI * (m * np.pi / l) ** 3 * (S @ (vals * ws))


def _root_moment(func, arm: Arm) -> float:
    """-EI w''(0) of a callable shape (one-sided 5-point difference)."""
    h = arm.length * 1e-3
    xs = h * np.arange(5)
    f = np.asarray(func(xs), dtype=float)
    d2 = (35 * f[0] - 104 * f[1] + 114 * f[2] - 56 * f[3] + 11 * f[4]) / (12 * h * h)
    return float(-arm.EI * d2)


def modal_initial(arm: Arm, k: float, N: int, *, steady_lambda=None, delta_theta: float = 0.0,
                  reading: str = "input-step", initial: InitialState | None = None, d0: float = 0.0) -> InitialModal:
    """The initial state in modal coordinates (N modes) for the options of :func:`flexarm.simulate.simulate`.

    ``d0`` is the input disturbance at t = 0: a steady state keeps the plant input
    ``u = u_c + d`` at ``lambda l``.
    """
    l, EI, T = arm.length, arm.EI, arm.T
    if initial is not None:
        if not isinstance(initial, InitialState):
            raise InputError(f"initial must be a flexarm.simulate.InitialState, got {type(initial).__name__}")
        eta = _project(initial.w, arm, N, "w") if initial.w is not None else np.zeros(N)
        nu = T * _project(initial.w_t, arm, N, "w_t") if initial.w_t is not None else np.zeros(N)
        moment = _root_moment(initial.w, arm) if initial.w is not None else 0.0
        u_c = moment - d0 if initial.u is None else check_finite("initial.u", initial.u)
        return InitialModal(u_c, eta, nu, mismatch=u_c + d0 - moment)
    if reading not in READINGS:
        raise InputError(f"perturbation must be one of {', '.join(READINGS)}, got {reading!r}")
    lam = 0.0 if steady_lambda is None else check_finite("steady_lambda", steady_lambda)
    dth = check_finite("delta_theta", delta_theta)
    U = lam * l
    eta = np.full(N, U)
    u_c = U - d0
    mismatch = 0.0
    if dth != 0.0:
        if reading in ("input-step", "bumpless"):
            dU = 3.0 * EI * dth / l
            eta += dU
            if reading == "bumpless":
                u_c += dU
            else:
                mismatch = -dU
        else:
            modes, c = _smooth_coefficients(k, l)
            for mj, cj in zip(modes, c, strict=True):
                if mj <= N:
                    eta[mj - 1] += dth * cj * EI * l * (mj * np.pi / l) ** 3 / 2  # EI m^3 pi^3 q_m/(2 l^2)
    return InitialModal(u_c, eta, np.zeros(N), mismatch=mismatch)
