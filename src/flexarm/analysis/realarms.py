r"""Minimum phase and passivity of G_yu for a real arm: tip mass, rotary inertia, compliant contact.

The paper proves (Secs. 2.2-2.3) that G_yu is minimum phase for ``k <= 0.592`` (exactly:
``k <= 2 - sqrt 2``, :mod:`flexarm.analysis.minphase`) and G_yu/s_hat positive real for
``k < 1/2`` (``k <= 1/2``, :mod:`flexarm.analysis.passivity`), for the massless tip on a rigid
surface. This module computes both sets of k for any undamped arm (:class:`flexarm.model.arm.Arm`),
exactly (``docs/real-arms.md`` Secs. 5-7):

**Passivity.** For the undamped arm G_yu is lossless: its poles ``+-j w_n`` (the certified
eigenvalues of :mod:`flexarm.model.modes`) are simple and, with the output
``y = k lambda + (k-1) EI v_xxx(0)``, its Mittag-Leffler expansion is
``G_yu = 1/l + sum_n A_n(k) s^2/(s^2 + w_n^2)`` with ``A_n(k) = a_n + k b_n`` affine in k
(``a_n = -A^sh_n``, ``b_n = A^lambda_n + A^sh_n``, the residues of the contact force and the root
shear, the same poles). By Foster's reactance theorem G_yu/s_hat is positive real iff every
``A_n(k) >= 0``: an intersection of half-lines, i.e. the interval
``[max_{b_n > 0} -a_n/b_n, min_{b_n < 0} -a_n/b_n]`` (:func:`passivity_interval`). Modes 1..N are
computed exactly; beyond, ``l A_n/2`` tends to the limits of
:func:`flexarm.control.armplant.residue_limits`-type high-frequency analysis (here
:func:`high_frequency_limits`), whose constraint closes the interval.

**Minimum phase.** For the undamped arm the zeros of G_yu are the roots of the entire function
``N(z; k) = a(z) + k b(z)`` of ``z = beta^4 = -s_hat^2``; G_yu is minimum phase iff all of them are
real and positive (``s_hat`` on the imaginary axis; any other root has a mirror image in
``Re s_hat > 0``). A pair of real roots can leave the axis only through a double root, where
``a b' - a' b = 0``; there ``k* = -a/b`` (:func:`critical_points`). The set of minimum-phase k
that contains the reference ``k = 0`` is bounded by the nearest critical values above and below
it whose pair is lost beyond them, and every verdict is certified by the argument principle:
the number of zeros in ``|z| < R^4`` (winding number along the quarter arc ``beta = R e^{i t}``,
``0 <= t <= pi/2``) equals the number of real roots found in ``(0, R)``
(:func:`minimum_phase_verdict`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..model.arm import Arm
from ..model.bvp import arm_coefficients, boundary_functions, output_factor
from ..model.modes import crossover_beta, eigenvalues, illinois
from ..validation import InputError, check_count, check_k
from .contour import ContourError, winding_number

__all__ = [
    "ArmZeros",
    "MinimumPhaseSet",
    "PassivityInterval",
    "critical_points",
    "crossover_beta",
    "arm_zeros",
    "k_bounds_map",
    "high_frequency_limits",
    "minimum_phase_set",
    "minimum_phase_verdict",
    "passivity_interval",
    "residue_parts",
]

_SQRT2 = math.sqrt(2.0)


def _check_arm(arm: Arm) -> Arm:
    if not isinstance(arm, Arm):
        raise InputError(f"arm must be a flexarm.Arm, got {type(arm).__name__}")
    if arm.damping or (arm.contact_damping and not arm.rigid_contact):
        raise InputError("the exact minimum-phase and passivity sets are computed for the undamped arm (contact and "
                         "structural damping add dissipation; see docs/real-arms.md Sec. 7): use "
                         "arm.replace(contact_damping=0, damping=0)")
    if arm.contact_stiffness == 0:
        raise InputError("contact_stiffness must be > 0: without contact the force output is undefined")
    return arm


def _force_key(output: str) -> str:
    if output not in ("y", "y_tip"):
        raise InputError(f"output must be 'y' or 'y_tip', got {output!r}")
    return "lambda" if output == "y" else "tip_shear"


# ---------------------------------------------------------------------------
# passivity: residues
# ---------------------------------------------------------------------------


def residue_parts(arm: Arm, count: int, output: str = "y") -> dict:
    """``l A_n / 2`` of the force (lambda or the tip shear) and of the root shear at the first ``count`` poles.

    Returns ``{"beta", "force", "shear"}`` (arrays): ``A^y_n(k) = k A^force_n + (k - 1) A^shear_n``.
    """
    arm = _check_arm(arm)
    count = check_count("count", count, maximum=100_000)
    key = _force_key(output)
    b = eigenvalues(arm, count, "u").beta
    p = 1j * b * b
    bf = boundary_functions(arm_coefficients(arm), p, derivative=True)
    l = arm.length
    out = {"beta": b}
    for name, k2 in (("force", key), ("shear", "shear")):
        A = 2.0 * output_factor(k2, arm) * bf.num[k2] / (p * bf.dden)  # modal residue A_n = 2 num/(p den')
        out[name] = (l * A / 2.0).real
    return out


def high_frequency_limits(arm: Arm, output: str = "y") -> dict:
    r"""The limits of ``l A^force_n/2`` and ``l A^shear_n/2`` as n -> inf, per ``sigma_n = +-1``.

    ``docs/real-arms.md`` Sec. 5: what the tip does at high frequency decides them. The root shear
    tends to ``-1`` always. The force: the paper's boundary ``sigma`` (``sigma_n = (-1)^n``,
    poles -> n pi); rigid surface with J > 0 (the tip rotation is blocked: poles -> tan b = tanh b)
    ``sqrt2 sigma`` (``sigma_n`` the sign of sin beta_n), i.e. ``l A^y/2 -> 1 - k + sqrt2 k sigma``;
    compliant surface, lambda: 0 (the spring force vanishes against the inertia of the tip or the
    bending at high frequency), ``l A^y/2 -> 1 - k``; compliant, tip shear: as on a rigid surface
    (``sqrt2 sigma`` with J > 0 and M > 0, ``sigma`` with M > 0, J = 0; the contact force itself with
    M = 0).
    """
    key = _force_key(output)
    rigid_like = arm.rigid_contact or (key == "tip_shear" and arm.tip_mass > 0)
    if rigid_like and arm.tip_inertia > 0:
        force = {"sigma=+1": _SQRT2, "sigma=-1": -_SQRT2}
        regime = "the tip rotation is blocked at high frequency (poles -> tan b = tanh b)"
    elif rigid_like:
        force = {"sigma=+1": 1.0, "sigma=-1": -1.0}
        regime = "the tip is pinned at high frequency (poles -> n pi)"
    else:
        force = {"sigma=+1": 0.0, "sigma=-1": 0.0}
        regime = "the contact force vanishes at high frequency"
    return {"force": force, "shear": {"sigma=+1": -1.0, "sigma=-1": -1.0}, "regime": regime}


@dataclass(frozen=True)
class PassivityInterval:
    """The set of k for which G_yu/s_hat (or G_y_tip/s_hat) is positive real, ``[k_min, k_max]``.

    Attributes
    ----------
    k_min, k_max : float
        Ends of the interval (``-inf`` when unbounded below); closed ends (an ``A_n`` vanishes there).
    limited_by : dict
        ``{"k_min": "mode n" | "high-mode limit" | None, "k_max": ...}``.
    modes : int
        Modes computed exactly (the rest: the high-frequency limits).
    beta, force, shear : ndarray
        The poles and ``l A_n/2`` of the force and the root shear.
    limits : dict
        :func:`high_frequency_limits`.
    tail : dict
        The constraints of the last computed modes against the limit (how they approach it).
    arm : Arm
    output : str
    """

    k_min: float
    k_max: float
    limited_by: dict
    modes: int
    beta: np.ndarray
    force: np.ndarray
    shear: np.ndarray
    limits: dict
    tail: dict
    arm: Arm = field(repr=False)
    output: str = "y"

    def contains(self, k) -> bool:
        return bool(self.k_min <= float(k) <= self.k_max)

    def residues(self, k) -> np.ndarray:
        """``l A_n(k)/2`` for n = 1..modes."""
        return k * self.force + (k - 1.0) * self.shear

    def to_dict(self) -> dict:
        return {"k_min": self.k_min, "k_max": self.k_max, "limited_by": self.limited_by, "modes": self.modes,
                "output": self.output, "limits": self.limits, "tail": self.tail,
                "first_residues": {"beta": self.beta[:12], "force": self.force[:12], "shear": self.shear[:12]},
                "arm": self.arm.to_dict()}

    def __str__(self) -> str:
        lo = "-inf" if self.k_min == -math.inf else f"{self.k_min:.8g}"
        return (f"G_{self.output}u/s_hat positive real iff {lo} <= k <= {self.k_max:.8g} (limited by "
                f"{self.limited_by['k_min']} / {self.limited_by['k_max']}; {self.modes} modes exact, "
                f"high modes: {self.limits['regime']})")


def _bounds(a, b, size=None):
    """Intersection of {k : a_i + k b_i >= 0}: (lower, its index, upper, its index); None index when unbounded.

    ``b_i`` within rounding of 0 (``|b_i| <= 64 eps size_i``, size the magnitude of the terms) counts as 0
    (then ``a_i >= 0`` is required of every k: the paper's even modes); the first index attaining an end
    (within 1e-12) is reported.
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    size = np.abs(a) + np.abs(b) if size is None else size
    b = np.where(np.abs(b) <= 64 * np.finfo(float).eps * size, 0.0, b)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = -a / b
    lo_mask, hi_mask = b > 0, b < 0
    lo = float(np.max(r[lo_mask])) if np.any(lo_mask) else -math.inf
    hi = float(np.min(r[hi_mask])) if np.any(hi_mask) else math.inf
    ilo = int(np.flatnonzero(lo_mask & (r >= lo - 1e-12 * abs(lo)))[0]) if np.any(lo_mask) else None
    ihi = int(np.flatnonzero(hi_mask & (r <= hi + 1e-12 * abs(hi)))[0]) if np.any(hi_mask) else None
    if np.any((b == 0) & (a < 0)):  # a residue negative for every k
        return math.nan, None, math.nan, None
    return lo, ilo, hi, ihi


def _modes_needed(arm: Arm, count: int, cap: int = 20_000) -> int:
    """``count``, or enough modes to pass 8 x :func:`crossover_beta` (at most ``cap``)."""
    bx = crossover_beta(arm)
    return int(min(max(count, math.ceil(8.0 * bx / math.pi) + 10), max(count, cap)))


def passivity_interval(arm: Arm, count: int = 400, output: str = "y") -> PassivityInterval:
    """The exact interval of k for which G_yu/s_hat (``output="y"``) or G_y_tip/s_hat is positive real.

    Modes 1..N exactly (residues at the certified poles; N = ``count`` or more, to 8 times
    :func:`crossover_beta`, where the worst residues of a compliant or inertial tip lie), the rest by
    the high-frequency limits (:func:`high_frequency_limits`): ``l A_n(k)/2 -> k F + (k - 1) Sh``; a
    limit constraint ``k F + (k-1) Sh >= 0`` joins the finite ones.
    """
    count = _modes_needed(_check_arm(arm), check_count("count", count, maximum=100_000))
    parts = residue_parts(arm, count, output)
    F, Sh = parts["force"], parts["shear"]
    a, b = -Sh, F + Sh  # A(k) = a + k b
    lim = high_frequency_limits(arm, output)
    la = np.array([-lim["shear"][s] for s in ("sigma=+1", "sigma=-1")])
    lb = np.array([lim["force"][s] + lim["shear"][s] for s in ("sigma=+1", "sigma=-1")])
    lo, ilo, hi, ihi = _bounds(a, b, np.abs(F) + 2.0 * np.abs(Sh))
    llo, _, lhi, _ = _bounds(la, lb)
    limited = {"k_min": f"mode {ilo + 1}" if ilo is not None else None,
               "k_max": f"mode {ihi + 1}" if ihi is not None else None}
    if llo > lo:
        lo, limited["k_min"] = llo, "high-mode limit"
    if lhi < hi:
        hi, limited["k_max"] = lhi, "high-mode limit"
    # how the constraints of the last modes approach the limit ones
    last = slice(max(0, count - 20), count)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = -a[last] / b[last]
    tail = {"last_modes": [int(max(0, count - 20)) + 1, int(count)],
            "upper_bounds_last": [float(x) for x in r[b[last] < 0][-4:]],
            "lower_bounds_last": [float(x) for x in r[b[last] > 0][-4:]],
            "limit_upper": lhi, "limit_lower": llo}
    return PassivityInterval(lo, hi, limited, int(count), parts["beta"], F, Sh, lim, tail, arm, output)


# ---------------------------------------------------------------------------
# minimum phase: zeros of N(z; k) = a(z) + k b(z)
# ---------------------------------------------------------------------------


def _ab(arm: Arm, beta, output: str, derivative: bool = False):
    """``a = -n_sh``, ``b = n_force + n_sh`` (scaled) at beta (s_hat = j beta^2) and their beta-derivatives."""
    key = _force_key(output)
    beta = np.asarray(beta, dtype=complex)
    s = 1j * beta * beta
    bf = boundary_functions(arm_coefficients(arm), s, derivative=derivative)
    a = -bf.num["shear"]
    b = bf.num[key] + bf.num["shear"]
    if not derivative:
        return a, b
    ds = 2j * beta  # d s_hat / d beta
    da = -bf.dnum["shear"] * ds
    db = (bf.dnum[key] + bf.dnum["shear"]) * ds
    return a, b, da, db


def _n(arm, beta, k, output, derivative=False):
    if not derivative:
        a, b = _ab(arm, beta, output)
        return a + k * b
    a, b, da, db = _ab(arm, beta, output, True)
    return a + k * b, da + k * db


def _real_roots(arm, k, output, R, per_pi=16):
    """Sign changes of the real N(beta; k) on (0, R), refined by bisection; returns the roots."""
    n = int(math.ceil(R / math.pi * per_pi)) + 2
    g = np.linspace(0.0, R, n)[1:] * (1.0 + 1.1e-9)
    f = _n(arm, g, k, output).real
    idx = np.flatnonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0)
    roots = (_illinois(lambda x: _n(arm, x, k, output).real, g[idx], g[idx + 1], f[idx], f[idx + 1])
             if idx.size else np.zeros(0))
    exact = g[:-1][f[:-1] == 0]
    return np.sort(np.concatenate([roots, exact]))


