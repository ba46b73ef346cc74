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
``robustness``, ``robust_inertia``, ``robust_damping``, ``robust_sensor``, ``robust_montecarlo``.
"""

from __future__ import annotations

import math

import numpy as np

from . import (
    figures,
    paper,
    steps_certified,
    steps_closedloop,
    steps_minphase,
    steps_passivity,
    steps_robustness,
    steps_simulate,
)
from .claims import numeric_claim
from .report import Plot, StepList, StepResult, Table
from .static import static_solution
from .tables import table1
from .transfer import G_lambda_u, G_tau_u, G_theta_u, G_yu

__all__ = ["STEPS"]

#: the ordered study; ``flexarm reproduce`` runs these
STEPS = StepList()

#: Eq. (31): y_d(t) = 1 - exp(-10 t) N, so y_d -> 1 N (the scenario of Fig. 5, an input, not a result)
_YD_FINAL = 1.0


def _kstr(k):
    return "-inf" if k == -math.inf else f"{k:g}"


# ---------------------------------------------------------------------------
@STEPS.add("arm", "The arm: parameters and derived epsilon, T (Sec. 3, Eq. 6)")
def arm_step(ctx):
    """The arm of the study, its derived quantities, and how it compares with the paper's."""
    a = ctx.arm
    rows = []
    units = {"rho": "kg/m", "length": "m", "EI": "N m^2", "hub_inertia": "kg m^2"}
    for key, unit in units.items():
        rows.append([key, unit, getattr(a, key), paper.ARM[key]])
    rows.append(["epsilon = I_h/(rho l^3)", "-", a.epsilon, None])
    rows.append(["T = sqrt(rho l^4/EI)", "s", a.T, None])
    same = ctx.is_paper_arm
    summary = (f"{a}. " + ("These are the parameters of the paper's simulation (Sec. 3): every printed value "
                           "applies." if same else
                           "This is not the paper's arm: printed values that depend on the arm are marked "
                           "'not applicable' and not compared; dimensionless results (Table 1, the breakaways) "
                           "do not depend on the arm and are still compared."))
    return StepResult(
        summary=summary,
        numbers={**a.to_dict(), "is_paper_arm": same},
        tables={"parameters": Table(["parameter", "unit", "this study", "paper (Sec. 3)"], rows,
                                    "Arm parameters and the derived dimensionless hub inertia and time scale")},
    )


