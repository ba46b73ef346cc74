"""Report step beyond the paper: Fig. 5 with a unilateral contact (``reproduce --robustness``).

``realloop_unilateral``  the surface pushes and never pulls: the tip of Fig. 5 lifts off where the bilateral lambda
                         would be negative, flies and lands; both engines (mode switching with plastic impacts, FE
                         with the penalised contact element), the energy balance (``docs/unilateral.md``)

Registered in the group "Beyond the paper: the real loop", after the steps of :mod:`.realloop`.
"""

from __future__ import annotations

import numpy as np

from ... import paper
from ..claims import finding
from ..step import GROUP_BEYOND, Plot, StepResult, Table

__all__ = ["register"]


def unilateral_figure(ctx, bil, runs, window):
    """lambda(t) and the gap of Fig. 5, bilateral beside unilateral, contact intervals shaded."""
    from ...simulate.unilateral import flights

    fig, (a, b) = ctx.figure(1, 2, figsize=(10.5, 4.2))
    sel = bil.t <= window
    a.plot(1e3 * bil.t[sel], bil.lam[sel], "k-", lw=1.0, label="bilateral (the paper's model)")
    for i, (name, r) in enumerate(runs.items()):
        s = r["t"] <= window
        a.plot(1e3 * r["t"][s], r["lambda"][s], color=f"C{i}", lw=0.9, label=f"unilateral, {name}")
        b.plot(1e3 * r["t"][s], 1e3 * r["gap"][s], color=f"C{i}", lw=0.9, label=f"gap, {name}")
    first = next(iter(runs.values()))
    for s, e, _v in flights(first["events"]):
        if s < window and e - s > 1e-3:
            for ax in (a, b):
                ax.axvspan(1e3 * s, 1e3 * min(e, window), color="0.85", lw=0)
    a.axhline(0, color="0.6", lw=0.6)
    a.set_xlabel("t [ms]")
    a.set_ylabel("contact force lambda [N]")
    a.legend(fontsize=7)
    b.set_xlabel("t [ms]")
    b.set_ylabel("gap [mm]")
    b.legend(fontsize=7)
    a.set_title("shaded: separated (flights longer than 1 ms)", fontsize=8)
    return fig


