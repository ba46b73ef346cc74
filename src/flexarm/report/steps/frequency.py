"""Report step ``frequency`` (Sec. 2.3): Bode and Nyquist plots of the exact G_yu, the loop gain's margins.

Passivity is a frequency-domain property; this step draws it. ``G_yu(j omega)`` is real for every omega
(``G_yu/s_hat`` is lossless), so the Nyquist curve of ``G_yu/s_hat`` lies on the imaginary axis, the
edge of the closed right half-plane; on the contour ``s_hat = sigma + j omega``, which passes each pole
on its right as the Nyquist contour's indentations do, it stays in ``Re >= 0`` exactly when every
residue is >= 0, i.e. k <= 1/2 -- the evidence, in the frequency domain, for the paper's Sec. 2.3
claim (``passivity.k_sup``). The step makes no claim of its own: the paper states no margins. It
checks its own computation (``AssertionError``, a failed step, when it does not hold).

The margins of the loop ``k_I l G_yu/s_hat`` at the paper's design point (k = 0.4, k_I = 7.533)
come from :func:`flexarm.control.margins.loop_margins`: every gain crossover bracketed between a
zero and a pole and solved on the exact curve, and the same for N-pair models (Eq. 25).
"""

from __future__ import annotations

import numpy as np

from ... import paper
from .. import figures
from ..step import Plot, StepResult, Table

__all__ = ["frequency_step"]

#: k of the Bode plot: inside the passive set, the design point, minimum phase but not passive, neither
BODE_K = (0.0, paper.K_SIM, 0.55, 0.7)
#: k of the Nyquist plot of G_yu/s_hat: the design point, the edge of the passive set, beyond it
NYQUIST_K = (paper.K_SIM, 0.5, 0.55)
#: N-pair models whose loop margins are compared with the exact loop's
PAIRS = (1, 2, 6)
#: loop delays [s] held against the delay limits of the crossovers (those of the robustness study)
DELAYS = (1e-4, 1e-3)


