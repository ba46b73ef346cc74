"""Report steps for the closed loop (Sec. 2.4): exact poles, Fig. 4, the gain 7.533, the direct-force baseline.

Registered by :mod:`flexarm.report.steps`, in report order after the Sec. 2.2-2.3 steps:

``closedloop``  the exact closed-loop poles at the paper's k = 0.4, k_I = 7.533 (Eqs. 28-30), the argument-
                principle count, the stability degree, the high modes; "the closed loop is (globally) stable"
``fig4``        Fig. 4, the root locus in k_I, exact and N-pair truncations; "stable for all 0 < k_I < inf"
``design``      k_I = 7.533 (Sec. 3): the stability-degree optimum of the 2-pair model (exact optimum in the
                evidence)
``baseline``    integral control of the contact force through the joint torque (Eq. 16): the right-half-plane
                zeros of G_lambda_tau (Sec. 2.1) and the closed-loop consequence

Units (docs/closedloop.md Sec. 1): ``u(t) = (k_I l / T) * integral of (y_d - y) dt``; k_I is dimensionless. The
closed loop of G_yu, ``chi = s_hat den + k_I l num`` with ``den = 2 l S/beta^2`` and ``num = N/beta``, does not
depend on the arm (l cancels): only its physical units do, through T. So every claim about it applies to every
arm (``--params``). The baseline plant G_lambda_tau depends on epsilon and is computed for the arm of the study;
its zeros (Q = 0) do not depend on the arm.
"""

from __future__ import annotations

import math

import numpy as np

from ... import paper
from .. import figures
from ..claims import numeric_claim, printed_decimals, qualitative_claim
from ..step import Plot, StepResult, Table

__all__ = ["baseline_step", "closedloop_step", "design_step", "fig4_step"]

#: the default region of the exact closed-loop poles, |s_hat| <= 2000
_RADIUS = 2000.0
#: N-pair truncations (Eq. 25) drawn with the exact locus in Fig. 4
_LOCUS_PAIRS = (1, 2, 6)
#: the truncation whose stability-degree optimum is compared with the printed k_I (docs/closedloop.md Sec. 6:
#: it is the one that reproduces 7.533; the claim tests that identification, the other optima are in the evidence)
_DESIGN_PAIRS = 2
#: a regime grid of k: inside the passive set k < 1/2, its edge k = 1/2, and 1/2 < k < 2 - sqrt 2 (minimum phase)
_REGIME_K = (-1.0, 0.0, 0.3, 0.45, 0.49, 0.5, 0.55, 0.58)
_REGIME_K_QUICK = (-1.0, 0.3, 0.49, 0.5, 0.55)


def _fmt_k(k):
    return f"{k:g}"


def _regime_label(k):
    from ...control.regime import K_MINIMUM_PHASE, K_PASSIVE

    if k < K_PASSIVE:
        return "passive (k < 1/2)"
    if k == K_PASSIVE:
        return "edge of the passive set (k = 1/2)"
    if k <= K_MINIMUM_PHASE:
        return "minimum phase, not passive (1/2 < k <= 2 - sqrt 2)"
    return "not minimum phase (k > 2 - sqrt 2)"


def _check_regimes(rows):
    """The exact verdict of docs/closedloop.md Sec. 4-5 on computed stability degrees: raise if it fails.

    ``rows`` is ``[(k, stability degrees...)]``: every value > 0 for k < 1/2, |value| <= 1e-12 at k = 1/2
    (the odd modes stay on the imaginary axis), every value < 0 for k > 1/2.
    """
    bad = []
    for k, values in rows:
        v = np.asarray(values, dtype=float)
        if k < 0.5 and not np.all(v > 0):
            bad.append(f"k = {k:g} < 1/2 has stability degree {np.min(v):.3g} <= 0")
        elif k == 0.5 and not np.all(np.abs(v) <= 1e-12):
            bad.append(f"k = 1/2 has stability degree {v[np.argmax(np.abs(v))]:.3g}, not 0")
        elif k > 0.5 and not np.all(v < 0):
            bad.append(f"k = {k:g} > 1/2 has stability degree {np.max(v):.3g} >= 0")
    if bad:
        raise AssertionError("the exact stability verdict does not hold on the regime grid: " + "; ".join(bad))