def _zero_count(arm, k, output, R):
    """Argument-principle count of the zeros of N(z; k) in |z| < R^4 (beta on the quarter arc)."""
    path = lambda t: R * np.exp(0.5j * np.pi * np.asarray(t, dtype=float))  # noqa: E731
    for attempt in range(6):
        try:
            w = winding_number(lambda z: _n(arm, z, k, output, True), path, n0=max(256, int(16 * R)),
                               with_derivative=True)
            return int(w.count), R
        except ContourError:
            R = R * (1.0 + 3.7e-3 * (attempt + 1))
            path = lambda t, R=R: R * np.exp(0.5j * np.pi * np.asarray(t, dtype=float))  # noqa: E731
    raise ContourError(f"the arc |beta| = {R:g} passes through zeros of N (k = {k:g})")  # pragma: no cover


def _rhp_count(arm, k, output, R, margin=1e-9):
    """Argument-principle count of the zeros of G_yu in Re s_hat > 0, |s_hat| < R^2.

    With ``s_hat = j beta^2``, ``Re s_hat > 0`` is the sector ``-pi/2 < arg beta < 0``, where each zero
    ``z = beta^4`` off the positive real axis has exactly one of its four roots. The contour runs
    along ``arg beta = -margin``, the arc ``|beta| = R`` and ``arg beta = -pi/2 + margin``; zeros on the
    imaginary s_hat-axis (real or imaginary beta) stay outside. (Counter-clockwise: out along
    ``arg beta = -pi/2 + margin``, the arc, back along ``arg beta = -margin``.)
    """
    a0, a1 = -0.5 * math.pi + margin, -margin

    def sector(R):
        def path(t):
            t = np.asarray(t, dtype=float)
            out = np.empty(t.shape, dtype=complex)
            u = t * 3.0
            m1, m2 = u < 1.0, (u >= 1.0) & (u < 2.0)
            m3 = u >= 2.0
            out[m1] = u[m1] * R * np.exp(1j * a0)
            out[m2] = R * np.exp(1j * (a0 + (u[m2] - 1.0) * (a1 - a0)))
            out[m3] = (3.0 - u[m3]) * R * np.exp(1j * a1)
            return out
        return path

    for attempt in range(6):
        try:
            w = winding_number(lambda z: _n(arm, z, k, output, True), sector(R), n0=max(512, int(24 * R)),
                               with_derivative=True)
            return int(w.count), R
        except ContourError:
            R = R * (1.0 + 3.7e-3 * (attempt + 1))
    raise ContourError(f"the sector contour |beta| = {R:g} passes through zeros of N (k = {k:g})")


