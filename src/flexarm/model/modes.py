r"""Natural frequencies and open-loop poles of the general arm, found completely (Wittrick-Williams count).

Two eigenvalue problems of the undamped arm (:mod:`flexarm.model.bvp`, ``docs/real-arms.md``):

``"hub"``
    the unforced arm, ``tau = 0``, the hub free to rotate with its inertia I_h: the natural
    frequencies (``flexarm modes``), the poles of every transfer function from tau. For the paper's
    arm the force poles ``beta_n(eps)`` of Eq. (16).
``"u"``
    the arm under the input u of Eq. (19) held at zero (the hub inertia compensated, the root a
    moment-free pin): the poles of every transfer function from u (``n pi`` for the paper's arm).
``"clamped"``
    the root clamped (``theta = 0``): the zeros of theta/u (the clamped-pinned ``c_n`` for the
    paper's arm).

Both are self-adjoint: the eigenvalues ``omega_hat^2 = beta^4`` are real and >= 0. There are no
closed-form brackets for a general tip, so the roots are counted instead. The
**Wittrick-Williams theorem** (Wittrick & Williams 1971) gives the exact number of eigenvalues
below ``omega_hat``:

.. math:: J(\hat\omega) = J_0(\hat\omega) + s\{\mathbf K(\hat\omega)\},

where ``K`` is the exact dynamic stiffness matrix of the beam on its free end degrees of freedom
(``theta(0)``, ``w(1)``, ``theta(1)``; ``w(0) = 0``, and ``w(1) = 0`` on a rigid surface) plus the
lumped terms (``-eps omega^2`` on the hub rotation for ``"hub"``, ``K_hat - mu_M omega^2`` on the tip
deflection, ``-mu_J omega^2`` on the tip rotation), ``s{K}`` its number of negative eigenvalues and
``J_0`` the number of clamped-clamped beam frequencies (``cosh b cos b = 1``) below
``omega_hat``: one in each ``(n pi, (n+1) pi)``, n >= 1, located by the sign of ``1 - cosh b cos b``.
With ``D = 1 - cosh b cos b`` the dynamic stiffness of the uniform beam on
``(w_0, w'_0, w_1, w'_1)`` is (dimensionless, the sign convention of the FE engine)

.. math:: \frac1D\begin{pmatrix} b^3 P & b^2 S & -b^3 Q & b^2 Q_m \\ & b R & -b^2 Q_m & b Q_3 \\
          & & b^3 P & -b^2 S \\ \text{sym.} & & & b R \end{pmatrix},
          \quad Q_m = \cosh b - \cos b,\ Q_3 = \sinh b - \sin b,

evaluated as ratios of scaled functions. Counting at every point of a grid in beta, each grid
interval is known to hold exactly ``J(b_{i+1}) - J(b_i)`` roots; intervals with one root are solved
by safeguarded Newton on the characteristic function (``Delta`` for ``"u"``, the numerator of
``tau/u`` for ``"hub"``), intervals with more are subdivided until the roots are separated. No
root can be missed or found twice, and the number of zero-frequency (rigid-body) modes is
``J(0+)``. The textbook checks (cantilever 1.87510407, 4.69409113; clamped-pinned 3.92660231;
cantilever with a tip mass equal to the beam mass 1.24791741) are in ``tests/model/test_modes.py``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..validation import InputError, check_count
from .arm import Arm
from .bvp import ArmCoefficients, arm_coefficients
from .reduced import reduced_real
from .roots import RootSet, newton_bracketed

__all__ = ["PROBLEMS", "NaturalFrequencies", "crossover_beta", "eigenvalue_count", "eigenvalues", "natural_frequencies",
           "rigid_body_modes", "u_poles"]

#: the eigenvalue problems: "hub" (tau = 0, free hub) and "u" (u = 0: the poles of the u-input functions)
PROBLEMS = ("hub", "u", "clamped")
MAX_COUNT = 200_000
_EPS = np.finfo(float).eps


def _undamped(coef: ArmCoefficients) -> ArmCoefficients:
    return ArmCoefficients(coef.mu_M, coef.mu_J, coef.K_hat, 0.0, 0.0, coef.eps)


def _stiffness(coef: ArmCoefficients, beta: np.ndarray, problem: str) -> np.ndarray:
    """Dynamic stiffness on the free end dofs plus the lumped terms, shape (n, m, m), real.

    The entries are ratios of the reduced functions of :mod:`flexarm.model.reduced` (``D = z T_r``):
    ``b R/D = R_r/T_r``, ``b^2 Q_m/D = Q_mr/T_r``, ``b Q_3/D = Q_3r/T_r``, ``b^3 P/D = P_r/T_r``,
    ``b^2 S/D = S_r/T_r`` -- accurate at every beta, the static stiffness (4, 6, 2, 12, 6) at 0.
    """
    b = np.asarray(beta, dtype=float)
    f = reduced_real(b)
    with np.errstate(divide="ignore", invalid="ignore"):
        T = f["Tr"]
        k_tt = f["Rr"] / T  # theta-theta (either end)
        k_tw = -f["Qmr"] / T  # theta_0 - w_1
        k_tt2 = f["Q3r"] / T  # theta_0 - theta_1
        k_ww = f["Pr"] / T  # w_1 - w_1
        k_wt = -f["Sr"] / T  # w_1 - theta_1
    w2 = b**4  # omega_hat^2
    hub = -coef.eps * w2 if problem == "hub" else np.zeros_like(b)
    tipr = -coef.mu_J * w2
    if problem == "clamped":  # theta(0) = 0: the dofs w(1), theta(1) (or theta(1) alone)
        if coef.rigid:
            return (k_tt + tipr)[..., None, None]
        K = np.empty(b.shape + (2, 2))
        K[..., 0, 0] = k_ww + coef.K_hat - coef.mu_M * w2
        K[..., 0, 1] = K[..., 1, 0] = k_wt
        K[..., 1, 1] = k_tt + tipr
        return K
    if coef.rigid:
        K = np.empty(b.shape + (2, 2))
        K[..., 0, 0] = k_tt + hub
        K[..., 0, 1] = K[..., 1, 0] = k_tt2
        K[..., 1, 1] = k_tt + tipr
        return K
    K = np.empty(b.shape + (3, 3))
    K[..., 0, 0] = k_tt + hub
    K[..., 0, 1] = K[..., 1, 0] = k_tw
    K[..., 0, 2] = K[..., 2, 0] = k_tt2
    K[..., 1, 1] = k_ww + coef.K_hat - coef.mu_M * w2
    K[..., 1, 2] = K[..., 2, 1] = k_wt
    K[..., 2, 2] = k_tt + tipr
    return K


def _clamped_count(beta: np.ndarray) -> np.ndarray:
    """J_0: number of roots of cosh b cos b = 1 in (0, beta) (one in each (n pi, (n+1) pi), n >= 1)."""
    b = np.asarray(beta, dtype=float)
    m = np.floor(b / np.pi).astype(np.int64)
    D = np.exp(-b) - 0.5 * (1.0 + np.exp(-2.0 * b)) * np.cos(b)  # sign of 1 - cosh cos
    past = np.sign(D) == np.where(m % 2 == 1, -1.0, 1.0)  # the sign after the root of (m pi, (m+1) pi)
    return np.where(m >= 1, m - 1 + past.astype(np.int64), 0)


def _count(coef: ArmCoefficients, beta: np.ndarray, problem: str, chunk: int = 65_536) -> np.ndarray:
    """Wittrick-Williams count of eigenvalues with omega_hat < beta^2 (beta > 0), vectorised (in chunks)."""
    beta = np.asarray(beta, dtype=float)
    if beta.size > chunk:
        flat = beta.ravel()
        return np.concatenate([_count(coef, flat[i:i + chunk], problem) for i in range(0, flat.size, chunk)]
                              ).reshape(beta.shape)
    K = _stiffness(coef, beta, problem)
    return _clamped_count(beta) + _negative_count(K)


def _negative_count(K: np.ndarray) -> np.ndarray:
    """Number of negative eigenvalues of symmetric 1x1, 2x2 or 3x3 matrices (batched), by Sylvester's law of
    inertia: the signs of the pivots of the LDL^T factorisation ``d_1 = a11``, ``d_2 = a22 - a12^2/a11``,
    ``d_3 = det / (d_1 d_2)``; where a pivot is (numerically) zero, the eigenvalues themselves."""
    m = K.shape[-1]
    a11 = K[..., 0, 0]
    if m == 1:
        return (a11 < 0).astype(np.int64)
    a12, a22 = K[..., 0, 1], K[..., 1, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        d2 = a22 - a12 * a12 / a11
        neg = (a11 < 0).astype(np.int64) + (d2 < 0)
        if m == 3:
            a13, a23, a33 = K[..., 0, 2], K[..., 1, 2], K[..., 2, 2]
            det = (a11 * (a22 * a33 - a23 * a23) - a12 * (a12 * a33 - a23 * a13) + a13 * (a12 * a23 - a22 * a13))
            d3 = det / (a11 * d2)
            neg = neg + (d3 < 0)
            bad = ~np.isfinite(d3)
        else:
            bad = ~np.isfinite(d2)
        A = np.abs(K)
        scale = A[..., 0, 0]
        for i in range(1, m * m):  # the largest |entry| (NaN propagates as in np.max), without a reduction
            scale = np.maximum(scale, A[..., i // m, i % m])
        bad |= np.abs(a11) <= 1e-12 * scale
        bad |= np.abs(d2) <= 1e-12 * scale
    if np.any(bad):  # a tiny pivot: the eigenvalues decide
        neg[bad] = np.sum(np.linalg.eigvalsh(K[bad]) < 0, axis=-1)
    return neg


def _char(coef: ArmCoefficients, beta, problem: str, derivative: bool = False):
    """The real characteristic function (scaled) at real beta, and with ``derivative`` f/f' (Newton step in beta).

    The real fast path of :func:`flexarm.model.reduced.reduced_real`: the arm is undamped, so every
    function is real on the real beta axis (``s_hat^2 = -beta^4``); the formulas of
    :mod:`flexarm.model.bvp` (Delta for ``"u"``, Delta + eps s^2 n_theta for ``"hub"``, n_theta for
    ``"clamped"``), with their beta-derivatives from the z-derivatives (``dz/dbeta = 4 beta^3``).
    """
    b = np.asarray(beta, dtype=float)
    names = ("Rr", "Sr") if coef.rigid else ("Rr", "Sr", "C")
    if problem != "u":
        names = names + (("Tr",) if coef.rigid else ("Tr", "Pr", "C", "One"))
    f = reduced_real(b, derivative=derivative, names=tuple(dict.fromkeys(names)))
    b3 = b * b * b
    s2 = -(b3 * b)  # s_hat^2 = -beta^4
    Y = coef.mu_J * s2
    Z = None if coef.rigid else coef.mu_M * s2 + coef.K_hat
    den = nth = None
    if problem != "clamped":
        den = (Y * f["Rr"] + 2.0 * f["Sr"] if coef.rigid else
               Y * Z * f["Rr"] + s2 * f["Rr"] + 2.0 * Z * f["Sr"] + 2.0 * Y * f["C"])
    if problem != "u":
        nth = (Y * f["Tr"] + f["Rr"] if coef.rigid else
               f["One"] + f["C"] + Y * Z * f["Tr"] + Z * f["Rr"] + Y * f["Pr"])
    val = den if problem == "u" else nth if problem == "clamped" else den + coef.eps * s2 * nth
    if not derivative:
        return val
    zb = 4.0 * b3  # dz/dbeta
    g = {n: f["d" + n] * zb for n in names}
    ds2 = -zb
    dY = coef.mu_J * ds2
    dden = dnth = None
    if coef.rigid:
        if problem != "clamped":
            dden = dY * f["Rr"] + Y * g["Rr"] + 2.0 * g["Sr"]
        if problem != "u":
            dnth = dY * f["Tr"] + Y * g["Tr"] + g["Rr"]
    else:
        dZ = coef.mu_M * ds2
        YZ, dYZ = Y * Z, dY * Z + Y * dZ
        if problem != "clamped":
            dden = (dYZ * f["Rr"] + YZ * g["Rr"] + ds2 * f["Rr"] + s2 * g["Rr"] + 2.0 * (dZ * f["Sr"] + Z * g["Sr"])
                    + 2.0 * (dY * f["C"] + Y * g["C"]))
        if problem != "u":
            dnth = g["C"] + dYZ * f["Tr"] + YZ * g["Tr"] + dZ * f["Rr"] + Z * g["Rr"] + dY * f["Pr"] + Y * g["Pr"]
    dval = (dden if problem == "u" else dnth if problem == "clamped"
            else dden + coef.eps * (ds2 * nth + s2 * dnth))
    with np.errstate(divide="ignore", invalid="ignore"):
        return val, val / dval


def eigenvalue_count(arm: Arm, omega_hat, problem: str = "hub") -> np.ndarray:
    """Number of eigenvalues ``< omega_hat`` (dimensionless, > 0) of the undamped arm (Wittrick-Williams).

    Zero-frequency (rigid-body) modes are counted. ``problem``: :data:`PROBLEMS`.
    """
    if problem not in PROBLEMS:
        raise InputError(f"problem must be one of {', '.join(PROBLEMS)}, got {problem!r}")
    w = np.asarray(omega_hat, dtype=float)
    if np.any(~np.isfinite(w)) or np.any(w <= 0):
        raise InputError("omega_hat must be finite and > 0")
    return _count(_undamped(arm_coefficients(arm)), np.sqrt(w), problem)


@dataclass(frozen=True)
class NaturalFrequencies:
    """The first positive eigenvalues of one problem of the undamped arm, ascending.

    Attributes
    ----------
    problem : str
    beta : ndarray
        ``beta_n`` (``omega_hat_n = beta_n^2``, ``omega_n = beta_n^2 / T`` rad/s).
    rigid_body_modes : int
        Number of zero-frequency modes (not in ``beta``).
    T : float
    count_check : dict
        The Wittrick-Williams counts that certify the list: ``{"beta_top", "count_below_top", "found"}``.
    residual : ndarray
        ``|f/f'| / beta`` at each root (relative Newton distance).
    arm : Arm
    notes : list of str
    """

    problem: str
    beta: np.ndarray
    rigid_body_modes: int
    T: float
    count_check: dict
    residual: np.ndarray
    arm: Arm = field(repr=False, default=None)
    notes: list = field(default_factory=list)

    @property
    def omega_hat(self) -> np.ndarray:
        return self.beta**2

    @property
    def omega_rad_s(self) -> np.ndarray:
        return self.beta**2 / self.T

    @property
    def frequency_hz(self) -> np.ndarray:
        return self.omega_rad_s / (2.0 * math.pi)

    def to_dict(self) -> dict:
        return {"problem": self.problem, "beta": [float(b) for b in self.beta],
                "omega_rad_s": [float(w) for w in self.omega_rad_s],
                "omega_hat": [float(w) for w in self.omega_hat],
                "frequency_hz": [float(f) for f in self.frequency_hz],
                "rigid_body_modes": int(self.rigid_body_modes), "T": self.T, "count_check": self.count_check,
                "max_residual": float(np.max(self.residual)) if self.residual.size else 0.0,
                "arm": None if self.arm is None else self.arm.to_dict(), "notes": list(self.notes),
                "units": "beta dimensionless; omega_hat = beta^2 = T omega; omega_rad_s = beta^2/T"}

    def __str__(self) -> str:
        what = {"hub": "natural frequencies (tau = 0, hub free with inertia I_h)",
                "u": "poles of the u-input transfer functions (u = 0)",
                "clamped": "frequencies with the root clamped (the zeros of theta/u)"}[self.problem]
        lines = [f"{what}; rigid-body modes: {self.rigid_body_modes}; "
                 f"Wittrick-Williams count below beta = {self.count_check['beta_top']:.6g}: "
                 f"{self.count_check['count_below_top']} (found {self.count_check['found']})",
                 f"{'n':>5} {'beta':>20} {'omega_hat':>18} {'omega rad/s':>16} {'f Hz':>14}"]
        for i, b in enumerate(self.beta):
            lines.append(f"{i + 1:>5} {b:20.14g} {b * b:18.12g} {b * b / self.T:16.10g} "
                         f"{b * b / self.T / (2 * math.pi):14.8g}")
        lines += [f"note: {n}" for n in self.notes]
        return "\n".join(lines)


def illinois(fun, lo, hi, flo, fhi, iters=80, rtol=4 * _EPS, noise: float = 1e-11, brackets: bool = False):
    """Vectorised Illinois (modified regula falsi) on brackets ``lo < hi`` with a sign change.

    Converged when the bracket is below ``rtol`` relative, or |f| below
    ``noise * min(|f(lo)|, |f(hi)|)`` (where the rounding of f would slow it and the caller polishes
    by Newton; ``noise = 0`` runs to the bracket tolerance). Returns the last iterates (and the
    brackets if asked).
    """
    lo, hi, flo, fhi = (np.array(v, dtype=float) for v in (lo, hi, flo, fhi))
    noise = noise * np.minimum(np.abs(flo), np.abs(fhi))  # |f| this small: a Newton step finishes it
    side = np.zeros(lo.size, dtype=int)
    last = np.full(lo.size, np.inf)
    act = np.arange(lo.size)
    for _ in range(iters):
        if act.size == 0:
            break
        a, b, fa, fb = lo[act], hi[act], flo[act], fhi[act]
        with np.errstate(divide="ignore", invalid="ignore"):
            x = (a * fb - b * fa) / (fb - fa)
        bad = ~np.isfinite(x) | (x <= a) | (x >= b)
        x = np.where(bad, 0.5 * (a + b), x)
        fx = fun(x)
        left = np.sign(fx) == np.sign(fa)
        sd = side[act]
        lo[act], hi[act] = np.where(left, x, a), np.where(left, b, x)
        flo[act] = np.where(left, fx, np.where(sd == -1, 0.5 * fa, fa))
        fhi[act] = np.where(left, np.where(sd == 1, 0.5 * fb, fb), fx)
        side[act] = np.where(left, 1, -1)
        zero = fx == 0
        lo[act[zero]] = hi[act[zero]] = x[zero]
        tol = rtol * np.abs(x)
        done = zero | (hi[act] - lo[act] <= tol) | (np.abs(fx) <= noise[act])
        last[act] = x
        act = act[~done]
    x = np.where(np.isfinite(last), last, 0.5 * (lo + hi))
    if brackets:
        return x, lo, hi
    return x


def _roots_in(coef, problem, lo, hi, counts_lo, counts_hi, depth=0, f_lo=None, f_hi=None):
    """Roots in the intervals (lo, hi) with known counts (and the characteristic function at their ends).

    An interval with one root and a sign change is solved by Illinois; one with more roots (or one
    root and no sign change: an end next to a singularity of the scaled function) is subdivided, its
    counts taken at the new points. Returns (roots, relative Newton residuals).
    """
    out_b, out_r = [], []
    n = counts_hi - counts_lo
    fa = _char(coef, lo, problem) if f_lo is None else f_lo
    fb = _char(coef, hi, problem) if f_hi is None else f_hi
    one = n == 1
    change = np.sign(fa) * np.sign(fb) < 0
    solve = one & change
    if np.any(solve):
        a0, b0 = lo[solve], hi[solve]
        # three Illinois steps (no derivative) from the bracket, then Newton safeguarded in it to 4 ulp
        r, lb, hb = illinois(lambda x: _char(coef, x, problem), a0, b0, fa[solve], fb[solve], iters=3,
                              brackets=True)
        r = newton_bracketed(lambda x: _char(coef, x, problem, derivative=True), lb, hb, r, np.sign(fa[solve]))
        _, st = _char(coef, r, problem, derivative=True)
        out_b.append(r)
        out_r.append(np.abs(st) / np.maximum(r, 1.0))
    exact = one & ~change & ((fa == 0) | (fb == 0))  # a root exactly at a grid point
    if np.any(exact):
        out_b.append(np.where(fa[exact] == 0, lo[exact], hi[exact]))
        out_r.append(np.zeros(int(np.sum(exact))))
    split = np.flatnonzero((n >= 2) | (one & ~change & ~exact))
    for i in split:
        a, b = float(lo[i]), float(hi[i])
        if depth > 60 or b - a <= 8 * _EPS * b:  # unresolvable: a multiple root at (a + b)/2
            out_b.append(np.full(int(n[i]), 0.5 * (a + b)))
            out_r.append(np.full(int(n[i]), (b - a) / b))
            continue
        g = np.linspace(a, b, 9)
        c = _count(coef, g[1:-1], problem)
        cs = np.concatenate([[counts_lo[i]], c, [counts_hi[i]]])
        fg = np.concatenate([[fa[i]], _char(coef, g[1:-1], problem), [fb[i]]])
        bb, rr = _roots_in(coef, problem, g[:-1], g[1:], cs[:-1], cs[1:], depth + 1, fg[:-1], fg[1:])
        out_b.append(bb)
        out_r.append(rr)
    if not out_b:
        return np.zeros(0), np.zeros(0)
    return np.concatenate(out_b), np.concatenate(out_r)


def _grid(beta_top, per_pi=2, dense_to=40.0):
    """Grid points in (0, beta_top]: ``per_pi`` per pi up to ``dense_to`` (where the tip's transitions and
    the contact mode sit), one per pi beyond (the eigenvalues are then about pi apart; an interval with
    two is subdivided by the counts)."""
    d = min(beta_top, dense_to)
    g = np.linspace(0.0, d, int(math.ceil(d / math.pi * per_pi)) + 1)[1:]
    if beta_top > d:
        g = np.concatenate([g, np.linspace(d, beta_top, int(math.ceil((beta_top - d) / math.pi)) + 1)[1:]])
    # keep grid points off the clamped-clamped roots (the dynamic stiffness is infinite there)
    return g * (1.0 + 1.37e-9)


def eigenvalues(arm: Arm, count: int, problem: str = "hub") -> NaturalFrequencies:
    """The first ``count`` positive eigenvalues of ``problem`` for the undamped ``arm`` (complete).

    Damping (contact damping, structural damping) is left out: these are the undamped
    frequencies, the starting points of the damped poles (:mod:`flexarm.control.armplant`).
    """
    count = check_count("count", count, maximum=MAX_COUNT)
    if problem not in PROBLEMS:
        raise InputError(f"problem must be one of {', '.join(PROBLEMS)}, got {problem!r}")
    coef = _undamped(arm_coefficients(arm))
    rigid = rigid_body_modes(arm, problem)
    b0 = 1e-3  # below the first positive eigenvalue: the count there is the rigid-body modes only
    need = count + rigid
    top = (count + 1.5) * math.pi
    for _ in range(60):  # one count of the grid checks both ends: only rigid-body modes below b0, enough below top
        grid = _grid(top)
        g = np.concatenate([[b0], grid[grid > b0]])
        c = _count(coef, g, problem)
        if c[0] > rigid:
            b0 *= 0.1
            if b0 < 1e-12:  # pragma: no cover
                raise RuntimeError("an eigenvalue below beta = 1e-12 (omega_hat < 1e-24): the arm is nearly free")
        elif c[-1] < need:
            top *= 1.5
        else:
            break
    else:  # pragma: no cover
        raise RuntimeError("could not bracket the requested eigenvalues")
    if np.any(np.diff(c) < 0):  # the count is monotone; a drop means a grid point sat on a singularity
        g = g * (1.0 + 3.1e-8)
        c = _count(coef, g, problem)
    f = _char(coef, g, problem)
    beta, res = _roots_in(coef, problem, g[:-1], g[1:], c[:-1], c[1:], 0, f[:-1], f[1:])
    order = np.argsort(beta)
    beta, res = beta[order][:count], res[order][:count]
    found = int(beta.size)
    check = {"beta_top": float(g[-1]), "count_below_top": int(c[-1] - rigid), "found": found,
             "grid_points": int(g.size), "rigid_below": float(b0)}
    notes = []
    if arm.contact_damping or arm.damping:
        notes.append("undamped frequencies: the contact damping and the structural damping are left out")
    if found < count:  # pragma: no cover
        raise RuntimeError(f"found {found} of {count} eigenvalues")
    return NaturalFrequencies(problem, beta, rigid, arm.T, check, res, arm, notes)


def crossover_beta(arm: Arm) -> float:
    r"""The beta beyond which the tip's high-frequency behaviour has set in (``docs/real-arms.md`` Sec. 5).

    The largest of: where the tip impedance over the beam's, ``zeta = K_hat/beta^3 - mu_M beta``, passes
    1 (the worst residues sit there), ``mu_J^(-1/3)`` (the rotary inertia takes over) and ``1/mu_M`` (the
    mass pins the tip); 0 for the paper's boundary.
    """
    if arm.uses_paper_model:
        return 0.0
    out = []
    if not arm.rigid_contact:
        K, M = arm.contact_stiffness_ratio, arm.tip_mass_ratio
        lo, hi = 1e-6, max(1.0, K ** (1.0 / 3.0)) * 2.0 + 10.0
        f = lambda b: K / b**3 - M * b - 1.0  # noqa: E731  (decreasing in b)
        if f(lo) > 0:
            while f(hi) > 0:
                hi *= 2.0
            for _ in range(100):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if f(mid) > 0 else (lo, mid)
            out.append(hi)
        if M > 0:
            out.append(1.0 / M)
    if arm.tip_inertia > 0:
        out.append(arm.tip_inertia_ratio ** (-1.0 / 3.0))
    return float(max(out)) if out else 0.0


def rigid_body_modes(arm: Arm, problem: str = "hub") -> int:
    """Zero-frequency modes: 1 without a contact spring (K = 0: the arm turns freely about the hub) for
    ``"hub"`` and ``"u"``, else 0 (a clamped root has none)."""
    return 1 if arm.contact_stiffness == 0 and problem != "clamped" else 0


def natural_frequencies(arm: Arm, count: int) -> NaturalFrequencies:
    """The first ``count`` positive natural frequencies of the unforced arm (``tau = 0``, free hub)."""
    return eigenvalues(arm, count, "hub")


def u_poles(arm: Arm, count: int) -> RootSet:
    """The first ``count`` poles of the u-input transfer functions (undamped) as a :class:`RootSet`.

    ``s_hat = +-j beta_n^2``; a rigid-body mode (no contact spring) is not listed (its double pole
    at 0 is reported as ``parameter["rigid_body_modes"]``).
    """
    nf = eigenvalues(arm, count, "u")
    b = nf.beta
    n = np.arange(1, b.size + 1)
    return RootSet("arm-poles", n, b, b * b, np.full(b.size, "simple"), b.astype(complex), nf.residual,
                   (b, b), {"rigid_body_modes": nf.rigid_body_modes})
