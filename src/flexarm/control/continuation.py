r"""The closed-loop poles mode by mode: the characteristic function chi, Newton on chi, continuation in k_I.

The machinery under :func:`flexarm.control.poles.closed_loop_poles`,
:func:`flexarm.control.stability.stability_degree` and the perturbed loops of
:mod:`flexarm.control.robust`; it works on any plant of the protocol of
:mod:`flexarm.control.plant`.

Characteristic function
-----------------------
For a plant ``G = num/den`` written as a ratio of *entire* functions of
``s_hat`` (scaled by a common positive factor, so neither overflows), the
closed-loop poles ``1 + (k_I l / s_hat) G = 0`` (Eq. 29) are exactly the zeros of

.. math:: \chi(\hat s) = \hat s\,\mathrm{den}(\hat s) + k_I\,l\,\mathrm{num}(\hat s),

(:func:`characteristic`) which is entire, so it has no poles to cancel and
counts *every* closed-loop pole -- including modes that a pole-zero
cancellation makes uncontrollable (e.g. the odd pinned modes at k = 1/2, which
stay at ``s_hat = j n^2 pi^2``). For G_yu (Eq. 20), ``num = N(beta, k)/beta``,
``den = 2 l S/beta^2``.

Modes
-----
Mode ``n`` is the closed-loop pole that starts at the open-loop pole ``p_n``
at ``k_I = 0`` (label 0: the integrator pole, which starts at 0).
:func:`solve_modes` finds each one by

1. :func:`continuation` in k_I from 0 (integrator pole and low modes): Euler
   predictor ``dp/dk_I = -l num / chi'`` and a Newton corrector, adaptive
   steps, vectorised over all tracked poles; or
2. :func:`newton` on chi directly from the plant's ``mode_guess`` (high modes,
   whose first-order shift is small against the mode spacing; for G_yu the
   two-term asymptotic formula :func:`flexarm.control.highmodes.yu_asymptotic_pole`).

:func:`mode_poles` adds the integrator. That no pole is missed in a region is
checked by :mod:`flexarm.control.poles` (argument principle and rectangle search).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "PoleCountError",
    "characteristic",
    "classify_modes",
    "continuation",
    "mode_guesses",
    "mode_poles",
    "newton",
    "relative_residual",
    "solve_modes",
]

_NEWTON_TOL = 1e-14
_GAMMA = 0.318309886  # imaginary detour of the gain path (1/pi; any generic value)


class PoleCountError(RuntimeError):
    """The argument-principle count disagrees with the poles found (or the continuation that finds them fails)."""


# ---------------------------------------------------------------------------
# characteristic function and Newton
# ---------------------------------------------------------------------------


def characteristic(plant, shat, ki: float, *, derivative: bool = False):
    """Scaled ``chi = s den + k_I l num`` (and ``chi'``, ``dchi/dk_I = l num``).

    Returns ``chi`` or ``(chi, dchi_ds, dchi_dki, size)`` where ``size = |s
    den| + k_I l |num|`` is the natural scale for the relative residual.
    """
    s = np.asarray(shat, dtype=complex)
    l = plant.length
    if not derivative:
        num, den = plant.num_den(s)
        return s * den + ki * l * num
    num, den, dnum, dden = plant.num_den(s, derivative=True)
    chi = s * den + ki * l * num
    return chi, den + s * dden + ki * l * dnum, l * num, np.abs(s * den) + ki * l * np.abs(num)


def relative_residual(plant, s, ki):
    """``|chi| / (|s den| + k_I l |num|)`` at ``s`` (inf where it is not finite)."""
    chi, _, _, size = characteristic(plant, s, ki, derivative=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.abs(chi) / size
    return np.where(np.isfinite(r), r, np.inf)


def newton(plant, ki, s, *, maxstep=None, maxiter=40, real=None, tol=_NEWTON_TOL):
    """Vectorised Newton on chi; returns (s, converged). ``real`` marks roots kept on the real axis.

    The iteration of :func:`flexarm.control.batch.newton_batch` (per element: a step limited to
    ``maxstep``, stopped at ``|step| <= tol max(1, |s|)``), on the plant's :func:`characteristic`.
    """
    from .batch import newton_batch

    return newton_batch(lambda idx, z, k: characteristic(plant, z, k, derivative=True), s, ki, maxstep=maxstep,
                        maxiter=maxiter, real=real, tol=tol)


# ---------------------------------------------------------------------------
# continuation in k_I and the modes
# ---------------------------------------------------------------------------


def continuation(plant, ki_target, p0, scale, k0=0.0):
    """Track the roots ``p0`` (at ``k_I = k0``) to ``k_I = ki_target``; all together, adaptive step.

    The gain follows the complex path ``k(t) = k0 + (ki - k0)(t + j g t(1-t))``,
    ``t: 0 -> 1`` (``g = 1/pi``): it is real only at the ends, so two roots
    generically never meet on the way (the "gamma trick" of homotopy
    continuation) -- a real-axis break-in/breakaway of the real-gain locus
    (e.g. the first pair and the integrator pole at k = -2) is passed without
    a double root. Roots are tracked in both half-planes (pass conjugates
    too). Euler predictor along ``dp/dt = -l num k'(t) / chi'``, loose Newton
    corrector (1e-9) on the way and a tight one (1e-14) at the end; a step is
    refused (and shortened) when the corrector does not converge, moves a
    root by more than a fraction of its length scale or makes two roots
    coincide. Returns ``(roots, steps)``.
    """
    p = np.array(p0, dtype=complex, copy=True)
    span = ki_target - k0

    def kof(t):
        return k0 + span * (t + 1j * _GAMMA * t * (1.0 - t))

    t = 0.0
    h = 0.25
    steps = 0
    while t < 1.0:
        h = min(h, 1.0 - t)
        kt = kof(t)
        _, dchi, dk, _ = characteristic(plant, p, kt, derivative=True)
        tangent = -dk * span * (1.0 + 1j * _GAMMA * (1.0 - 2.0 * t)) / dchi
        lim = 0.3 * np.maximum(scale, 0.1 * np.abs(p))
        move = np.abs(tangent) * h
        if np.any(move > lim):
            h = min(h, float(np.min(lim / np.maximum(np.abs(tangent), 1e-300))))
        pred = p + h * tangent
        tnew = t + h if t + h < 1.0 - 1e-15 else 1.0
        q, conv = newton(plant, kof(tnew) if tnew < 1.0 else ki_target, pred, maxiter=6, maxstep=0.5 * lim, tol=1e-9)
        ok = bool(np.all(conv)) and bool(np.all(np.abs(q - pred) <= 0.5 * lim))
        if ok and q.size > 1:
            d = np.abs(q[:, None] - q[None, :]) + np.eye(q.size) * 1e300
            ok = bool(np.min(d) > 1e-8 * (1.0 + np.min(np.abs(q))))
        if ok:
            p, t = q, tnew
            h *= 2.0
        else:
            h *= 0.3
            if h < 1e-13:
                raise PoleCountError("continuation in k_I stalled (two closed-loop poles meet?); "
                                     "try a slightly different k_I")
        steps += 1
        if steps > 20000:  # pragma: no cover
            raise PoleCountError("continuation in k_I did not finish in 20000 steps")
    p, _ = newton(plant, ki_target, p, maxiter=10)
    near_real = np.abs(p.imag) <= 1e-9 * np.maximum(1.0, np.abs(p))
    if np.any(near_real):  # polish on the real axis (chi is real there)
        pr, _ = newton(plant, ki_target, p[near_real].real + 0j, maxiter=10, real=np.ones(int(near_real.sum()), bool))
        p[near_real] = pr.real
    return p, steps


def mode_guesses(plant, n, ki):
    """Starting guesses for the closed-loop poles of modes ``n``: ``plant.mode_guess`` or first order."""
    if hasattr(plant, "mode_guess"):
        return np.asarray(plant.mode_guess(n, ki), dtype=complex)
    p = plant.poles(n)
    return p - ki * plant.length * plant.residues(n) / p


def classify_modes(plant, ki, n):
    """Open-loop poles, their spacing and the easy/hard split of :func:`solve_modes` for modes ``n``."""
    p_open = plant.poles(n)
    below = np.where(n == 1, 0.0, plant.poles(np.maximum(n - 1, 1)))
    above = plant.poles(n + 1)
    gap = np.minimum(np.abs(p_open - below), np.abs(above - p_open))
    shift = np.abs(ki * plant.length * plant.residues(n) / p_open)
    return p_open, gap, shift < 0.08 * gap


def solve_modes(plant, ki, n, integrator=False):
    """Closed-loop poles of the modes with indices ``n`` (array, increasing).

    A mode is *easy* when its first-order shift ``k_I l |r_n / p_n|`` is below
    8% of the spacing of the open-loop poles around it: then Newton from
    ``mode_guess`` (checked not to wander off), otherwise continuation in k_I.
    Returns (poles, continuation steps, number continued); with
    ``integrator=True`` the integrator pole is tracked too and the first item
    is ``(poles, labels)`` (label 0 for the integrator).
    """
    n = np.asarray(n, dtype=int)
    if n.size == 0:
        if integrator:
            p0, st = continuation(plant, ki, np.array([0j]), np.array([1.0]))
            return (p0, np.zeros(1, int)), st, 0
        return np.zeros(0, complex), 0, 0
    p_open = plant.poles(n)
    below = plant.poles(n - 1) if n[0] > 1 else np.concatenate([[0.0], plant.poles(n[1:] - 1)])
    below = np.where(n == 1, 0.0, below)
    above = plant.poles(n + 1)
    gap = np.minimum(np.abs(p_open - below), np.abs(above - p_open))
    shift = np.abs(ki * plant.length * plant.residues(n) / p_open)
    easy = shift < 0.08 * gap
    out = np.zeros(n.size, complex)
    steps = 0
    if np.any(easy):
        e = np.flatnonzero(easy)
        g = mode_guesses(plant, n[e], ki)
        on_axis = p_open[e].imag == 0  # real open-loop poles (perturbed plants): keep Newton on the real axis
        g = np.where(on_axis, g.real + 0j, g)
        pe, conv = newton(plant, ki, g, maxstep=0.1 * gap[e], real=on_axis if np.any(on_axis) else None)
        moved = ~conv | (np.abs(pe - g) > 0.2 * gap[e])
        out[e] = pe
        easy[e[moved]] = False
    hard = np.flatnonzero(~easy)
    # track each hard mode and its conjugate (and the integrator), in the whole plane; a real open-loop
    # pole (a perturbed plant, flexarm.control.robust) is its own conjugate and is started once
    cj = hard[p_open[hard].imag != 0]
    starts = np.concatenate([p_open[hard], np.conj(p_open[cj])])
    scale = np.concatenate([gap[hard], gap[cj]])
    origin = np.concatenate([hard, cj])
    if integrator:
        starts = np.concatenate([[0j], starts])
        scale = np.concatenate([[abs(p_open[0])], scale])
        origin = np.concatenate([[-1], origin])
    if starts.size:
        ph, steps = continuation(plant, ki, starts, scale)
        # the tracked set must be closed under conjugation; keep the upper half (reals as they are)
        up, lo = np.sort_complex(ph[ph.imag > 0]), np.sort_complex(np.conj(ph[ph.imag < 0]))
        if up.size != lo.size or (up.size and np.max(np.abs(up - lo) / np.maximum(1.0, np.abs(up))) > 1e-8):
            raise PoleCountError("continuation lost the conjugate symmetry of the roots; try a slightly different k_I")
        keep = ph.imag >= 0
        ph, origin = ph[keep], origin[keep]
        lab = np.where(origin < 0, 0, n[np.maximum(origin, 0)])
        hard_out = ph
        hard_lab = lab
    else:
        hard_out, hard_lab = np.zeros(0, complex), np.zeros(0, int)
    out_lab = n.copy()
    easy_idx = np.flatnonzero(easy)
    out = np.concatenate([hard_out, out[easy_idx]])
    labels_all = np.concatenate([hard_lab, out_lab[easy_idx]])
    order = np.argsort(labels_all, kind="stable")
    out, labels_all = out[order], labels_all[order]
    if not integrator:
        return out, steps, int(hard.size)
    return (out, labels_all), steps, int(hard.size)


def mode_poles(plant, ki, nmax):
    """Closed-loop poles of the integrator (label 0) and modes 1..nmax (Im >= 0), with labels.

    Returns ``(poles, labels, info)``, ``info`` counting the modes continued and solved by Newton only.
    """
    (poles, labels), steps, hard = solve_modes(plant, ki, np.arange(1, nmax + 1), integrator=True)
    return poles, labels, {"continued": hard + 1, "newton_only": int(nmax - hard), "continuation_steps": steps}
