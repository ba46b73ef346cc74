"""Report steps beyond the paper: the robustness of the integral force loop (``reproduce --robustness``).

The paper's loop (Eq. 28 with the acceleration feedback of Eq. 19, ``tau = I_h theta_ddot + u``) is studied under
the implementation errors a real controller has -- an estimate ``I_h_hat != I_h``, a loop delay, force and shear
sensor gain errors -- with and without structural (Kelvin-Voigt) damping, exactly and over all modes
(:mod:`flexarm.control.robust`, :func:`flexarm.study.robustness.robustness_study`; derivations in
``docs/robustness.md``). The results are **findings** (:func:`flexarm.report.claims.finding`: no printed value, no
verdict), listed in the page's section "Beyond the paper: robustness"; the one claim of the paper they bear on
("the globally stable infinite-dimensional closed loop system can be achieved", Sec. 1, Sec. 4) is a claim with a
verdict (``robust_damping.globally_stable``).

Registered last by :mod:`flexarm.report.steps` with ``robustness=True``: without ``--robustness`` they are listed as
skipped, exactly as the certified step is without ``--certified``.

``robustness``         runs the study (serially: faster than the local Dask cluster for a study this small, see
                       :data:`EXECUTOR`); the stability degree over (k, k_I) of the nominal loop (heat map)
``robust_inertia``     a hub-inertia estimate error dI = I_h - I_h_hat of either sign, undamped
``robust_damping``     the damping that makes a mismatch or a delay harmless; the stable region in (dI/I_h, zeta_1);
                       the paper's claim of a globally stable closed loop, read as a property of the implemented loop
``robust_sensor``      force and shear sensor gain errors: the design moves to k' = k g_lambda/g
``robust_montecarlo``  the Monte-Carlo failure probability (dI, sensor gains, damping) with its Wilson interval

Every step computes for the arm of the study (``--params``); the residual inertias are fractions of its I_h.
"""

from __future__ import annotations

import math

import numpy as np

from ... import paper
from .. import figures
from ..claims import finding, qualitative_claim
from ..step import Plot, StepResult, Table

__all__ = ["EXECUTOR", "register"]

#: how the study's sweeps run. Measured on this 2-core machine (three interleaved runs, load 0.8-1.4):
#: ``robustness_study(executor="serial")`` 4.4-6.1 s, ``executor="dask"`` (a local cluster per sweep) 6.9-7.6 s;
#: its three sweeps alone 2.7-3.4 s serially against 3.6-4.0 s on one shared local cluster (start-up and
#: shut-down included). In the report the second core also draws the figures, so serial it is.
EXECUTOR = "serial"
#: Monte-Carlo samples (full / --quick)
_SAMPLES, _SAMPLES_QUICK = 200, 100
_SEED = 1
#: the key of the study in ``ctx.shared``
_KEY = "robustness_study"
#: sensor-gain curves: g_lambda with g_shear = 1, and g_shear with g_lambda = 1 (full / --quick)
_G_LAMBDA = (np.linspace(0.5, 2.5, 41), np.linspace(0.5, 2.5, 21))
_G_SHEAR = (np.linspace(0.5, 2.0, 31), np.linspace(0.5, 2.0, 16))
#: the delays whose undamped stability degree the damping step reports (those of the study's thresholds)
_DELAYS = (1e-4, 1e-3)


def _study(ctx):
    return ctx.shared[_KEY]


def _none(x):
    """A float for a table or the numbers; NaN (not computed / not applicable) becomes None."""
    x = float(x)
    return None if math.isnan(x) else x


