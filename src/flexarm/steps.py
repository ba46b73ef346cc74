"""The study of ``flexarm reproduce``: one step per table, figure or number of the paper.

Every step is a function ``step(ctx) -> StepResult`` registered in order in
:data:`STEPS` with ``@STEPS.add(name, title)``; it computes from the exact
model, reads the printed values from :mod:`flexarm.paper` (never retyped
here) and returns its numbers, tables, figures and claims. See
``docs/report.md`` for how to add a step.

Steps present (the analyses of the other modules join as they land):

``arm``           the arm and its derived epsilon, T (Eq. 6, Sec. 3)
``table1``        Table 1, every printed entry against the exact root (72 claims)
``breakaway``     the first double root of Eq. (22) and the order of the later ones (Sec. 2.2)
``final_values``  the final values of the Fig. 5 run (Sec. 3) from the static solution
"""

from __future__ import annotations

import math

import numpy as np

from . import figures, paper
from .claims import numeric_claim, qualitative_claim
from .report import Plot, StepList, StepResult, Table
from .roots import breakaway_values, clamped_pinned_roots
from .special import output_zero_function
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
    """Each of the 72 printed entries of Table 1 against the exact root of Eq. (22)."""
    t = table1()
    rows_by_k = {r.parameter["k"]: r for r in t.rows}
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
    summary = (f"{t.n_agree} of {len(t.comparisons)} printed entries agree with the exact roots of N(beta, k) = 0 "
               f"to the printed three decimals; {nd} disagree, all in the row k = 0.592: the exact equation has two "
               "simple roots near 3.927 there (not a double root: 0.592 < k_1* = 0.59272) and roots 3-6 have "
               "already merged and left the real axis (k_3* = 0.585799 < 0.592). The roots are dimensionless: they "
               "do not depend on the arm.")
    return StepResult(
        summary=summary,
        numbers={"entries": len(t.comparisons), "agree": t.n_agree, "disagree": nd},
        tables={
            "comparison": Table(["k", "n", "paper_beta", "computed_beta", "difference", "verdict", "reason"],
                                comparison, "Every printed entry (beta to 3 decimals) against the exact root"),
            "roots": Table(["k", "n", "beta", "omega", "status", "beta_re", "beta_im"], roots,
                           "Exact roots beta_n(k) of Eq. (22), omega = beta^2; complex where roots have merged"),
        },
        figures={"roots_vs_k": Plot(figures.table1_figure(t, points=4000 if ctx.quick else 20_000),
                                    "Exact roots beta_n(k) of Eq. (22) (curve) with Table 1's printed entries "
                                    "(circles agree, crosses disagree) and the double roots at the clamped-pinned "
                                    "roots c_j (diamonds). (b), (c): at k = 0.592 roots 1, 2 are two simple roots, "
                                    "not a double one, and roots 3, 4 have merged and left the axis.")},
        claims=claims,
    )