def minimum_phase_verdict(arm: Arm, k: float, *, R: float | None = None, output: str = "y") -> dict:
    """Is G_yu minimum phase at k? ``{"minimum_phase", "rhp_zeros", "zeros_counted", "R", ...}``.

    Certified on ``|beta| < R`` (default ``60 pi``, i.e. ``|s_hat| < R^2``): the argument-principle
    count of the zeros in ``Re s_hat > 0`` (:func:`_rhp_count`, the sector of the beta-plane), and,
    as a second count, all zeros of N(z; k) in ``|z| < R^4`` against the real roots found in
    ``(0, R)``. Beyond R the asymptotic argument of ``docs/real-arms.md`` Sec. 6 applies.
    """
    arm = _check_arm(arm)
    k = check_k(k)
    R = 60.0 * math.pi + 0.7 if R is None else float(R)
    rhp, R = _rhp_count(arm, k, output, R)
    count, R2 = _zero_count(arm, k, output, R)
    real = _real_roots(arm, k, output, R2)
    return {"k": k, "minimum_phase": bool(rhp == 0), "rhp_zeros": int(rhp), "zeros_counted": int(count),
            "real_zeros_found": int(real.size), "R": float(R), "first_zeros_beta": [float(x) for x in real[:8]]}


def _illinois(fun, lo, hi, flo, fhi):
    """Illinois to the bracket tolerance (:func:`flexarm.model.modes.illinois` without the noise stop)."""
    return illinois(fun, lo, hi, flo, fhi, iters=60, rtol=4e-16, noise=0.0)


