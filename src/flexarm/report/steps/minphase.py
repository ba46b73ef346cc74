"""Report steps for Sec. 2.2: Fig. 2, the breakaway points, the minimum-phase set of k.

The step functions are registered, in report order, by :mod:`flexarm.report.steps`
(``fig2``, ``breakaway``, ``minphase``); the passivity step is in
:mod:`flexarm.report.steps.passivity`, the certified one in
:mod:`flexarm.report.steps.certified`. All of it is dimensionless (Eq. 22 does not
contain the arm), so every claim here applies to every arm.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from ... import paper
from .. import figures
from ..claims import numeric_claim, printed_decimals, qualitative_claim
from ..step import Plot, StepResult, Table

__all__ = ["breakaway_step", "fig2_step", "minphase_step"]

_EPS = float(np.finfo(float).eps)
_ORDINAL = {1: "first", 2: "second", 3: "third"}


def _trunc(x: float, decimals: int) -> float:
    """``x`` truncated (not rounded) to ``decimals`` decimals, as a printed decimal."""
    return float(Fraction(math.trunc(Fraction(x) * 10**decimals), 10**decimals))


def _pi_bracket(offset: float) -> str:
    """``n + offset`` in units of pi as text: -0.5 -> '(n - 1/2) pi'."""
    f = Fraction(offset).limit_denominator(8)
    if f == 0:
        return "n pi"
    return f"(n {'-' if f < 0 else '+'} {abs(f)}) pi"


# ---------------------------------------------------------------------------
def fig2_step(ctx):
    """Fig. 2: the root locus of the zeros, the paper's 6-pair truncation (corrected Eq. 21) and the exact one."""
    from ...analysis.minphase import breakaway_points, fig2_figure, locus_k_grid, zeros_root_locus
    from ...model.roots import force_zero_roots, output_zero_roots
    from ...model.special import terms_real

    pairs = paper.FIG2_PAIRS
    printed = paper.BREAKAWAYS_6PAIR
    loc = zeros_root_locus(pairs, exact=True, k=locus_k_grid(80 if ctx.quick else 240))
    unlocated = int(np.sum(~np.isfinite(loc.exact_beta)))
    six = [d for d in loc.six_pair if d["in_range"]]
    if len(six) != len(printed):
        raise AssertionError(f"the {pairs}-pair truncation has {len(six)} breakaways with k < 1, the paper prints "
                             f"{len(printed)}")
    exact = breakaway_points(len(printed))
    command = f"flexarm rootlocus zeros --pairs {pairs} --exact --out fig2.png"
    claims, rows = [], []
    for n, (d, e, (s_p, k_p)) in enumerate(zip(six, exact, printed, strict=True), start=1):
        rows.append([n, s_p, d["shat"], e.shat, k_p, d["k"], e.k])
        dec = printed_decimals(k_p)
        claims.append(numeric_claim(
            f"fig2.breakaway{n}.s_hat", f"the {_ORDINAL[n]} breakaway point of the {pairs}-pair root locus of Eq. (21) "
            f"is s_hat = +-{s_p}j", "Sec. 2.2, Eq. (21), Fig. 2", s_p, d["shat"],
            evidence={"figure": "locus", "command": command,
                      "summary": f"critical point of the corrected Eq. (21) with the exact a_n (tan a + tanh a = 0), "
                                 f"found by bisection on its log-derivative; the exact breakaway (Eq. 22) is at "
                                 f"s_hat = +-{e.shat:.4f}j (c_{e.j}^2), {d['shat'] - e.shat:+.3f}j away"}))
        if _trunc(d["k"], dec) == k_p or round(d["k"], dec) == k_p:
            why = f"the {pairs}-pair value is k = {d['k']:.6f}"
        elif _trunc(e.k, dec) == k_p:
            why = (f"{k_p} is not the {pairs}-pair value k = {d['k']:.6f} (rounded {round(d['k'], dec)}, truncated "
                   f"{_trunc(d['k'], dec)}) but the exact k_{e.j}* = {e.k:.7f} of Eq. (22) truncated (see "
                   "breakaway.k): the printed point mixes the truncation's frequency with the exact k")
        else:
            why = f"neither the {pairs}-pair k = {d['k']:.6f} nor the exact k_{e.j}* = {e.k:.7f} gives {k_p}"
        claims.append(numeric_claim(
            f"fig2.breakaway{n}.k", f"the {_ORDINAL[n]} breakaway point of the {pairs}-pair root locus (s_hat = "
            f"+-{s_p}j) occurs at k = {k_p}", "Sec. 2.2, Eq. (21), Fig. 2", k_p, d["k"],
            evidence={"figure": "locus", "command": command,
                      "summary": f"{why}; the exact pair leaves the imaginary axis at k_{e.j}* = {e.k:.7f} "
                                 f"(s_hat = +-{e.shat:.4f}j): the exact k_j* decrease, the truncated ones increase"}))

    # Eq. (21) as printed against the corrected form, at exact zeros, with many pairs (products A1, A5)
    big = 2000  # tail of the products ~ z/(3 pi^4 N^3): below 1e-8 for these zeros
    a4 = force_zero_roots(big).beta ** 4
    checks = []
    for k in (-1.0, 0.3):
        c = k / (1.0 - k)
        for b in output_zero_roots(3, k).beta:
            z = b**4  # z = -s_hat^2
            x = 1.0 - z / a4
            lp = float(np.sum(np.log(np.abs(x))))          # log |P/(2 beta)| = log |prod (1 + 4 s^2/w_2n^2)|
            lq = float(np.sum(np.log1p(z / (4.0 * a4))))   # log Q/(2 beta) = log prod (1 - s^2/w_2n^2)
            sgn = float(np.prod(np.sign(x)))
            t = terms_real(np.array([b]))
            closed = float(t.P[0] / t.Q[0])
            checks.append({"k": k, "beta": float(b), "printed_lhs": c * sgn * math.exp(lp - lq),
                           "corrected_lhs": c * sgn * math.exp(lq - lp), "minus_c_squared": -c * c,
                           "products_vs_closed_form": abs(sgn * math.exp(lp - lq) - closed) / abs(closed)})
    worst_corr = max(abs(ch["corrected_lhs"] + 1.0) for ch in checks)
    worst_print = min(abs(ch["printed_lhs"] + 1.0) for ch in checks)
    prod_err = max(ch["products_vs_closed_form"] for ch in checks)
    if worst_corr > 1e-6 or prod_err > 1e-6:
        raise AssertionError(f"corrected Eq. (21) misses the exact zeros by {worst_corr:.2e} (products vs closed form "
                             f"{prod_err:.2e})")
    ex = checks[3]
    claims.append(qualitative_claim(
        "fig2.eq21", "the zeros of G_yu are the roots of Eq. (21)", "Sec. 2.2, Eq. (21)", paper.EQ21,
        f"at the exact zeros the printed left side is -c^2 (c = k/(1-k)), e.g. {ex['printed_lhs']:.6f} at k = "
        f"{ex['k']:g}, not -1; with the two products swapped it is -1 to {worst_corr:.1e} ({big} pairs)",
        worst_print < 1e-6,
        evidence={"figure": "locus", "command": command,
                  "summary": "with A1 (Q = 2 beta prod(1 - s_hat^2/w_2n^2)) and A5 (P = 2 beta prod(1 + 4 s_hat^2/"
                             "w_2n^2)), N = (1-k)P + kQ = 0 is k/(1-k) * prod(1 - s_hat^2/w_2n^2)/prod(1 + 4 s_hat^2/"
                             "w_2n^2) = -1: the printed Eq. (21) has the products swapped, so as printed it gives the "
                             f"zeros for 1 - k instead of k. The products agree with the closed forms to "
                             f"{prod_err:.1e}. The printed breakaways ({printed[0][0]}j, ...) are those of the "
                             "corrected form",
                  "checks": checks}))
    summary = (f"The paper's Fig. 2 is the root locus of the zeros of the {pairs}-pair truncation of Eq. (21), with "
               "its two products swapped back (as printed it describes 1 - k). Reproduced with the exact a_n, its "
               "breakaways are at " + ", ".join(f"+-{d['shat']:.3f}j (k = {d['k']:.4f})" for d in six) +
               f": the frequencies agree with the printed ones, the k's only when truncated, and the first printed k "
               f"({printed[0][1]}) is the exact k_1* truncated, not the truncation's. The exact zeros (red) leave the "
               "imaginary axis at c_j "
               "with decreasing k_j* -> 2 - sqrt 2, return to the real axis at s_hat = +-2 m^2 pi^2 and tend to "
               f"+-2 a_n^2 as k -> 1; {unlocated} exact zeros of the {loc.k.size}-point k grid were not located.")
    return StepResult(
        summary=summary,
        numbers={**loc.to_dict(), "eq21_checks": checks, "eq21_pairs": big},
        tables={"breakaways": Table(
            ["n", "printed s_hat/j", f"{pairs}-pair s_hat/j", "exact s_hat/j = c_j^2", "printed k",
             f"{pairs}-pair k", "exact k_j*"], rows,
            f"Breakaways of the {pairs}-pair truncation (corrected Eq. 21, exact a_n) and of the exact Eq. (22)")},
        figures={"locus": Plot(fig2_figure(loc),
                               f"Fig. 2 reproduced: zeros of G_yu for k in (-inf, 1), {pairs}-pair truncation (blue, "
                               "breakaways x) and exact Eq. (22) (red, breakaways o at c_j, break-ins squares). "
                               f"Right: zoom on the first breakaway, {six[0]['shat']:.3f}j (truncated; printed "
                               f"{printed[0][0]}j) vs {exact[0].shat:.3f}j (exact).")},
        claims=claims,
    )