# ---------------------------------------------------------------------------
def closedloop_step(ctx):
    """The exact closed loop at the paper's k = 0.4, k_I = 7.533: poles, count, stability degree, high modes."""
    from ...control.poles import closed_loop_poles, high_mode_study
    from ...control.regime import K_PASSIVE
    from ...control.stability import stability_degree

    arm = ctx.arm
    k, ki = paper.K_SIM, paper.K_I
    cl = closed_loop_poles(k, ki, radius=_RADIUS, arm=arm)  # raises PoleCountError if the count disagrees
    cc = cl.count_check
    worst = float(np.max(cl.residual))
    if not cc["agree"] or worst > 1e-10:
        raise AssertionError(f"closed-loop poles: count check {cc}, worst scaled residual {worst:.1e} "
                             "(tolerance 1e-10)")
    sd = cl.stability_degree
    T = cl.T
    count = 500 if ctx.quick else 2000
    hm = high_mode_study(k, ki, count, arm=arm)
    others = [high_mode_study(kk, ki, count // 4, arm=arm) for kk in (K_PASSIVE, 0.55)]
    # the two-term formula has error O(K^5 B^-4), B = n pi (docs/closedloop.md Sec. 4): check the constant
    tail = hm.n >= 20
    err = np.abs(hm.decay - hm.asymptotic)
    asym_err = float(np.max(err[hm.n >= 100]))
    ratio = float(np.max((err[tail] - 1e-12 * ki) * (hm.n[tail] * np.pi) ** 4 / ki**5))
    if ratio > 0.05:
        raise AssertionError(f"the asymptotic high-mode formula misses the exact decay rates by up to {ratio:.3g} "
                             "K^5/(n pi)^4 for n >= 20 (expected O(K^5 B^-4) with a small constant)")
    approach = hm.approach
    lim_odd, lim_even = ki * (1.0 - 2.0 * k), ki
    # the verdict across k at the paper's k_I (docs/closedloop.md Sec. 4-5)
    regime_k = _REGIME_K_QUICK if ctx.quick else _REGIME_K
    regime = [(kk, stability_degree(kk, ki, arm=arm)) for kk in sorted(set(regime_k) | {k})]
    _check_regimes([(kk, [s.value]) for kk, s in regime])
    counted = cc["poles_counted"]
    holds = bool(sd.value > 0 and sd.attained and cc["agree"] and approach == {"odd": "below", "even": "below"})
    edge = next(s for kk, s in regime if kk == K_PASSIVE)
    above = [(kk, s) for kk, s in regime if kk > K_PASSIVE]
    computed = (
        f"{'exponentially stable' if holds else 'not shown stable'} at k = {k:g}, k_I = {ki:g}: all {counted} poles in "
        f"|s_hat| <= {_RADIUS:g} have Re < 0 (argument principle: {cc['winding_number']}), stability degree "
        f"{sd.value:.6f} (1/T) = {sd.per_second:.4f} 1/s, limited by {sd.limited_by}; the high-mode decay rates tend "
        f"to k_I (1 - 2k) = {lim_odd:.4f} (odd) and k_I = {lim_even:.4f} (even) from {approach['odd']} (odd) and "
        f"{approach['even']} (even), so the infimum over all modes is attained. Exact verdict: for k < 1/2 "
        "exponentially stable with a positive margin for every k_I > 0; not at k = 1/2 (stability degree 0, "
        f"{edge.value:.1e} in floating point: the odd modes stay at j n^2 pi^2); unstable for k > 1/2 ("
        + ", ".join(f"k = {kk:g}: {s.value:.4g}" for kk, s in above) + ": odd modes grow at rates -> k_I (2k - 1))")
    claims = [qualitative_claim(
        "closedloop.stable", f"the passive integral controller (Eq. 28; k = {k:g}, k_I = {ki:g} in Sec. 3) stabilizes "
        "the infinite-dimensional closed-loop system: a globally stable infinite-dimensional closed loop",
        "Sec. 1 (Introduction); Sec. 4 (Conclusions); k, k_I of Sec. 3", paper.CLOSED_LOOP_STABLE, computed, holds,
        evidence={"figure": "high_modes", "command": f"flexarm closedloop --k {k:g} --ki {ki:g} --json",
                  "summary": "closed-loop poles = zeros of the entire chi = s_hat den + k_I l num (Eq. 29; no "
                             "pole-zero cancellation can hide one), found by continuation in k_I from the open-loop "
                             f"poles and Newton (scaled residual <= {worst:.1e}), counted by the argument principle on "
                             f"|s_hat| = {_RADIUS:g}; beyond the region the decay of mode n is K c_n - K^3 c_n q_n/"
                             f"(24 B^2) + O(B^-3) (B = n pi, c_n = 1 - k + k(-1)^n), checked against the exact poles "
                             f"of modes 1..{count} (error <= {ratio:.3g} K^5/(n pi)^4 for n >= 20, {asym_err:.1e} for "
                             "n >= 100). The stability degree is the "
                             "infimum over all modes (the tail bounded by the asymptotic formula)",
                  "stability_degree": sd.to_dict(), "count_check": cc,
                  "regimes": {_fmt_k(kk): {"stability_degree": s.value, "attained": s.attained,
                                           "limited_by": s.limited_by} for kk, s in regime}})]
    pole_rows = [["integrator" if m == 0 else int(m), float(p.real), float(p.imag), float(p.imag / T),
                  float(-p.real / abs(p)), float(-p.real), float(-p.real / T), float(r)]
                 for p, m, r in zip(cl.s_hat, cl.mode, cl.residual, strict=True)]
    regime_rows = [[kk, _regime_label(kk), s.value, s.per_second, s.attained, s.limited_by,
                    "exponentially stable" if s.value > 0 else ("not exponentially stable (on the axis)"
                                                                if kk == K_PASSIVE else "unstable")]
                   for kk, s in regime]
    pick = [i for i, n in enumerate(hm.n) if n in (1, 2, 3, 4, 5, 11, 12, 101, 102, 501, 502, 999, 1000, 1999, 2000)]
    hm_rows = {"n": hm.n, "decay": hm.decay, "limit": hm.limit, "limit - decay": hm.limit - hm.decay,
               "asymptotic": hm.asymptotic, "asymptotic - exact": hm.asymptotic - hm.decay,
               "Im s_hat": hm.s_hat.imag}
    summary = (f"At the paper's k = {k:g}, k_I = {ki:g} the exact closed loop has {counted} poles in |s_hat| <= "
               f"{_RADIUS:g}, all in Re s_hat < 0 (the argument principle counts {cc['winding_number']}); the slowest "
               f"is mode 1 at {cl.s_hat[cl.mode == 1][0].real:.6f} {cl.s_hat[cl.mode == 1][0].imag:+.6f}j, so the "
               f"stability degree is {sd.value:.6f} (1/T) = {sd.per_second:.4f} 1/s (T = {T:.6g} s). The decay rates "
               f"of the high modes tend to k_I (1 - 2k) = {lim_odd:.4f} (odd) and k_I = {lim_even:.4f} (even) from "
               f"below (checked on modes 1..{count}; the asymptotic formula agrees to {asym_err:.1e} from n = 100): "
               "the infinite-dimensional loop is exponentially stable, as the paper says. The exact verdict: "
               "exponentially stable for every k < 1/2 and every k_I > 0; at k = 1/2 the odd modes stay on the "
               "imaginary axis; for k > 1/2 (including the part 1/2 < k <= 2 - sqrt 2 of the minimum-phase set) "
               "unstable for every k_I > 0. The poles do not depend on the arm; their physical units do (through T).")
    return StepResult(
        summary=summary,
        numbers={"k": k, "ki": ki, "radius": _RADIUS, "T": T, "poles_counted": counted,
                 "winding_number": cc["winding_number"], "max_residual": worst,
                 "stability_degree": sd.value, "stability_degree_per_s": sd.per_second,
                 "stability_degree_limited_by": sd.limited_by, "stability_degree_attained": sd.attained,
                 "high_modes": {"count": count, "approach": approach, "limit_odd": lim_odd, "limit_even": lim_even,
                                "max_asymptotic_error_n_ge_100": asym_err,
                                "max_asymptotic_error_over_K5_B4_n_ge_20": ratio,
                                "selected": [{"n": int(hm.n[i]), "decay": float(hm.decay[i]),
                                              "limit_minus_decay": float(hm.limit[i] - hm.decay[i]),
                                              "asymptotic_minus_exact": float(hm.asymptotic[i] - hm.decay[i])}
                                             for i in pick]},
                 "regimes": [{"k": kk, **s.to_dict()} for kk, s in regime]},
        tables={
            "poles": Table(["mode", "Re s_hat", "Im s_hat", "frequency [rad/s]", "damping ratio", "decay [1/T]",
                            "decay [1/s]", "scaled residual"], pole_rows,
                           f"Exact closed-loop poles in |s_hat| <= {_RADIUS:g} (Im >= 0; conjugates are poles too), "
                           f"k = {k:g}, k_I = {ki:g}, T = {T:.6g} s"),
            "regimes": Table(["k", "regime", "stability degree [1/T]", "stability degree [1/s]", "attained",
                              "limited by", "verdict"], regime_rows,
                             f"The exact stability degree at k_I = {ki:g} across the regimes of k"),
            "high_modes": Table.from_columns(hm_rows, f"Exact decay rates of modes 1..{count} against their limits "
                                                       "and the asymptotic formula", in_json=False),
        },
        figures={"high_modes": Plot(figures.closed_loop_figure([hm, *others]),
                                    f"The high modes of the exact closed loop at k_I = {ki:g}: (a) decay rates of "
                                    f"modes 1..{count} at k = {k:g}, tending to k_I (1 - 2k) (odd) and k_I (even) "
                                    "from below, and for k = 1/2 (odd modes on the imaginary axis) and k = 0.55 (odd "
                                    "modes growing); (b) the error of the two-term asymptotic formula, falling like "
                                    "n^-4.")},
        claims=claims,
    )


# ---------------------------------------------------------------------------
def fig4_step(ctx):
    """Fig. 4: the root locus in k_I (exact and N-pair truncations) and "stable for all 0 < k_I < inf"."""
    from ...control.locus import gain_root_locus, output_zero_omega
    from ...control.regime import K_MINIMUM_PHASE, K_PASSIVE
    from ...control.stability import stability_degree_grid
    from ...model.transfer import G_yu

    arm = ctx.arm
    k = paper.K_SIM
    ki = np.geomspace(0.01, 1000.0, 11 if ctx.quick else 41)  # --quick: one gain per half decade
    loc = gain_root_locus(k, ki, pairs=_LOCUS_PAIRS, radius=400.0, arm=arm)
    sd = loc.stability_degree
    tsd = loc.truncated_stability_degree
    # for every k_I > 0: chi(j w) = j w den + k_I l num with num, den real on the axis, so a pole on the axis needs a
    # common zero of num and den: a zero w_an(k) of G_yu at a pole n^2 pi^2 (docs/closedloop.md Sec. 5)
    wz = output_zero_omega(k, 60)
    wp = (np.arange(1, 61) * np.pi) ** 2
    gap = float(np.min(np.abs(wz[:, None] - wp[None, :]) / wp[None, :]))
    w = np.linspace(0.5, wp[-1], 4001)
    num, den = G_yu(k, arm).num_den(1j * w)
    imag_rel = float(np.max(np.abs(num.imag) / (np.abs(num) + 1e-300)) + np.max(np.abs(den.imag) / np.abs(den)))
    # the conditions: the stability degree on a (k, k_I) grid
    ks = sorted(set(_REGIME_K_QUICK if ctx.quick else _REGIME_K) | {k})
    kig = np.geomspace(0.01, 10.0, 4) if ctx.quick else np.geomspace(0.01, 30.0, 8)
    grid = stability_degree_grid(ks, kig, arm=arm)
    _check_regimes(list(zip(ks, grid, strict=True)))
    row_k = grid[ks.index(k)]
    trunc_ok = {N: bool(np.all(v > 0)) for N, v in tsd.items()}
    holds = bool(loc.stable_for_all and all(trunc_ok.values()) and gap > 1e-6 and imag_rel < 1e-9)
    i_min, i_max = int(np.argmin(sd)), int(np.argmax(sd))
    dev = {N: float(np.max(np.abs(v - sd) / sd)) for N, v in tsd.items()}
    pairs_txt = ", ".join(str(N) for N in _LOCUS_PAIRS)
    computed = (
        f"{'holds' if holds else 'does not hold'} for k = {k:g} (and for every k < 1/2): every pole in Re s_hat < 0 at "
        f"each of the {ki.size} gains {ki[0]:g} .. {ki[-1]:g} (stability degree {sd[i_min]:.4g} at k_I = "
        f"{ki[i_min]:g} to {sd[i_max]:.4g} at k_I = {ki[i_max]:.4g}), and for every k_I > 0 no pole can reach the "
        f"imaginary axis (num, den real there without common zeros: the zeros w_an stay >= {gap:.3g} (relative) away "
        f"from the poles n^2 pi^2). The margin vanishes as k_I -> 0 (~ k_I (1 - 2k)) and as k_I -> inf (the first "
        f"pair ends on j w_a1); the {pairs_txt}-pair truncations are stable for every gain too. Fails outside the "
        f"passive set: at k = 1/2 (stability degree 0) and for k > 1/2 (unstable for every k_I > 0) -- including "
        f"1/2 < k <= {paper.MINIMUM_PHASE_K_MAX} where the paper calls G_yu minimum phase (exact: <= "
        f"{K_MINIMUM_PHASE:.6f})")
    claims = [qualitative_claim(
        "fig4.stable_for_all_ki", "it can be easily verified (see Fig. 4) using a simple root locus plot that the "
        f"I-control suffices to stabilize the closed-loop system for all {paper.KI_STABLE_RANGE[0]:g} < k_I < inf",
        "Sec. 2.4, Eqs. (29)-(30), Fig. 4", paper.STABLE_FOR_ALL_KI, computed, holds,
        evidence={"figure": "root_locus",
                  "command": f"flexarm rootlocus gain --k {k:g} --out fig4.png --json",
                  "summary": "for k < 1/2 G_yu/s_hat = A_0/s + sum A_i s/(s^2 + w_i^2) with A_i > 0 is positive real: "
                             "at k_I = 0+ every pole moves left (by k_I l A_i/2), and on s_hat = j w num and den are "
                             f"real (checked to {imag_rel:.1e} on {w.size} points), so chi(j w) != 0 unless both "
                             "vanish -- never for k != 1/2. Hence the strong form: exponential stability (stability "
                             "degree > 0, attained) for every k_I > 0 -- but not uniformly: the margin tends to 0 at "
                             "both ends. The (k, k_I) grid (table 'conditions') shows the verdict by regime: > 0 for "
                             "k < 1/2, = 0 at k = 1/2, < 0 above. The N-pair truncations (Eq. 25, exact zeros) are "
                             "positive real as well; they differ from the exact loop by at most "
                             + ", ".join(f"{100 * v:.2g} % ({N} pair{'s' if N > 1 else ''})" for N, v in dev.items())
                             + " in the stability degree on the grid",
                  "truncated_stable": {str(N): v for N, v in trunc_ok.items()},
                  "conditions": {_fmt_k(kk): {"min": float(np.min(r)), "max": float(np.max(r))}
                                 for kk, r in zip(ks, grid, strict=True)}})]
    gain_rows = []
    for j, x in enumerate(ki):
        r = loc.exact[j]
        integ = r.s_hat[r.mode == 0]
        gain_rows.append([float(x), float(sd[j]), float(sd[j] / r.T), *[float(tsd[N][j]) for N in _LOCUS_PAIRS],
                          float(integ[0].real) if integ.size else None, len(r),
                          r.count_check.get("winding_number"), bool(r.count_check.get("agree"))])
    cond_rows = [[kk, _regime_label(kk), float(np.min(r)), float(np.max(r)),
                  "stable for every k_I" if np.all(r > 0) else ("on the axis for every k_I" if kk == K_PASSIVE
                                                                else "unstable for every k_I")]
                 for kk, r in zip(ks, grid, strict=True)]
    summary = (f"Fig. 4 reproduced for k = {k:g}: the exact closed-loop poles in |s_hat| <= 400 for {ki.size} gains "
               f"k_I = {ki[0]:g} .. {ki[-1]:g} (each set checked by the argument principle), with the {pairs_txt}-pair "
               "truncations of Eq. (25). Every branch starts at an open-loop pole j n^2 pi^2 (the integrator at 0), "
               "moves into the left half-plane and ends on a zero j w_an(k) (the integrator pole runs to "
               f"-inf like -k_I^2 (1 - k)^2/2). The paper's claim holds for every k < 1/2, in the strong sense "
               f"(exponential stability), but the margin is not uniform: it peaks at {sd[i_max]:.4f} (1/T) near "
               f"k_I = {ki[i_max]:.3g} and tends to 0 for small and large gains. It fails at k = 1/2 and for every "
               f"k > 1/2 (table 'conditions': {len(ks)} values of k). At k = {k:g} the stability degree on the "
               f"coarse grid ranges {float(np.min(row_k)):.4g} .. {float(np.max(row_k)):.4g}.")
    return StepResult(
        summary=summary,
        numbers={"k": k, "ki": ki, "radius": loc.radius, "stable_for_all": loc.stable_for_all,
                 "verdict": loc.verdict(), "stability_degree": sd,
                 "truncated_stability_degree": {str(N): v for N, v in tsd.items()},
                 "max_relative_sd_difference_truncated": {str(N): v for N, v in dev.items()},
                 "zero_pole_min_relative_gap": gap, "axis_imag_rel": imag_rel,
                 "conditions": {"k": ks, "ki": kig, "stability_degree": grid}},
        tables={
            "gains": Table(["k_I", "exact stability degree [1/T]", "exact stability degree [1/s]",
                            *[f"{N}-pair stability degree [1/T]" for N in _LOCUS_PAIRS], "integrator pole Re s_hat",
                            "poles listed (Im >= 0)", "argument principle (all)", "count agrees"], gain_rows,
                           f"The root locus of Fig. 4 (k = {k:g}): stability degree per gain, exact and truncated"),
            "conditions": Table(["k", "regime", "min stability degree", "max stability degree", "verdict"],
                                cond_rows, f"Exact stability degree over k_I = {kig[0]:g} .. {kig[-1]:g} "
                                           f"({kig.size} gains) for each k"),
        },
        figures={
            "root_locus": Plot(loc.figure(),
                               f"Fig. 4 reproduced (k = {k:g}): closed-loop poles as k_I goes from {ki[0]:g} to "
                               f"{ki[-1]:g}, exact (lines) and {pairs_txt}-pair truncations (dots); right: the "
                               "stability degree, positive for every gain but vanishing at both ends."),
        },
        claims=claims,
    )


# ---------------------------------------------------------------------------
def design_step(ctx):
    """k_I = 7.533 (Sec. 3): the stability-degree optimum of the 2-pair model; the exact optimum and the loss."""
    from ...control.design import design_ki, sd_curve
    from ...control.stability import stability_degree

    arm = ctx.arm
    k, kp = paper.K_SIM, paper.K_I
    pairs = (1, _DESIGN_PAIRS) if ctx.quick else (1, _DESIGN_PAIRS, 4, 6)
    # the search interval: the full run scans [0.1, 200]; --quick scans [2, 20], which holds the maximum (the
    # stability degree rises like k_I (1 - 2k) and falls to 0 beyond it: fig4, right panel) -- checked below
    lo, hi = (2.0, 20.0) if ctx.quick else (0.1, 200.0)
    d = design_ki(k, pairs=pairs, ki_range=(lo, hi), arm=arm)
    ex = d.exact
    if not ex["local_check"]["is_local_max"]:
        raise AssertionError(f"the exact optimum k_I = {ex['ki']:.6f} is not a local maximum: {ex['local_check']}")
    if not all(1.05 * lo < x < hi / 1.05 for x in [ex["ki"], *(t["ki"] for t in d.truncated)]):
        raise AssertionError(f"an optimum lies at the edge of the search interval [{lo:g}, {hi:g}]: {d}")
    two = next(t for t in d.truncated if t["pairs"] == _DESIGN_PAIRS)
    sd_p = stability_degree(k, kp, arm=arm)
    loss = (ex["stability_degree"] - sd_p.value) / ex["stability_degree"]
    dec = printed_decimals(kp)
    matches = [t["pairs"] for t in d.truncated if round(t["ki"], dec) == kp]
    z = ex["ki"] * np.linspace(0.97, 1.03, 9 if ctx.quick else 31)
    zoom = {"exact": sd_curve(k, z, arm=arm), f"{_DESIGN_PAIRS}-pair": sd_curve(k, z, pairs=_DESIGN_PAIRS, arm=arm)}
    gain_phys = kp * arm.length / arm.T
    others = "; ".join(f"{t['pairs']}-pair optimum {t['ki']:.6f}" for t in d.truncated if t["pairs"] != _DESIGN_PAIRS)
    claims = [numeric_claim(
        "design.ki", f"k_I = {kp} (the gain of the simulations; how it was chosen is not stated) is the stability-"
        f"degree optimum of the {_DESIGN_PAIRS}-pair truncated model (Eq. 25) at k = {k:g}", "Sec. 3", kp, two["ki"],
        evidence={"figure": "stability_degree", "command": f"flexarm design-ki --k {k:g} --json",
                  "summary": f"the {_DESIGN_PAIRS}-pair optimum is {two['ki']:.6f}; the exact loop's optimum is "
                             f"k_I* = {ex['ki']:.6f} ({100 * (ex['ki'] - kp) / kp:+.2f} % from {kp}), stability degree "
                             f"{ex['stability_degree']:.6f} (1/T) = {ex['per_second']:.4f} 1/s, limited by "
                             f"{ex['limited_by']} (lower at k_I* +- 1 %: a true local maximum); at the printed {kp} "
                             f"the exact stability degree is {sd_p.value:.6f}, a loss of {100 * loss:.4f} % -- the "
                             f"paper's gain is practically optimal. Other truncations: {others}. Optima that round to "
                             f"{kp}: {', '.join(f'{N} pairs' for N in matches) or 'none'}. k_I is dimensionless, so "
                             f"this holds for every arm; the physical gain k_I l/T is {gain_phys:.4g} m/s for this "
                             "arm",
                  "exact_optimum": ex["ki"], "exact_stability_degree": ex["stability_degree"],
                  "exact_stability_degree_at_paper_ki": sd_p.value, "relative_loss_at_paper_ki": loss,
                  "matches": matches})]
    rows = [["exact loop", ex["ki"], ex["stability_degree"], ex["stability_degree"], 0.0, round(ex["ki"], dec) == kp]]
    rows += [[f"{t['pairs']}-pair model (Eq. 25)", t["ki"], t["stability_degree"], t["exact_stability_degree_at_ki"],
              t["relative_ki_error"], round(t["ki"], dec) == kp] for t in d.truncated]
    rows.append([f"paper (Sec. 3), k_I = {kp}", kp, None, sd_p.value, (kp - ex["ki"]) / ex["ki"], True])
    summary = (f"Maximising the exact stability degree over k_I at k = {k:g} gives k_I* = {ex['ki']:.6f} (stability "
               f"degree {ex['stability_degree']:.6f} (1/T) = {ex['per_second']:.4f} 1/s); the {_DESIGN_PAIRS}-pair "
               f"truncated model's optimum is {two['ki']:.6f}, which rounds to the paper's unexplained {kp}: the "
               f"printed gain is the {_DESIGN_PAIRS}-pair design. It is practically optimal for the exact loop too "
               f"(stability degree {sd_p.value:.6f} at {kp}, {100 * loss:.4f} % below the optimum). k_I is "
               f"dimensionless: the design holds for every arm (physical gain k_I l/T = {gain_phys:.4g} m/s here).")
    return StepResult(
        summary=summary,
        numbers={**d.to_dict(), "paper_ki": kp, "paper_ki_stability_degree": sd_p.value,
                 "relative_loss_at_paper_ki": loss, "matches": matches, "physical_gain_m_per_s": gain_phys,
                 "zoom": {"ki": z, **zoom}},
        tables={"optima": Table(["model", "k_I*", "stability degree of the model at k_I* [1/T]",
                                 "exact stability degree at k_I* [1/T]", "k_I* / exact k_I* - 1",
                                 f"rounds to {kp}"], rows,
                                f"Stability-degree optima at k = {k:g}, exact and truncated, and the paper's gain")},
        figures={"stability_degree": Plot(figures.design_figure(d, z, zoom),
                                          f"The stability degree near its optimum at k = {k:g}: the {_DESIGN_PAIRS}-"
                                          f"pair model peaks at {two['ki']:.4f} (the paper's {kp}), the exact loop at "
                                          f"{ex['ki']:.4f} (the whole range of k_I: fig4, right panel).")},
        claims=claims,
    )


# ---------------------------------------------------------------------------
def _half_disc(radius):
    """Counter-clockwise boundary of {Re s > 0, |s| < radius}: the arc -jR -> R -> jR, then the axis back (t: 0..2)."""
    def path(t):
        t = np.asarray(t, dtype=float)
        out = np.empty(t.shape, dtype=complex)
        arc = t < 1.0
        out[arc] = radius * np.exp(1j * np.pi * (t[arc] - 0.5))
        out[~arc] = 1j * radius * (1.0 - 2.0 * (t[~arc] - 1.0))
        return out

    return path


def baseline_step(ctx):
    """Direct integral force feedback through G_lambda_tau (Eq. 16): its RHP zeros and the unstable loop."""
    from ...analysis.contour import circle, winding_number
    from ...control.baseline import baseline_poles, baseline_study
    from ...model.arm import Arm
    from ...model.roots import force_zero_roots
    from ...model.transfer import G_lambda_tau

    arm = ctx.arm
    tf = G_lambda_tau(arm)
    ms = (1, 2, 5, 10) if ctx.quick else (1, 2, 5, 10, 20)
    rs = force_zero_roots(max(ms) + 1)
    a = rs.beta
    zeros = 2.0 * a * a  # s_hat = +-2 a_n^2 (Q(beta) = 0 at beta = a_n (1 -+ i))
    num, _, dnum, _ = tf.num_den(zeros + 0j, derivative=True)
    newton = np.abs(num / dnum) / zeros  # distance to the nearest zero of the closed form, relative
    asym = np.abs(a - (np.arange(1, a.size + 1) - 0.25) * np.pi)
    counts = []
    for m in ms:
        r = 2.0 * a[m - 1] * a[m]  # between the m-th and (m+1)-th zero

        def f(s):
            return tf.num_den(s)[0]

        half = winding_number(f, _half_disc(r), t0=0.0, t1=2.0, n0=256)
        disc = winding_number(f, circle(0.0, r), n0=256)
        counts.append({"m": m, "radius": float(r), "rhp": half.count, "disc": disc.count,
                       "agree": half.count == m and disc.count == 2 * m})
    zeros_ok = bool(all(c["agree"] for c in counts) and np.max(newton) < 1e-10)
    z_txt = ", ".join(f"{v:.4f}" for v in zeros[:4])
    claims = [qualitative_claim(
        "baseline.rhp_zeros", "in Eq. (17) G_lambda_tau(s_hat) has infinitely many zeros in Re(s_hat) > 0; thus "
        "G_lambda_tau(s_hat) is a non-minimum phase", "Sec. 2.1, Eqs. (16)-(17)", paper.G_LAMBDA_TAU_RHP_ZEROS,
        f"{'holds' if zeros_ok else 'not confirmed'}: the zeros are the real s_hat = +-2 a_n^2 (tan a + tanh a = 0, "
        f"a_n -> (n - 1/4) pi), one in Re s_hat > 0 for every n: {z_txt}, ...; the argument principle counts m zeros "
        f"in the right half-disc and 2m in the disc below 2 a_m a_(m+1) for m = {', '.join(map(str, ms))} (none "
        "complex); they do not depend on the arm", zeros_ok,
        evidence={"figure": "poles", "command": f"flexarm roots force-zeros --count {max(ms)}",
                  "summary": "the numerator of Eq. (16), sinh beta + sin beta = 2 beta prod (1 - s_hat^2/w_2n^2) (A1), "
                             "vanishes at beta = a_n (1 -+ i), i.e. s_hat = +-2 a_n^2 with a_n the roots of tan a + "
                             f"tanh a = 0; at the located zeros the Newton distance of the closed form is <= "
                             f"{np.max(newton):.1e} (relative), and |a_n - (n - 1/4) pi| = {asym[0]:.1e}, "
                             f"{asym[1]:.1e}, ... -> 0",
                  "counts": counts})]
    kis = np.geomspace(0.01, 100.0, 9 if ctx.quick else 17)
    b = baseline_study(kis, radius=500.0, arm=arm)
    bad = [r.count_check for r in b.results if not r.count_check.get("agree")]
    if bad:
        raise AssertionError(f"baseline closed-loop poles: argument-principle count disagrees: {bad[0]}")
    # large gains: the poles end on the zeros of G_lambda_tau, the right-half-plane ones +2 a_n^2 included
    ki_big = 1.0e4
    near = baseline_poles(ki_big, radius=4.0 * zeros[0], arm=arm)
    real_rhp = sorted(float(p.real) for p in near.s_hat if p.imag == 0 and p.real > 0)
    # the residue signs for other hub inertias (G_lambda_tau depends on epsilon; its zeros do not)
    eps_signs = {}
    for eps in (arm.epsilon, 1e-3, 1.0, 100.0):
        other = Arm(arm.rho, arm.length, arm.EI, eps * arm.rho * arm.length**3)
        A = G_lambda_tau(other).modal(8).A
        eps_signs[f"{eps:.6g}"] = "".join("+" if x > 0 else "-" for x in A)
    alternate = all(v == "-+" * 4 for v in eps_signs.values())
    growth1 = float(b.first_order_growth[0] * kis[0])
    rel_first = abs(b.max_re[0] - growth1) / growth1
    negative = [i + 1 for i, A in enumerate(b.residues) if A < 0]
    unstable = bool(np.all(b.unstable > 0) and np.all(b.max_re > 0) and real_rhp)
    lo, hi = int(np.min(b.unstable)), int(np.max(b.unstable))
    n_rhp = f"{lo}" if lo == hi else f"{lo}-{hi}"
    computed = (
        f"{'holds' if unstable else 'does not hold'}, more strongly than stated: tau = (k_I l/s_hat)(lambda_d - "
        f"lambda) is unstable for every k_I > 0 (critical gain {b.critical_gain:g}): {n_rhp} poles in Re s_hat > 0 "
        f"within |s_hat| <= {b.radius:g} at each of the {kis.size} gains {kis[0]:g} .. {kis[-1]:g} (max Re p from "
        f"{b.max_re[0]:.4g} to {b.max_re[-1]:.4g}). G_lambda_tau(j w) "
        "is real, so no pole crosses the imaginary axis at a finite frequency: the modes with negative residues (n = "
        f"{', '.join(map(str, negative[:4]))}, ...; A_1 = {b.residues[0]:.4g}) leave it to the right as soon as "
        f"k_I > 0 (Re p_1 = -k_I l A_1/2 = {growth1:.4g} predicted at k_I = {kis[0]:g}, {b.max_re[0]:.4g} exact), and "
        f"as k_I -> inf the poles end on the zeros, the right-half-plane ones included (at k_I = {ki_big:g} the "
        f"real pole {real_rhp[0] if real_rhp else float('nan'):.4g} is near 2 a_1^2 = {zeros[0]:.4g})")
    claims.append(qualitative_claim(
        "baseline.unstable", "the non-minimum phase (of the contact force through the joint torque, G_lambda_tau) is "
        "the cause of system instability: its zeros limit what the closed loop can achieve, hence the redefined "
        "output (the integral controller of Eq. 28 applied to lambda with tau as input fails)",
        "Abstract; Sec. 2.1 (after Eq. 17)", paper.BASELINE_INSTABILITY, computed, unstable,
        evidence={"figure": "poles", "command": "flexarm baseline --json",
                  "summary": "closed-loop poles of tau = (k_I l/s_hat)(lambda_d - lambda) on G_lambda_tau (Eq. 16) = "
                             "zeros of chi = s_hat l (2S/beta^2 + eps s_hat^2 R/beta^3) + k_I l Q/beta, each set "
                             "counted by the argument principle; the residues A_n = 4Q(beta_n)/(l D'(beta_n)) "
                             "alternate in sign (" + ", ".join(f"{A:+.4g}" for A in b.residues[:5]) + ", ...), so the "
                             "poles and zeros do not interlace and the loop is not passive for any gain. The "
                             f"first-order growth agrees to {rel_first:.1e} at k_I = {kis[0]:g}. Computed for this "
                             f"arm's epsilon = {arm.epsilon:.6g} (G_lambda_tau depends on it); the signs of A_1..A_8 "
                             "for other epsilon: " + ", ".join(f"{e}: {v}" for e, v in eps_signs.items())
                             + (" (alternating for all)" if alternate else ""),
                  "residues_A_n": b.residues.tolist(), "critical_gain": b.critical_gain,
                  "residue_signs_by_epsilon": eps_signs, "large_gain": {"ki": ki_big, "real_rhp_poles": real_rhp}}))
    zero_rows = [[n, float(a[n - 1]), (n - 0.25) * math.pi, float(zeros[n - 1]), float(newton[n - 1])]
                 for n in range(1, a.size + 1)]
    count_rows = [[c["m"], c["radius"], c["rhp"], c["m"], c["disc"], 2 * c["m"], c["agree"]] for c in counts]
    gain_rows = [[float(x), float(m), float(m / b.T), int(u), r.count_check.get("winding_number"),
                  bool(r.count_check.get("agree"))]
                 for x, m, u, r in zip(b.ki, b.max_re, b.unstable, b.results, strict=True)]
    summary = (f"The direct design -- the integral controller of Eq. (28) on the measured contact force with the joint "
               f"torque as input, G_lambda_tau of Eq. (16) (epsilon = {arm.epsilon:.6g}) -- is unstable for every "
               f"gain: at each of {kis.size} gains from {kis[0]:g} to {kis[-1]:g}, {n_rhp} "
               f"poles lie in Re s_hat > 0 (max Re p = {b.max_re[0]:.3g} .. {b.max_re[-1]:.3g}). The reason: "
               "G_lambda_tau has the real zeros +-2 a_n^2, one in the right half-plane for every n (as the paper "
               f"says: {z_txt}, ...), and residues of alternating sign, so the odd modes move right at k_I = 0+ "
               "and, for large gains, end on the right-half-plane zeros. This is the quantitative reason for the "
               "paper's output redefinition.")
    return StepResult(
        summary=summary,
        numbers={"epsilon": arm.epsilon, "zeros_s_hat": zeros, "a_n": a, "zero_counts": counts,
                 "max_newton_distance": float(np.max(newton)), "ki": b.ki, "max_re": b.max_re,
                 "unstable_poles": b.unstable, "residues_A_n": b.residues,
                 "first_order_growth_dRe_dki": b.first_order_growth, "critical_gain": b.critical_gain,
                 "radius": b.radius, "first_order_relative_error": rel_first,
                 "large_gain": {"ki": ki_big, "real_rhp_poles": real_rhp}, "residue_signs_by_epsilon": eps_signs},
        tables={
            "zeros": Table(["n", "a_n", "(n - 1/4) pi", "zero s_hat = 2 a_n^2 (Re > 0)", "Newton distance (rel.)"],
                           zero_rows, "The right-half-plane zeros of G_lambda_tau (Eq. 17)"),
            "zero_counts": Table(["m", "radius", "zeros in Re s > 0 (argument principle)", "expected m",
                                  "zeros in |s| < radius", "expected 2m", "agree"], count_rows,
                                 "Argument-principle counts of the zeros of G_lambda_tau"),
            "gains": Table(["k_I", "max Re p [1/T]", "max Re p [1/s]", "poles in Re s > 0", "argument principle",
                            "count agrees"], gain_rows,
                           f"Direct force feedback: closed-loop poles in |s_hat| <= {b.radius:g} per gain"),
        },
        figures={"poles": Plot(figures.baseline_figure(b, zeros),
                               "Direct integral force feedback through G_lambda_tau (Eq. 16): closed-loop poles for "
                               f"k_I = {kis[0]:g} .. {kis[-1]:g} (colour) and the right-half-plane zeros 2 a_n^2; the "
                               "odd modes are in Re s_hat > 0 for every gain (table 'gains': the largest real part, "
                               "growing like -k_I l A_1/2 at first).")},
        claims=claims,
    )