def critical_points(arm: Arm, R: float, output: str = "y", per_pi: int = 24) -> list[dict]:
    """Double real zeros of N(beta; k) for beta in (0, R): zeros of ``W = a b' - a' b``, ``k* = -a/b`` there.

    Each entry: ``{"beta", "k", "lost": "above" | "below"}`` -- the side of k* on which the pair of
    real zeros meeting at beta is lost (has left the axis); ``k* >= 1`` is left out.
    """
    n = int(math.ceil(R / math.pi * per_pi)) + 2
    g = np.linspace(0.0, R, n)[1:] * (1.0 + 1.3e-9)

    def W(x):
        a, b, da, db = _ab(arm, x, output, True)
        return (a * db - da * b).real

    w = W(g)
    idx = np.flatnonzero(np.sign(w[:-1]) * np.sign(w[1:]) < 0)
    out = []
    if idx.size == 0:
        return out
    bc = _illinois(W, g[idx], g[idx + 1], w[idx], w[idx + 1])
    a, b = _ab(arm, bc, output)
    ks = (-a / b).real
    keep = np.isfinite(ks) & (ks < 1.0)
    bc, ks = bc[keep], ks[keep]
    if bc.size == 0:
        return out
    # the side on which the pair is lost: count sign changes of N near beta on both sides of k* (all at once)
    d = 0.02 * np.maximum(1.0, bc / 10.0)
    gg = bc[:, None] + d[:, None] * np.linspace(-1.0, 1.0, 81)[None, :]
    a, b = _ab(arm, gg.ravel(), output)
    a, b = a.real.reshape(gg.shape), b.real.reshape(gg.shape)
    eta = 1e-7 * np.maximum(1.0, np.abs(ks))[:, None]
    nz = {}
    for side, kk in (("above", ks[:, None] + eta), ("below", ks[:, None] - eta)):
        f = a + kk * b
        nz[side] = np.sum(np.sign(f[:, :-1]) * np.sign(f[:, 1:]) < 0, axis=1)
    for i in range(bc.size):
        if nz["above"][i] == nz["below"][i]:
            continue  # an inflection, not a double root
        out.append({"beta": float(bc[i]), "k": float(ks[i]),
                    "lost": "above" if nz["above"][i] < nz["below"][i] else "below"})
    return out