# ---------------------------------------------------------------------------
def breakaway_step(ctx):
    """The double roots of Eq. (22): (i) the first one, (ii) their order, (iii) none below 0.592; k_j* -> 2 - sqrt 2."""
    from ...analysis.minphase import K_LIMIT, breakaway_points
    from ...model.roots import breakaway_values, clamped_pinned_roots

    count = 5 if ctx.quick else 10
    bks = breakaway_points(count)
    cp = clamped_pinned_roots(2 * count).beta
    c, _ = breakaway_values(2 * count)
    for b in bks:  # N = dN/dbeta = 0 (to 1e-12), at the clamped-pinned roots, closed form of k
        if max(b.residual_N, b.residual_dN) > 1e-12:
            raise AssertionError(f"breakaway {b.n} is not a double root: |N|, |dN| = {b.residual_N:.1e}, "
                                 f"{b.residual_dN:.1e}")
        if max(abs(b.beta - cp[b.j - 1]), abs(b.beta - c[b.j])) > 4 * _EPS * b.beta:
            raise AssertionError(f"breakaway {b.n}: beta = {b.beta!r} is not c_{b.j} = {cp[b.j - 1]!r}")
        if abs(b.k - b.k_closed) > 4 * _EPS:
            raise AssertionError(f"breakaway {b.n}: Newton k = {b.k!r}, closed form {b.k_closed!r}")
    b1 = bks[0]
    pr = paper.FIRST_DOUBLE_ROOT
    lim = K_LIMIT
    ev = {"figure": "first_double_root", "N_residual": b1.residual_N, "dN_residual": b1.residual_dN}
    claims = [
        numeric_claim("breakaway.beta", f"the smallest real positive double root of N(beta, k) = 0 is beta = "
                      f"{pr['beta']}", "Sec. 2.2 (i), Eq. (22)", pr["beta"], b1.beta,
                      evidence={**ev, "command": "flexarm roots clamped-pinned --count 1",
                                "summary": "the exact double root is the first clamped-pinned root c_1 "
                                           "(tan c = tanh c), where g = P/Q is stationary"}),
        numeric_claim("breakaway.s_hat", f"the first breakaway point is at s_hat = +-{pr['s_hat']}j",
                      "Sec. 2.2 (i)", pr["s_hat"], b1.shat,
                      evidence={**ev, "command": "flexarm roots clamped-pinned --count 1",
                                "summary": "the exact breakaway is at s_hat = +-j c_1^2 (the omega column)"}),
        numeric_claim("breakaway.k", f"the first double root occurs at k = {pr['k']}", "Sec. 2.2 (i)", pr["k"], b1.k,
                      evidence={**ev, "command": "flexarm minphase --count 1",
                                "summary": "the exact value is k_1* = 2/(2 + sqrt(1 + tanh^2 c_1) - sech c_1) "
                                           "(= -g/(1 - g) at c_1, g = P/Q), solved as N = dN/dbeta = 0"}),
    ]
    kj = np.array([b.k for b in bks])
    dk = np.diff(kj)
    # differences of consecutive k_j* below 1e-13 are rounding noise (k_j* -> 2 - sqrt 2 super-exponentially)
    resolved = np.abs(dk) > 1e-13
    increasing = bool(resolved.any() and np.all(dk[resolved] > 0))
    nres = int(np.count_nonzero(resolved))
    trend = "positive" if increasing else "negative" if np.all(dk[resolved] < 0) else "mixed"
    claims.append(qualitative_claim(
        "breakaway.ordering", "a larger value of real positive double roots occurs at a larger value of k",
        "Sec. 2.2 (ii)", "k_j* increases with the double root beta = c_j",
        f"k_j* decreases: k_1* = {kj[0]:.7f}, k_3* = {kj[1]:.7f}, k_5* = {kj[2]:.8f}, ... -> 2 - sqrt 2 = {lim:.8f}",
        increasing,
        evidence={"figure": "first_double_root", "command": "flexarm minphase --count 10",
                  "summary": f"of the first {count} double roots (odd j <= {bks[-1].j}), the {nres} consecutive "
                             f"differences of k_j* that exceed rounding (1e-13) are all {trend}: k_1* - k_3* = "
                             f"{kj[0] - kj[1]:.3e}; k_j* = 2/(2 + sqrt(1 + tanh^2 c_j) - sech c_j) = 2 - sqrt 2 + "
                             "2(3 - 2 sqrt 2) exp(-c_j) + ..., strictly decreasing to the limit of Eq. (23) "
                             "(sin b + cos b = -k/(1-k) has real roots iff k <= 2 - sqrt 2)"}))
    k_iii = pr["k"]
    below = [b for b in bks if b.k < k_iii]
    claims.append(qualitative_claim(
        "breakaway.none_below", f"there are no real positive double roots for k < {k_iii}, so no breakaway point "
        f"on the imaginary s_hat-axis for k < {k_iii}", "Sec. 2.2 (iii)", f"none for k < {k_iii}",
        f"{len(below)} of the first {count} double roots have k < {k_iii}: k_3* = {kj[1]:.7f}, k_5* = {kj[2]:.8f}, "
        f"... (every k_j*, j >= 3 odd: they decrease to 2 - sqrt 2 = {lim:.7f})", not below,
        evidence={"figure": "first_double_root", "command": "flexarm minphase --json",
                  "summary": f"each is a double root to |N|, |dN/dbeta| <= "
                             f"{max(max(b.residual_N, b.residual_dN) for b in bks):.1e} (relative), at beta = c_j; "
                             "below 0.592 lie infinitely many breakaways, at s_hat = +-j c_j^2 = "
                             + ", ".join(f"{b.shat:.2f}j" for b in below[:3]) + ", ..."}))
    table = Table(["n", "j", "beta = c_j", "s_hat/j = c_j^2", "k_j* (N = dN = 0)", "k_j* closed form",
                   "k_j* two-term asymptote", "k_j* - (2 - sqrt 2)", "|N|", "|dN/dbeta|"],
                  [[b.n, b.j, b.beta, b.shat, b.k, b.k_closed, b.k_asymptotic, b.k - lim, b.residual_N,
                    b.residual_dN] for b in bks],
                  "The breakaways of Eq. (22) with k < 1: double roots at beta = c_j (odd j), k_j* from the 2x2 Newton "
                  "solve, the closed form and the asymptote 2 - sqrt 2 + 2(3 - 2 sqrt 2) exp(-c_j)")
    summary = (f"The double roots of Eq. (22) with k < 1 are exactly the odd clamped-pinned roots beta = c_j, at "
               f"k_j* = 2/(2 + sqrt(1 + tanh^2 c_j) - sech c_j) (checked against the 2x2 solve N = dN/dbeta = 0 to "
               f"4 ulp). The first is c_1 = {b1.beta:.6f} (s_hat = +-{b1.shat:.6f}j) at k_1* = {b1.k:.7f}; the later "
               f"ones occur at decreasing k, towards k_limit = 2 - sqrt 2 = {lim:.10f} (Eq. 23), which they reach to "
               f"double precision by j = {next((b.j for b in bks if b.k - lim < 1e-15), bks[-1].j)}. So (ii) and (iii) "
               "are false for the exact equation.")
    return StepResult(
        summary=summary,
        numbers={"beta_1": b1.beta, "s_hat_1": b1.shat, "k_1": b1.k, "k_limit": lim,
                 "k_limit_closed_form": "2 - sqrt(2)",
                 "k_asymptotics": "k_j* = 2 - sqrt2 + 2(3 - 2 sqrt2) exp(-c_j) + O(exp(-2 c_j)), c_j ~ (j + 1/4) pi",
                 "N_residual": b1.residual_N, "dN_residual": b1.residual_dN, "double_roots_checked": count,
                 "breakaways": [b.to_dict() for b in bks]},
        tables={"double_roots": table},
        figures={"first_double_root": Plot(
            figures.breakaway_figure(2 * count),
            "(a) The exact locus k(beta) of Eq. (22) peaks at the first clamped-pinned root c_1: that is the double "
            "root; the printed point (3.921, 0.592) is off it. (b) The later double roots occur at smaller k, "
            "decreasing to 2 - sqrt 2 along the asymptote of Eq. (23).")},
        claims=claims,
    )