# ---------------------------------------------------------------------------
@STEPS.add("table1", "Table 1: the zeros omega_alpha_n(k) = beta_n(k)^2 of G_yu")
def table1_step(ctx):
    """Each of the 72 printed entries of Table 1 against the exact root of Eq. (22) and the 6-pair truncation."""
    from .minphase import table1_revisited

    t = table1()
    rows_by_k = {r.parameter["k"]: r for r in t.rows}
    pairs = paper.FIG2_PAIRS
    trunc = {(e["k"], e["n"]): e for e in table1_revisited(pairs)}
    claims = []
    for cmp in t.comparisons:
        kval = -math.inf if cmp["k"] == "-inf" else cmp["k"]
        ks, n = _kstr(kval), cmp["n"]
        row = rows_by_k[kval]
        i = n - 1
        command = "flexarm table1" if cmp["computed_beta"] is not None else \
            f"flexarm roots output-zeros --k {ks} --count {len(paper.TABLE1[kval])}"
        ev = {"command": command, "figure": "roots_vs_k", "status": str(row.status[i])}
        absent = None
        if cmp["computed_beta"] is None:
            b = row.complex_beta[i]
            ev["complex_beta"] = [float(b.real), float(b.imag)]
            absent = (f"no real root: {cmp['reason'].split(' (')[0]}; the exact root is complex, "
                      f"beta = {b.real:.5f} {'+' if b.imag >= 0 else '-'} {abs(b.imag):.5f}j")
        tr = trunc[(cmp["k"], n)]
        ev["truncated_beta"] = tr["truncated_beta"]
        if cmp["verdict"] != "agrees":  # what the paper's 6-pair truncation (corrected Eq. 21) gives instead
            tb = "no real root" if tr["truncated_beta"] is None else f"beta = {tr['truncated_beta']:.5f}"
            ev["summary"] = (f"the {pairs}-pair truncation (corrected Eq. 21) gives {tb} here, which "
                             f"{'matches' if tr['truncated_matches_paper'] else 'does not match'} the printed value"
                             + ("" if tr["truncated_matches_paper"] else
                                ": the printed entry is neither the exact root nor the truncation's"))
        c = numeric_claim(
            f"table1.k={ks}.n={n}",
            f"omega_alpha{n}(k = {ks}) = {cmp['paper_beta']:.3f}^2: root {n} of Eq. (22)",
            "Table 1 (Eq. 22)", cmp["paper_beta"], cmp["computed_beta"],
            decimals=paper.TABLE1_DECIMALS, absent=absent, evidence=ev)
        # the verdict logic of flexarm.claims and of flexarm.tables must agree
        agrees = c.verdict == "agrees within printed precision"
        if agrees != (cmp["verdict"] == "agrees"):
            raise AssertionError(f"verdicts differ for {c.id}: claims {c.verdict!r}, table1 {cmp['verdict']!r}")
        claims.append(c)
    roots = []
    for r in t.rows:
        for i in range(len(r)):
            b = r.complex_beta[i]
            roots.append([_kstr(r.parameter["k"]), int(r.n[i]), None if not np.isfinite(r.beta[i]) else
                          float(r.beta[i]), None if not np.isfinite(r.omega[i]) else float(r.omega[i]),
                          str(r.status[i]), float(b.real), float(b.imag)])
    comparison = [[c["k"], c["n"], c["paper_beta"], c["computed_beta"], c["difference"], c["verdict"], c["reason"]]
                  for c in t.comparisons]
    nd = len(t.disagreements)
    truncation = [[e["k"], e["n"], e["paper_beta"], e["exact_beta"], e["truncated_beta"],
                   None if e["truncated_beta"] is None else e["truncated_beta"] - e["paper_beta"],
                   e["truncated_matches_paper"]] for e in trunc.values()]
    bad_tr = [e for e in trunc.values() if e["exact_verdict"] != "agrees"]
    n_tr = sum(e["truncated_matches_paper"] for e in trunc.values())
    summary = (f"{t.n_agree} of {len(t.comparisons)} printed entries agree with the exact roots of N(beta, k) = 0 "
               f"to the printed three decimals; {nd} disagree, all in the row k = 0.592: the exact equation has two "
               "simple roots near 3.927 there (not a double root: 0.592 < k_1* = 0.59272) and roots 3-6 have "
               "already merged and left the real axis (k_3* = 0.585799 < 0.592). The roots are dimensionless: they "
               f"do not depend on the arm. The paper's {pairs}-pair truncation (corrected Eq. 21) reproduces "
               f"{n_tr} of the 72 entries to three decimals; in the failing row it gives "
               + ", ".join("none" if e["truncated_beta"] is None else f"{e['truncated_beta']:.3f}" for e in bad_tr)
               + f" ({sum(e['truncated_matches_paper'] for e in bad_tr)} of {len(bad_tr)} match the printed digits): "
               "real roots where the exact ones are complex, since its pairs leave the axis only at larger k.")
    return StepResult(
        summary=summary,
        numbers={"entries": len(t.comparisons), "agree": t.n_agree, "disagree": nd, "truncation_pairs": pairs,
                 "truncation_agree": n_tr},
        tables={
            "comparison": Table(["k", "n", "paper_beta", "computed_beta", "difference", "verdict", "reason"],
                                comparison, "Every printed entry (beta to 3 decimals) against the exact root"),
            "roots": Table(["k", "n", "beta", "omega", "status", "beta_re", "beta_im"], roots,
                           "Exact roots beta_n(k) of Eq. (22), omega = beta^2; complex where roots have merged"),
            "truncation": Table(["k", "n", "paper_beta", "exact_beta", f"{pairs}-pair beta", f"{pairs}-pair - paper",
                                 f"{pairs}-pair rounds to paper"], truncation,
                                f"Table 1 revisited: every entry against the {pairs}-pair truncation (corrected "
                                "Eq. 21, exact a_n); exact_beta empty where the exact root is not real"),
        },
        figures={"roots_vs_k": Plot(figures.table1_figure(t, points=4000 if ctx.quick else 20_000),
                                    "Exact roots beta_n(k) of Eq. (22) (curve) with Table 1's printed entries "
                                    "(circles agree, crosses disagree) and the double roots at the clamped-pinned "
                                    "roots c_j (diamonds). (b), (c): at k = 0.592 roots 1, 2 are two simple roots, "
                                    "not a double one, and roots 3, 4 have merged and left the axis.")},
        claims=claims,
    )


