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
from .bvp import ArmCoefficients, arm_coefficients, boundary_functions
from .reduced import reduced
from .roots import RootSet, newton_bracketed

__all__ = ["PROBLEMS", "NaturalFrequencies", "eigenvalue_count", "eigenvalues", "natural_frequencies",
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
    f = reduced(b.astype(complex) ** 4, b.astype(complex), derivative=False)
    with np.errstate(divide="ignore", invalid="ignore"):
        T = f.Tr.real
        k_tt = f.Rr.real / T  # theta-theta (either end)
        k_tw = -f.Qmr.real / T  # theta_0 - w_1
        k_tt2 = f.Q3r.real / T  # theta_0 - theta_1
        k_ww = f.Pr.real / T  # w_1 - w_1
        k_wt = -f.Sr.real / T  # w_1 - theta_1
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
    ev = np.linalg.eigvalsh(K)
    neg = np.sum(ev < 0, axis=-1)
    return _clamped_count(beta) + neg


def _char(coef: ArmCoefficients, beta, problem: str, derivative: bool = False):
    """The real characteristic function (scaled) at real beta, and f/f' (Newton step in beta)."""
    b = np.asarray(beta, dtype=float)
    s = 1j * b * b
    bf = boundary_functions(coef, s, derivative=derivative)
    key = {"u": None, "hub": "tau", "clamped": "theta"}[problem]
    f = bf.den if key is None else bf.num[key]
    if not derivative:
        return f.real
    df = bf.dden if key is None else bf.dnum[key]
    dfb = (df * 2j * b).real  # d/dbeta = d/ds * ds/dbeta
    with np.errstate(divide="ignore", invalid="ignore"):
        return f.real, f.real / dfb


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


def _roots_in(coef, problem, lo, hi, counts_lo, counts_hi, depth=0):
    """Roots in (lo, hi) (arrays of intervals) with known counts; returns list of (beta, residual)."""
    out_b, out_r = [], []
    n = counts_hi - counts_lo
    one = n == 1
    if np.any(one):
        a, b = lo[one], hi[one]
        fa = _char(coef, a, problem)
        sign_lo = np.sign(fa)
        ok = sign_lo != 0

        def fun(x):
            return _char(coef, x, problem, derivative=True)

        if np.any(ok):
            r = newton_bracketed(fun, a[ok], b[ok], 0.5 * (a[ok] + b[ok]), sign_lo[ok])
            f, st = _char(coef, r, problem, derivative=True)
            out_b.append(r)
            out_r.append(np.abs(st) / np.maximum(r, 1.0))
        if np.any(~ok):  # a root exactly at the grid point
            out_b.append(a[~ok])
            out_r.append(np.zeros(int(np.sum(~ok))))
    many = np.flatnonzero(n >= 2)
    for i in many:
        a, b = float(lo[i]), float(hi[i])
        if depth > 60 or b - a <= 8 * _EPS * b:  # unresolvable: a multiple root at (a + b)/2
            out_b.append(np.full(int(n[i]), 0.5 * (a + b)))
            out_r.append(np.full(int(n[i]), (b - a) / b))
            continue
        g = np.linspace(a, b, 9)
        c = _count(coef, g[1:-1], problem)
        cs = np.concatenate([[counts_lo[i]], c, [counts_hi[i]]])
        bb, rr = _roots_in(coef, problem, g[:-1], g[1:], cs[:-1], cs[1:], depth + 1)
        out_b.append(bb)
        out_r.append(rr)
    if not out_b:
        return np.zeros(0), np.zeros(0)
    return np.concatenate(out_b), np.concatenate(out_r)


def _grid(beta_top, per_pi=8):
    n = int(math.ceil(beta_top / math.pi * per_pi)) + 1
    g = np.linspace(0.0, beta_top, n)[1:]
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
    while int(_count(coef, np.array([b0]), problem)[0]) > rigid:
        b0 *= 0.1
        if b0 < 1e-12:  # pragma: no cover
            raise RuntimeError("an eigenvalue below beta = 1e-12 (omega_hat < 1e-24): the arm is nearly free")
    need = count + rigid
    top = (count + 1.5) * math.pi
    for _ in range(40):
        c_top = int(_count(coef, np.array([top]), problem)[0])
        if c_top >= need:
            break
        top *= 1.5
    else:  # pragma: no cover
        raise RuntimeError("could not bracket the requested eigenvalues")
    g = np.concatenate([[b0], _grid(top)[_grid(top) > b0]])
    c = _count(coef, g, problem)
    if np.any(np.diff(c) < 0):  # the count is monotone; a drop means a grid point sat on a singularity
        g = g * (1.0 + 3.1e-8)
        c = _count(coef, g, problem)
    beta, res = _roots_in(coef, problem, g[:-1], g[1:], c[:-1], c[1:])
    order = np.argsort(beta)
    beta, res = beta[order][:count], res[order][:count]
    found = int(beta.size)
    check = {"beta_top": float(top), "count_below_top": int(c_top - rigid), "found": found,
             "grid_points": int(g.size), "rigid_below": float(b0)}
    notes = []
    if arm.contact_damping or arm.damping:
        notes.append("undamped frequencies: the contact damping and the structural damping are left out")
    if found < count:  # pragma: no cover
        raise RuntimeError(f"found {found} of {count} eigenvalues")
    return NaturalFrequencies(problem, beta, rigid, arm.T, check, res, arm, notes)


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