# ---------------------------------------------------------------------------
def _regime_grid(k_limit):
    """The regime grid of k (one or more k in each regime of G_yu) for the zero counts, plus the printed bound 0.592."""
    kp = paper.MINIMUM_PHASE_K_MAX
    return [(-1000.0, "-1000"), (-1.0, "-1"), (0.0, "0"), (0.3, "0.3"), (0.5, "0.5"),
            (k_limit - 1e-6, "2 - sqrt 2 - 1e-6"), (k_limit + 1e-6, "2 - sqrt 2 + 1e-6"),
            (kp, f"{kp} (printed bound)"), (0.7, "0.7"), (0.95, "0.95")]


def _crossing_k(beta):
    """The k at which ``beta`` is a root of Eq. (22): k = -g/(1 - g), g = P/Q (scaled, exact ratio)."""
    from ...model.special import terms_real

    t = terms_real(np.array([float(beta)]))
    g = float(t.P[0] / t.Q[0])
    return -g / (1.0 - g)


def _bracket_failures(ks, nmax, brackets):
    """Roots beta_n(k) (n <= nmax) outside ``brackets(n) -> (lo, hi, lo_closed, hi_closed)`` (in units of pi)."""
    from ...model.roots import output_zero_roots

    fails = []
    for k in ks:
        b = output_zero_roots(nmax, k).beta
        for n in range(1, nmax + 1):
            lo, hi, lc, hc = brackets(n)
            x = b[n - 1] / math.pi
            if not np.isfinite(x):
                fails.append({"k": float(k), "n": n, "beta": None, "why": "no real root (the pair left the axis)"})
            elif not ((x >= lo if lc else x > lo) and (x <= hi if hc else x < hi)):
                fails.append({"k": float(k), "n": n, "beta": float(b[n - 1]),
                              "why": f"beta/pi = {x:.7f} outside ({lo:g}, {hi:g})"})
    return fails