@dataclass(frozen=True)
class MinimumPhaseSet:
    """The set of k around 0 for which G_yu is minimum phase, ``[k_min, k_max]``, certified.

    Attributes
    ----------
    k_min, k_max : float
        The nearest critical values below and above 0 beyond which a pair of zeros is lost
        (``-inf``/the high-frequency bound when none is found below R).
    limited_by : dict
        ``{"k_min", "k_max"}``: ``"double zero at beta = ..."`` or ``"high-frequency limit"``.
    critical : list of dict
        :func:`critical_points`.
    checks : list of dict
        :func:`minimum_phase_verdict` at k = 0 and just inside and outside both ends.
    high_frequency : dict
        The asymptotic bound from the zeros beyond R (``docs/real-arms.md`` Sec. 6).
    R : float
    arm : Arm
    output : str
    """

    k_min: float
    k_max: float
    limited_by: dict
    critical: list
    checks: list
    high_frequency: dict
    R: float
    arm: Arm = field(repr=False)
    output: str = "y"

    @property
    def certified(self) -> bool:
        """Every check agrees: minimum phase inside the ends, not outside (where tested); False without checks."""
        return bool(self.checks) and all(c["expected"] == c["minimum_phase"] for c in self.checks)

    def contains(self, k) -> bool:
        return bool(self.k_min <= float(k) <= self.k_max)

    def to_dict(self) -> dict:
        return {"k_min": self.k_min, "k_max": self.k_max, "limited_by": self.limited_by, "certified": self.certified,
                "critical": self.critical[:40], "checks": self.checks, "high_frequency": self.high_frequency,
                "R": self.R, "output": self.output, "arm": self.arm.to_dict()}

    def __str__(self) -> str:
        lo = "-inf" if self.k_min == -math.inf else f"{self.k_min:.8g}"
        return (f"G_{self.output}u minimum phase iff {lo} <= k <= {self.k_max:.8g} ({self.limited_by['k_min']} / "
                f"{self.limited_by['k_max']}; argument-principle checks {'agree' if self.certified else 'DISAGREE'} "
                f"on |beta| < {self.R:.4g})")


