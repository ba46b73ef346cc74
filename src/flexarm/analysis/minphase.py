r"""Minimum phase of G_yu: breakaways, the exact set of k, zero counting, Fig. 2.

The zeros of G_yu (Eq. 20) are the roots of ``N(beta, k) = (1-k) P + k Q``
(Eq. 22), ``beta^4 = -s_hat^2``. With ``c = k/(1-k)`` and ``g = P/Q``
(``docs/derivation.md`` section 7) they solve ``g(beta) = -c`` and

.. math:: g' = (\cos\beta - \cosh\beta) R / Q^2,

so on the real beta axis (the imaginary s_hat-axis) g is stationary exactly at
the clamped-pinned roots c_j (tan c = tanh c). The double roots (breakaways
of Fig. 2) are ``beta_j* = c_j``, ``k_j* = -g(c_j)/(1 - g(c_j))``; only odd j
give k < 1, and there, with ``tan c_j = tanh c_j``,

.. math:: k_j^* = \frac{2}{2 + \sqrt{1 + \tanh^2 c_j} - \operatorname{sech} c_j}
          = 2 - \sqrt2 + 2(3 - 2\sqrt2) e^{-c_j} + O(e^{-2 c_j}),

which is **strictly decreasing** in j (``sqrt(1 + tanh^2 c) - sech c`` increases
with c) to ``k_inf = 2 - sqrt 2`` (Eq. 23: ``sin b + cos b = -c`` has real
roots iff ``c <= sqrt 2``). Hence:

* for ``k <= 2 - sqrt 2`` every piece ``(c_{n-1}, c_n)`` holds exactly one
  real root (g + c alternates in sign over the c_j), and since N/beta has
  exactly n zeros in ``|beta| < c_{2m}``-type discs (argument principle) no
  zero is off the axis: **G_yu is (marginally) minimum phase iff k <= 2 - sqrt 2**;
* for ``k > 2 - sqrt 2`` the pairs j with ``k_j* < k`` -- all odd j beyond some
  J, so infinitely many -- have merged and left the axis: two zeros of G_yu in
  the open right half-plane per pair.

The paper's "minimum phase iff k <= 0.592" (Sec. 2.2) misclassifies every k
in ``(2 - sqrt 2, 0.592]``, and its statement (ii) ("larger double roots
occur at larger k") is false for the exact equation (it holds only for the
6-pair truncation, :func:`six_pair_breakaways`).

Zeros that left the axis return to the real s_hat-axis at the break-in
points ``beta = m pi (1 + i)`` (``s_hat = +-2 m^2 pi^2``, m odd) at
``k_m^b = cosh(m pi)/(1 + cosh(m pi))`` (``g = (-1)^m cosh(m pi)`` there), and
tend to the contact-force zeros ``s_hat = +-2 a_n^2`` as k -> 1.

The argument principle (:func:`count_rhp_zeros`) counts zeros of the exact,
scaled N/beta in right-half-plane regions independently of this reasoning.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from .. import paper
from ..display import TableDisplay, new_axes
from ..model.roots import clamped_pinned_roots, force_zero_roots, output_zero_roots, output_zero_roots_many
from ..model.special import output_zero_coefficient, terms, terms_real
from ..validation import check_count, check_k
from .contour import ContourError, winding_number

__all__ = [
    "K_LIMIT",
    "Breakaway",
    "MinimumPhaseResult",
    "ZeroCount",
    "break_in_points",
    "breakaway_points",
    "count_rhp_zeros",
    "is_minimum_phase",
    "minimum_phase_analysis",
    "rhp_zeros",
    "six_pair_breakaways",
    "six_pair_zeros",
    "table1_revisited",
    "ZerosRootLocus",
    "fig2_figure",
    "locus_k_grid",
    "zeros_root_locus",
]

#: sup of the minimum-phase set (attained): 2 - sqrt(2) = 0.58578643762690495...
K_LIMIT = 2.0 - math.sqrt(2.0)
_EPS = np.finfo(float).eps
SECTOR_MARGIN = 1e-9  #: angle (rad) kept between the counting sector and the beta axes


def is_minimum_phase(k) -> bool:
    """Exact verdict: G_yu has no zero in Re s_hat > 0 iff k <= 2 - sqrt(2).

    Decided in exact rational arithmetic on the binary value of ``k``
    (``k <= 2 - sqrt 2  <=>  (2 - k)^2 >= 2`` for k < 2; equality is
    impossible for rational k), so floats next to the boundary are classified
    correctly. ``k = -inf`` (the limit) is minimum phase.
    """
    k = check_k(k, allow_minus_inf=True)
    if k == -math.inf:
        return True
    q = Fraction(k)
    return (2 - q) ** 2 >= 2


# ---------------------------------------------------------------------------
# breakaways (double roots on the imaginary axis) and break-ins (on the real axis)
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Breakaway:
    """A double zero ``s_hat = +-j shat`` of G_yu on the imaginary axis at ``k``.

    ``n`` counts the breakaways with k < 1 (n = 1, 2, ...); ``j = 2n - 1`` is
    the clamped-pinned index (``beta = c_j``). ``k_closed`` is the closed form
    ``2/(2 + sqrt(1 + tanh^2 c_j) - sech c_j)``, ``k_asymptotic`` the
    two-term asymptote ``2 - sqrt2 + 2(3 - 2 sqrt2) e^{-c_j}``;
    ``residual_N`` and ``residual_dN`` are ``|N|`` and ``|dN/dbeta|`` at the
    solution relative to the sizes of their terms.
    """

    n: int
    j: int
    beta: float
    shat: float
    k: float
    k_closed: float
    k_asymptotic: float
    residual_N: float
    residual_dN: float

    def to_dict(self) -> dict:
        return dict(self.__dict__)


def breakaway_points(count: int = 10) -> list[Breakaway]:
    """The first ``count`` breakaways with k < 1, solved as N = dN/dbeta = 0 (Eq. 22).

    A 2x2 Newton iteration in (beta, c = k/(1-k)) on the scaled functions
    ``P + cQ`` and ``2C + cQ'`` (Jacobian ``[[2C + cQ', Q], [-2R + cQ'', Q']]``),
    started from ``beta = (j + 1/4) pi``; it converges to ``beta = c_j``
    exactly as the analysis says (the tests compare with
    :func:`flexarm.model.roots.clamped_pinned_roots`).
    """
    count = check_count("count", count, maximum=1_000_000)
    j = 2 * np.arange(1, count + 1) - 1
    b = (j + 0.25) * np.pi
    t = terms_real(b)
    c = -t.P / t.Q
    for _ in range(60):
        t = terms_real(b)
        F1 = t.P + c * t.Q
        F2 = 2 * t.C + c * t.Qp
        J11, J12, J21, J22 = F2, t.Q, -2 * t.R + c * t.Qpp, t.Qp
        det = J11 * J22 - J12 * J21
        db = (F1 * J22 - J12 * F2) / det
        dc = (J11 * F2 - J21 * F1) / det
        b, c = b - db, c - dc
        if np.all(np.abs(db) <= 4 * _EPS * b):
            break
    t = terms_real(b)
    rN = np.abs(t.P + c * t.Q) / (np.abs(t.P) + np.abs(c * t.Q))
    rdN = np.abs(2 * t.C + c * t.Qp) / (2 * np.abs(t.C) + np.abs(c * t.Qp))
    k = c / (1 + c)
    th = np.tanh(b)
    k_closed = 2.0 / (2.0 + np.sqrt(1 + th * th) - 1.0 / np.cosh(b))
    k_asym = K_LIMIT + 2 * (3 - 2 * math.sqrt(2)) * np.exp(-b)
    return [Breakaway(int(i + 1), int(j[i]), float(b[i]), float(b[i] ** 2), float(k[i]), float(k_closed[i]),
                      float(k_asym[i]), float(rN[i]), float(rdN[i])) for i in range(count)]


def break_in_points(count: int = 3) -> list[dict]:
    """Where merged pairs reach the real s_hat-axis: ``beta = m pi (1+i)``, m = 1, 3, 5, ...

    On the ray arg beta = pi/4 (real s_hat) ``g = P/Q`` is real and stationary
    only where ``cos beta = cosh beta``; there ``g = (-1)^m cosh(m pi)``, so
    for odd m the double zero ``s_hat = +-2 m^2 pi^2`` occurs at
    ``k = cosh(m pi)/(1 + cosh(m pi))``.
    """
    count = check_count("count", count, maximum=1000)
    out = []
    for i in range(count):
        m = 2 * i + 1
        kb = 1.0 / (1.0 + 1.0 / math.cosh(m * math.pi)) if m * math.pi < 700 else 1.0
        out.append({"m": m, "beta": [m * math.pi, m * math.pi], "shat": 2 * (m * math.pi) ** 2, "k": kb})
    return out


# ---------------------------------------------------------------------------
# the paper's 6-pole-zero-pair approximation (corrected Eq. 21)
# ---------------------------------------------------------------------------


def _six_pair_a4(pairs):
    return force_zero_roots(pairs).beta ** 4


def six_pair_breakaways(pairs: int = 6) -> list[dict]:
    r"""Breakaways of the truncated Eq. (21) with ``pairs`` factors (exact a_n).

    The corrected Eq. (21) is ``(k/(1-k)) prod(1 - s^2/w_2n^2)/prod(1 + 4 s^2/w_2n^2) = -1``
    (numerator from A1 = Q, denominator from A5 = P; the printed equation has
    them swapped). In ``z = -s_hat^2``: ``g_N(z) = prod(1 - z/a_n^4)/prod(1 + z/(4 a_n^4))``,
    and the double roots are its critical points, the roots of
    ``sum 1/(z - a_n^4) - sum 1/(z + 4 a_n^4) = 0`` -- exactly one in each
    ``(a_n^4, a_{n+1}^4)`` (the sum runs from +inf to -inf there) and none
    elsewhere on z > 0. Solved by bisection on the log-derivative (no
    products formed); ``k = -g_N/(1 - g_N)`` with g_N from log-sums.
    Returns ``[{"n", "shat", "beta", "k"}]`` for all N - 1 critical points
    (those with k > 1 are outside the paper's range and flagged).
    """
    pairs = check_count("pairs", pairs, maximum=10_000)
    A4 = _six_pair_a4(pairs)
    out = []
    for n in range(pairs - 1):
        lo, hi = A4[n], A4[n + 1]

        def dlog(z, _A4=A4):
            return np.sum(1.0 / (z - _A4)) - np.sum(1.0 / (z + 4.0 * _A4))

        a, b = lo * (1 + 1e-14), hi * (1 - 1e-14)
        for _ in range(200):  # bisection: dlog > 0 at a, < 0 at b
            m = 0.5 * (a + b)
            if m <= a or m >= b:
                break
            if dlog(m) > 0:
                a = m
            else:
                b = m
        z = 0.5 * (a + b)
        sgn = np.prod(np.sign(1 - z / A4))
        lg = np.sum(np.log(np.abs(1 - z / A4))) - np.sum(np.log1p(z / (4 * A4)))
        g = sgn * math.exp(lg)
        k = -g / (1 - g)
        out.append({"n": n + 1, "shat": float(math.sqrt(z)), "beta": float(z**0.25), "k": float(k),
                    "in_range": bool(k < 1)})
    return out


def six_pair_zeros(k, pairs: int = 6) -> np.ndarray:
    """The ``pairs`` zeros z_n = -s_hat^2 of the truncated numerator (corrected Eq. 21).

    Roots of ``prod(1 - z/a_n^4) + c prod(1 + z/(4 a_n^4))`` (c = k/(1-k)),
    a polynomial of degree ``pairs`` in z: companion-matrix roots in the
    scaled variable ``z / a_N^4``, each polished by Newton on the product form
    (factors of size O(1), no overflow). Sorted by |z|. Real positive z are
    zeros ``s_hat = +-j sqrt(z)`` on the imaginary axis (beta = z^(1/4)).
    """
    from numpy.polynomial import polynomial as P

    pairs = check_count("pairs", pairs, maximum=60)
    k = check_k(k, allow_minus_inf=True)
    c = output_zero_coefficient(k)
    A4 = _six_pair_a4(pairs)
    sc = A4[-1]
    pp, qq = np.array([1.0]), np.array([1.0])
    for x in A4:
        pp = P.polymul(pp, [1.0, -sc / x])
        qq = P.polymul(qq, [1.0, sc / (4 * x)])
    z = P.polyroots(P.polyadd(pp, c * qq)).astype(complex) * sc
    for _ in range(30):
        if np.any(np.min(np.abs(z[:, None] - A4), axis=1) == 0):
            break  # a root exactly at a_n^4 (k = 0): nothing to polish
        fp = np.prod(1 - z[:, None] / A4, axis=1)
        fq = np.prod(1 + z[:, None] / (4 * A4), axis=1)
        dp = fp * np.sum(1.0 / (z[:, None] - A4), axis=1)
        dq = fq * np.sum(1.0 / (z[:, None] + 4 * A4), axis=1)
        with np.errstate(all="ignore"):
            step = (fp + c * fq) / (dp + c * dq)
        step = np.where(np.isfinite(step), step, 0.0)
        z = z - step
        if np.all(np.abs(step) <= 4 * _EPS * np.abs(z)):
            break
    z = np.where(np.abs(z.imag) <= 1e-12 * np.abs(z), z.real + 0j, z)
    return z[np.argsort(np.abs(z))]


# ---------------------------------------------------------------------------
# argument-principle zero counts in right-half-plane regions
# ---------------------------------------------------------------------------


def _nb(beta, c):
    """Scaled ``f = N/((1-k) beta) = P/beta + c Q/beta`` and ``df/dbeta`` at complex beta.

    f depends on beta^4 only; both are multiplied by the same positive factor.
    """
    beta = np.asarray(beta, dtype=complex)
    t = terms(beta)
    f = 2.0 * (1.0 + c) * np.exp(-t.log_scale) + t.Pr2 + c * t.Qr2
    with np.errstate(all="ignore"):
        df = (2.0 * t.C + c * t.Qp - f) / beta
    df = np.where(np.abs(beta) < 1e-6, 0.0, df)  # f = 2(1 + c) + O(beta^4) at the origin
    return f, df


def _winding(c, path, t0, t1, n0=512, max_points=2_000_000):
    """Winding number of f = N/beta along ``path``; returns (count, raw, min |f|/median |f|).

    :func:`flexarm.analysis.contour.winding_number` with the distance-to-zero
    refinement (``with_derivative=True``), which keeps the count safe when two
    zeros lie closer together than the sampling near the contour.
    """
    try:
        w = winding_number(lambda z: _nb(z, c), path, t0=t0, t1=t1, n0=n0, max_points=max_points,
                           with_derivative=True)
    except ContourError as e:
        raise RuntimeError(f"{e} (N vanishes near the counting contour; choose another radius or margin)") from e
    return w.count, w.raw, w.min_rel_abs


@dataclass(frozen=True)
class ZeroCount:
    """Zeros of G_yu inside ``|s_hat| < radius_shat`` counted three ways.

    Attributes
    ----------
    k : float
    m : int
        The disc is ``|beta| < c_{2m}`` (an even clamped-pinned root, where
        ``|g + c| >= g(c_{2m}) - 1 > 0.4`` so no zero is near the circle).
    radius_beta, radius_shat : float
        ``c_{2m}`` and ``c_{2m}^2``.
    total : int
        Argument principle for N/beta in the z = beta^4 disc (all zeros).
    axis : int
        Real roots in ``(0, c_{2m})`` from the sign analysis (zeros on the
        imaginary s_hat-axis).
    rhp_sector : int
        Argument principle directly on the right-half-plane region (the
        sector ``margin < arg beta < pi/2 - margin``, i.e. Re s_hat > 0 less
        two wedges of half-angle 2 margin at the imaginary axis).
    predicted : int
        Axis analysis: ``2m - axis`` (two RHP zeros per merged pair).
    located : list of complex
        RHP zeros ``s_hat`` located by continuation (``output_zero_roots``).
    """

    k: float
    m: int
    radius_beta: float
    radius_shat: float
    total: int
    axis: int
    rhp_sector: int
    predicted: int
    located: list = field(default_factory=list)
    min_rel_abs: float = 1.0

    @property
    def rhp(self) -> int:
        return self.total - self.axis

    @property
    def agree(self) -> bool:
        return self.rhp == self.rhp_sector == self.predicted == len(self.located) and self.total == 2 * self.m

    def to_dict(self) -> dict:
        return {
            "k": self.k, "m": self.m, "radius_beta": self.radius_beta, "radius_shat": self.radius_shat,
            "total": self.total, "axis": self.axis, "rhp_total_minus_axis": self.rhp,
            "rhp_sector": self.rhp_sector, "predicted": self.predicted,
            "located": [[float(s.real), float(s.imag)] for s in self.located], "agree": self.agree,
        }


def rhp_zeros(k, count: int = 40) -> np.ndarray:
    """The right-half-plane zeros ``s_hat`` of G_yu among the first ``count`` roots (sorted by |s_hat|).

    Each root beta_n that is not real gives the zeros ``+-j beta_n^2``; the
    one with positive real part is kept (pairs n, n+1 give a conjugate pair).
    """
    count = check_count("count", count, maximum=1_000_000)
    r = output_zero_roots(count, k)
    b = r.complex_beta[r.status == "complex"]
    if not np.all(np.isfinite(b)):
        raise RuntimeError(f"k = {k:g}: some zeros that left the axis could not be located; "
                           "try a smaller count")
    s = 1j * b * b
    s = np.where(s.real > 0, s, -s)
    return s[np.argsort(np.abs(s))]


def count_rhp_zeros(k, m: int, *, margin: float = SECTOR_MARGIN) -> ZeroCount:
    """Count zeros of G_yu in ``|s_hat| < c_{2m}^2`` by the argument principle (see :class:`ZeroCount`).

    The right half s_hat-plane is the quadrant ``-pi/2 < arg beta < 0``
    (``beta = sqrt(-i s_hat)``); N/beta is a function of beta^4, so its zeros
    there are those in ``0 < arg beta < pi/2``, where the contour is laid.
    """
    k = check_k(k)
    m = check_count("m", m, maximum=100_000)
    c = output_zero_coefficient(k)
    rho = float(clamped_pinned_roots(2 * m).beta[-1])
    tot = _winding(c, lambda t: rho * np.exp(0.5j * np.pi * np.asarray(t)), 0.0, 1.0, n0=256)
    th0, th1 = margin, 0.5 * np.pi - margin

    def sector(t):
        t = np.asarray(t, dtype=float)
        out = np.empty(t.shape, dtype=complex)
        a, b_, cc = t < 1, (t >= 1) & (t < 2), t >= 2
        out[a] = rho * t[a] * np.exp(1j * th0)
        out[b_] = rho * np.exp(1j * (th0 + (th1 - th0) * (t[b_] - 1)))
        out[cc] = rho * (3 - t[cc]) * np.exp(1j * th1)
        return out

    sec = _winding(c, sector, 0.0, 3.0, n0=768)
    roots = output_zero_roots(2 * m + 2, k)
    inside = roots.beta < rho
    axis = int(np.sum(np.isfinite(roots.beta) & inside))
    s = rhp_zeros(k, 2 * m + 2)
    located = [complex(v) for v in s if abs(v) < rho * rho]
    return ZeroCount(k, m, rho, rho * rho, tot[0], axis, sec[0], 2 * m - axis, located, min(tot[2], sec[2]))


# ---------------------------------------------------------------------------
# Table 1 against the exact equation and the 6-pair truncation
# ---------------------------------------------------------------------------


def table1_revisited(pairs: int = 6) -> list[dict]:
    """Every Table 1 entry: printed, exact (Eq. 22) and the ``pairs``-pair truncation.

    One dict per (k, n): ``paper_beta``, ``exact_beta`` (None if not real),
    ``exact_status`` and ``reason``, ``truncated_beta`` (the n-th positive
    real root z^(1/4) of the truncated numerator, None if it has fewer real
    roots) and ``truncated_complex`` (its non-real roots as beta = z^(1/4)).
    """
    from ..model.tables import table1

    t = table1()
    out = []
    for c in t.comparisons:
        k = -math.inf if c["k"] == "-inf" else float(c["k"])
        z = six_pair_zeros(k, pairs)
        real = np.sort(z.real[(z.imag == 0) & (z.real >= 0)])
        bt = real ** 0.25
        n = c["n"]
        entry = {
            "k": c["k"], "n": n, "paper_beta": c["paper_beta"], "exact_beta": c["computed_beta"],
            "exact_verdict": c["verdict"], "reason": c["reason"],
            "truncated_beta": float(bt[n - 1]) if n - 1 < len(bt) else None,
        }
        entry["truncated_matches_paper"] = (entry["truncated_beta"] is not None
                                           and abs(entry["truncated_beta"] - c["paper_beta"]) <= 5e-4 + 1e-12)
        out.append(entry)
    return out


# ---------------------------------------------------------------------------
# the whole analysis as one result
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class MinimumPhaseResult(TableDisplay):
    """Breakaways, the exact minimum-phase set and the paper's claims (Sec. 2.2).

    Create with :func:`minimum_phase_analysis`. ``to_dict()`` is the JSON of
    ``flexarm minphase``; ``plot()`` draws k_j* against j with the limit.
    """

    breakaways: list
    k_limit: float
    six_pair: list
    break_ins: list
    certified: dict | None = None

    paper_claim_k_max: float = paper.MINIMUM_PHASE_K_MAX

    def _display_table(self):
        rows = [[b.n, b.j, b.beta, b.shat, b.k, b.k - self.k_limit] for b in self.breakaways]
        return (f"Breakaways of the zeros of G_yu: minimum phase iff k <= {self.k_limit:.10f} = 2 - sqrt 2 "
                f"(paper: k <= {self.paper_claim_k_max})", ["n", "j", "beta = c_j", "s_hat/j", "k_j*",
                                                           "k_j* - (2 - sqrt 2)"], rows)

    @property
    def minimum_phase_k_max(self) -> float:
        return self.k_limit

    @property
    def paper_claim_holds(self) -> bool:
        """True iff the exact set ends at the printed bound (to the resolution of a double)."""
        k = self.paper_claim_k_max
        return is_minimum_phase(k) and not is_minimum_phase(np.nextafter(k, 1.0))

    @property
    def misclassified(self) -> dict:
        lo, hi = self.k_limit, self.paper_claim_k_max
        return {"interval": [lo, hi], "left_exact": "2 - sqrt(2)", "open_left": True, "closed_right": True,
                "width": hi - lo,
                "paper_says": "minimum phase", "exact": "non-minimum phase: infinitely many RHP zeros"}

    def paper_claims(self) -> list[dict]:
        b = self.breakaways
        six = [d for d in self.six_pair if d["in_range"]]
        inc_exact = all(b[i + 1].k > b[i].k for i in range(len(b) - 1))
        inc_six = all(six[i + 1]["k"] > six[i]["k"] for i in range(len(six) - 1))
        below = [x for x in b if x.k < paper.MINIMUM_PHASE_K_MAX]
        fd = paper.FIRST_DOUBLE_ROOT
        return [
            {"claim": "(i) smallest double root beta = 3.921, s_hat = 15.372j at k = 0.592",
             "exact": f"beta = c_1 = {b[0].beta:.6f}, s_hat = {b[0].shat:.6f}j at k_1* = {b[0].k:.7f}",
             "holds": abs(b[0].beta - fd["beta"]) < 5e-4 and abs(b[0].shat - fd["s_hat"]) < 5e-4},
            {"claim": "(ii) larger double roots occur at larger k",
             "exact": "k_j* strictly decreasing: " + ", ".join(f"{x.k:.8f}" for x in b[:4]) + " ...",
             "holds": inc_exact, "six_pair_truncation": inc_six},
            {"claim": "(iii) no real positive double roots for k < 0.592",
             "exact": f"{len(below)} of the first {len(b)} breakaways have k < 0.592 "
                      f"(k_3* = {b[1].k:.7f}, ...)" if len(b) > 1 else "",
             "holds": len(below) == 0},
            {"claim": "minimum phase iff -inf < k <= 0.592",
             "exact": f"minimum phase iff k <= 2 - sqrt(2) = {self.k_limit:.10f}",
             "holds": self.paper_claim_holds},
        ]

    def six_pair_reproduction(self) -> list[dict]:
        out = []
        six = [d for d in self.six_pair if d["in_range"]]
        for d, (s_p, k_p) in zip(six, paper.BREAKAWAYS_6PAIR, strict=False):
            out.append({
                "shat": d["shat"], "k": d["k"], "paper_shat": s_p, "paper_k": k_p,
                "shat_rounds_to_paper": round(d["shat"], 3) == s_p,
                "k_rounds_to_paper": round(d["k"], 3) == k_p,
                "k_truncates_to_paper": math.floor(d["k"] * 1000) / 1000 == k_p,
            })
        return out

    def to_dict(self) -> dict:
        d = {
            "breakaways": [{"n": b.n, "j": b.j, "beta": b.beta, "shat": b.shat, "k": b.k, "k_closed_form": b.k_closed,
                            "k_asymptotic": b.k_asymptotic, "residual_N": b.residual_N,
                            "residual_dN": b.residual_dN} for b in self.breakaways],
            "k_limit": self.k_limit,
            "k_limit_closed_form": "2 - sqrt(2)",
            "k_asymptotics": "k_j* = 2 - sqrt2 + 2(3 - 2 sqrt2) exp(-c_j) + O(exp(-2 c_j)), c_j ~ (j + 1/4) pi",
            "minimum_phase_k_max": self.minimum_phase_k_max,
            "minimum_phase_set": "-inf < k <= 2 - sqrt(2) (closed)",
            "paper_claim_k_max": self.paper_claim_k_max,
            "paper_claim_holds": self.paper_claim_holds,
            "misclassified": self.misclassified,
            "paper_claims": self.paper_claims(),
            "six_pair": {"breakaways": self.six_pair, "reproduction": self.six_pair_reproduction()},
            "break_ins": self.break_ins,
        }
        if self.certified is not None:
            d["certified"] = self.certified
        return d

    def __str__(self) -> str:
        lines = ["Breakaways of the zeros of G_yu (double roots of N(beta, k), Eq. 22):",
                 f"{'n':>3} {'j':>3} {'beta = c_j':>18} {'s_hat/j':>20} {'k_j*':>20}"]
        for b in self.breakaways:
            lines.append(f"{b.n:>3} {b.j:>3} {b.beta:>18.12f} {b.shat:>20.12f} {b.k:>20.16f}")
        lines += [f"k_j* decreases to k_limit = 2 - sqrt(2) = {self.k_limit:.16f}",
                  f"minimum phase iff k <= {self.k_limit:.10f}; paper: k <= {self.paper_claim_k_max} "
                  f"-> {'holds' if self.paper_claim_holds else 'WRONG'}; misclassified: "
                  f"({self.k_limit:.10f}, {self.paper_claim_k_max}]",
                  "6-pair approximation (corrected Eq. 21), breakaways with k < 1:"]
        for r in self.six_pair_reproduction():
            lines.append(f"  s_hat = {r['shat']:.6f}j at k = {r['k']:.6f}   (paper: {r['paper_shat']}j at "
                         f"k = {r['paper_k']})")
        if self.certified:
            k1 = self.certified["k1"]
            lines.append(f"certified k_1* in {k1['enclosure']}")
        return "\n".join(lines)

    def plot(self, ax=None):
        """k_j* - (2 - sqrt 2) against c_j (log scale) with the asymptote; returns the matplotlib Figure."""
        fig, ax = new_axes(ax)
        c = np.array([b.beta for b in self.breakaways])
        dk = np.array([b.k for b in self.breakaways]) - self.k_limit
        ok = dk > 0
        ax.semilogy(c[ok], dk[ok], "o", label="exact k_j* - (2 - sqrt 2)")
        cc = np.linspace(c.min(), c.max(), 200)
        ax.semilogy(cc, 2 * (3 - 2 * math.sqrt(2)) * np.exp(-cc), "-", label="2(3 - 2 sqrt2) exp(-c)")
        ax.set_xlabel("beta = c_j")
        ax.set_ylabel("k_j* - (2 - sqrt 2)")
        ax.set_title("Breakaway k decreases to 2 - sqrt 2")
        ax.legend()
        return fig


def minimum_phase_analysis(count: int = 10, *, certified: bool = False) -> MinimumPhaseResult:
    """Breakaways, minimum-phase set, 6-pair reproduction (and certified enclosures).

    Examples
    --------
    >>> r = minimum_phase_analysis(3)
    >>> round(r.breakaways[0].k, 7), r.paper_claim_holds
    (0.5927228, False)
    """
    count = check_count("count", count, maximum=100_000)
    cert = None
    if certified:
        from .certify import certified_summary

        cert = certified_summary(min(count, 5))
    return MinimumPhaseResult(breakaway_points(count), K_LIMIT, six_pair_breakaways(6), break_in_points(3), cert)


# ---------------------------------------------------------------------------
# Fig. 2: the root locus of the zeros for k over (-inf, 1)
# ---------------------------------------------------------------------------


def locus_k_grid(points: int = 240) -> np.ndarray:
    """The k grid of the zeros' root locus (Fig. 2) over (-inf, 1), about ``points`` values, sorted.

    Log-spaced negative k down to -1e4, dense around the breakaways (the six-pair ones in range and the
    break-in points) and near 1; the default of :func:`zeros_root_locus`.
    """
    n = max(points // 6, 4)
    ks = np.concatenate([
        -np.logspace(4, -2, n), np.linspace(0.0, 0.58, n), np.linspace(0.5855, 0.6, n),
        np.linspace(0.6, 0.99, 2 * n), 1.0 - np.logspace(-2, -5, n),
        [b["k"] for b in break_in_points(2)], [d["k"] for d in six_pair_breakaways(6) if d["in_range"]],
    ])
    return np.unique(ks[ks < 1.0])


@dataclass(frozen=True)
class ZerosRootLocus(TableDisplay):
    """Zeros of G_yu as k runs over (-inf, 1): the N-pair truncation and the exact equation.

    Attributes
    ----------
    k : ndarray
        The k grid.
    pairs : int
        Factors of the truncated Eq. (21).
    truncated_z : ndarray, shape (len(k), pairs)
        Zeros ``z = -s_hat^2`` of the truncation (:func:`six_pair_zeros`).
    exact_beta : ndarray or None, shape (len(k), exact_count)
        Exact roots beta_n(k) (``RootSet.complex_beta``: real on the
        imaginary s_hat-axis, complex after merging; tracked in the complex
        plane by continuation from the merge point, and on the real s_hat-axis
        after the break-in).
    """

    k: np.ndarray
    pairs: int
    truncated_z: np.ndarray
    exact_beta: np.ndarray | None
    six_pair: list
    breakaways: list
    break_ins: list

    def _display_table(self):
        rows = [["exact", b.n, b.shat, b.k] for b in self.breakaways]
        rows += [[f"{self.pairs}-pair", i + 1, d["shat"], d["k"]] for i, d in enumerate(self.six_pair)
                 if d.get("in_range", True)]
        return (f"Root locus of the zeros of G_yu (Fig. 2): breakaways, exact and {self.pairs}-pair",
                ["model", "n", "s_hat/j", "k"], rows)

    @staticmethod
    def shat_of_z(z):
        """Both zeros ``s_hat = +-sqrt(-z)`` of each z (complex array), flattened."""
        s = np.sqrt(-np.asarray(z, dtype=complex))
        return np.concatenate([s.ravel(), -s.ravel()])

    def truncated_shat(self):
        return self.shat_of_z(self.truncated_z)

    def exact_shat(self):
        if self.exact_beta is None:
            return np.array([], dtype=complex)
        b = self.exact_beta[np.isfinite(self.exact_beta)]
        return self.shat_of_z(b**4)

    def to_dict(self) -> dict:
        d = {"pairs": self.pairs, "k_points": int(self.k.size), "k_min": float(self.k.min()),
             "k_max": float(self.k.max()), "six_pair_breakaways": self.six_pair,
             "exact_breakaways": [{"n": b.n, "shat": b.shat, "k": b.k} for b in self.breakaways],
             "exact_break_ins": self.break_ins, "exact": self.exact_beta is not None}
        if self.exact_beta is not None:
            d["exact_unlocated"] = int(np.sum(~np.isfinite(self.exact_beta)))
        return d

    def plot(self, ax=None):
        """Draw the locus (see :func:`fig2_figure`); returns the matplotlib Figure."""
        fig, ax = new_axes(ax, figsize=(7, 6))
        _draw_locus(self, ax, window=(-700, 700, -420, 420))
        return fig


def _draw_locus(loc: ZerosRootLocus, ax, window):
    x0, x1, y0, y1 = window

    def clip(s):
        return s[(s.real >= x0) & (s.real <= x1) & (s.imag >= y0) & (s.imag <= y1)]

    st = clip(loc.truncated_shat())
    ax.plot(st.real, st.imag, ".", ms=2.5, color="tab:blue", label=f"{loc.pairs}-pair truncation (Eq. 21)")
    if loc.exact_beta is not None:
        se = clip(loc.exact_shat())
        ax.plot(se.real, se.imag, ".", ms=1.5, color="tab:red", alpha=0.7, label="exact (Eq. 22)")
        for b in loc.breakaways:
            if y0 <= b.shat <= y1:
                ax.plot([0, 0], [b.shat, -b.shat], "o", mfc="none", color="tab:red", ms=7)
        for b in loc.break_ins:
            if x0 <= b["shat"] <= x1:
                ax.plot([b["shat"], -b["shat"]], [0, 0], "s", mfc="none", color="tab:red", ms=7)
    for d in loc.six_pair:
        if d["in_range"] and y0 <= d["shat"] <= y1:
            ax.plot([0, 0], [d["shat"], -d["shat"]], "x", color="tab:blue", ms=8)
    ax.axhline(0, color="k", lw=0.4)
    ax.axvline(0, color="k", lw=0.4)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_xlabel("Re s_hat")
    ax.set_ylabel("Im s_hat")


def zeros_root_locus(pairs: int = 6, exact: bool = True, k=None, exact_count: int | None = None) -> ZerosRootLocus:
    """Compute the root locus of the zeros of G_yu for k over (-inf, 1) (Fig. 2).

    Parameters
    ----------
    pairs : int
        Factors of the truncated product (the paper uses 6).
    exact : bool
        Also compute the exact zeros (``exact_count`` roots, default ``2 pairs``).
    k : array_like, optional
        The k grid (default: :func:`locus_k_grid`).
    """
    pairs = check_count("pairs", pairs, maximum=60)
    ks = locus_k_grid() if k is None else np.asarray([check_k(v) for v in np.atleast_1d(k)], dtype=float)
    tz = np.array([six_pair_zeros(v, pairs) for v in ks])
    eb = None
    if exact:
        m = check_count("exact_count", exact_count or 2 * pairs, maximum=10_000)
        eb = np.array([r.complex_beta for r in output_zero_roots_many(m, ks)])
    return ZerosRootLocus(ks, pairs, tz, eb, six_pair_breakaways(pairs), breakaway_points(3), break_in_points(2))


def fig2_figure(locus: ZerosRootLocus):
    """Fig. 2 from a :class:`ZerosRootLocus`: the whole locus and a zoom on the first breakaway.

    Returns a matplotlib Figure (``pyplot`` is not used, so no window opens).
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 5.5))
    ax1, ax2 = fig.subplots(1, 2)
    _draw_locus(locus, ax1, window=(-700, 700, -420, 420))
    ax1.set_title(f"Zeros of G_yu, k in (-inf, 1): {locus.pairs}-pair truncation"
                  + (" vs exact" if locus.exact_beta is not None else ""))
    ax1.legend(loc="lower left", fontsize=8, markerscale=4)
    _draw_locus(locus, ax2, window=(-40, 40, 0, 125))
    ax2.set_title("zoom: breakaways (o exact, x truncated), break-in (square)")
    fig.set_layout_engine("tight")  # laid out when drawn (once)
    return fig