# ---------------------------------------------------------------------------
def robustness_step(ctx):
    """Run :func:`flexarm.study.robustness.robustness_study` once for the report; the nominal (k, k_I) map."""
    import time

    from ...control import stability_degree
    from ...study.robustness import robustness_study

    k, ki = paper.K_SIM, paper.K_I
    samples = _SAMPLES_QUICK if ctx.quick else _SAMPLES
    t0 = time.perf_counter()
    study = robustness_study(k, ki, arm=ctx.arm, executor=EXECUTOR, samples=samples, seed=_SEED)
    seconds = time.perf_counter() - t0
    ctx.shared[_KEY] = study
    nom = study.nominal
    t = nom.table
    sd = np.asarray(t["stability_degree"], dtype=float)
    kk, kki = np.asarray(t["k"], dtype=float), np.asarray(t["ki"], dtype=float)
    # the exact verdict (docs/closedloop.md Sec. 4-5): every point with k < 1/2 is exponentially stable
    bad = [(float(a), float(b), float(c)) for a, b, c in zip(kk, kki, sd, strict=True) if a < 0.5 and not c > 0]
    if bad:
        raise AssertionError(f"nominal loop: points with k < 1/2 and stability degree <= 0: {bad[:3]}")
    design = stability_degree(k, ki, arm=ctx.arm)
    ib, iw = int(np.argmax(sd)), int(np.argmin(sd))
    ks, kis = sorted(set(kk.tolist())), sorted(set(kki.tolist()))
    T = ctx.arm.T
    computed = (f"exponentially stable at all {sd.size} points of the grid k = {ks[0]:g} .. {ks[-1]:g} ({len(ks)}) x "
                f"k_I = {kis[0]:g} .. {kis[-1]:g} ({len(kis)}, log): stability degree from {sd[iw]:.4g} (1/T) at "
                f"k = {kk[iw]:.4g}, k_I = {kki[iw]:.4g} to {sd[ib]:.4g} at k = {kk[ib]:.4g}, k_I = {kki[ib]:.4g}; at "
                f"the paper's design (k = {k:g}, k_I = {ki:g}) {design.value:.4g} (1/T) = {design.per_second:.4g} 1/s, "
                f"{design.value / sd[ib]:.2f} of the best grid point")
    findings = [finding(
        "robustness.nominal_map", "with exact hub-inertia compensation and exact sensors the loop is exponentially "
        "stable over the whole (k, k_I) grid with k < 1/2, and its stability degree varies by a factor "
        f"{sd[ib] / sd[iw]:.0f} over it", computed,
        evidence={"figure": "nominal_heatmap", "command": "flexarm sweep --k=-0.5:0.45:8 --ki 0.5:30:8:log --json",
                  "summary": "exact stability degree over all modes (flexarm.control.stability_degree, the "
                             "numbers flexarm closedloop gives) at every grid point; the worst point is at the "
                             "largest k and the smallest k_I of the grid, where the margin k_I (1 - 2k) of the odd "
                             "high modes is smallest",
                  "best": {"k": float(kk[ib]), "ki": float(kki[ib]), "stability_degree": float(sd[ib])},
                  "worst": {"k": float(kk[iw]), "ki": float(kki[iw]), "stability_degree": float(sd[iw])}})]
    rows = [[float(a), float(b), float(c), float(c) / T, str(lim), bool(mp), bool(ps)]
            for a, b, c, lim, mp, ps in zip(kk, kki, sd, t["limited_by"], t["minimum_phase"], t["passive"],
                                            strict=True)]
    parts = {name: r.info.get("elapsed_s") for name, r in (("nominal", nom), ("inertia_damping", study.inertia_damping),
                                                           ("montecarlo", study.montecarlo))}
    summary = (f"The robustness study (flexarm.study.robustness_study, {EXECUTOR}, {seconds:.1f} s): the paper's loop "
               "under the implementation errors a real controller has, computed exactly over all modes. This section "
               "is not part of the paper: its results are findings, not claims (the one paper claim they bear on is "
               "robust_damping.globally_stable). First the nominal loop (exact compensation, exact sensors) over a "
               f"(k, k_I) grid: {computed}.")
    return StepResult(
        summary=summary,
        numbers={"k": k, "ki": ki, "executor": EXECUTOR, "study_seconds": seconds, "sweep_seconds": parts,
                 "montecarlo_samples": samples, "seed": _SEED, "nominal": nom.summary(points_limit=0)["metrics"],
                 "design_stability_degree": design.value, "design_stability_degree_per_s": design.per_second},
        tables={"nominal": Table(["k", "k_I", "stability degree [1/T]", "stability degree [1/s]", "limited by",
                                  "minimum phase", "passive"], rows,
                                 "Exact stability degree of the nominal loop over the (k, k_I) grid")},
        figures={"nominal_heatmap": Plot(figures.robustness_heatmap_figure(
            nom, "ki", "k", mark=(ki, k), title="exact stability degree of the nominal loop over (k, k_I)"),
            "Beyond the paper: the exact stability degree (1/T) of the nominal loop over (k, k_I), k < 1/2; the "
            f"paper's design (k = {k:g}, k_I = {ki:g}) is marked.")},
        claims=findings,
    )


