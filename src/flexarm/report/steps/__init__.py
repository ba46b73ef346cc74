"""The study of ``flexarm reproduce``: one step per table, figure or number of the paper.

Every step is a function ``step(ctx) -> StepResult`` registered in order in
:data:`STEPS` with ``@STEPS.add(name, title, group=...)`` (``group``: the heading
the page shows it under); it computes from the exact
model, reads the printed values from :mod:`flexarm.paper` (never retyped
here) and returns its numbers, tables, figures and claims. See
``docs/report.md`` for how to add a step.

Steps, in report order:

``arm``           the arm and its derived epsilon, T (Eq. 6, Sec. 3)
``table1``        Table 1, every printed entry against the exact root and the 6-pair truncation (72 claims)
``fig2``          Fig. 2, the 6-pair and the exact root locus of the zeros, Eq. (21) (:mod:`.steps_minphase`)
``breakaway``     the double roots of Eq. (22): (i) the first, (ii) their order, (iii) none below 0.592
``minphase``      the exact minimum-phase set against k <= 0.592, argument-principle counts, root brackets
``passivity``     passivity of G_yu/s_hat, residues, Eq. (27) (:mod:`.steps_passivity`)
``frequency``     Bode and Nyquist plots of the exact G_yu, the loop gain's margins at the design point
``certified``     arb enclosures, with --certified (:mod:`.steps_certified`)
``closedloop``    exact closed-loop poles at the paper's k, k_I; high modes; "stable" (:mod:`.steps_closedloop`)
``fig4``          Fig. 4, the root locus in k_I, exact and truncated; "stable for all 0 < k_I < inf"
``design``        k_I = 7.533: the 2-pair stability-degree optimum (exact optimum in the evidence)
``baseline``      direct force feedback through G_lambda_tau (Eq. 16): RHP zeros, unstable for every k_I
``fig5``, ``fig6`` the simulations of Sec. 3: Figs. 5 and 6 and their claims (:mod:`.steps_simulate`)
``final_values``  the final values of the Fig. 5 run (Sec. 3) from the static solution

Beyond the paper, only with ``--real-arms`` (``real_arms=True``; also run for a real arm given with ``--params``),
the real arms (:mod:`.realarms`: a tip body, a compliant contact, damping): ``realarms_modes``, ``realarms_engine``,
``realarms_rigid``, ``realarms_compliant``, ``realarms_output``, ``realarms_arms``; then, only with ``--robustness``
(``robustness=True``; :mod:`.robustness`), registered last: ``robustness``, ``robust_inertia``,
``robust_damping``, ``robust_sensor``, ``robust_montecarlo``, and the real loop (:mod:`.realloop`):
``realloop_sampled``, ``realloop_rate``, ``realloop_saturation``, ``realloop_preload``, and the unilateral contact
(:mod:`.unilateral`): ``realloop_unilateral``.
"""

from __future__ import annotations

from ... import paper
from ..step import StepList
from . import (
    arm,
    certified,
    closedloop,
    frequency,
    minphase,
    passivity,
    realarms,
    realloop,
    robustness,
    simulation,
    table1,
    unilateral,
)

__all__ = ["EXPECTED_SECONDS", "STEPS"]

#: the ordered study; ``flexarm reproduce`` runs these
STEPS = StepList()

#: the page's groups of the paper's steps (headings, in order); a step beyond the paper names its own
GROUP_ARM = "The arm (Sec. 3)"
GROUP_ZEROS = "Table 1, the zeros of G_yu and minimum phase (Sec. 2.2)"
GROUP_PASSIVITY = "Passivity and the frequency response (Sec. 2.3)"
GROUP_LOOP = "The closed loop (Sec. 2.4)"
GROUP_SIMULATION = "The simulations (Sec. 3)"