def _high_frequency_mp(arm: Arm, output: str) -> dict:
    """The bound the zeros beyond R put on k (``docs/real-arms.md`` Sec. 6)."""
    key = _force_key(output)
    rigid_like = arm.rigid_contact or (key == "tip_shear" and arm.tip_mass > 0)
    if rigid_like and arm.tip_inertia > 0:
        return {"k_max": 0.5, "reason": "high zeros solve k + (1-k) sin beta = 0 asymptotically: real iff k <= 1/2"}
    if rigid_like:
        return {"k_max": 2.0 - _SQRT2, "reason": "high zeros solve sin b + cos b = -k/(1-k) (Eq. 23): real iff "
                                                 "k <= 2 - sqrt 2"}
    return {"k_max": 1.0, "reason": "the high zeros tend to simple real roots (sin beta = 0 or tan = tanh) for "
                                    "every k < 1"}


def minimum_phase_set(arm: Arm, *, R: float | None = None, output: str = "y", certify: bool = True) -> MinimumPhaseSet:
    """The certified set of k (containing 0) for which G_yu of ``arm`` is minimum phase.

    Critical values ``k*`` of the double real zeros below ``R`` (default ``40 pi``) bound it; the
    high-frequency argument bounds it beyond R. Argument-principle verdicts at ``k = 0`` and at
    ``k_min, k_max -+ 1e-6`` certify it (:attr:`MinimumPhaseSet.certified`).
    """
    arm = _check_arm(arm)
    R = 40.0 * math.pi + 0.7 if R is None else float(R)
    R = max(R, 6.0 * crossover_beta(arm) + 0.7)
    crit = critical_points(arm, R, output)
    hf = _high_frequency_mp(arm, output)
    ups = [c for c in crit if c["lost"] == "above" and c["k"] >= 0.0]
    los = [c for c in crit if c["lost"] == "below" and c["k"] <= 0.0]
    k_max, lim_hi = hf["k_max"], "high-frequency limit"
    if ups:
        c = min(ups, key=lambda c: c["k"])
        if c["k"] <= k_max:
            k_max, lim_hi = c["k"], f"double zero at beta = {c['beta']:.8g}"
    k_min, lim_lo = -math.inf, None
    if los:
        c = max(los, key=lambda c: c["k"])
        k_min, lim_lo = c["k"], f"double zero at beta = {c['beta']:.8g}"
    checks = []
    tests = [(0.0, True)] if certify else []
    if k_max < 1.0 and certify:
        tests += [(k_max - 1e-6 * max(1.0, abs(k_max)), True), (min(k_max + 1e-6 * max(1.0, abs(k_max)), 1 - 1e-9),
                                                                 lim_hi == "high-frequency limit")]
    if math.isfinite(k_min) and certify:
        tests += [(k_min + 1e-6 * max(1.0, abs(k_min)), True), (k_min - 1e-6 * max(1.0, abs(k_min)), False)]
    for kk, expect in tests:
        v = minimum_phase_verdict(arm, kk, R=R, output=output)
        v["expected"] = bool(expect)
        checks.append(v)
    return MinimumPhaseSet(k_min, k_max, {"k_min": lim_lo, "k_max": lim_hi}, crit, checks, hf, R, arm, output)