# ---------------------------------------------------------------------------
def inertia_step(ctx):
    """The undamped loop under a residual hub inertia dI = I_h - I_h_hat of either sign."""
    st = _study(ctx).inertia
    T, Ih = st.T, ctx.arm.hub_inertia
    d = st.delta_inertia
    sd = st.stability_degree
    if not np.all(sd < 0):
        ok = [f"{x:g}" for x, s in zip(d, sd, strict=True) if s >= 0]
        raise AssertionError(f"inertia mismatch: stable for dI = {', '.join(ok)} (the exact analysis says unstable)")
    neg, pos = d < 0, d > 0
    a = st.asymptotics
    limit = a["growth_per_ki"] * st.ki
    real = st.open_loop_real_pole
    rows = []
    for i, x in enumerate(d):
        p = st.rightmost[i]
        fu = int(st.first_unstable_mode[i])
        rows.append([float(x), float(x) / Ih, float(sd[i]), float(-sd[i] / T), _none(p.real), _none(p.imag),
                     st.limited_by[i], fu or None, _none(real[i])])
    i_small = int(np.argmin(np.where(pos, d, np.inf)))
    i_neg = int(np.argmax(np.where(neg, d, -np.inf)))  # the smallest |dI| < 0
    over = (f"{int(neg.sum())} of {int(neg.sum())} over-estimates (dI/I_h = {d[neg].min() / Ih:.3g} .. "
            f"{d[neg].max() / Ih:.3g}) leave a real unstable pole: the plant itself has one at s_hat = "
            + ", ".join(f"{s:.4g}" for s in real[neg]) + " (1/T), and the closed loop one further right, growth "
            + ", ".join(f"{g:.4g}" for g in -sd[neg] / T) + " 1/s; the smaller the error, the faster the growth "
            f"(dI = {d[i_neg]:.3g} kg m^2: {-sd[i_neg] / T:.4g} 1/s, the real pole ~ (sqrt 2/|d_eps|)^(2/3))")
    under = (f"{int(pos.sum())} of {int(pos.sum())} under-estimates (dI/I_h = {d[pos].min() / Ih:.3g} .. "
             f"{d[pos].max() / Ih:.3g}) make oscillatory modes grow: at dI = {d[i_small]:.3g} kg m^2 the first "
             f"unstable mode is {int(st.first_unstable_mode[i_small])} and the fastest ({st.limited_by[i_small]}) "
             f"grows at {-sd[i_small] / T:.4g} 1/s at {abs(st.rightmost[i_small].imag) / T:.4g} rad/s; as dI -> 0+ "
             f"the growth tends to {a['growth_per_ki']:.6g} k_I = {limit:.5g} (1/T) = {limit / T:.5g} 1/s (not to 0) "
             "at a frequency that grows like dI^(-2/3), and every mode past the interlacing crossing x_c = "
             f"{a['odd']['x_crossing']:.4g} grows (infinitely many)")
    findings = [
        finding("robust_inertia.overestimate", "an over-estimated hub inertia in the acceleration feedback (I_h_hat > "
                "I_h, dI < 0) makes the undamped loop unstable through a real pole, however small the error", over,
                evidence={"figure": "growth", "command": "python -c \"from flexarm.control.robust import "
                                                        "inertia_mismatch_study; print(inertia_mismatch_study())\"",
                          "summary": "with tau = I_h_hat theta_ddot + u the hub equation (5) keeps dI theta_ddot = u "
                                     "+ EI w_xx(0): G = (beta/l) N/(2S - d_eps beta^3 R), d_eps = dI/(rho l^3); for "
                                     "dI < 0 (a negative point inertia) the denominator has a positive real root; "
                                     "closed-loop poles by continuation and Newton over all modes, counted by the "
                                     "argument principle (docs/robustness.md Sec. 2-3)"}),
        finding("robust_inertia.underestimate", "an under-estimated hub inertia (I_h_hat < I_h, dI > 0) makes the "
                "undamped loop unstable through infinitely many high modes, however small the error: exact hub-"
                "inertia compensation is a non-generic case", under,
                evidence={"figure": "growth", "command": "python -c \"from flexarm.control.robust import "
                                                        "inertia_mismatch_study; print(inertia_mismatch_study())\"",
                          "summary": "a point inertia dI > 0 lowers the pole of mode n towards the clamped-pinned "
                                     "frequency, the more the higher the mode (x = d_eps beta^3/2), while the zeros of "
                                     "N do not move: past x_c the pole-zero interlacing is broken, the residue A_n is "
                                     "negative and the integral loop pushes that mode into Re s > 0; the exact decay "
                                     "of every mode, and the asymptotic bound beyond the computed ones "
                                     "(docs/robustness.md Sec. 3)",
                          "asymptotics": a})]
    summary = (f"The acceleration feedback tau = I_h theta_ddot + u (Eq. 19) cancels the hub inertia only if the "
               f"controller knows I_h exactly. With an estimate I_h_hat and dI = I_h - I_h_hat (I_h = {Ih:g} kg m^2), "
               f"exact closed-loop poles at k = {st.k:g}, k_I = {st.ki:g}, no damping: every dI != 0 tested is "
               f"unstable. {over[0].upper() + over[1:]}. {under[0].upper() + under[1:]}.")
    return StepResult(
        summary=summary,
        numbers={"k": st.k, "ki": st.ki, "hub_inertia": Ih, "T": T, "delta_inertia": d, "ratio": d / Ih,
                 "stability_degree": sd, "growth_per_s": -sd / T, "limited_by": list(st.limited_by),
                 "first_unstable_mode": st.first_unstable_mode,
                 "open_loop_real_pole": [_none(x) for x in real],
                 "growth_limit_dI_to_0": limit, "growth_limit_dI_to_0_per_s": limit / T,
                 "x_crossing_odd": a["odd"]["x_crossing"], "x_most_unstable_odd": a["odd"]["x_most_unstable"]},
        tables={"mismatch": Table(["dI [kg m^2]", "dI / I_h", "stability degree [1/T]", "growth [1/s]",
                                   "rightmost Re s_hat", "rightmost Im s_hat", "limited by", "first unstable mode",
                                   "open-loop real pole [1/T]"], rows,
                                  f"Exact closed loop under a residual hub inertia, k = {st.k:g}, k_I = {st.ki:g}, "
                                  "undamped (negative stability degree: unstable)")},
        figures={"growth": Plot(figures.inertia_mismatch_figure(st),
                                "Beyond the paper: growth rate (1/s) of the fastest-growing closed-loop pole against "
                                "the residual hub inertia |dI| = |I_h - I_h_hat|, for both signs, and its frequency "
                                "(dI > 0), with the limit of the growth as dI -> 0+.")},
        claims=findings,
    )


