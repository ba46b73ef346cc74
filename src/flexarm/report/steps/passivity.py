"""Report step for Sec. 2.3: passivity of G_yu/s_hat, the residues of Eqs. (26)-(27).

Registered by :mod:`flexarm.report.steps` as ``passivity``. The verdicts are
dimensionless (they depend on k only); the residues A_i scale with 1/l, so
they are computed for the arm of the study.
"""

from __future__ import annotations

import numpy as np

from ... import paper
from .. import figures
from ..claims import qualitative_claim
from ..step import Plot, StepResult, Table

__all__ = ["passivity_step"]


def _grid(k_limit):
    """k across every regime: passive (k <= 1/2), minimum phase only (1/2, 2 - sqrt 2], neither."""
    return [-1000.0, -1.0, 0.0, 0.3, paper.K_SIM, 0.49, 0.5, 0.5 + 1e-6, 0.55, k_limit - 1e-6,
            paper.MINIMUM_PHASE_K_MAX, 0.7, 0.95]


def passivity_step(ctx):
    """G_yu/s_hat passive iff k <= 1/2 (printed: k < 0.5); Eq. (27) against the exact residues."""
    from ...analysis.minphase import K_LIMIT
    from ...analysis.passivity import PASSIVE_K_MAX, passivity, residue_convergence
    from ...model.transfer import G_yu

    arm = ctx.arm
    count = 6 if ctx.quick else 10
    sup = paper.PASSIVE_K_SUP
    results = [passivity(k, count, arm) for k in _grid(K_LIMIT)]
    rows, bad = [], []
    for r in results:
        num = np.max(np.abs(r.residues_numeric - r.residues)) / np.max(np.abs(r.residues))
        if num > 1e-6:  # the closed-form residues against the closed-form G_yu near each pole
            bad.append(f"k = {r.k:g}: residues differ from the near-pole evaluation by {num:.1e}")
        if r.positive_real_grid["passes"] != r.passive:
            bad.append(f"k = {r.k:g}: Re G/s on the grid {'passes' if r.positive_real_grid['passes'] else 'fails'}, "
                       f"exact verdict passive = {r.passive}")
        rows.append([r.k, r.minimum_phase, r.passive, r.interlacing, r.interlacing_after_cancellation, r.A0,
                     float(r.residues[0]), float(r.residues[1]), float(num), r.positive_real_grid["min_re"],
                     r.positive_real_grid["passes"], " ".join(str(x) for x in r.zeros_between_poles[:6]), r.reason])
    if bad:
        raise AssertionError("; ".join(bad))
    inside = [r for r in results if r.k < sup]
    holds = all(r.passive and r.positive_real_grid["passes"] and r.interlacing and np.all(r.residues > 0)
                for r in inside)
    at_half = next(r for r in results if r.k == PASSIVE_K_MAX)
    above = [r for r in results if r.k > PASSIVE_K_MAX]
    example = next(r for r in above if r.k == 0.55)  # minimum phase, not passive
    claims = [qualitative_claim(
        "passivity.k_sup", f"G_yu(s_hat)/s_hat is a passive transfer function for -inf < k < {sup}",
        "Sec. 2.3", f"passive for -inf < k < {sup}",
        (f"{'holds' if holds else 'does not hold'} (as a sufficient condition): passive iff k <= "
         f"{PASSIVE_K_MAX} (closed); k = {PASSIVE_K_MAX} is {'passive too' if at_half.passive else 'not passive'} "
         f"(A_odd = 0, the zeros cancel the poles), "
         f"{'no' if not any(r.passive for r in above) else 'some'} k > {PASSIVE_K_MAX} is passive "
         "(A_odd = (2/l)(1 - 2k) < 0)"),
        holds,
        evidence={"figure": "residues", "command": f"flexarm passivity --k {at_half.k:g} --json",
                  "summary": "G_yu/s_hat is lossless (poles 0, +-j i^2 pi^2; real on the imaginary axis), so it is "
                             "positive real iff every residue is >= 0: A_0 = 1/l, A_i = (2/l)(1 - k + k(-1)^i). On "
                             f"the grid ({len(results)} values of k) every k < {sup} has positive residues, strictly "
                             "interlacing poles and zeros and Re G/s >= 0 near the imaginary axis (sigma = 1e-2, "
                             "1e-4); at k = 1/2 the reduced function is positive real; above, Re G/s < 0 near the "
                             "odd poles",
                  "exact_set": "-inf < k <= 1/2 (closed)"})]
    claims.append(qualitative_claim(
        "passivity.interlacing", f"for -inf < k < {sup} the poles and zeros of G_yu/s_hat interlace: 0 < omega_a1 < "
        "pi^2 < omega_a2 < 4 pi^2 < ...", "Sec. 2.3", f"interlacing for -inf < k < {sup}",
        f"holds on the grid (roots n <= {count}): one zero in each (0, pi^2), ((i - 1)^2 pi^2, i^2 pi^2); at k = 1/2 "
        "only after cancelling the odd poles; for 1/2 < k <= 2 - sqrt 2 two zeros in ((2m - 1)^2 pi^2, (2m)^2 pi^2) "
        "and none in ((2m)^2 pi^2, (2m + 1)^2 pi^2)", all(r.interlacing for r in inside),
        evidence={"figure": "residues", "command": "flexarm passivity --k 0.55",
                  "summary": "from the signs N(n pi) = sinh(n pi)[(1 - k)(-1)^n + k] (negative at odd n for k < 1/2) "
                             "and the piece count of the root finder; zeros between consecutive poles: "
                             + "; ".join(f"k = {r.k:g}: {' '.join(map(str, r.zeros_between_poles[:4]))}"
                                         for r in (inside[0], at_half, example))}))
    # A_0 = 1/l: the modal residue at s_hat = 0 against the DC gain of the closed form
    dc = float(np.real(G_yu(paper.K_SIM, arm).dcgain()))
    a0 = [r.A0 for r in results]
    a0_err = max(abs(a - 1.0 / arm.length) * arm.length for a in a0)
    claims.append(qualitative_claim(
        "passivity.A0", f"A_0 = {paper.A0}", "Sec. 2.3, Eq. (26)", paper.A0,
        f"A_0 = {a0[0]:.12g} = 1/l for l = {arm.length:g} m, every k (relative difference {a0_err:.1e}); G_yu(0) = "
        f"{dc:.12g}", a0_err <= 1e-12 and abs(dc * arm.length - 1.0) <= 1e-12,
        evidence={"command": f"flexarm passivity --k {paper.K_SIM:g} --json",
                  "summary": "A_0 = lim s_hat G_yu/s_hat = G_yu(0) = 1/l: at rest y = lambda and u = lambda l"}))
    # Eq. (27) with exact zeros, corrected prefactor 1/(i^4 pi^4) and as printed 1/omega_ai^2
    conv = [residue_convergence(k, arm=arm) for k in (-1.0, 0.3, paper.K_SIM)]
    last = [c["rows"][-1] for c in conv]
    printed_ok = all(r["max_rel_error_printed"] < 1e-3 for r in last)
    corrected_ok = all(r["max_rel_error"] < 1e-6 for r in last)
    c4 = next(c for c in conv if c["k"] == paper.K_SIM)
    n6 = c4["rows"][0]
    claims.append(qualitative_claim(
        "passivity.eq27", "the residues of the N-pair form of G_yu/s_hat are given by Eq. (27)", "Sec. 2.3, Eq. (27)",
        paper.EQ27,
        f"{'correct' if printed_ok else 'the prefactor is wrong'}: with the exact zeros the formula converges to the "
        f"exact A_i only with 1/(i^4 pi^4) in place of 1/omega_ai^2 (max error {last[-1]['max_rel_error']:.1e} at "
        f"N = {last[-1]['N']}, slope {c4['slope']:.2f}); as printed the error stays "
        f"{100 * last[-1]['max_rel_error_printed']:.0f} % at k = {c4['k']:g}", printed_ok,
        evidence={"figure": "eq27_convergence", "command": f"flexarm passivity --k {paper.K_SIM:g} --json",
                  "summary": "partial fractions of (1/l) prod(1 + s^2/omega_an^2)/(s prod(1 + s^2/(n^4 pi^4))) at "
                             "s^2 = -i^4 pi^4 give A_i = -(A_0/(i^4 pi^4)) prod (n^2 pi^2/omega_an)^2 prod "
                             "(omega_an^2 - i^4 pi^4)/prod_{n != i}(n^4 pi^4 - i^4 pi^4): the printed 1/omega_ai^2 "
                             "scales A_i by i^4 pi^4/omega_ai^2 (the sign, so the passivity argument, is unaffected). "
                             f"With N = {n6['N']} pairs (as in Fig. 2) even the corrected form is "
                             f"{100 * n6['max_rel_error']:.0f} % off at k = {c4['k']:g}"
                             + ("" if corrected_ok else "; the corrected form did not converge either"),
                  "convergence": conv}))
    mid = [r for r in results if PASSIVE_K_MAX < r.k <= K_LIMIT]
    mp_np = bool(mid) and all(r.minimum_phase and not r.passive for r in mid)
    claims.append(qualitative_claim(
        "passivity.mp_not_passive", "with the new output the transfer function is a marginal minimum phase but not "
        "necessarily passive", "Sec. 2.1", "minimum phase does not imply passive",
        f"{'holds' if mp_np else 'does not hold'}: for the {len(mid)} values 1/2 < k <= 2 - sqrt 2 = {K_LIMIT:.7f} "
        f"of the grid G_yu is {'' if all(r.minimum_phase for r in mid) else 'not always '}minimum phase and "
        f"G_yu/s_hat {'is never' if not any(r.passive for r in mid) else 'is sometimes'} passive: e.g. "
        f"k = {example.k:g}, A_1 = {example.residues[0]:.4g}",
        mp_np,
        evidence={"figure": "residues", "command": f"flexarm passivity --k {example.k:g}",
                  "summary": "between the passivity boundary 1/2 and the minimum-phase boundary 2 - sqrt 2 the zeros "
                             "stay on the imaginary axis but pair up between the poles (2m - 1)^2 pi^2 and "
                             "(2m)^2 pi^2, so interlacing fails and the odd residues (2/l)(1 - 2k) are negative; "
                             "Re G/s on the grid: " + ", ".join(f"{r.positive_real_grid['min_re']:.3g} at k = {r.k:g}"
                                                               for r in mid)}))
    show = [r for r in results if r.k in (0.3, paper.K_SIM, 0.5, 0.55, 0.7)]
    conv_rows = [[c["k"], row["N"], row["max_rel_error"], row["max_rel_error_printed"]] for c in conv
                 for row in c["rows"]]
    summary = (f"G_yu/s_hat is lossless with residues A_0 = 1/l and A_i = (2/l)(1 - k + k(-1)^i) (exact, Eq. 26), so "
               f"it is passive (positive real) iff k <= 1/2: the printed range k < {sup} is right as a sufficient "
               "condition and leaves out only the endpoint. Between 1/2 and 2 - sqrt 2 G_yu is minimum phase but "
               "G_yu/s_hat is not passive (negative odd residues, two zeros between alternate poles). The truncated "
               "residues of Eq. (27) converge to the exact ones like N^-4 only with the prefactor 1/(i^4 pi^4); the "
               f"printed 1/omega_ai^2 is a slip. Residues are for l = {arm.length:g} m (they scale with 1/l; the "
               "verdicts do not depend on the arm).")
    return StepResult(
        summary=summary,
        numbers={"passive_k_max": PASSIVE_K_MAX, "passive_set": "-inf < k <= 1/2 (closed)",
                 "paper_passive_k_sup": sup, "minimum_phase_k_max": K_LIMIT, "residue_count": count,
                 "A0": results[0].A0, "by_k": [r.to_dict() for r in results], "eq27_convergence": conv},
        tables={
            "verdicts": Table(["k", "minimum phase", "passive", "interlacing (strict)", "interlacing after cancelling",
                               "A_0", "A_1", "A_2", "residues vs near-pole evaluation", "min Re G/s (grid)",
                               "PR grid passes", "zeros between poles i = 1..6", "reason"], rows,
                              f"Passivity of G_yu/s_hat across the regimes of k (residues for l = {arm.length:g} m)"),
            "eq27_convergence": Table(["k", "N", "max rel error, prefactor 1/(i^4 pi^4)",
                                       "max rel error, printed 1/omega_ai^2"], conv_rows,
                                      "Eq. (27) with N pairs and exact zeros against the exact residues, i <= 6"),
        },
        figures={
            "residues": Plot(figures.residues_figure(show, eq27_k=paper.K_SIM),
                             "l A_i of G_yu/s_hat: positive for k < 1/2 (passive), odd ones zero at k = 1/2, negative "
                             "above (not passive, though minimum phase up to 2 - sqrt 2); crosses: Eq. (27) with "
                             "6 pairs (corrected prefactor) at the simulation's k."),
            "eq27_convergence": Plot(figures.eq27_convergence_figure(conv),
                                     "Eq. (27) with exact zeros: with the prefactor 1/(i^4 pi^4) the error falls like "
                                     "N^-4; with the printed 1/omega_ai^2 it does not fall."),
        },
        claims=claims,
    )