def unilateral_step(ctx):
    """Fig. 5 with a surface that cannot pull, both engines, against the bilateral loop."""
    from ...simulate import simulate
    from ...simulate.unilateral import DEFAULT_PENALTY, flights, simulate_unilateral

    k, ki, arm = paper.K_SIM, paper.K_I, ctx.arm
    E = 8 if ctx.quick else 16
    window = 0.12
    t = np.concatenate([np.linspace(0.0, window, 601), np.linspace(window, 2.0, 941)[1:]])
    yd = 1.0 - np.exp(-10.0 * t)
    runs = {"mode switching": simulate_unilateral(arm, k, ki, t, yd, engine="modal", elements=E),
            "FE, penalty": simulate_unilateral(arm, k, ki, t, yd, engine="fem", elements=E)}
    bil = simulate(k, ki, 2.0, arm=arm, modes=64, t=t, estimate_error=False)
    rows, long = [], {}
    for name, r in runs.items():
        info, en = r["info"], r["info"]["energy"]
        fl = max(flights(r["events"]), key=lambda f: f[1] - f[0])
        long[name] = fl
        rows.append([name, info["separations"], info["time_separated"], 1e3 * fl[0], 1e3 * fl[1], fl[2],
                     info["largest_gap"], float(np.min(r["lambda"])), float(r["lambda"][-1]),
                     en["relative_residual"]])
    m, f = long["mode switching"], long["FE, penalty"]
    rattle = {name: [abs(e["tip_velocity"]) for e in r["events"]
                     if e["kind"] == "contact" and e["time"] > long[name][1]] for name, r in runs.items()}
    mi, fi = runs["mode switching"]["info"], runs["FE, penalty"]["info"]
    pen = (f"penalty {DEFAULT_PENALTY:g} N/m" if arm.rigid_contact else
           f"the arm's contact {arm.contact_stiffness:g} N/m, {arm.contact_damping:g} N s/m")
    comp = (f"{E} elements; bilateral min lambda {float(np.min(bil.lam)):.6f} N. Unilateral: lambda >= 0 throughout; "
            f"the long flight from {1e3 * m[0]:.3f} ms to {1e3 * m[1]:.3f} ms (mode switching; FE with the {pen}: "
            f"{1e3 * f[0]:.3f} to {1e3 * f[1]:.3f} ms), largest gap {1e3 * mi['largest_gap']:.4f} mm "
            f"({1e3 * fi['largest_gap']:.4f}), impact velocity {m[2]:.5f} m/s ({f[2]:.5f}); then the tip rattles: "
            f"{len(rattle['mode switching'])} ({len(rattle['FE, penalty'])}) further landings, up to "
            f"{max(rattle['mode switching'], default=0.0):.4f} m/s; {mi['separations']} and "
            f"{fi['separations']} separations in all (hops before the long flight and the rattle after it; their "
            f"number is sensitive to the mesh, the impact law and rounding), {mi['time_separated'] * 1e3:.2f} and "
            f"{fi['time_separated'] * 1e3:.2f} ms separated; lambda at "
            f"2 s {runs['mode switching']['lambda'][-1]:.6f} and {runs['FE, penalty']['lambda'][-1]:.6f} N; energy "
            f"balance residual {mi['energy']['relative_residual']:.1e}, {fi['energy']['relative_residual']:.1e} "
            "(relative)")
    findings = [finding(
        "realloop.unilateral", "with a surface that can only push, the tip of Fig. 5 lifts off for about 50 ms at "
        "the start of the bilateral lambda's negative dip, flies a third of a millimetre from the surface, lands "
        "with an impact and the loop then settles to 1 N", comp,
        evidence={"figure": "unilateral", "command": "flexarm simulate --k 0.4 --ki 7.533 --t-end 2 --contact "
                                                     "unilateral --compare",
                  "summary": "switched closed loop, exact propagation between events, separations and landings by "
                             "root finding on the contact force and the gap; mode switching with plastic impacts "
                             "against the FE model with a critically damped penalty (docs/unilateral.md)"})]
    return StepResult(
        summary="Fig. 5 with a unilateral contact (lambda = max(0, K delta + c delta_t); docs/unilateral.md): " + comp
                + ".",
        numbers={"elements": E, "bilateral_min_lambda": float(np.min(bil.lam)),
                 "engines": {name: {"separations": r["info"]["separations"],
                                    "time_separated": r["info"]["time_separated"],
                                    "largest_gap": r["info"]["largest_gap"], "long_flight": list(long[name]),
                                    "final_lambda": float(r["lambda"][-1]),
                                    "landings_after_the_long_flight": len(rattle[name]),
                                    "energy_relative_residual": r["info"]["energy"]["relative_residual"]}
                             for name, r in runs.items()}},
        tables={"unilateral": Table(["engine", "separations", "time separated [s]", "long flight from [ms]",
                                     "to [ms]", "impact velocity [m/s]", "largest gap [m]", "min lambda [N]",
                                     "lambda(2 s) [N]", "energy residual"], rows,
                                    f"Fig. 5 with a unilateral contact (k = {k:g}, k_I = {ki:g}, {E} elements)")},
        figures={"unilateral": Plot(unilateral_figure(ctx, bil, runs, window),
                                    "Fig. 5, first 120 ms: lambda(t) bilateral (black) and unilateral (both engines), "
                                    "and the gap; shaded: the tip separated.")},
        claims=findings)


def register(steps) -> None:
    """Append ``realloop_unilateral`` to ``steps`` (``robustness=True``), in the real loop's group."""
    steps.add("realloop_unilateral", "Beyond the paper: the real loop -- a unilateral contact, the tip lifts off and "
              "lands", robustness=True, group=f"{GROUP_BEYOND}: the real loop")(unilateral_step)