# ---------------------------------------------------------------------------
def damping_step(ctx):
    """Structural damping that makes a mismatch or a delay harmless; the paper's claim of a globally stable loop."""
    from ...control.robust import MAX_DAMPING, RobustPlant, robust_stability_degree

    study = _study(ctx)
    arm = ctx.arm
    Ih, T = arm.hub_inertia, arm.T
    k, ki = study.k, study.ki
    thr = study.thresholds
    inertia = ctx.result("robust_inertia").numbers
    # the delays of the thresholds, undamped: exact stability degree over all modes (with the retarded roots)
    delay_sd = []
    for tau in _DELAYS:
        s = robust_stability_degree(RobustPlant(k, arm, 0.0, delay=tau), ki)
        delay_sd.append({"delay": tau, "stability_degree": s.value, "per_second": s.per_second,
                         "limited_by": s.limited_by, "attained": s.attained})
    if not all(r["stability_degree"] < 0 for r in delay_sd):
        raise AssertionError(f"delay: undamped loop not unstable: {delay_sd}")
    # the grid (dI/I_h x zeta_1): rows with dI < 0 unstable at every zeta_1, stability degree falling with zeta_1
    g = study.inertia_damping.table
    ratio, zeta = np.asarray(g["inertia_error_ratio"], float), np.asarray(g["damping"], float)
    gsd = np.asarray(g["stability_degree"], float)
    grid_rows = [[float(r), float(z), float(s), float(s) / T, str(lim), bool(s > 0)]
                 for r, z, s, lim in zip(ratio, zeta, gsd, g["limited_by"], strict=True)]
    stable_from = {}
    for r in sorted(set(ratio.tolist())):
        m = ratio == r
        order = np.argsort(zeta[m])
        zs, ss = zeta[m][order], gsd[m][order]
        stable_from[f"{r:g}"] = float(zs[np.argmax(ss > 0)]) if np.any(ss > 0) else None
        if r < 0 and (np.any(ss > 0) or np.any(np.diff(ss) > 0)):
            raise AssertionError(f"dI/I_h = {r:g} < 0: damping should not help, got {ss.tolist()}")
    ti = thr["inertia"]
    neg = [r for r in ti if r["delta_inertia"] < 0]
    pos = [r for r in ti if r["delta_inertia"] > 0]
    cured = [r for r in pos if r["zeta_1"] is not None]
    never = [r for r in pos if r["zeta_1"] is None]
    if any(r["zeta_1"] is not None for r in neg) or any(r["stable_undamped"] for r in ti + thr["delay"]):
        raise AssertionError(f"damping thresholds contradict the exact analysis: {ti}")
    slopes = [math.log(b["zeta_1"] / a_["zeta_1"]) / math.log(b["delta_inertia"] / a_["delta_inertia"])
              for a_, b in zip(cured, cured[1:], strict=False)]
    dslope = (math.log(thr["delay"][1]["zeta_1"] / thr["delay"][0]["zeta_1"])
              / math.log(thr["delay"][1]["delay"] / thr["delay"][0]["delay"])
              if len(thr["delay"]) == 2 and all(r["zeta_1"] for r in thr["delay"]) else None)
    cur_txt = "; ".join(f"dI/I_h = {r['delta_inertia'] / Ih:.3g} needs zeta_1 >= {r['zeta_1']:.3g}" for r in cured)
    never_txt = "; ".join(f"dI/I_h = {r['delta_inertia'] / Ih:.3g}"
                          + (" (I_h_hat = 0: no acceleration feedback at all)"
                             if math.isclose(r["delta_inertia"], Ih, rel_tol=1e-12) else "")
                          + f" is not stabilised by any zeta_1 <= {MAX_DAMPING:g} ({r.get('reason', '')})"
                          for r in never)
    neg_txt = "; ".join(f"dI/I_h = {r['delta_inertia'] / Ih:.3g}: stability degree {r['stability_degree_at']:.4g} "
                        f"(1/T) even at zeta_1 = {MAX_DAMPING:g}" for r in neg)
    delay_txt = "; ".join(f"tau_d = {r['delay']:g} s: {s['stability_degree']:.4g} (1/T) undamped ({s['limited_by']}), "
                          f"stable for zeta_1 >= {r['zeta_1']:.3g}"
                          for r, s in zip(thr["delay"], delay_sd, strict=True))
    findings = [
        finding("robust_damping.underestimate", "structural damping makes a small under-estimate of the hub inertia "
                "harmless; the damping needed grows with the error", cur_txt + (f"; {never_txt}" if never_txt else "")
                + (f"; local slopes d log zeta_1 / d log dI = {', '.join(f'{x:.3g}' for x in slopes)}" if slopes
                   else ""),
                evidence={"figure": "thresholds", "command": "python -c \"from flexarm.control.robust import "
                                                             "damping_threshold; print(damping_threshold(0.4, 7.533, "
                                                             f"delta_inertia={pos[0]['delta_inertia']:g}))\"",
                          "summary": "Kelvin-Voigt damping EI -> EI(1 + c d/dt) enters every ratio of the exact "
                                     "model through beta^4 = -s_hat^2/(1 + c_hat s_hat) (stiffness-proportional "
                                     "modal damping zeta_n = c_hat w_n/2, given as zeta_1); the smallest zeta_1 with "
                                     "a positive exact stability degree by bisection in log zeta_1 (rtol 1e-3); "
                                     "typical structural damping of a metal link is zeta ~ 1e-3 .. 1e-2",
                          "thresholds": ti}),
        finding("robust_damping.overestimate", "no amount of structural damping cures an over-estimated hub inertia "
                "(dI < 0): damping moves its real pole further right", neg_txt + "; on the grid every dI/I_h < 0 row "
                "is unstable at every zeta_1, its stability degree falling as zeta_1 grows (" + ", ".join(
                    f"dI/I_h = {r:g}: {gsd[(ratio == r)][np.argmin(zeta[ratio == r])]:.4g} -> "
                    f"{gsd[(ratio == r)][np.argmax(zeta[ratio == r])]:.4g}" for r in sorted(set(ratio[ratio < 0])))
                + "). Design rule: err on the low side of I_h_hat, never above I_h",
                evidence={"figure": "stable_region", "command": "flexarm sweep --inertia-error-ratio=-0.01,-0.0001 "
                                                                "--damping 1e-6:0.05:7:log --json",
                          "summary": "exact stability degree on the (dI/I_h, zeta_1) grid of the study and the "
                                     "bisection of the damping threshold, which finds no zeta_1 <= 0.05 for dI < 0"}),
        finding("robust_damping.delay", "a loop delay destabilises the undamped loop however small it is; structural "
                "damping restores stability above a threshold that grows like tau_d^2", delay_txt
                + (f"; slope d log zeta_1 / d log tau_d = {dslope:.3g}" if dslope is not None else ""),
                evidence={"figure": "thresholds",
                          "command": "python -c \"from flexarm.control.robust import RobustPlant, "
                                                             "robust_stability_degree; print(robust_stability_degree("
                                                             "RobustPlant(0.4, delay=1e-3), 7.533))\"",
                          "summary": "y(t) -> y(t - tau_d): num -> num exp(-s_hat tau_d/T); the high-mode shift is "
                                     "turned by exp(-j w_n tau_hat), which comes arbitrarily close to -1 for "
                                     "infinitely many modes, so the decay rates come arbitrarily close to "
                                     "-W0(k_I tau_hat)/tau_hat < 0; the retarded roots are counted by the argument "
                                     "principle in a box (docs/robustness.md Sec. 3)",
                          "undamped": delay_sd}),
    ]
    # the paper's claim, read as a property of the implemented loop (the paper's model has no damping)
    perturbed = [*np.asarray(inertia["stability_degree"], dtype=float).tolist(),
                 *(r["stability_degree"] for r in delay_sd)]
    holds = bool(all(v > 0 for v in perturbed))  # the robust reading: stable under every small error tested
    d_in = np.asarray(inertia["delta_inertia"])
    sd_in = np.asarray(inertia["stability_degree"], dtype=float)
    delays = ", ".join(f"{r['stability_degree']:.4g}" for r in delay_sd)
    computed = (f"{'holds' if holds else 'does not hold'} in the paper's undamped model: the exactly compensated loop "
                "is exponentially stable (claim closedloop.stable holds), but every residual hub inertia tested, "
                f"|dI|/I_h = {np.min(np.abs(d_in)) / Ih:.3g} .. {np.max(np.abs(d_in)) / Ih:.3g} of either sign, "
                f"and every loop delay tested ({', '.join(f'{t:g}' for t in _DELAYS)} s) makes it unstable "
                f"(stability degree {np.max(sd_in):.4g} .. {np.min(sd_in):.4g} and {delays} (1/T)). Structural "
                f"damping at or above a threshold restores it: {cur_txt}; "
                + "; ".join(f"tau_d = {r['delay']:g} s needs zeta_1 >= {r['zeta_1']:.3g}" for r in thr["delay"])
                + "; an over-estimate (dI < 0) is never restored")
    claims = [qualitative_claim(
        "robust_damping.globally_stable", "the globally stable infinite-dimensional closed loop system can be achieved "
        "(the passive integral controller, Eq. 28, with the acceleration feedback tau = I_h theta_ddot + u of Eq. 19), "
        "read as a property of the implemented loop: it persists under a small error in the hub-inertia compensation "
        "(I_h_hat != I_h) or a small loop delay, in the paper's (undamped) model",
        "Sec. 1 (Introduction); Sec. 4 (Conclusions); Eq. (19)", paper.CLOSED_LOOP_STABLE, computed, holds,
        evidence={"figure": "thresholds", "command": "flexarm reproduce --robustness",
                  "summary": "exact closed-loop poles over all modes of the plant with tau = I_h_hat theta_ddot + u "
                             "(step robust_inertia) and with a loop delay (this step), flexarm.control.robust; the "
                             "nominal "
                             "verdict (every k < 1/2, every k_I > 0) is closedloop.stable, which holds. The exact "
                             "compensation is a non-generic case: stability under the slightest error needs damping "
                             "the paper's model does not have, and above the thresholds of this step it is there",
                  "inertia_stability_degree": inertia["stability_degree"], "delta_inertia": inertia["delta_inertia"],
                  "delay": delay_sd, "thresholds": thr})]
    th_rows = [[f"dI = {r['delta_inertia']:.3g} kg m^2 (dI/I_h = {r['delta_inertia'] / Ih:.3g})", r["zeta_1"],
                r["bracket"][0], r["bracket"][1], r["stability_degree_at"], r.get("reason")] for r in ti]
    th_rows += [[f"delay tau_d = {r['delay']:g} s", r["zeta_1"], r["bracket"][0], r["bracket"][1],
                 r["stability_degree_at"], r.get("reason")] for r in thr["delay"]]
    summary = (f"How much structural (Kelvin-Voigt) damping, as the damping ratio zeta_1 of mode 1, makes an "
               f"implementation error harmless at k = {k:g}, k_I = {ki:g}. Hub inertia: {cur_txt}"
               + (f"; {never_txt}" if never_txt else "") + f". Over-estimates: {neg_txt}: never. Delays: {delay_txt}. "
               "The paper's model is undamped, so its claim of a globally stable closed loop holds for the exactly "
               "compensated loop only (claim robust_damping.globally_stable).")
    return StepResult(
        summary=summary,
        numbers={"k": k, "ki": ki, "thresholds": thr, "undamped_delay": delay_sd,
                 "grid_stable_from_zeta_1": stable_from, "threshold_slopes_inertia": slopes,
                 "threshold_slope_delay": dslope},
        tables={"thresholds": Table(["error", "zeta_1 needed", "bracket low", "bracket high",
                                     "stability degree at zeta_1 [1/T]", "reason"], th_rows,
                                    "Smallest first-mode damping ratio that makes the loop exponentially stable "
                                    "(empty: none <= 0.05)"),
                "grid": Table(["dI / I_h", "zeta_1", "stability degree [1/T]", "stability degree [1/s]", "limited by",
                               "stable"], grid_rows,
                              f"Exact stability degree over (dI/I_h, zeta_1) at k = {k:g}, k_I = {ki:g}")},
        figures={
            "stable_region": Plot(figures.robustness_heatmap_figure(
                study.inertia_damping, "damping", "inertia_error_ratio",
                title="stability degree over (dI/I_h, zeta_1); black: 0 (stable region: blue)"),
                "Beyond the paper: the stable region under a hub-inertia error -- the exact stability degree over the "
                "inertia error dI/I_h (rows, not to scale) and the first-mode damping ratio zeta_1; blue is stable. "
                "Over-estimates (dI < 0) are unstable at every damping."),
            "thresholds": Plot(figures.damping_threshold_figure(thr, Ih),
                               "Beyond the paper: the smallest damping ratio zeta_1 of mode 1 that makes (a) an "
                               "under-estimated hub inertia and (b) a loop delay harmless, with the range of "
                               "structural damping typical of a metal link (grey)."),
        },
        claims=findings + claims,
    )