def _interval_claims(ctx, k3):
    """Sec. 2.2's brackets of the roots beta_n(k) for k < 0.5 (i) and 0.5 < k <= 0.592 (ii)."""
    spec = paper.ROOT_INTERVALS
    nmax = 20 if ctx.quick else 40
    s1, s2 = spec["i"], spec["ii"]
    # (i): every finite Table 1 column below 1/2 and a log-spaced sweep down to -1e6
    k_i = sorted({k for k in paper.TABLE1 if np.isfinite(k) and k < s1["k"][1]}
                 | {float(-x) for x in np.logspace(0, 6, 7 if ctx.quick else 13)})

    def br_i(n):
        b = s1["n=1"] if n == 1 else s1["n>=2"]
        return n + b["bracket"][0], n + b["bracket"][1], *b["closed"]

    def br_weak(n):
        return n - 1.0, float(n), False, False

    f_i = _bracket_failures(k_i, nmax, br_i)
    f_weak = _bracket_failures(k_i, nmax, br_weak)
    # where beta_n crosses its printed lower end (n - 1/2) pi (odd n >= 3): below that k, beta_n < (n - 1/2) pi
    kx_i = {n: _crossing_k((n + s1["n>=2"]["bracket"][0]) * math.pi) for n in (3, 5, 7)}
    lo_i = _pi_bracket(s1["n>=2"]["bracket"][0])

    def at_i(n):
        return f"{Fraction(n) + Fraction(s1['n>=2']['bracket'][0])} pi"

    c_i = qualitative_claim(
        "minphase.intervals_i", f"for -inf < k < {s1['k'][1]} there is exactly one root beta_n in 0 < beta < pi "
        f"(n = 1) and in {lo_i} < beta < n pi (n >= 2)", "Sec. 2.2, after Eq. (24) (i); Sec. 2.3",
        f"(0, pi), ({lo_i}, n pi) for -inf < k < {s1['k'][1]}",
        (f"{'false' if f_i else 'true'}: {len(f_i)} roots of the grid lie outside the brackets, "
         f"{sum(f['n'] in kx_i and f['k'] < kx_i[f['n']] for f in f_i)} of them below the k where beta_n = {lo_i} "
         f"(n odd): beta_3 = {at_i(3)} at k = {kx_i[3]:.4f}, beta_5 = {at_i(5)} at k = {kx_i[5]:.5g}, ...; the "
         f"weaker ((n - 1) pi, n pi), all the interlacing proof needs, "
         f"{'fails ' + str(len(f_weak)) + ' times' if f_weak else 'holds for every k of the grid'}"),
        not f_i,
        evidence={"command": "flexarm roots output-zeros --k -10000 --count 3",
                  "summary": f"{len(k_i)} values of k in [-1e6, 1/2), roots n <= {nmax}: {len(f_i)} outside the "
                             f"printed brackets (first: " + ("; ".join(f"k = {f['k']:g}, n = {f['n']}: {f['why']}"
                                                                      for f in f_i[:2]) or "none") +
                             f"), {len(f_weak)} outside ((n - 1) pi, n pi). At (n - 1/2) pi (n odd) sin = 1, cos = 0 "
                             "and g = P/Q = cosh/(1 + sinh) < 1, so k = -g/(1 - g) ~ -exp((n - 1/2) pi)/2 there",
                  "crossings": {str(n): v for n, v in kx_i.items()}, "failures": f_i[:20]})
    # (ii): 0.5 < k <= 0.592
    k_ii = sorted({float(x) for x in np.linspace(s2["k"][0], s2["k"][1], 12 if ctx.quick else 47)[1:]}
                  | {s2["k"][0] + 1e-6, s2["k"][0] + 1e-3})

    def br_ii(n):
        b = s2["odd"] if n % 2 else s2["even"]
        return n + b["bracket"][0], n + b["bracket"][1], *b["closed"]

    f_ii = _bracket_failures(k_ii, nmax, br_ii)
    kx_ii = {n: _crossing_k((n + s2["even"]["bracket"][1]) * math.pi) for n in (2, 4)}
    odd_bad = [f for f in f_ii if f["n"] % 2 and f["beta"] is not None]
    even_bad = [f for f in f_ii if f["n"] % 2 == 0 and f["beta"] is not None]
    absent = [f for f in f_ii if f["beta"] is None]
    ev_hi = _pi_bracket(s2["even"]["bracket"][1])

    def at_ii(n):
        return f"{Fraction(n) + Fraction(s2['even']['bracket'][1])} pi"

    c_ii = qualitative_claim(
        "minphase.intervals_ii", f"for {s2['k'][0]} < k <= {s2['k'][1]} there is exactly one root beta_n in "
        f"n pi < beta <= {_pi_bracket(s2['odd']['bracket'][1])} (n odd) and in "
        f"{_pi_bracket(s2['even']['bracket'][0])} <= beta < {ev_hi} (n even)",
        "Sec. 2.2, after Eq. (24) (ii)", f"brackets for {s2['k'][0]} < k <= {s2['k'][1]}",
        (f"{'false' if f_ii else 'true'}: {len(even_bad)} even roots above {ev_hi} (beta_2 > {at_ii(2)} for "
         f"{s2['k'][0]} < k < {kx_ii[2]:.7f}, beta_4 > {at_ii(4)} for k < {kx_ii[4]:.7f}, ...), {len(absent)} roots "
         f"not real (for k > k_3* = {k3:.7f} the pairs n >= 3 left the axis), {len(odd_bad)} real odd roots outside "
         "their bracket"),
        not f_ii,
        evidence={"command": "flexarm roots output-zeros --k 0.501 --count 4",
                  "summary": f"{len(k_ii)} values of k in (1/2, {s2['k'][1]}], roots n <= {nmax}: {len(even_bad)} "
                             f"even roots above {ev_hi}, {len(odd_bad)} odd roots outside their bracket, "
                             f"{len(absent)} roots not real (k > k_3*); at (n - 1/2) pi (n even) g = -cosh/(sinh - 1), "
                             f"so beta_n crosses it at k = cosh/(cosh + sinh - 1) -> 1/2",
                  "crossings": {str(n): v for n, v in kx_ii.items()}, "failures": f_ii[:20]})
    return [c_i, c_ii], {"intervals_i_failures": len(f_i), "intervals_i_weak_failures": len(f_weak),
                         "intervals_i_crossings": {str(n): v for n, v in kx_i.items()},
                         "intervals_ii_failures": len(f_ii),
                         "intervals_ii_crossings": {str(n): v for n, v in kx_ii.items()}}