# Sec. 3 (the arm) and Sec. 2.2 (Table 1)
STEPS.add("arm", "The arm: parameters and derived epsilon, T (Sec. 3, Eq. 6)", group=GROUP_ARM)(arm.arm_step)
with STEPS.group(GROUP_ZEROS):
    STEPS.add("table1", "Table 1: the zeros omega_alpha_n(k) = beta_n(k)^2 of G_yu")(table1.table1_step)
    # Sec. 2.2-2.3: the zeros, minimum phase, passivity
    STEPS.add("fig2", "Fig. 2: the root locus of the zeros, 6-pair truncation (Eq. 21) and exact")(minphase.fig2_step)
    STEPS.add("breakaway", "The breakaway points: the double roots of N(beta, k) = 0 (Sec. 2.2 (i)-(iii), "
              "Eqs. 22-23)")(minphase.breakaway_step)
    STEPS.add("minphase", "The minimum-phase condition on k (Sec. 2.2, Conclusions)")(minphase.minphase_step)
STEPS.add("passivity", "Passivity of G_yu/s_hat and the residues of Eqs. (26)-(27) (Sec. 2.3)",
          group=GROUP_PASSIVITY)(passivity.passivity_step)
STEPS.add("frequency", "The frequency response: Bode and Nyquist plots of the exact G_yu, the loop's margins "
          "(Sec. 2.3)", group=GROUP_PASSIVITY)(frequency.frequency_step)
STEPS.add("certified", "Certified enclosures (interval arithmetic, --certified)", needs=("breakaway",),
          certified=True, group=GROUP_ZEROS)(certified.certified_step)
# Sec. 2.4: the closed loop
with STEPS.group(GROUP_LOOP):
    STEPS.add("closedloop", f"The exact closed loop at k = {paper.K_SIM}, k_I = {paper.K_I}: poles, stability "
              "degree, high modes (Eqs. 28-30)")(closedloop.closedloop_step)
    STEPS.add("fig4", "Fig. 4: the root locus in k_I, exact and N-pair truncations (Sec. 2.4)")(closedloop.fig4_step)
    STEPS.add("design", f"The gain k_I = {paper.K_I} (Sec. 3): stability-degree optimum, exact and truncated")(
        closedloop.design_step)
    STEPS.add("baseline", "Baseline: integral control of the contact force through the joint torque "
              "(Eqs. 16-17)")(closedloop.baseline_step)
# Sec. 3: the simulations and the final values
with STEPS.group(GROUP_SIMULATION):
    simulation.register(STEPS)
    STEPS.add("final_values", "Final values of the Fig. 5 run (Sec. 3, after Eq. 31)")(simulation.final_values_step)
# Beyond the paper: real arms, only with --real-arms (or a real arm in --params); group "Beyond the paper: real arms"
realarms.register(STEPS)
# Beyond the paper, only with --robustness: registered last (group "Beyond the paper: robustness")
robustness.register(STEPS)
realloop.register(STEPS)
unilateral.register(STEPS)

#: seconds of the steps with their figures (a full report, the 2-core development machine, one lane and one BLAS
#: thread each): the runner's two lanes take the longest units first; the others count 0.5 s
EXPECTED_SECONDS = {"table1": 0.7, "fig2": 1.3, "breakaway": 0.6, "minphase": 1.6, "certified": 0.1,
                    "passivity": 0.7, "frequency": 1.9, "closedloop": 1.0, "fig4": 1.9, "design": 0.9,
                    "baseline": 0.8, "fig5": 1.0, "fig6": 1.0, "final_values": 0.2, "realarms_modes": 0.8,
                    "realarms_rigid": 1.7, "realarms_compliant": 4.9, "realarms_output": 4.0, "realarms_arms": 1.0,
                    "robustness": 2.8, "robust_inertia": 0.8, "robust_damping": 2.0, "robust_sensor": 1.8,
                    "robust_montecarlo": 1.2, "realloop_sampled": 1.9, "realloop_rate": 4.3,
                    "realloop_saturation": 1.4, "realloop_preload": 1.9, "realloop_unilateral": 2.0}
for _st in STEPS:
    _st.seconds = EXPECTED_SECONDS.get(_st.name, _st.seconds)
del _st