def frequency_step(ctx):
    """Bode plot of G_yu, Nyquist plots of G_yu/s_hat and of the loop gain, the margins at the design point."""
    from ...control.margins import loop_margins
    from ...model.transfer import G_yu

    arm = ctx.arm
    k, ki = paper.K_SIM, paper.K_I
    sigma = figures.NYQUIST_SIGMA
    # the lossless property: G_yu(j omega) real on the Bode grid, for every k drawn
    w = figures.bode_frequencies(k_values=BODE_K)
    imag = max(float(np.max(np.abs(v.imag) / np.maximum(np.abs(v), 1e-300))) for v in
               (G_yu(kk, arm)(1j * w) for kk in BODE_K))
    # which side of the imaginary axis G_yu/s_hat passes each pole on
    s = figures.nyquist_contour(360.0, sigma)
    min_re = {kk: float(np.min((G_yu(kk, arm)(s) / s).real)) for kk in NYQUIST_K}
    bad = [f"k = {kk:g}: min Re G/s = {v:.3g}" for kk, v in min_re.items()
           if (kk <= 0.5 and v < -1e-12) or (kk > 0.5 and not v < 0)]
    if imag > 1e-12 or bad:
        raise AssertionError(f"G_yu(j omega) not real (|Im|/|G| up to {imag:.1e}) or the contour is on the wrong side: "
                             + "; ".join(bad))
    # the loop gain at the design point: exact (crossovers below the 20th pole) and N-pair models
    exact = loop_margins(k, ki, arm=arm, poles=12 if ctx.quick else 20)
    trunc = [loop_margins(k, ki, arm=arm, pairs=n) for n in PAIRS]
    if exact.residual > 1e-9 or exact.real_part > 1e-12:
        raise AssertionError(f"crossovers: | |L| - 1 | up to {exact.residual:.1e}, |Re L|/|L| up to "
                             f"{exact.real_part:.1e}")
    reach = []
    for d in DELAYS:
        below = np.nonzero(exact.delay_limit * arm.T < d)[0]
        reach.append({"delay_s": d, "crossover": int(below[0]) + 1 if below.size else None,
                      "w_c": float(exact.crossover[below[0]]) if below.size else None})
    cols, rows = exact.table()
    trows = [[m.pairs, len(m.crossover), float(m.crossover[0]), float(m.crossover[-1]), m.phase_margin_deg,
              m.modulus_margin, m.delay_margin, 1e3 * m.delay_margin_s] for m in trunc]
    trows.append(["exact", f"infinitely many ({len(exact.crossover)} listed)", float(exact.crossover[0]), None,
                  exact.phase_margin_deg, exact.modulus_margin, 0.0, 0.0])
    first = exact.crossover[0]
    reached = "; ".join(f"{1e3 * r['delay_s']:g} ms reaches -1 at crossover {r['crossover']} "
                        f"(omega_c = {r['w_c']:.4g})" for r in reach if r["crossover"])
    summary = (
        f"G_yu(j omega) is real for every omega (largest |Im|/|G| on the grid of {len(w)} frequencies and "
        f"{len(BODE_K)} values of k: {imag:.1e}): the Nyquist curve of G_yu/s_hat lies on the imaginary axis, the "
        f"edge of the closed right half-plane. On the contour s_hat = {sigma:g} + j omega, which passes each pole "
        "j n^2 pi^2 on its right, it stays in Re >= 0 for k <= 1/2 (min Re G/s_hat "
        + ", ".join(f"{v:.3g} at k = {kk:g}" for kk, v in min_re.items())
        + "): positive real exactly when k <= 1/2, the frequency-domain evidence for the passivity claim of "
        f"Sec. 2.3. The loop gain k_I l G_yu/s_hat at the design point k = {k:g}, k_I = {ki:g} crosses |L| = 1 "
        f"first at omega_c = {first:.5g} (1/T) = {first / arm.T:.4g} rad/s and then once between every zero and "
        "pole, always at a phase of -90 or +90 deg: phase margin 90 deg at every crossover, no phase crossover "
        f"(gain margin infinite), modulus margin min |1 + L| = {exact.modulus_margin:.6g} (the sensitivity "
        "never exceeds 1). Its delay margin is 0: the crossovers go on to infinite frequency and the delay "
        f"that reaches -1 falls like pi/(2 omega_c) ({reached}). The N-pair models promise delay margins of "
        + ", ".join(f"{1e3 * m.delay_margin_s:.3g} ms (N = {m.pairs})" for m in trunc)
        + ": an artefact of the truncation.")
    return StepResult(
        summary=summary,
        numbers={"lossless_max_imag_rel": imag, "bode_k": list(BODE_K), "nyquist_sigma": sigma,
                 "nyquist_min_re": {f"{kk:g}": v for kk, v in min_re.items()},
                 "margins": exact.to_dict(), "truncated_margins": {str(m.pairs): m.to_dict() for m in trunc},
                 "delays_reaching_minus_one": reach},
        tables={
            "crossovers": Table(cols, rows, f"Gain crossovers of the exact loop gain k_I l G_yu/s_hat, k = {k:g}, "
                                            f"k_I = {ki:g} (the first {len(rows)}; T = {arm.T:.6g} s)"),
            "models": Table(["N-pair model", "crossovers", "first omega_c [1/T]", "last omega_c [1/T]",
                             "phase margin [deg]", "modulus margin", "delay margin [T]", "delay margin [ms]"], trows,
                            "The margins of the N-pair models (Eq. 25) against the exact loop"),
        },
        figures={
            "bode": Plot(figures.bode_figure(BODE_K, arm=arm, k_design=k),
                         f"Bode plot of the exact G_yu(j omega) for k = {', '.join(f'{kk:g}' for kk in BODE_K)}, with "
                         f"the 2- and 6-pair models at k = {k:g}: poles at omega = n^2 pi^2, zeros at omega_an(k) "
                         "(for k = 0.7 > 2 - sqrt 2 the higher zeros have left the axis: no notches); the phase "
                         "is 0 or -180 deg since G_yu(j omega) is real."),
            "nyquist": Plot(figures.nyquist_figure(NYQUIST_K, arm=arm, sigma=sigma),
                            f"Nyquist plot of the exact G_yu/s_hat on s_hat = {sigma:g} + j omega (passing each pole "
                            "on its right), compressed to the unit disc: for k <= 1/2 every loop is in Re > 0 "
                            "(positive real, Sec. 2.3); for k = 0.55 the odd poles' loops are in Re < 0."),
            "loop": Plot(figures.loop_figure(exact, trunc, sigma=sigma, delays=DELAYS, arm=arm),
                         f"The loop gain L = k_I l G_yu/s_hat at k = {k:g}, k_I = {ki:g}: (a) Nyquist plot, exact "
                         "and 1-, 2-, 6-pair models, far from -1; (b) |L(j omega)| with the gain crossovers; (c) the "
                         "delay that moves each crossover onto -1: it falls to 0 for the exact loop, not for the "
                         "models."),
        },
    )