@dataclass(frozen=True)
class ArmZeros:
    """The zeros of G_yu (``output``) of an undamped arm with ``|beta| < R``.

    ``beta`` holds the first real ones (``s_hat = +-j beta^2``, ascending); ``rhp`` counts the zeros in
    ``Re s_hat > 0`` (each zero off the imaginary axis has one there); ``counted`` is the
    argument-principle total in ``|z| < R^4``, equal to ``found + rhp`` (``found`` the real zeros
    below R) when no zero is missed (``complete``).
    """

    k: float
    beta: np.ndarray
    rhp: int
    counted: int
    R: float
    output: str = "y"
    found: int = -1

    @property
    def complete(self) -> bool:
        """The count in ``|z| < R^4`` equals the real zeros found there plus the right-half-plane ones."""
        return self.counted == (self.found if self.found >= 0 else self.beta.size) + self.rhp

    @property
    def omega(self) -> np.ndarray:
        return self.beta**2

    def to_dict(self) -> dict:
        return {"k": self.k, "beta": self.beta, "omega": self.omega, "rhp_zeros": self.rhp, "counted": self.counted,
                "found_below_R": self.found, "complete": self.complete, "R": self.R, "output": self.output}


def arm_zeros(arm: Arm, k: float, count: int = 20, *, output: str = "y") -> ArmZeros:
    """The first ``count`` real zeros of G_yu and the number in ``Re s_hat > 0`` below them, certified.

    The real roots of N(beta; k) (sign changes, refined until the argument-principle total in
    ``|z| < R^4`` equals the real ones plus the right-half-plane count of :func:`_rhp_count`).
    """
    arm = _check_arm(arm)
    k = check_k(k)
    count = check_count("count", count, maximum=20_000)
    R = (count + 2.25) * math.pi
    for _ in range(8):
        total, R = _zero_count(arm, k, output, R)
        rhp, _ = _rhp_count(arm, k, output, R)
        for per_pi in (16, 128, 1024):
            real = _real_roots(arm, k, output, R, per_pi=per_pi)
            if real.size + rhp == total:
                break
        if real.size >= count or real.size + rhp >= count:
            break
        R *= 1.5
    return ArmZeros(k, real[:count], int(rhp), int(total), float(R), output, int(real.size))