# ---------------------------------------------------------------------------
def sensor_step(ctx):
    """Force and shear sensor gain errors: the loop of G_yu(k') at the gain k_I g."""
    from ...control import K_MINIMUM_PHASE, K_PASSIVE, stability_degree
    from ...control.robust import RobustPlant, robust_stability_degree

    arm = ctx.arm
    k, ki = paper.K_SIM, paper.K_I
    j = 1 if ctx.quick else 0
    rows, curves, bad, worst = [], {}, [], 0.0
    for label, gls, gss in ((f"g_shear = 1, g_lambda varied ({_G_LAMBDA[j].size})", _G_LAMBDA[j],
                             np.ones_like(_G_LAMBDA[j])),
                            (f"g_lambda = 1, g_shear varied ({_G_SHEAR[j].size})", np.ones_like(_G_SHEAR[j]),
                             _G_SHEAR[j])):
        sds = []
        for gl, gs in zip(gls, gss, strict=True):
            p = RobustPlant(k, arm, 0.0, float(gl), float(gs))
            s = robust_stability_degree(p, ki)
            ke, g = p.k_eff, p.gain
            # the exact verdict in k' (docs/robustness.md Sec. 2): stable iff k' < 1/2, on the axis at k' = 1/2
            edge = abs(ke - K_PASSIVE) <= 1e-9
            if (edge and abs(s.value) > 1e-9) or (not edge and (s.value > 0) != (ke < K_PASSIVE)):
                bad.append((float(gl), float(gs), ke, s.value))
            if p.minimum_phase != (ke <= K_MINIMUM_PHASE) or (not edge and p.passive != (ke < K_PASSIVE)):
                bad.append((float(gl), float(gs), ke, "minimum phase / passive flag"))
            sds.append(s.value)
            rows.append([float(gl), float(gs), float(gl / gs), ke, g, bool(p.minimum_phase), bool(p.passive), s.value,
                         s.per_second, s.limited_by, bool(s.attained)])
        curves[label] = (gls / gss, np.asarray(sds))
    if bad:
        raise AssertionError(f"sensor gains: the exact verdict k' < 1/2 fails at {bad[:3]}")
    # the reduction G = g G_yu(k'): the same stability degree as the nominal loop of G_yu(k') at k_I g
    for gl, gs in ((0.9, 1.0), (1.3, 1.0), (1.0, 0.8)):
        p = RobustPlant(k, arm, 0.0, gl, gs)
        worst = max(worst, abs(robust_stability_degree(p, ki).value
                               - stability_degree(p.k_eff, ki * p.gain, arm=arm).value))
    if worst > 1e-9:
        raise AssertionError(f"sensor gains: G = g G_yu(k') reduction off by {worst:.3g}")
    r_pass = (1.0 - k) / k
    r_mp = K_MINIMUM_PHASE * (1.0 - k) / (k * (1.0 - K_MINIMUM_PHASE))
    pick = [r for r in rows if r[1] == 1.0 and any(abs(r[0] - v) < 1e-9 for v in (0.9, 1.1, 1.3, 1.5, 1.6))]
    sd_txt = ", ".join(f"{r[7]:.4g} (g_lambda = {r[0]:g})" for r in pick)
    computed = (f"k' = k g_lambda/g, g = (1 - k) g_shear + k g_lambda: at every one of the {len(rows)} gain pairs the "
                f"exact stability degree is > 0 exactly where k' < 1/2, i.e. g_lambda/g_shear < (1 - k)/k = "
                f"{r_pass:.4g} at k = {k:g} (0 on the boundary, < 0 beyond); minimum phase iff k' <= 2 - sqrt 2, i.e. "
                f"g_lambda/g_shear <= {r_mp:.4g}; stability degree (1/T) at g_shear = 1: {sd_txt}; the loop equals "
                f"that of G_yu(k') at the gain k_I g (to {worst:.1e})")
    findings = [finding(
        "robust_sensor.design_shift", "force and shear sensor gain errors do not destabilise the loop by themselves: "
        "they move the design to an effective weight k', and the loop stays stable while k' < 1/2", computed,
        evidence={"figure": "stability_degree", "command": "flexarm sweep --k 0.4 --g-lambda 0.5:2.5:41 --json",
                  "summary": "y = (k-1)[g_s EI v_xxx(0) + g_lambda lambda] + g_lambda lambda gives G = g G_yu(k') "
                             "exactly (Eq. 20 with the sensor gains); so minimum phase and passivity follow k' "
                             "(docs/robustness.md Sec. 2), and the exact stability degree over all modes is computed "
                             "for each gain pair (flexarm.control.robust.robust_stability_degree)",
                  "passive_ratio_bound": r_pass, "minimum_phase_ratio_bound": r_mp})]
    summary = (f"Sensor gain errors g_lambda (contact force) and g_shear (root shear) at k = {k:g}, k_I = {ki:g}: "
               f"{computed}. A force sensor reading more than {r_pass:.3g} times the shear sensor, relative to their "
               "design, destroys the passivity on which the design rests.")
    return StepResult(
        summary=summary,
        numbers={"k": k, "ki": ki, "points": len(rows), "passive_ratio_bound": r_pass,
                 "minimum_phase_ratio_bound": r_mp, "reduction_max_difference": worst},
        tables={"gains": Table(["g_lambda", "g_shear", "g_lambda/g_shear", "k'", "g", "minimum phase", "passive",
                                "stability degree [1/T]", "stability degree [1/s]", "limited by", "attained"], rows,
                               f"Exact stability degree under sensor gain errors, k = {k:g}, k_I = {ki:g}")},
        figures={"stability_degree": Plot(figures.sensor_gain_figure(curves, k),
                                          "Beyond the paper: the exact stability degree against the ratio of the "
                                          "force- and shear-sensor gains; it changes sign where k' = 1/2.")},
        claims=findings,
    )


