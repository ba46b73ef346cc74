"""The simulations of Sec. 3 in the report: Fig. 5 (force regulation) and Fig. 6 (disturbance rejection).

Two steps, registered from :mod:`flexarm.report.steps` by :func:`register` (after the analyses of
Sec. 2, before ``final_values``):

``fig5``  the response to y_d = 1 - exp(-10 t) (Eq. 31): the exact modal engine with its
          per-signal error estimate, the paper's N-pair products (Eq. 25) for N = 1..9, the
          finite-element engine as an independent check; the final values of Sec. 3 from the
          simulation (claims ``fig5.final.*``, beside the static ``final.*``), "hardly discernible
          since N >= 4" per signal, "quick response and high accuracy with internal stability",
          and whether the tip stays on the surface.
``fig6``  the joint-angle offset Delta theta = theta(0) - theta_ss = -0.2 rad under the three
          readings of ``docs/simulation.md`` §6 (``input-step``, ``bumpless``, ``smooth``): "the
          disturbance rejection is achieved successfully", the reading of the offset as a
          disturbance entering the plant (Fig. 3), and contact.

Every simulation runs on the arm of the study; the printed values apply only to the paper's arm
(``ctx.is_paper_arm``), the structural claims (the hub inertia cancels; contact) to every arm.
The numbers quoted in the comments are for the paper's arm.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from ... import paper
from ...model.static import static_solution
from ...model.transfer import G_lambda_u, G_tau_u, G_theta_u, G_yu
from .. import figures
from ..claims import numeric_claim, qualitative_claim
from ..step import Plot, StepResult, Table

__all__ = ["DISCERNIBLE", "PRODUCT_NMAX", "fig5_step", "fig6_step", "register"]

#: "hardly discernible": the largest difference over the run below 1 % of the signal's full scale, about the
#: width of a line in a printed figure panel (1 pt on a panel 2 in high is 0.7 %)
DISCERNIBLE = 0.01
#: the products N = FIG5_DISCERNIBLE_N .. PRODUCT_NMAX are held against the exact response and each other
#: (the paper does not say how far it went)
PRODUCT_NMAX = 8
#: a transient has "died out" when its size at the end of the run is below this fraction of its largest size
_RETURNED = 1e-3

#: the signals of the panels of Figs. 5 and 6: key, unit, label
_PANEL_SIGNALS = (("lambda", "N", "lambda"), ("u", "N m", "EI v_xx(0,t)"), ("tau", "N m", "tau"),
                  ("theta", "rad", "theta"))
_FINAL = {"lambda": ("lambda(t)", "N"), "vxx0": ("v_xx(0, t)", "1/m"), "theta": ("theta(t)", "rad"),
          "tau": ("tau(t)", "N m")}


def register(steps) -> None:
    """Append the steps ``fig5`` and ``fig6`` to ``steps`` (a :class:`~flexarm.report.StepList`)."""
    steps.add("fig5", "Fig. 5: contact-force regulation, y_d = 1 - exp(-10 t) (Sec. 3, Eq. 31)")(fig5_step)
    steps.add("fig6", "Fig. 6: disturbance rejection after a joint-angle offset (Sec. 3, Fig. 3)")(fig6_step)


def _resolution(ctx) -> dict:
    """Modes, FE mesh and output step: the error estimates in the step show these are converged for plotting."""
    return {"modes": 64 if ctx.quick else 128, "elements": 16 if ctx.quick else 32,
            "dt": 1e-3 if ctx.quick else 5e-4}


def _maxdiff(a, b, key) -> float:
    return float(np.max(np.abs(np.asarray(a[key]) - np.asarray(b[key]))))


def _f(v, fmt=".4g", unit=""):
    return "-" if v is None else f"{v:{fmt}}{unit}"


def _csv_table(columns: dict, caption: str) -> Table:
    """A long time series as a CSV-only table (rows built with numpy, not element by element)."""
    data = np.column_stack([np.asarray(v, dtype=float) for v in columns.values()])
    return Table(list(columns), data.tolist(), caption, in_json=False)


def _series_columns(res) -> dict:
    """The signals of a result as CSV columns with units."""
    from ...simulate import SIGNALS

    cols = {"t [s]": res.t}
    for key, unit, _ in SIGNALS:
        cols[f"{key} [{unit}]"] = res[key]
    return cols


# ---------------------------------------------------------------------------
def fig5_step(ctx):
    """Fig. 5 from the exact modal engine, the paper's N-pair products and the FE engine, with the claims of Sec. 3."""
    from ...model.roots import force_zero_roots
    from ...simulate import simulate
    from ...simulate.metrics import step_metrics
    from ...simulate.scenarios import fig5

    arm, res = ctx.arm, _resolution(ctx)
    N, E, dt = res["modes"], res["elements"], res["dt"]
    case = {**fig5(), "arm": arm, "dt": dt}
    t_end = case["t_end"]
    exact = simulate(**case, modes=N)  # with the error estimate: N/2, N, 2N modes
    keys = [k for k, _, _ in _PANEL_SIGNALS]
    label = {k: lab for k, _, lab in _PANEL_SIGNALS}
    unit = {k: u for k, u, _ in _PANEL_SIGNALS}
    scale = {k: float(np.max(np.abs(exact[k]))) or 1.0 for k in keys}
    n0 = paper.FIG5_DISCERNIBLE_N
    products = {n: simulate(**case, method="product", modes=n, estimate_error=False)
                for n in range(1, PRODUCT_NMAX + 2)}
    fem = simulate(**case, method="fem", elements=E)  # with its own estimate (E/4, E/2, E)
    # the output grid: linear interpolation between the samples against a 10x finer grid, over the start-up
    # where the signals vary fastest (the high modes decay at >= the stability degree afterwards)
    t_fine = min(0.25, t_end)
    fine = simulate(**{**case, "t_end": t_fine, "dt": dt / 10}, modes=N, estimate_error=False)
    grid = {k: float(np.max(np.abs(np.interp(fine.t, exact.t, exact[k]) - fine[k]))) for k in keys}
    sigma = float(exact.info["stability_degree"])
    settled, t_long = None, None
    if sigma > 0:  # run on until e^-40 of the slowest transient is left: the limits of Sec. 3
        t_long = max(t_end, math.ceil(2 * 40.0 / sigma) / 2)
        settled = simulate(**{**case, "t_end": t_long, "dt": t_long / 2000}, modes=N, estimate_error=False)
    static = exact.static or {}
    est = exact.error_estimate or {}
    fest = fem.error_estimate or {}

    # differences of the paper's products to the exact response and to each other
    p_exact = {k: {n: _maxdiff(p, exact, k) for n, p in products.items() if n <= PRODUCT_NMAX} for k in keys}
    p_step = {k: {n: _maxdiff(products[n], products[n + 1], k) for n in range(1, PRODUCT_NMAX + 1)} for k in keys}
    claimed = range(n0, PRODUCT_NMAX + 1)
    p_spread = {k: max(_maxdiff(products[a], products[b], k) for a, b in itertools.combinations(claimed, 2))
                for k in keys}
    fe_diff = {k: _maxdiff(fem, exact, k) for k in keys}

    claims = []
    # --- the final values of Sec. 3, from the simulation (the static solution is step final_values)
    for name, (sym, u) in _FINAL.items():
        val = None if settled is None else settled.final[name]
        st = static.get(name)
        arm_dependent = name != "lambda"
        ev = {"figure": "panels", "static_claim": f"final.{name}", "command": f"flexarm simulate --t-end "
              f"{_f(t_long, 'g')} --json", "t": t_long, "static_value": st,
              "value_at_end_of_fig5": exact.final[name]}
        if val is not None:
            ev["summary"] = (f"the simulated response (modal engine, N = {N}) at t = {t_long:g} s, where "
                             f"e^(-sigma t) = {math.exp(-sigma * t_long):.1e} of the slowest transient is left, equals "
                             f"the static solution of claim final.{name} ({st:.6g} {u}) to {abs(val - st):.1e}; at "
                             f"t = {t_end:g} s (the end of Fig. 5) it is {exact.final[name]:.6g} {u}")
        claims.append(numeric_claim(
            f"fig5.final.{name}", f"lim {sym} = {paper.FINAL_VALUES[name]:g} {u}, reached by the simulated response",
            "Sec. 3, after Eq. (31); Fig. 5", paper.FINAL_VALUES[name], val,
            applies=ctx.is_paper_arm or not arm_dependent,
            absent="the closed loop is not asymptotically stable here, so the response has no limit",
            not_applicable_reason=f"the printed value is for the paper's arm; for this arm the simulation gives "
                                  f"{_f(val, '.6g')} {u} (static solution {_f(st, '.6g')} {u})",
            evidence=ev))

    # --- "hardly discernible since N >= 4", per signal
    verdicts = {}
    for k in keys:
        worst_n = max(claimed, key=lambda n: p_exact[k][n])
        worst, spread = p_exact[k][worst_n], p_spread[k]
        ok = worst <= DISCERNIBLE * scale[k] and spread <= DISCERNIBLE * scale[k]
        verdicts[k] = ok
        text = (f"{'holds' if ok else 'does not hold'} for {label[k]}: the products with N = {n0}..{PRODUCT_NMAX} "
                f"differ from the exact response by up to {worst:.2e} {unit[k]} ({worst / scale[k]:.2%} of full scale "
                f"{scale[k]:.4g} {unit[k]}, at N = {worst_n}; N = {n0}: {p_exact[k][n0]:.2e}) and from each other by "
                f"up to {spread:.2e} {unit[k]} ({spread / scale[k]:.2%}); threshold {DISCERNIBLE:.0%} of full scale")
        claims.append(qualitative_claim(
            f"fig5.discernible.{k}", f"the simulation results of Fig. 5 are hardly discernible since N >= {n0}: "
            f"{label[k]}", "Sec. 3; Fig. 5", f"hardly discernible for N >= {n0}", text, ok,
            applies=ctx.is_paper_arm,
            not_applicable_reason=f"the claim is about the paper's Fig. 5; for this arm: {text}",
            evidence={"figure": "panels", "table": "products",
                      "command": f"flexarm simulate --method product --modes {n0} --json",
                      "summary": f"{text}. The exact curve is converged far below that: modal N = {N} -> {2 * N} "
                                 f"changes {label[k]} by {est[k]['max_abs_change']:.1e} {unit[k]}, the FE engine "
                                 f"(E = {E}, independent of the transfer functions) differs by {fe_diff[k]:.1e}",
                      "threshold_relative": DISCERNIBLE, "full_scale": scale[k],
                      "product_vs_exact": {str(n): v for n, v in p_exact[k].items()},
                      "product_vs_next": {str(n): v for n, v in p_step[k].items()},
                      "spread_for_claimed_N": spread}))

    # --- "quick response and high accuracy with internal stability", and contact
    m = exact.metrics
    lam_f = static.get("lambda", float(exact.y_d[-1]))
    yd_settle = step_metrics(exact.t, exact.y_d, final=lam_f, initial=0.0)["settling_time"]
    settle = m.get("settling_time")
    sse = None if settled is None else settled.final["lambda"] - lam_f
    track = (float(np.max(np.abs(exact.lam - exact.y_d)[exact.t >= settle])) if settle is not None else None)
    c = exact.contact
    lost_text = (f"lambda(t) < 0 from t = {c['first_time'] * 1e3:.1f} ms for {c['time_negative'] * 1e3:.1f} ms "
                 f"(min {c['min_lambda']:.4f} N at {c['min_time'] * 1e3:.1f} ms)" if c["lost"] else
                 f"lambda(t) >= 0 throughout (min {c['min_lambda']:.4g} N)")
    perf_ok = sigma > 0 and settle is not None and sse is not None and abs(sse) <= 1e-6 * scale["lambda"]
    perf = (f"{'holds' if perf_ok else 'does not hold'} in the linear model: rise time {_f(m.get('rise_time'), '.3f')} "
            f"s, 2 % settling time {_f(settle, '.3f')} s (the reference y_d itself settles in "
            f"{_f(yd_settle, '.3f')} s), "
            f"overshoot {_f(m.get('overshoot_percent'), '.2f')} %, peak |tau| {m['peak_torque']:.4f} N m at "
            f"{m['peak_torque_time']:.3f} s, |lambda - y_d| <= {_f(track, '.1e')} N after settling, steady-state "
            f"error {_f(sse, '.1e')} N at t = {_f(t_long, 'g')} s, stability degree {sigma:.4g} 1/s (every closed-loop "
            f"pole in Re s <= -{sigma:.4g} 1/s); but {lost_text}: the tip would leave the surface (claim fig5.contact)")
    claims.append(qualitative_claim(
        "fig5.performance", "the tracking of a desired contact force trajectory promises both quick response and high "
        "accuracy with internal stability", "Sec. 3; Fig. 5", "quick response, high accuracy, internal stability",
        perf, perf_ok, applies=ctx.is_paper_arm,
        not_applicable_reason=f"the claim is about the paper's Fig. 5; for this arm: {perf}",
        evidence={"figure": "panels", "command": "flexarm simulate --json",
                  "summary": "internal stability: the closed-loop poles (roots of Eq. 29 with the N-mode G_yu, "
                             "certified complete) all lie left of -sigma; high accuracy: integral action, zero "
                             "steady-state error at the simulated limit; quick: settled within the run. The metrics "
                             f"are from the exact response on a {1e-3 / dt:g} kHz grid", "metrics": m,
                  "stability_degree": sigma, "reference_settling_time": yd_settle, "steady_state_error": sse,
                  "tracking_error_after_settling": track, "contact": c}))
    pc, fc = products[n0].contact, fem.contact
    a1 = float(force_zero_roots(1).beta[0])  # G_lambda_u has the real zeros s_hat = +-2 a_n^2 (transfer.zero_z)
    contact_text = (f"{'holds' if not c['lost'] else 'does not hold'}: {lost_text} in the exact response (converged: "
                    f"N -> 2N changes lambda by {est['lambda']['max_abs_change']:.1e} N); the paper's own N = {n0} "
                    f"product: min {pc['min_lambda']:.4f} N, FE (E = {E}): min {fc['min_lambda']:.4f} N")
    claims.append(qualitative_claim(
        "fig5.contact", "the tip stays on the surface during the force regulation of Fig. 5 (lambda(t) >= 0), as the "
        "constrained model assumes", "Sec. 2, Eqs. (3)-(4) (tip pinned); Fig. 5(a)",
        "lambda(t) >= 0 (permanent contact assumed)", contact_text, not c["lost"],
        evidence={"figure": "panels", "command": "flexarm simulate --json   # \"contact\", and the CLI warning",
                  "summary": "the contact force is a non-minimum-phase output of the root moment: G_lambda_u has "
                             f"the real zeros s_hat = +-2 a_n^2, the first in the right half-plane at s = 2 a_1^2/T = "
                             f"{2 * a1**2 / arm.T:.1f} 1/s, so with y_d rising from 0 lambda first moves the wrong "
                             "way. A real arm would lift off; the linear model (tip pinned) cannot say what happens "
                             "then",
                  "exact": c, "product": pc, "fem": fc}))

    # --- tables, figures, numbers
    p_rows = [[n] + [p_exact[k][n] for k in keys] + [p_step[k][n] for k in keys] + [products[n].contact["min_lambda"]]
              for n in range(1, PRODUCT_NMAX + 1)]
    p_cols = (["N"] + [f"|product - exact| {label[k]} [{unit[k]}]" for k in keys]
              + [f"|product_N - product_N+1| {label[k]} [{unit[k]}]" for k in keys] + ["min lambda [N]"])
    e_rows = [[f"modal, N = {N}: change N -> 2N (error estimate)"] + [est[k]["max_abs_change"] for k in keys],
              [f"modal, N = {N // 2} -> {N}"] + [_estimate_prev(exact, k) for k in keys],
              [f"FE, E = {E}: max |FE - modal| (the FE gets y_d sampled at dt, linear in between: the u and theta "
               "parts scale like dt^2)"] + [fe_diff[k] for k in keys],
              [f"FE, E = {E // 2} -> {E} (FE error estimate)"] + [fest[k]["max_abs_change"] for k in keys],
              [f"output grid dt = {dt:g} s: linear interpolation vs dt/10 (0..{t_fine:g} s)"] + [grid[k] for k in keys],
              [f"product N = {n0}: max |product - modal|"] + [p_exact[k][n0] for k in keys],
              ["full scale max |signal|"] + [scale[k] for k in keys]]
    e_cols = ["check"] + [f"{label[k]} [{unit[k]}]" for k in keys]
    metric_rows = [["rise time (10-90 %)", m.get("rise_time"), "s"], ["2 % settling time", settle, "s"],
                   ["2 % settling time of y_d itself", yd_settle, "s"],
                   ["overshoot", m.get("overshoot_percent"), "%"], ["peak |tau|", m["peak_torque"], "N m"],
                   ["time of peak |tau|", m["peak_torque_time"], "s"],
                   ["max |lambda - y_d| after settling", track, "N"],
                   ["steady-state error at t_long", sse, "N"], ["stability degree", sigma, "1/s"],
                   ["min lambda", c["min_lambda"], "N"], ["time of min lambda", c["min_time"], "s"],
                   ["lambda < 0 for", c.get("time_negative", 0.0), "s"]]
    models = {"t [s]": exact.t}
    for name, r in (("product N=1", products[1]), (f"product N={n0}", products[n0]), (f"FE E={E}", fem)):
        for k in keys:
            models[f"{k} {name} [{unit[k]}]"] = r[k]
    vals = {n: settled.final[n] if settled is not None else None for n in _FINAL}
    engines = (f"in every engine (the paper's N = {n0} product and the FE too)"
               if c["lost"] and pc["lost"] and fc["lost"] else
               f"(product N = {n0}: {'lost' if pc['lost'] else 'kept'}, FE: {'lost' if fc['lost'] else 'kept'})")
    summary = (f"The exact closed loop (modal engine, N = {N} modes, {exact.t.size} samples at dt = {dt:g} s, "
               f"k = {exact.k:g}, k_I = {exact.ki:g}) on {arm.name}: lambda rises in {_f(m.get('rise_time'), '.3f')} "
               f"s, settles (2 %) in {_f(settle, '.3f')} s with {_f(m.get('overshoot_percent'), '.2f')} % "
               f"overshoot, peak |tau| {m['peak_torque']:.4f} N m; stability degree {sigma:.4g} 1/s. Its own error "
               f"estimate (N -> 2N) is {est['lambda']['max_abs_change']:.1e} N (lambda), "
               f"{est['tau']['max_abs_change']:.1e} N m (tau), {est['theta']['max_abs_change']:.1e} rad (theta); the "
               f"FE engine (E = {E}) agrees to {fe_diff['lambda']:.1e} N, {fe_diff['tau']:.1e} N m, "
               f"{fe_diff['theta']:.1e} rad. Simulated limits (t = {_f(t_long, 'g')} s): lambda "
               f"{_f(vals['lambda'], '.6g')} N, v_xx(0) {_f(vals['vxx0'], '.6g')} 1/m, theta "
               f"{_f(vals['theta'], '.6g')} rad, tau {_f(vals['tau'], '.6g')} N m. The paper's products for N >= {n0} "
               f"are within {DISCERNIBLE:.0%} of full scale for "
               f"{', '.join(label[k] for k in keys if verdicts[k]) or 'no signal'}, not for "
               f"{', '.join(label[k] for k in keys if not verdicts[k]) or 'none'}. Finding: {lost_text} {engines}"
               + (" -- the tip would leave the surface, which the model (tip pinned) excludes." if c["lost"] else "."))
    return StepResult(
        summary=summary,
        numbers={"modes": N, "elements": E, "dt": dt, "t_end": t_end, "samples": int(exact.t.size),
                 "metrics": m, "stability_degree": sigma, "reference_settling_time": yd_settle,
                 "steady_state_error": sse, "t_long": t_long, "final_simulated": vals, "final_at_t_end": exact.final,
                 "static": static, "contact": c, "full_scale": scale, "error_estimate": est,
                 "fem_error_estimate": fest, "fem_minus_modal": fe_diff, "grid_interpolation_error": grid,
                 "product_minus_exact": {k: {str(n): v for n, v in p_exact[k].items()} for k in keys},
                 "product_step": {k: {str(n): v for n, v in p_step[k].items()} for k in keys},
                 "product_spread_claimed_N": p_spread, "discernible_threshold": DISCERNIBLE,
                 "discernible": verdicts, "product_contact": {str(n): p.contact for n, p in products.items()},
                 "fem_contact": fc, "warnings": exact.warnings},
        tables={"metrics": Table(["quantity", "value", "unit"], metric_rows,
                                 "Performance of the exact Fig. 5 response (lambda against y_d)"),
                "products": Table(p_cols, p_rows, "The paper's N-pair products (Eq. 25) against the exact response: "
                                                  f"largest differences over 0..{t_end:g} s"),
                "engines": Table(e_cols, e_rows, "Accuracy of the exact curves: the engines' error estimates, the "
                                                 "independent FE engine, the output grid (largest over the run)"),
                "series": _csv_table(_series_columns(exact), f"Exact Fig. 5 response (modal, N = {N})"),
                "series_models": _csv_table(models, f"The paper's products N = 1, {n0} and the FE engine (E = {E}) "
                                                    "on the same grid")},
        figures={
            "panels": Plot(figures.fig5_figure(exact, {1: products[1], n0: products[n0]},
                                               label=f"exact (modal, N = {N})"),
                           f"Fig. 5 recomputed: (a) lambda and y_d, (b) tau and EI v_xx(0,t), (c) theta; exact "
                           f"response (modal, N = {N}, converged to {est['lambda']['max_abs_change']:.0e} N, "
                           f"{est['tau']['max_abs_change']:.0e} N m, {est['theta']['max_abs_change']:.0e} rad) with "
                           f"the paper's products N = 1 and N = {n0}. lambda dips to {c['min_lambda']:.3f} N at "
                           f"{c['min_time'] * 1e3:.0f} ms. The differences of the products for every N are in the "
                           "table 'products'.")},
        claims=claims,
    )