# ---------------------------------------------------------------------------
# Sec. 2.2-2.3 (issue 3): the step functions live in steps_minphase / steps_passivity / steps_certified;
# registered here so that this file keeps the order of the report.
STEPS.add("fig2", "Fig. 2: the root locus of the zeros, 6-pair truncation (Eq. 21) and exact")(
    steps_minphase.fig2_step)
STEPS.add("breakaway", "The breakaway points: the double roots of N(beta, k) = 0 (Sec. 2.2 (i)-(iii), Eqs. 22-23)")(
    steps_minphase.breakaway_step)
STEPS.add("minphase", "The minimum-phase condition on k (Sec. 2.2, Conclusions)")(steps_minphase.minphase_step)
STEPS.add("passivity", "Passivity of G_yu/s_hat and the residues of Eqs. (26)-(27) (Sec. 2.3)")(
    steps_passivity.passivity_step)
STEPS.add("certified", "Certified enclosures (interval arithmetic, --certified)", needs=("breakaway",),
          certified=True)(steps_certified.certified_step)

# Sec. 2.4 and 3 (issue 4): the closed loop; step functions in steps_closedloop.
STEPS.add("closedloop", f"The exact closed loop at k = {paper.K_SIM}, k_I = {paper.K_I}: poles, stability degree, "
          "high modes (Eqs. 28-30)")(steps_closedloop.closedloop_step)
STEPS.add("fig4", "Fig. 4: the root locus in k_I, exact and N-pair truncations (Sec. 2.4)")(steps_closedloop.fig4_step)
STEPS.add("design", f"The gain k_I = {paper.K_I} (Sec. 3): stability-degree optimum, exact and truncated")(
    steps_closedloop.design_step)
STEPS.add("baseline", "Baseline: integral control of the contact force through the joint torque (Eqs. 16-17)")(
    steps_closedloop.baseline_step)
steps_simulate.register(STEPS)  # Sec. 3: fig5, fig6 (:mod:`.steps_simulate`)


