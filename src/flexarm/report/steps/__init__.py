"""The study of ``flexarm reproduce``: one step per table, figure or number of the paper.

Every step is a function ``step(ctx) -> StepResult`` registered in order in
:data:`STEPS` with ``@STEPS.add(name, title)``; it computes from the exact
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
``certified``     arb enclosures, with --certified (:mod:`.steps_certified`)
``closedloop``    exact closed-loop poles at the paper's k, k_I; high modes; "stable" (:mod:`.steps_closedloop`)
``fig4``          Fig. 4, the root locus in k_I, exact and truncated; "stable for all 0 < k_I < inf"
``design``        k_I = 7.533: the 2-pair stability-degree optimum (exact optimum in the evidence)
``baseline``      direct force feedback through G_lambda_tau (Eq. 16): RHP zeros, unstable for every k_I
``fig5``, ``fig6`` the simulations of Sec. 3: Figs. 5 and 6 and their claims (:mod:`.steps_simulate`)
``final_values``  the final values of the Fig. 5 run (Sec. 3) from the static solution

Beyond the paper, only with ``--robustness`` (``robustness=True``; :mod:`.steps_robustness`), registered last:
``robustness``, ``robust_inertia``, ``robust_damping``, ``robust_sensor``, ``robust_montecarlo``; then the real loop
(:mod:`.realloop`): ``realloop_sampled``, ``realloop_rate``, ``realloop_saturation``, ``realloop_preload``.
"""

from __future__ import annotations

from ... import paper
from ..step import StepList
from . import arm, certified, closedloop, minphase, passivity, realloop, robustness, simulation, table1

__all__ = ["STEPS"]

#: the ordered study; ``flexarm reproduce`` runs these
STEPS = StepList()

# Sec. 3 (the arm) and Sec. 2.2 (Table 1)
STEPS.add("arm", "The arm: parameters and derived epsilon, T (Sec. 3, Eq. 6)")(arm.arm_step)
STEPS.add("table1", "Table 1: the zeros omega_alpha_n(k) = beta_n(k)^2 of G_yu")(table1.table1_step)
# Sec. 2.2-2.3: the zeros, minimum phase, passivity
STEPS.add("fig2", "Fig. 2: the root locus of the zeros, 6-pair truncation (Eq. 21) and exact")(minphase.fig2_step)
STEPS.add("breakaway", "The breakaway points: the double roots of N(beta, k) = 0 (Sec. 2.2 (i)-(iii), Eqs. 22-23)")(
    minphase.breakaway_step)
STEPS.add("minphase", "The minimum-phase condition on k (Sec. 2.2, Conclusions)")(minphase.minphase_step)
STEPS.add("passivity", "Passivity of G_yu/s_hat and the residues of Eqs. (26)-(27) (Sec. 2.3)")(
    passivity.passivity_step)
STEPS.add("certified", "Certified enclosures (interval arithmetic, --certified)", needs=("breakaway",),
          certified=True)(certified.certified_step)
# Sec. 2.4: the closed loop
STEPS.add("closedloop", f"The exact closed loop at k = {paper.K_SIM}, k_I = {paper.K_I}: poles, stability degree, "
          "high modes (Eqs. 28-30)")(closedloop.closedloop_step)
STEPS.add("fig4", "Fig. 4: the root locus in k_I, exact and N-pair truncations (Sec. 2.4)")(closedloop.fig4_step)
STEPS.add("design", f"The gain k_I = {paper.K_I} (Sec. 3): stability-degree optimum, exact and truncated")(
    closedloop.design_step)
STEPS.add("baseline", "Baseline: integral control of the contact force through the joint torque (Eqs. 16-17)")(
    closedloop.baseline_step)
# Sec. 3: the simulations and the final values
simulation.register(STEPS)
STEPS.add("final_values", "Final values of the Fig. 5 run (Sec. 3, after Eq. 31)")(simulation.final_values_step)
# Beyond the paper, only with --robustness: registered last
robustness.register(STEPS)
realloop.register(STEPS)