def _estimate_prev(res, key):
    """The change N/2 -> N is not stored; the observed order gives it back from N -> 2N."""
    e = (res.error_estimate or {}).get(key, {})
    p = e.get("observed_order")
    return None if p is None else e["max_abs_change"] * 2.0**p


# ---------------------------------------------------------------------------
def fig6_step(ctx):
    """Fig. 6 under the three readings of the offset, with the claims of Sec. 3 on disturbance rejection."""
    from ...model.arm import Arm
    from ...model.static import static_solution
    from ...simulate import READINGS, simulate
    from ...simulate.scenarios import FIG6_READING, fig6

    arm, res = ctx.arm, _resolution(ctx)
    N, dt, E = res["modes"], res["dt"], 16
    dth = paper.FIG6_DELTA_THETA
    runs = {r: simulate(**fig6(r), arm=arm, modes=N, dt=dt) for r in READINGS}
    t_end = float(runs[FIG6_READING].t[-1])
    lam_ss = fig6()["steady_lambda"]
    ss = static_solution(lam_ss, arm)
    theta_per_newton = static_solution(1.0, arm).theta
    lam0 = (ss.theta + dth) / theta_per_newton  # (theta_ss + dth) phi(x) is the static shape of this tip force
    U = 3 * arm.EI * dth / arm.length  # root moment of dth phi(x): phi = (3 EI/l) w_s
    steady = {"lambda": ss.lam, "u": ss.u, "theta": ss.theta, "tau": ss.tau}
    step_ns = (16, 64, 256)
    step_runs = figures.fig6_input_step_runs(arm=arm, modes=step_ns)
    fe_step = simulate(**fig6("input-step"), arm=arm, method="fem", elements=E, dt=dt, estimate_error=False)
    fe_bump = simulate(**fig6("bumpless"), arm=arm, method="fem", elements=E, dt=dt, estimate_error=False)
    # the printed relation weights the disturbance with I_h; in the loop of Eq. (19) I_h cancels
    ih_runs, ih_fe = {}, {}
    for f in (0.1, 10.0):
        other = Arm(arm.rho, arm.length, arm.EI, arm.hub_inertia * f, name=f"{arm.name}, I_h x {f:g}")
        ih_runs[f] = simulate(**fig6(FIG6_READING), arm=other, modes=N, dt=dt, estimate_error=False)
        ih_fe[f] = simulate(**fig6("bumpless"), arm=other, method="fem", elements=E, dt=dt, estimate_error=False)
    base = runs[FIG6_READING]
    ih_diff = max(max(_maxdiff(r, base, k) for k in ("lambda", "u", "theta")) for r in ih_runs.values())
    ih_diff_fe = max(max(_maxdiff(r, fe_bump, k) for k in ("lambda", "u", "theta")) for r in ih_fe.values())
    ih_tau = _maxdiff(ih_runs[10.0], base, "tau")
    ih_independent = max(ih_diff, ih_diff_fe) <= 1e-9 * max(abs(lam0), abs(U), 1.0)
    differ = {k: _maxdiff(runs["bumpless"], runs["smooth"], k) for k in ("theta", "u", "lambda")}
    readings_differ = differ["theta"] > DISCERNIBLE * abs(dth)

    rows, back, conv = [], {}, {}
    for r, x in runs.items():
        e = x.error_estimate or {}
        conv[r] = {k: bool(e.get(k, {}).get("converging", True)) for k in ("lambda", "u", "tau", "theta")}
        back[r] = {}
        for k in ("lambda", "u", "theta", "tau"):
            dev = np.abs(x[k] - steady[k])
            back[r][k] = {"end": float(dev[-1]), "max": float(dev.max()),
                          "ratio": float(dev[-1] / dev.max()) if dev.max() > 0 else 0.0}
        rows.append([r, float(x.lam[0]), x.contact["min_lambda"], x.contact["min_time"], float(x.theta[0]),
                     back[r]["theta"]["end"], back[r]["u"]["end"], back[r]["lambda"]["end"], conv[r]["lambda"],
                     conv[r]["tau"], x.contact["lost"]])
    sigma = min(float(x.info["stability_degree"]) for x in runs.values())
    checked = [(r, k) for r in runs for k in ("lambda", "u", "theta") if conv[r][k]]
    not_functions = [(r, k) for r in runs for k in ("lambda", "u", "theta", "tau") if not conv[r][k]]
    worst = max(checked, key=lambda rk: back[rk[0]][rk[1]]["ratio"])
    returned = sigma > 0 and all(back[r][k]["ratio"] <= _RETURNED for r, k in checked)
    step_min = {n: float(x.lam.min()) for n, x in step_runs.items()}
    step_at = {n: float(np.interp(0.1, x.t, x.lam)) for n, x in step_runs.items()}
    step_text = (f"{', '.join(f'{v:.0f}' for v in step_min.values())} N for N = "
                  f"{', '.join(map(str, step_ns))}")
    lam0_text = (f"the perturbed shape (theta_ss + Delta theta) phi(x) is the static shape of lambda_0 = "
                 f"3 EI (theta_ss + Delta theta)/l^2 = {lam0:.4f} N (FE, E = {E}: lambda(0) = {fe_step.lam[0]:.4f} N)")
    lost_all = all(x.contact["lost"] for x in runs.values())
    contact_text = (f"{'does not hold' if lost_all else 'holds only partly'}: {lam0_text}; bumpless lambda(0) = "
                    f"{runs['bumpless'].lam[0]:.4f} N (min {runs['bumpless'].contact['min_lambda']:.3f} N), smooth "
                    f"lambda(0) = {runs['smooth'].lam[0]:.3f} N; the input-step reading's truncations reach min lambda "
                    + ", ".join(f"{v:.0f} N (N = {n})" for n, v in step_min.items()))
    n_lost = sum(x.contact["lost"] for x in runs.values())

    claims = []
    back_text = (f"every reading returns to the steady state within the {t_end:g} s of Fig. 6" if returned else
                 f"the transients decay (stability degree {sigma:.4g} 1/s) but are not below {_RETURNED:g} of their "
                 f"largest size by t = {t_end:g} s in every reading")
    rej = (f"{'holds' if returned else 'does not hold'} in the linear model: {back_text} (stability degree "
           f"{sigma:.4g} 1/s); at t = {t_end:g} s |theta - theta_ss| <= "
           f"{max(back[r]['theta']['end'] for r in runs):.1e} rad (of {abs(dth):g}), |u - u_ss| <= "
           f"{max(back[r]['u']['end'] for r in runs):.1e} N m, |lambda - lambda_ss| <= "
           f"{max(back[r]['lambda']['end'] for r in runs if conv[r]['lambda']):.1e} N "
           f"({', '.join(r for r in runs if conv[r]['lambda'])}); but contact is lost at t = 0 in "
           f"{'every' if lost_all else str(n_lost) + ' of 3'} reading ({lam0_text}), and under the input-step reading "
           f"lambda(t) is not a function (no limit as N grows: min lambda {step_text})")
    claims.append(qualitative_claim(
        "fig6.rejection", f"the disturbance rejection is achieved successfully (Fig. 6: Delta theta = theta(0) - "
        f"{paper.FINAL_VALUES['theta']:g} = {dth:g} rad)", "Sec. 3; Fig. 6", "disturbance rejected successfully",
        rej, returned, applies=ctx.is_paper_arm,
        not_applicable_reason=f"the claim is about the paper's Fig. 6; for this arm: {rej}",
        evidence={"figure": "panels", "command": f"flexarm simulate --disturbance-theta {dth:g} --perturbation smooth",
                  "summary": f"all three readings of the offset (docs/simulation.md section 6) simulated with N = {N} "
                             f"modes: a transient counts as gone when its size at t = {t_end:g} s is below "
                             f"{_RETURNED:g} of its largest (worst: {worst[0]} {worst[1]}, "
                             f"{back[worst[0]][worst[1]]['ratio']:.1e}); signals that do not converge with N (not "
                             f"functions of t: {', '.join(f'{r} {k}' for r, k in not_functions)}) are not judged",
                  "return_to_steady_state": back, "converging": conv, "input_step_min_lambda": step_min}))

    dist_ok = (not ih_independent) and not readings_differ
    dist = (f"{'holds' if dist_ok else 'does not hold as derived'}: Eq. (19) uses the measured theta_ddot, so in "
            "Eq. (5) I_h theta_ddot cancels (initial values included) and leaves u = EI v_xx(0,t): no hub dynamics "
            "remain, theta(0) = w_x(0,0) enters only as part of the initial beam shape. Computed: lambda, u, theta "
            f"do not change when I_h is multiplied by 0.1 or 10 (max difference {ih_diff:.1e}, FE {ih_diff_fe:.1e}; "
            f"only tau = I_h theta_ddot + u changes, by {ih_tau:.3g} N m), whereas the printed relation scales the "
            "disturbance with I_h; and the response depends on which shape carries the offset: with the same Delta "
            f"theta the bumpless and smooth readings differ by {differ['theta']:.3f} rad in theta, {differ['u']:.3f} "
            f"N m in u and {differ['lambda']:.2f} N in lambda. The input-step reading (w = w_ss + Delta theta phi) "
            "is a "
            f"disturbance at the plant input, but a step of {-U:.3f} N m = -3 EI Delta theta/l (the root moment that "
            "held the shape phi), independent of I_h")
    claims.append(qualitative_claim(
        "fig6.disturbance_input", "the initial joint angular displacement perturbed from the steady state solution can "
        f"be regarded as a disturbance entering the plant (Fig. 3), since {paper.FIG6_DISTURBANCE_RELATION}",
        "Sec. 3; Fig. 3; Eqs. (5), (19)", paper.FIG6_DISTURBANCE_RELATION, dist, dist_ok,
        evidence={"figure": "panels",
                  "command": "python -c \"from flexarm import Arm; from flexarm.simulate import simulate; from "
                             "flexarm.simulate.scenarios import fig6; a, b = (simulate(**fig6('smooth'), "
                             "arm=Arm(0.307, 0.85, 5.425, h), estimate_error=False) for h in (0.001, 0.1)); "
                             "print(abs(a.theta - "
                             "b.theta).max(), abs(a.lam - b.lam).max(), abs(a.tau - b.tau).max())\"",
                  "summary": "Eq. (5) I_h theta_ddot = tau + EI w_xx(0,t) with tau = I_h theta_ddot + u (Eq. 19, "
                             "theta_ddot measured) gives u = -EI w_xx(0,t), whatever theta(0): the hub inertia is "
                             "compensated, so an I_h-weighted term cannot appear. With the tip pinned the link cannot "
                             "turn rigidly; the offset must be carried by some shape w(x,0) with w_x(0,0) = theta(0), "
                             "and the response depends on that shape (three readings implemented)",
                  "hub_inertia_factors": [0.1, 10.0], "max_difference_modal": ih_diff, "max_difference_fem": ih_diff_fe,
                  "tau_difference": ih_tau, "readings_difference": differ, "input_step_moment": -U}))
    claims.append(qualitative_claim(
        "fig6.contact", "the tip stays on the surface during the disturbance rejection of Fig. 6 (lambda(t) >= 0), "
        "as the constrained model assumes", "Sec. 2, Eqs. (3)-(4) (tip pinned); Fig. 6(a)",
        "lambda(t) >= 0 (permanent contact assumed)", contact_text, not any(x.contact["lost"] for x in runs.values()),
        evidence={"figure": "panels", "command": f"flexarm simulate --disturbance-theta {dth:g} --perturbation smooth "
                                                 "--json   # \"contact\"",
                  "summary": f"lambda_0 < 0 whenever Delta theta < -theta_ss = {-ss.theta:.4g} rad: the offset pulls "
                             "the tip off the surface at t = 0, before the controller acts; a real arm would lose "
                             "contact and the linear model cannot say what happens next",
                  "lambda_0_static": lam0, "fem_lambda_0": float(fe_step.lam[0]),
                  "contact": {r: x.contact for r, x in runs.items()}}))

    series = {"t [s]": base.t}
    for r, x in runs.items():
        for k, u, _ in _PANEL_SIGNALS:
            series[f"{k} {r} [{u}]"] = x[k]
    shown = runs[FIG6_READING]
    whole = [r for r in runs if all(conv[r].values())]  # readings whose four panel signals converge with N
    partial = {r: [k for k, ok in conv[r].items() if not ok] for r in runs if r not in whole}
    conv_text = (f"the readings whose panels all converge with N: {', '.join(whole) or 'none'}"
                 + "".join(f"; {r}: not {', '.join(ks)}" for r, ks in partial.items()))
    summary = (f"The 1 N steady state on {arm.name} with theta(0) - theta_ss = {dth:g} rad (theta_ss = {ss.theta:.6g} "
               f"rad), k = {shown.k:g}, k_I = {shown.ki:g}, modal engine N = {N}, three readings of the offset "
               f"(docs/simulation.md section 6): {back_text} (stability degree {sigma:.4g} 1/s). The figure shows "
               f"the '{FIG6_READING}' reading (change N -> 2N: lambda "
               f"{shown.error_estimate['lambda']['max_abs_change']:.1e} N, tau "
               f"{shown.error_estimate['tau']['max_abs_change']:.1e} N m, theta "
               f"{shown.error_estimate['theta']['max_abs_change']:.1e} rad); {conv_text}. Under the input-step reading "
               f"the initial state violates u = -EI w_xx(0) by {-U:.3f} N m and lambda(t) has no limit as N grows "
               f"(min {step_text}). Finding: {lam0_text} -- contact is lost at t = 0 in "
               f"{'every reading' if lost_all else str(n_lost) + ' readings'}.")
    return StepResult(
        summary=summary,
        numbers={"modes": N, "dt": dt, "t_end": t_end, "delta_theta": dth, "theta_ss": ss.theta, "lambda_0": lam0,
                 "initial_moment_mismatch_input_step": -U, "fem_elements": E,
                 "fem_input_step_lambda_0": float(fe_step.lam[0]),
                 "fem_bumpless_minus_modal": {k: _maxdiff(fe_bump, runs["bumpless"], k)
                                              for k in ("lambda", "u", "theta")},
                 "stability_degree": sigma, "return_to_steady_state": back, "converging": conv,
                 "initial_lambda": {r: float(x.lam[0]) for r, x in runs.items()},
                 "initial_theta": {r: float(x.theta[0]) for r, x in runs.items()},
                 "contact": {r: x.contact for r, x in runs.items()},
                 "error_estimate": {r: x.error_estimate for r, x in runs.items()},
                 "input_step_min_lambda": {str(n): v for n, v in step_min.items()},
                 "input_step_lambda_at_0_1s": {str(n): v for n, v in step_at.items()},
                 "hub_inertia_max_difference": {"modal": ih_diff, "fem": ih_diff_fe, "tau": ih_tau},
                 "readings_difference_bumpless_smooth": differ,
                 "warnings": {r: x.warnings for r, x in runs.items()}},
        tables={"readings": Table(
            ["reading", "lambda(0) [N]", "min lambda [N]", "t of min [s]", "theta(0) [rad]",
             f"|theta - theta_ss| at {t_end:g} s [rad]", f"|u - u_ss| at {t_end:g} s [N m]",
             f"|lambda - lambda_ss| at {t_end:g} s [N]", "lambda converges with N", "tau converges with N",
             "contact lost"], rows,
            f"The three readings of theta(0) - theta_ss = {dth:g} rad (modal, N = {N}; the input-step reading's "
            "lambda and "
            "tau depend on N)"),
            "input_step_n": Table(["N", "min lambda over 0..0.2 s [N]", "lambda(0.1 s) [N]"],
                             [[n, step_min[n], step_at[n]] for n in step_ns],
                             "Input-step reading: lambda(t) of the N-mode truncation has no limit as N grows"),
            "series": _csv_table(series, f"Fig. 6 responses of the three readings (modal, N = {N}); the input-step "
                                         "reading's lambda and tau depend on N")},
        figures={
            "panels": Plot(figures.fig6_figure(shown, FIG6_READING, dth,
                                               others={r: x for r, x in runs.items() if r != FIG6_READING}),
                           f"Fig. 6 recomputed for the '{FIG6_READING}' reading: (a) lambda, (b) tau and EI v_xx(0,t), "
                           f"(c) theta, with theta of the other two readings dotted (the same theta(0); the responses "
                           f"differ by up to {differ['theta']:.3f} rad). lambda(0) = {shown.lam[0]:.2f} N: the offset "
                           "pulls the tip off the surface."),
            "input_step": Plot(figures.fig6_input_step_figure(step_runs),
                                  "The input-step reading: lambda(t) of the N-mode truncation for N = "
                                  f"{', '.join(map(str, step_ns))} -- no limit as N grows (the initial state "
                                  "violates the boundary condition u = -EI w_xx(0)).")},
        claims=claims,
    )


#: Eq. (31): y_d(t) = 1 - exp(-10 t) N, so y_d -> 1 N (the scenario of Fig. 5, an input, not a result)
_YD_FINAL = 1.0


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
    # independent route: closed-form transfer functions near s_hat = 0 (series branch of flexarm.model.special)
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