# ---------------------------------------------------------------------------
def montecarlo_step(ctx):
    """The Monte-Carlo failure probability of the study (inertia error, sensor gains, damping)."""
    study = _study(ctx)
    mc = study.montecarlo
    f = mc.failure_probability()
    t = mc.table
    ratio = np.asarray(t["inertia_error_ratio"], float)
    sd = np.asarray(t["stability_degree"], float)
    stable = sd > 0
    spec = mc.spec
    fixed = dict(spec.fixed)
    dists = "; ".join(f"{d.name} ~ {d.kind}({d.a:g}, {d.b:g})" for d in spec.distributions)
    n_neg, n_pos = int(np.sum(ratio < 0)), int(np.sum(ratio > 0))
    f_neg, f_pos = int(np.sum(~stable & (ratio < 0))), int(np.sum(~stable & (ratio > 0)))
    pos_fail = ratio[~stable & (ratio > 0)]
    pos_ok = ratio[stable & (ratio > 0)]
    decides = ("the sign of the hub-inertia error decides: " if f_neg == n_neg and f_pos <= 0.1 * n_pos else "")
    computed = (f"P(unstable) = {f['probability']:.3g} ({f['failures']} of {f['n']} samples), "
                f"{100 * f['confidence']:.0f} % {f['method']} [{f['ci_low']:.3g}, {f['ci_high']:.3g}]; {decides}"
                f"{f_neg} of the {n_neg} samples with dI < 0 fail and {f_pos} of the {n_pos} with dI > 0"
                + (f" (dI/I_h >= {pos_fail.min():.4g}, beyond what this damping covers; the largest stable one "
                   f"{pos_ok.max():.4g})" if f_pos and pos_ok.size else ""))
    findings = [finding(
        "robust_montecarlo.failure_probability", f"the probability that an implementation with random errors ({dists}) "
        f"and structural damping zeta_1 = {fixed.get('damping', 0):g} is unstable at the paper's design, and what "
        "decides it", computed,
        evidence={"figure": "samples", "command": "flexarm sweep --dist inertia_error_ratio=uniform:-0.02:0.02 "
                                                  "--dist g_lambda=lognormal:1:0.02 --dist g_shear=lognormal:1:0.02 "
                                                  f"--damping {fixed.get('damping', 0):g} --samples {f['n']} "
                                                  f"--seed {spec.seed} --json",
                  "summary": f"{f['n']} samples from numpy.random.default_rng({spec.seed}), the exact stability degree "
                             "over all modes of each (flexarm.study, flexarm.control.robust); "
                             "failure = stability degree <= 0",
                  "failure_probability": f})]
    srows = [["all", f["n"], f["failures"], f["probability"], f["ci_low"], f["ci_high"]]]
    from ...study.result import wilson_interval

    for name, n, fl in (("dI < 0 (over-estimated I_h)", n_neg, f_neg), ("dI > 0 (under-estimated I_h)", n_pos, f_pos)):
        if n:
            p, lo, hi = wilson_interval(fl, n)
            srows.append([name, n, fl, p, lo, hi])
    cols = {c: t[c] for c in ("point", "inertia_error_ratio", "delta_inertia", "g_lambda", "g_shear", "damping",
                              "k_eff", "gain", "stability_degree", "stability_degree_per_s", "limited_by", "stable")}
    ke = np.asarray(t["k_eff"], float)
    summary = (f"A Monte-Carlo study at k = {study.k:g}, k_I = {study.ki:g}: {dists}; zeta_1 = "
               f"{fixed.get('damping', 0):g} fixed. {computed}. The sensor-gain errors move k' only within "
               f"{ke.min():.4g} .. {ke.max():.4g}, far from 1/2 (step robust_sensor); the hub-inertia error does the "
               "damage (steps robust_inertia, robust_damping).")
    return StepResult(
        summary=summary,
        numbers={"failure_probability": f, "by_sign": {"negative": {"n": n_neg, "failures": f_neg},
                                                       "positive": {"n": n_pos, "failures": f_pos}},
                 "samples": f["n"], "seed": spec.seed, "fixed": fixed,
                 "distributions": [d.to_dict() for d in spec.distributions],
                 "stability_degree_quantiles": {q: float(np.quantile(sd, q)) for q in (0.05, 0.5, 0.95)}},
        tables={"failure": Table(["samples", "n", "failures", "P(unstable)", "95 % CI low", "95 % CI high"], srows,
                                 "Monte-Carlo failure probability with the Wilson score interval"),
                "samples": Table.from_columns(cols, "Every Monte-Carlo sample with its exact stability degree",
                                              in_json=False)},
        figures={"samples": Plot(figures.montecarlo_figure(mc),
                                 "Beyond the paper: Monte-Carlo robustness -- (a) the exact stability degree of each "
                                 "sample against the hub-inertia error dI/I_h (symmetric log), (b) its histogram with "
                                 "the failure probability and its 95 % confidence interval.")},
        claims=findings,
    )


# ---------------------------------------------------------------------------
def register(steps) -> None:
    """Append the robustness steps to ``steps`` (``robustness=True``: they run only with ``--robustness``)."""
    steps.add("robustness", "Beyond the paper: the robustness study; the stability degree over (k, k_I)",
              robustness=True)(robustness_step)
    steps.add("robust_inertia", "Beyond the paper: a hub-inertia estimate error in tau = I_h_hat theta_ddot + u",
              needs=("robustness",), robustness=True)(inertia_step)
    steps.add("robust_damping", "Beyond the paper: the damping that makes an inertia mismatch or a delay harmless",
              needs=("robustness", "robust_inertia"), robustness=True)(damping_step)
    steps.add("robust_sensor", "Beyond the paper: force and shear sensor gain errors", robustness=True)(sensor_step)
    steps.add("robust_montecarlo", "Beyond the paper: Monte-Carlo failure probability", needs=("robustness",),
              robustness=True)(montecarlo_step)