# ---------------------------------------------------------------------------
@STEPS.add("final_values", "Final values of the Fig. 5 run (Sec. 3, after Eq. 31)")
def final_values_step(ctx):
    """The limits lambda, v_xx(0), theta, tau for y_d -> 1 N from the closed-form static solution.

    With integral action the loop settles (when it is stable) at y = y_d(inf);
    at rest y = lambda for every k (the root shear balances the tip force), so
    lambda -> y_d(inf), and the static solution gives the rest. Cross-check:
    the same limits from the exact transfer functions at s_hat = 1e-6.
    """
    arm = ctx.arm
    k = paper.K_SIM
    unit = static_solution(1.0, arm)
    lam = _YD_FINAL / unit.y(k)  # y is linear in lambda at rest
    sol = static_solution(lam, arm)
    computed = {"lambda": sol.lam, "vxx0": sol.vxx0, "theta": sol.theta, "tau": sol.tau}
    # independent route: closed-form transfer functions near s_hat = 0 (series branch of flexarm.special)
    s0 = 1e-6 / math.sqrt(max(1.0, arm.epsilon))  # keeps the O(eps s_hat^2) term of tau/u below 1e-12
    u_tf = _YD_FINAL / float(np.real(G_yu(k, arm)(s0)))
    tf = {"lambda": u_tf * float(np.real(G_lambda_u(arm)(s0))), "vxx0": u_tf / arm.EI,
          "theta": u_tf * float(np.real(G_theta_u(arm)(s0))), "tau": u_tf * float(np.real(G_tau_u(arm)(s0)))}
    rel = {n: abs(tf[n] - computed[n]) / abs(computed[n]) for n in computed}
    if max(rel.values()) > 1e-9:
        raise AssertionError(f"static solution and transfer functions disagree: {rel}")
    labels = {"lambda": ("lim lambda(t) = lim y(t) = 1 N", "N"),
              "vxx0": ("lim v_xx(0, t) = 0.157 1/m", "1/m"),
              "theta": ("lim theta(t) = 4.439e-2 rad", "rad"),
              "tau": ("lim tau(t) = 0.85 N m", "N m")}
    formulas = {"lambda": "y = lambda at rest for every k", "vxx0": "v_xx(0) = lambda l / EI",
                "theta": "theta = lambda l^2 / (3 EI)", "tau": "tau = u = lambda l (theta_ddot = 0)"}
    claims = []
    for name, (stmt, u) in labels.items():
        arm_dependent = name != "lambda"  # lambda -> y_d(inf) for any arm
        claims.append(numeric_claim(
            f"final.{name}", stmt, "Sec. 3, after Eq. (31)", paper.FINAL_VALUES[name], computed[name],
            applies=ctx.is_paper_arm or not arm_dependent,
            not_applicable_reason=f"the printed value is for the paper's arm; for this arm the static solution gives "
                                  f"{computed[name]:.6g} {u}",
            evidence={"command": "python -c \"from flexarm import static_solution; "
                                 "print(static_solution(1.0).to_dict())\"", "figure": "static_shape",
                      "summary": f"closed-form static solution, {formulas[name]}; the exact transfer functions at "
                                 f"s_hat = {s0:g} agree to {rel[name]:.1e}; assumes the closed loop settles "
                                 "(stability is the closed-loop step's subject)"}))
    rows = [[n, labels[n][1], computed[n], tf[n], paper.FINAL_VALUES[n] if (ctx.is_paper_arm or n == "lambda")
             else None] for n in computed]
    summary = (f"For y_d -> {_YD_FINAL:g} N and k = {k:g} on {arm.name}: lambda -> {sol.lam:.6g} N, "
               f"v_xx(0) -> {sol.vxx0:.6g} 1/m, theta -> {sol.theta:.6g} rad, tau -> {sol.tau:.6g} N m "
               "(closed-form static solution; the exact transfer functions near s_hat = 0 agree to "
               f"{max(rel.values()):.1e}).")
    return StepResult(
        summary=summary,
        numbers={**{f"{n}_final": v for n, v in computed.items()}, "y_d_final": _YD_FINAL, "k": k,
                 "max_relative_difference_static_vs_tf": max(rel.values())},
        tables={"final_values": Table(["quantity", "unit", "static solution", f"transfer functions at s_hat={s0:.1g}",
                                       "paper"], rows, "Final values of the Fig. 5 run")},
        figures={"static_shape": Plot(figures.static_shape_figure(sol),
                                       "The link at rest at the end of the Fig. 5 run: neutral axis w(x), "
                                       "rigid-body line x theta and elastic deflection v(x).")},
        claims=claims,
    )


# ---------------------------------------------------------------------------
# Beyond the paper (issue 7): the robustness steps, last, only with --robustness (:mod:`.steps_robustness`)
steps_robustness.register(STEPS)