#: the dimensionless tip and contact parameters of :func:`k_bounds_map` and the Arm fields they set
MAP_PARAMETERS = {"tip_mass_ratio": "M/(rho l)", "tip_inertia_ratio": "J/(rho l^3)",
                  "contact_stiffness_ratio": "K l^3/EI"}


def _with_ratios(arm: Arm, **ratios) -> Arm:
    """``arm`` with the tip and contact given as ratios (:data:`MAP_PARAMETERS`)."""
    ch = {}
    if "tip_mass_ratio" in ratios:
        ch["tip_mass"] = ratios["tip_mass_ratio"] * arm.rho * arm.length
    if "tip_inertia_ratio" in ratios:
        ch["tip_inertia"] = ratios["tip_inertia_ratio"] * arm.rho * arm.length**3
    if "contact_stiffness_ratio" in ratios:
        ch["contact_stiffness"] = ratios["contact_stiffness_ratio"] * arm.EI / arm.length**3
    return arm.replace(**ch)


def k_bounds_map(arm: Arm, x: str, xs, y: str, ys, *, output: str = "y", modes: int = 200,
                 R: float = 20.0 * math.pi + 0.7) -> dict:
    """The passive and minimum-phase sets of k over a grid of two tip/contact ratios (:data:`MAP_PARAMETERS`).

    Returns ``{"x", "y", "passive_max", "passive_min", "mp_max", "mp_min"}`` (arrays of shape
    ``(len(ys), len(xs))``): :func:`passivity_interval` with ``modes`` modes and the critical-value
    bounds of :func:`minimum_phase_set` (no argument-principle checks here: certify sample points
    with :func:`minimum_phase_verdict`).
    """
    for name in (x, y):
        if name not in MAP_PARAMETERS:
            raise InputError(f"map parameter must be one of {', '.join(MAP_PARAMETERS)}, got {name!r}")
    xs, ys = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    shape = (ys.size, xs.size)
    out = {key: np.full(shape, np.nan) for key in ("passive_max", "passive_min", "mp_max", "mp_min")}
    for i, yv in enumerate(ys):
        for j, xv in enumerate(xs):
            a = _with_ratios(arm, **{x: xv, y: yv})
            pi = passivity_interval(a, modes, output)
            mp = minimum_phase_set(a, R=R, output=output, certify=False)
            out["passive_max"][i, j], out["passive_min"][i, j] = pi.k_max, pi.k_min
            out["mp_max"][i, j], out["mp_min"][i, j] = mp.k_max, mp.k_min
    out.update(x=x, y=y, xs=xs, ys=ys, output=output)
    return out