# ---------------------------------------------------------------------------
@STEPS.add("breakaway", "The first breakaway point: the double root of N(beta, k) = 0 (Sec. 2.2)")
def breakaway_step(ctx):
    """The printed first double root (beta, s_hat, k) and the claimed order of the later ones."""
    count = 15  # k_j* reaches 2 - sqrt 2 to rounding by j = 9
    c, g = breakaway_values(count)
    kj = np.concatenate([[-np.inf], -g[1:] / (1.0 - g[1:])])  # j = 0: c_0 = 0, g = 1, k = -inf
    c1 = float(clamped_pinned_roots(1).beta[0])
    if abs(c1 - c[1]) > 4 * np.finfo(float).eps * c1:
        raise AssertionError(f"breakaway_values c_1 = {c[1]!r} differs from clamped_pinned_roots {c1!r}")
    k1 = float(kj[1])
    # the double root: N = dN/dbeta = 0 at (c_1, k_1*) (scaled N, relative to its parts)
    F, dF = output_zero_function(np.array([c1]), k1, derivative=True)
    scale = float(np.abs(output_zero_function(np.array([c1]), 0.0)[0]))
    res_N, res_dN = abs(float(F[0])) / scale, abs(float(dF[0])) / scale
    if max(res_N, res_dN) > 1e-10:
        raise AssertionError(f"(c_1, k_1*) is not a double root: |N| = {res_N:.2e}, |dN/dbeta| = {res_dN:.2e}")
    pr = paper.FIRST_DOUBLE_ROOT
    lim = 2.0 - math.sqrt(2.0)
    odd = np.arange(1, len(c), 2)
    ev = {"figure": "first_double_root", "N_residual": res_N, "dN_residual": res_dN}
    claims = [
        numeric_claim("breakaway.beta", "the smallest real positive double root of N(beta, k) = 0 is beta = 3.921",
                      "Sec. 2.2 (i), Eq. (22)", pr["beta"], c1,
                      evidence={**ev, "command": "flexarm roots clamped-pinned --count 1",
                                "summary": "the exact double root is the first clamped-pinned root c_1 "
                                           "(tan c = tanh c), where g = P/Q is stationary"}),
        numeric_claim("breakaway.s_hat", "the first breakaway point is at s_hat = +-15.372j",
                      "Sec. 2.2 (i)", pr["s_hat"], c1 * c1,
                      evidence={**ev, "command": "flexarm roots clamped-pinned --count 1",
                                "summary": "s_hat = +-j c_1^2 (the omega column)"}),
        numeric_claim("breakaway.k", "the first double root occurs at k = 0.592", "Sec. 2.2 (i)", pr["k"], k1,
                      evidence={**ev, "command": "python -c \"from flexarm.roots import breakaway_values; "
                                                 "c, g = breakaway_values(1); print(-g[1] / (1 - g[1]))\"",
                                "summary": "k_1* = -g(c_1)/(1 - g(c_1)), g = P/Q"}),
    ]
    dk = np.diff(kj[odd])
    # differences of consecutive k_j* below 1e-13 are rounding noise (k_j* -> 2 - sqrt 2 super-exponentially)
    resolved = np.abs(dk) > 1e-13
    increasing = bool(resolved.any() and np.all(dk[resolved] > 0))
    nres = int(np.count_nonzero(resolved))
    claims.append(qualitative_claim(
        "breakaway.ordering", "a larger value of real positive double roots occurs at a larger value of k",
        "Sec. 2.2 (ii)", "k_j* increases with the double root beta = c_j",
        f"k_j* decreases: k_1* = {kj[1]:.7f}, k_3* = {kj[3]:.7f}, k_5* = {kj[5]:.8f}, ... -> 2 - sqrt 2 = {lim:.8f}",
        increasing,
        evidence={"figure": "first_double_root",
                  "command": "python -c \"from flexarm.roots import breakaway_values; c, g = breakaway_values(9); "
                             "print([-g[j] / (1 - g[j]) for j in (1, 3, 5, 7, 9)])\"",
                  "summary": f"of the first {len(odd)} double roots (odd j <= {odd[-1]}), the {nres} consecutive "
                             f"differences of k_j* that exceed rounding (1e-13) are all "
                             f"{'positive' if increasing else 'negative' if np.all(dk[resolved] < 0) else 'mixed'}: "
                             f"k_1* - k_3* = {kj[1] - kj[3]:.3e}; the later k_j* equal 2 - sqrt 2 to rounding, the "
                             "limit of Eq. (23) (sin b + cos b = -k/(1-k) has real roots iff k <= 2 - sqrt 2)"}))
    table = Table(["j", "c_j", "s_hat_j = c_j^2", "k_j*", "k_j* - (2 - sqrt 2)"],
                  [[int(j), float(c[j]), float(c[j] ** 2), float(kj[j]), float(kj[j] - lim)] for j in odd],
                  "Double roots of N(beta, k) = 0 with k < 1: beta = c_j (odd j), at k = k_j*")
    summary = (f"The first double root of Eq. (22) is exactly the first clamped-pinned root, beta = c_1 = {c1:.6f} "
               f"(s_hat = +-{c1 * c1:.6f}j), at k = k_1* = {k1:.7f} (|N|, |dN/dbeta| <= {max(res_N, res_dN):.1e} "
               f"there). The later double roots (odd j) occur at decreasing k, towards 2 - sqrt 2 = {lim:.7f}.")
    return StepResult(
        summary=summary,
        numbers={"beta_1": c1, "s_hat_1": c1 * c1, "k_1": k1, "k_limit": lim, "N_residual": res_N,
                 "dN_residual": res_dN, "double_roots_checked": int(len(odd))},
        tables={"double_roots": table},
        figures={"first_double_root": Plot(
            figures.breakaway_figure(count),
            "(a) The exact locus k(beta) of Eq. (22) peaks at the first clamped-pinned root c_1: that is the double "
            "root; the printed point (3.921, 0.592) is off it. (b) The later double roots occur at smaller k, "
            "decreasing to 2 - sqrt 2.")},
        claims=claims,
    )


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