def minphase_step(ctx):
    """The exact minimum-phase set k <= 2 - sqrt 2 against the printed k <= 0.592, checked by zero counting."""
    from ...analysis.minphase import K_LIMIT, count_rhp_zeros, is_minimum_phase, minimum_phase_analysis, rhp_zeros
    from ...model.arm import PAPER_ARM, Arm
    from ...model.transfer import G_yu

    mp = minimum_phase_analysis(5 if ctx.quick else 10)
    M = 3 if ctx.quick else 6
    counts, rows, mismatch = {}, [], []
    for k, label in _regime_grid(K_LIMIT):
        zc = [count_rhp_zeros(k, m) for m in range(1, M + 1)]
        counts[label] = zc
        verdict = is_minimum_phase(k)
        for z in zc:
            rows.append([label, k, z.m, z.radius_shat, z.total, z.axis, z.rhp, z.rhp_sector, z.predicted,
                         len(z.located), z.agree, verdict])
            if not z.agree:
                mismatch.append((label, z.m))
        if verdict != (zc[-1].rhp_sector == 0):
            mismatch.append((label, "verdict"))
    if mismatch:
        raise AssertionError(f"argument-principle counts disagree with the axis analysis at {mismatch}")
    kp = paper.MINIMUM_PHASE_K_MAX
    s_kp = rhp_zeros(kp, 12)
    s_kp = s_kp[s_kp.imag > 0]
    mis = mp.misclassified
    located = {f"{kp}": rhp_zeros(kp, 2 * M + 2), "0.7": rhp_zeros(0.7, 2 * M + 2)}
    at_kp = next(zc for (k, _), zc in zip(_regime_grid(K_LIMIT), counts.values(), strict=True) if k == kp)
    claims = [numeric_claim(
        "minphase.k_max", f"G_yu is minimum phase iff -inf < k <= {kp} (a necessary and sufficient condition)",
        "Sec. 2.2; Sec. 4 (Conclusions)", kp, K_LIMIT,
        evidence={"figure": "zero_counts", "command": "flexarm minphase --json",
                  "summary": f"the exact set is -inf < k <= 2 - sqrt 2 = {K_LIMIT:.10f} (closed; decided exactly): "
                             f"every k in ({mis['interval'][0]:.10f}, {kp}] (width {mis['width']:.7f}) is "
                             "misclassified as minimum phase -- the printed condition is necessary but not "
                             f"sufficient. At k = {kp} the pairs j = 3, 5, 7, ... (k_j* < {kp}) have left the axis: "
                             "infinitely many zeros in Re s_hat > 0, s_hat = "
                             + ", ".join(f"{s.real:.4f} +- {s.imag:.4f}j" for s in s_kp[:3]) + ", ... (argument "
                             f"principle: {', '.join(str(z.rhp_sector) for z in at_kp)} of them in |s_hat| < c_2m^2, "
                             f"m = 1..{M})",
                  "misclassified": mis, "paper_claim_holds": mp.paper_claim_holds,
                  "is_minimum_phase": {"2 - sqrt 2": is_minimum_phase(K_LIMIT), str(kp): is_minimum_phase(kp)}})]
    # Conclusions: the condition does not depend on the arm; l G_yu(s_hat) is the same function for every arm
    other = Arm(1.0, 2.0, 100.0, 5.0, name="check arm") if ctx.is_paper_arm else ctx.arm
    s = np.array([0.3 + 2.0j, 5.0 + 100.0j, 20.0 + 300.0j, 1e-3 + 15.4j])
    diffs = []
    for k in (-1.0, 0.4, K_LIMIT, kp):
        a = PAPER_ARM.length * G_yu(k, PAPER_ARM)(s)
        b = other.length * G_yu(k, other)(s)
        diffs.append(float(np.max(np.abs(a - b) / np.abs(a))))
    claims.append(qualitative_claim(
        "minphase.arm_independent", "the minimum phase condition is independent of the physical parameters of the "
        "link", "Sec. 4 (Conclusions)", "independent of rho, l, EI, I_h",
        f"{'holds' if max(diffs) <= 1e-12 else 'does not hold'}: l G_yu(s_hat) is the same function for "
        f"{PAPER_ARM.name} and {other.name} (max relative difference {max(diffs):.1e} at test points); its zeros "
        "solve Eq. (22), which contains no arm parameter", max(diffs) <= 1e-12,
        evidence={"command": "flexarm minphase --params arm.toml --json",
                  "summary": "Eq. (20): G_yu = (beta/2l) N(beta, k)/(sin beta sinh beta) in the dimensionless s_hat = "
                             "T s; the arm enters only through the factor 1/l and the time scale T (which does not "
                             "move zeros across the imaginary axis); the hub inertia does not enter at all"}))
    claims_iv, numbers_iv = _interval_claims(ctx, mp.breakaways[1].k)
    claims += claims_iv
    pc = mp.paper_claims()
    summary = (f"G_yu has no zeros in Re s_hat > 0 iff k <= 2 - sqrt 2 = {K_LIMIT:.10f}: for larger k the pairs with "
               f"k_j* < k -- all odd j beyond some J, so infinitely many -- have merged and left the imaginary axis. "
               f"The printed k <= {kp} therefore misclassifies every k in ({K_LIMIT:.10f}, {kp}]. The argument "
               f"principle on the exact, scaled N/beta (discs |s_hat| < c_2m^2, m = 1..{M}, and the right-half-plane "
               f"sector) agrees with this axis analysis on all {len(counts)} values of k of the regime grid. The "
               f"printed root brackets of Sec. 2.2 fail at their edges as well (beta_3 leaves its bracket for k < "
               f"{numbers_iv['intervals_i_crossings']['3']:.4f}, beta_2 for 1/2 < k < "
               f"{numbers_iv['intervals_ii_crossings']['2']:.7f}).")
    return StepResult(
        summary=summary,
        numbers={"k_limit": K_LIMIT, "minimum_phase_set": "-inf < k <= 2 - sqrt(2) (closed)",
                 "paper_claim_k_max": kp, "paper_claim_holds": mp.paper_claim_holds, "misclassified": mis,
                 "paper_claims": pc, "rhp_zeros_at_printed_bound": [[float(v.real), float(v.imag)] for v in s_kp],
                 "arm_independence_max_difference": max(diffs), "radii": M, **numbers_iv},
        tables={"zero_counts": Table(
            ["k", "k value", "m", "radius |s_hat| = c_2m^2", "total zeros (disc)", "on the imaginary axis",
             "RHP = total - axis", "RHP (sector count)", "RHP predicted", "RHP located", "agree", "minimum phase"],
            rows, "Zeros of G_yu counted by the argument principle on the regime grid of k (plus the printed "
                  "bound), against the axis analysis and the located zeros")},
        figures={"zero_counts": Plot(
            figures.zero_count_figure(counts, located),
            f"(a) Zeros of G_yu in Re s_hat > 0 within |s_hat| < c_2m^2, counted by the argument principle (dots) and "
            f"predicted from the merged pairs (crosses): none for k <= 2 - sqrt 2, two per merged pair beyond. (b) The "
            f"zeros in the right half-plane at the printed bound k = {kp} (which the paper calls minimum phase) and "
            "at k = 0.7.")},
        claims=claims,
    )
