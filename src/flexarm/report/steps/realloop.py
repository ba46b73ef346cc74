"""Report steps beyond the paper: the loop as a digital controller builds it (``reproduce --robustness``).

The paper's integral loop implemented on a computer: sampled at a finite rate with a zero-order hold, its integrator
discretised, with a computation delay, a limited command and the contact force's preload (derivations and every
number in ``docs/sampled.md``; :mod:`flexarm.control.sampled`, :mod:`flexarm.simulate.sampled`,
:mod:`flexarm.simulate.preload`). The results are findings (:func:`flexarm.report.claims.finding`).

Registered after the robustness steps with ``robustness=True`` (they run only with ``--robustness``):

``realloop_sampled``     the exact discrete poles at 1 kHz: the undamped arm (every sampled loop unstable; the point
                         sample undefined) against structural damping; Fig. 5 sampled at 1 kHz beside the continuous
``realloop_rate``        the stability boundary in (sample rate, k_I) with damping zeta_1 = 1e-3, both samplers; the
                         lowest stable rate at the paper's k_I
``realloop_saturation``  a limited command: windup without anti-windup, and the ringing of the open (limited) loop
``realloop_preload``     the smallest preload that keeps lambda(t) >= 0 through Fig. 5, from its exact minimum

Figures are functions of this module (``*_figure``); each step computes for the arm of the study (``--params``).
"""

from __future__ import annotations

import math

import numpy as np

from ... import paper
from ..claims import finding
from ..step import GROUP_BEYOND, Plot, StepResult, Table

__all__ = ["register"]

#: the rate [Hz] and damping of the step-by-step examples
_RATE = 1000.0
_ZETA = 1e-3
#: the (rate, k_I) grid of the stability map (full / --quick)
_RATES = (np.geomspace(20.0, 2000.0, 21), np.geomspace(20.0, 2000.0, 11))
_KIS = (np.geomspace(1.0, 20.0, 9), np.geomspace(1.0, 20.0, 5))


def _new(ctx, ncols=1, figsize=(7.0, 4.2)):
    fig, axes = ctx.figure(1, ncols, figsize=figsize)
    return fig, axes


# ---------------------------------------------------------------------------
def poles_figure(ctx, results):
    """z-plane poles of the sampled loop: one panel per :class:`~flexarm.control.sampled.SampledPoles`."""
    fig, axes = _new(ctx, len(results), figsize=(4.2 * len(results), 4.4))
    for ax, (title, r) in zip(np.atleast_1d(axes), results, strict=True):
        r.plot(ax)
        ax.set_title(f"{title}\nspectral radius {r.spectral_radius:.6f}", fontsize=9)
    return fig


def response_figure(ctx, cont, sampled, label):
    """lambda(t) and u(t) of the continuous loop and of the sampled one."""
    fig, (a, b) = _new(ctx, 2, figsize=(10.0, 4.0))
    a.plot(cont.t, cont.lam, "k-", lw=1.0, label="continuous (modal engine)")
    a.plot(sampled.t, sampled.lam, "C1-", lw=0.9, label=label)
    a.axhline(0, color="0.6", lw=0.6)
    a.set_xlabel("t [s]")
    a.set_ylabel("contact force lambda [N]")
    a.legend(fontsize=8)
    b.plot(cont.t, cont.u, "k-", lw=1.0, label="continuous")
    b.step(sampled.t, sampled.u, "C1-", lw=0.9, where="pre", label=label)
    b.set_xlabel("t [s]")
    b.set_ylabel("u = EI v_xx(0, t) [N m]")
    b.legend(fontsize=8)
    return fig


def stability_map_figure(ctx, maps, ki_mark, lowest):
    """The discrete stability degree over (sample rate, k_I), its zero contour, per sampler."""
    fig, axes = _new(ctx, len(maps), figsize=(5.2 * len(maps), 4.4))
    axes = np.atleast_1d(axes)
    for ax, (sampler, rates, kis, sd) in zip(axes, maps, strict=True):
        v = np.clip(sd, -10, 10)
        pc = ax.pcolormesh(rates, kis, v.T, shading="nearest", cmap="RdBu", vmin=-10, vmax=10)
        ax.contour(rates, kis, sd.T, levels=[0.0], colors="k", linewidths=1.0)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("sample rate [Hz]")
        ax.set_title(f"{sampler} sampler", fontsize=9)
        rate = lowest.get(sampler)
        if rate is not None:
            ax.plot([rate], [ki_mark], marker="*", ms=12, color="gold", mec="k", ls="none",
                    label=f"lowest stable rate {rate:.4g} Hz")
            ax.legend(fontsize=7, loc="upper left")
        fig.colorbar(pc, ax=ax, label="-ln(rho)/h [1/s] (clipped at +-10)")
    axes[0].set_ylabel("k_I")
    return fig


def saturation_figure(ctx, runs, limit):
    """lambda, u and the integrator of the limited loop, per anti-windup."""
    fig, (a, b) = _new(ctx, 2, figsize=(10.0, 4.2))
    for i, (name, r) in enumerate(runs.items()):
        a.plot(r.t, r.lam, color=f"C{i}", lw=0.9, label=name)
        b.plot(r.t, r["u_integrator"], color=f"C{i}", lw=0.9, ls="--", label=f"integrator, {name}")
        b.plot(r.t, r.u, color=f"C{i}", lw=0.9, label=f"u, {name}")
    first = next(iter(runs.values()))
    a.plot(first.t, first.y_d, "k:", lw=0.8, label="y_d")
    a.axhline(0, color="0.6", lw=0.6)
    a.set_xlabel("t [s]")
    a.set_ylabel("lambda [N]")
    a.legend(fontsize=7)
    b.axhline(limit, color="0.5", lw=0.6)
    b.set_ylim(-0.5, max(3.0, 1.3 * limit))
    b.set_xlabel("t [s]")
    b.set_ylabel("[N m] (integrator clipped at 3)")
    b.legend(fontsize=6, ncol=2)
    return fig


def preload_figure(ctx, r, offset):
    """lambda(t) of Fig. 5 near its minimum, and with the smallest reference offset."""
    fig, ax = _new(ctx, 1, figsize=(7.0, 4.0))
    sel = r.t <= 0.1
    ax.plot(1e3 * r.t[sel], r.lam[sel], "k-", lw=1.0, label="Fig. 5 from rest")
    ax.plot(1e3 * r.t[sel], r.lam[sel] + offset, "C2-", lw=1.0, label=f"with the offset p = {offset:.6f} N")
    ax.axhline(0, color="C3", lw=0.7)
    ax.set_xlabel("t [ms]")
    ax.set_ylabel("lambda [N]")
    ax.legend(fontsize=8)
    return fig


# ---------------------------------------------------------------------------
def sampled_step(ctx):
    """The exact discrete poles at 1 kHz, undamped and damped; Fig. 5 sampled at 1 kHz."""
    from ...control.sampled import sampled_poles
    from ...model.sampling import SampleHold
    from ...simulate import SampledController, simulate
    from ...simulate.sampled import ModalHoldPlant, loop_monodromy

    k, ki, arm = paper.K_SIM, paper.K_I, ctx.arm
    rows, res = [], {}
    for z in (0.0, 1e-4, 1e-3, 1e-2):
        for s in ("average", "point"):
            if s == "point" and z == 0.0:
                continue
            r = sampled_poles(k, ki, SampleHold(_RATE, s), damping=z, arm=arm)
            res[(s, z)] = r
            rows.append([s, z, r.spectral_radius, r.per_second, r.limited_by, r.stable, r.certified])
    und = res[("average", 0.0)]
    rates = (5000.0,)
    more = {f: sampled_poles(k, ki, SampleHold(f), arm=arm) for f in rates}
    # point sampling of the undamped arm: the N-mode loops do not converge
    point_n = {}
    for N in (16, 32, 64):
        M = loop_monodromy(ModalHoldPlant(arm, k, N, 0.0), SampledController(_RATE, "point"), k, ki)
        point_n[N] = float(np.max(np.abs(np.linalg.eigvals(M))))
    hm = und.high_mode_estimate
    growth = {f: math.log(r.spectral_radius) * f for f, r in [(_RATE, und)] + list(more.items())}
    computed_u = (f"average sampler, backward Euler, no delay: spectral radius {und.spectral_radius:.7f} at "
                  f"{_RATE:g} Hz (growth {growth[_RATE]:.3g} 1/s, limited by {und.limited_by}, near the Nyquist mode "
                  f"{math.sqrt(1 / (math.pi * SampleHold(_RATE).period_hat(arm.T))):.3g}); "
                  + "; ".join(f"{r.spectral_radius:.7f} at {f:g} Hz ({growth[f]:.3g} 1/s)" for f, r in more.items())
                  + f"; beyond the {und.modes_matrix} modes solved, the first-order estimate puts "
                  f"{hm['unstable_modes']} of modes {hm['modes'][0]}..{hm['modes'][1]} outside the unit circle")
    dmp = res[("average", _ZETA)]
    computed_d = (f"with Kelvin-Voigt damping zeta_1 = 1e-4, 1e-3, 1e-2 the {_RATE:g} Hz loop is stable with both "
                  "samplers, certified by the argument principle with the tail bound: spectral radius "
                  + ", ".join(f"{res[('average', z)].spectral_radius:.7f}" for z in (1e-4, 1e-3, 1e-2))
                  + " (average), "
                  + ", ".join(f"{res[('point', z)].spectral_radius:.7f}" for z in (1e-4, 1e-3, 1e-2))
                  + f" (point); at zeta_1 = {_ZETA:g} the stability degree is {dmp.per_second:.4g} 1/s (the continuous "
                  "undamped loop: 5.436 1/s)")
    computed_p = ("the point-sampled N-mode loops of the undamped arm have spectral radius "
                  + ", ".join(f"{v:.5f} (N = {n})" for n, v in point_n.items())
                  + ": no limit, as the samples of y under a held u are divergent series")
    cont = simulate(k, ki, 2.0, arm=arm, modes=64, estimate_error=False)
    samp = simulate(k, ki, 2.0, arm=arm, modes=64, controller=SampledController(_RATE), damping=_ZETA,
                    estimate_error=False)
    findings = [
        finding("realloop.undamped_unstable", "on the paper's undamped arm every sampled implementation of the "
                "integral loop is unstable: high modes aliased near and above the Nyquist frequency leave the unit "
                "circle, infinitely many of them, at growth rates that do not vanish as the rate grows", computed_u,
                evidence={"figure": "poles", "command": f"flexarm closedloop --k {k} --ki {ki} --sample-rate 1000",
                          "summary": "exact discrete poles of the zero-order-hold loop, mode by mode (eigenvalues of "
                                     "the truncation polished by Newton on chi summed over 4000 modes); to first "
                                     "order a high mode moves by the continuous shift times the sampler's response "
                                     "at its true frequency times the sensitivity at its aliased frequency, whose "
                                     "real part is odd in the aliased frequency (docs/sampled.md Sec. 4)"}),
        finding("realloop.point_sampler", "the instantaneous (point) sample of y of the undamped arm is not defined",
                computed_p, evidence={"command": "python -m pytest tests/control/test_sampled.py -k point",
                                      "summary": "after a jump of the held u, y(t) = G(0) + sum A_m cos(m^2 pi^2 t) "
                                                 "with A_m not decaying: a theta function on its boundary "
                                                 "(docs/sampled.md Sec. 2); N-mode loops by the time stepper's "
                                                 "one-period map"}),
        finding("realloop.damped_stable", "structural damping makes the sampled loop stable: the 1 kHz loop is "
                "stable for zeta_1 >= 1e-4 with either sampler", computed_d,
                evidence={"figure": "poles", "command": f"flexarm closedloop --k {k} --ki {ki} --sample-rate 1000 "
                                                        "--damping 1e-3",
                          "summary": "count of the poles outside |z| = 1 and outside the spectral radius by the "
                                     "winding number of chi, with the Rouche bound of the modes beyond those summed "
                                     "(docs/sampled.md Sec. 5)"}),
    ]
    summary = (f"The integral loop as a digital controller at {_RATE:g} Hz (zero-order hold on u, backward Euler, "
               "no delay), exact over all modes. Undamped: " + computed_u + ". " + computed_p[0].upper()
               + computed_p[1:] + ". Damped: " + computed_d + ".")
    return StepResult(
        summary=summary,
        numbers={"rate": _RATE, "undamped": und.to_dict(), "damped": {f"{s}-{z:g}": r.to_dict()
                                                                    for (s, z), r in res.items() if z > 0},
                 "undamped_other_rates": {f"{f:g}": r.spectral_radius for f, r in more.items()},
                 "point_undamped_truncations": point_n,
                 "fig5_sampled": {"min_lambda": samp.contact["min_lambda"], "final_lambda": samp.final["lambda"],
                                  "settling_time": samp.metrics.get("settling_time")}},
        tables={"spectral_radius": Table(["sampler", "zeta_1", "spectral radius", "stability degree [1/s]",
                                          "limited by", "stable", "certified"], rows,
                                         f"Exact discrete poles of the {_RATE:g} Hz loop (k = {k:g}, k_I = {ki:g})")},
        figures={"poles": Plot(poles_figure(ctx, [("undamped, average", und), (f"zeta_1 = {_ZETA:g}, average", dmp),
                                                  (f"zeta_1 = {_ZETA:g}, point", res[("point", _ZETA)])]),
                               f"Closed-loop poles of the {_RATE:g} Hz loop in the z-plane: undamped (x: outside the "
                               f"unit circle) and with damping zeta_1 = {_ZETA:g}."),
                 "fig5": Plot(response_figure(ctx, cont, samp, f"{_RATE:g} Hz, zeta_1 = {_ZETA:g}"),
                              f"Fig. 5 with the loop sampled at {_RATE:g} Hz (average sampler, zeta_1 = {_ZETA:g}) "
                              "beside the continuous loop: lambda(t) and the held u(t).")},
        claims=findings)


def rate_step(ctx):
    """The stability boundary in (sample rate, k_I) with zeta_1 = 1e-3; the lowest stable rate at the paper's k_I."""
    from ...control.sampled import lowest_stable_rate, sampled_spectral_radius
    from ...model.sampling import SampleHold

    k, ki, arm = paper.K_SIM, paper.K_I, ctx.arm
    q = 1 if ctx.quick else 0
    rates, kis = _RATES[q], _KIS[q]
    samplers = ("point",) if ctx.quick else ("point", "average")
    maps, lowest, rows = [], {}, []
    for s in samplers:
        sd = np.empty((rates.size, kis.size))
        for i, f in enumerate(rates):
            for j, x in enumerate(kis):
                rho = sampled_spectral_radius(k, float(x), SampleHold(float(f), s), damping=_ZETA, arm=arm)
                sd[i, j] = -math.log(rho) * f
        maps.append((s, rates, kis, sd))
        st = lowest_stable_rate(k, ki, sampler=s, damping=_ZETA, arm=arm, rate_range=(20.0, 2000.0),
                                per_decade=8 if ctx.quick else 12)
        lowest[s] = st.rate
        windows = [c for c in st.crossings[:-1]]
        rows.append([s, st.rate, len(windows) // 2, "; ".join(f"{c['rate']:.4g} Hz -> {c['to']}" for c in windows)])
    comp = "; ".join(f"{s} sampler: {lowest[s]:.4g} Hz" for s in samplers if lowest[s] is not None)
    win = [r for r in rows if r[2] > 0]
    comp_w = ("" if not win else "; below it the average sampler also has windows of stability (" + win[0][3] + ")")
    findings = [finding(
        "realloop.lowest_rate", f"with damping zeta_1 = {_ZETA:g} the paper's design (k = {k:g}, k_I = {ki:g}) needs "
        "a sample rate of at least a few hundred Hz, and the boundary in (rate, k_I) rises with k_I",
        f"lowest stable rate at k_I = {ki:g}: {comp}{comp_w}",
        evidence={"figure": "map", "command": f"flexarm closedloop --k {k} --ki {ki} --lowest-stable-rate --damping "
                                              f"{_ZETA:g} --sampler point",
                  "summary": "log scan of the rate with every change of stability bisected (stability is not "
                             "monotonic in the rate: aliasing), exact spectral radius at each rate "
                             "(docs/sampled.md Sec. 7)"})]
    return StepResult(
        summary=(f"Stability of the sampled loop over (sample rate, k_I), zeta_1 = {_ZETA:g}, backward Euler, no "
                 f"delay ({rates.size} x {kis.size} grid per sampler). Lowest stable rate at the paper's k_I: "
                 f"{comp}{comp_w}."),
        numbers={"zeta_1": _ZETA, "lowest_stable_rate": lowest,
                 "map": {s: {"rate": r.tolist(), "ki": x.tolist(), "stability_degree_per_s": v.tolist()}
                         for s, r, x, v in maps}},
        tables={"lowest": Table(["sampler", "lowest stable rate [Hz]", "windows below", "crossings below"], rows,
                                f"Lowest stable sample rate at k = {k:g}, k_I = {ki:g}, zeta_1 = {_ZETA:g}")},
        figures={"map": Plot(stability_map_figure(ctx, maps, ki, lowest),
                             f"Discrete stability degree -ln(rho)/h over (sample rate, k_I), zeta_1 = {_ZETA:g}; "
                             "black: the stability boundary; star: the lowest stable rate at the paper's k_I.")},
        claims=findings)


def saturation_step(ctx):
    """A limited command with the three anti-windups: 2 N set point limited to 1.2 N m, back to 1 N at t = 1 s."""
    from ...model.static import static_solution
    from ...simulate import SampledController, simulate

    k, ki, arm = paper.K_SIM, paper.K_I, ctx.arm
    limit = 1.2 * static_solution(1.0, arm).u / 0.85
    ref = "1 + step(1 - t)"
    runs = {aw: simulate(k, ki, 3.0, arm=arm, reference=ref, modes=32, damping=_ZETA, estimate_error=False,
                         controller=SampledController(_RATE, torque_limit=limit, anti_windup=aw))
            for aw in ("none", "conditional", "back-calculation")}
    t = runs["none"].t
    i09, i15, i20 = np.searchsorted(t, [0.9, 1.5, 2.0])
    ring = runs["conditional"].lam[np.searchsorted(t, 0.3):i09]
    rel = {}
    for aw, r in runs.items():   # when u leaves the limit after the set point drops
        idx = np.flatnonzero(r.u[i09:] < limit - 1e-9)
        rel[aw] = float(t[i09 + idx[0]]) if idx.size else None
    s1 = static_solution(1.0, arm).u
    none_at = "after the 3 s shown" if rel["none"] is None else f"at t = {rel['none']:.4g} s"
    comp = (f"u limited to {limit:.4g} N m, set point 2 N (needs {2 * s1:.4g} N m) then 1 N at t = 1 s, {_RATE:g} Hz, "
            f"zeta_1 = {_ZETA:g}: while limited the loop is open and the arm rings at its first mode, lambda between "
            f"{ring.min():.3g} and {ring.max():.3g} N (static {limit / s1:.3g} N); without anti-windup the integrator "
            f"reaches {runs['none']['u_integrator'][i09]:.3g} N m and u leaves the limit only {none_at} "
            f"(lambda {runs['none'].lam[i20]:.3g} N at 2 s); conditional integration and back-calculation leave it at "
            f"t = {rel['conditional']:.4g} and {rel['back-calculation']:.4g} s and settle (lambda "
            f"{runs['conditional'].lam[-1]:.5g}, {runs['back-calculation'].lam[-1]:.5g} N at 3 s)")
    findings = [finding("realloop.saturation", "a limited command opens the loop: the lightly damped arm rings and "
                        "leaves the surface, and without anti-windup the recovery is delayed by seconds", comp,
                        evidence={"figure": "saturation",
                                  "command": "flexarm simulate --sample-rate 1000 --damping 1e-3 --reference "
                                             "'1 + step(1 - t)' --torque-limit 1.2 --anti-windup none --t-end 3",
                                  "summary": "sampled-data simulation, N = 32 damped modes propagated exactly over "
                                             "each period (docs/sampled.md Sec. 6)"})]
    return StepResult(
        summary="A limited command (torque limit on u) with the three anti-windup options: " + comp + ".",
        numbers={"limit": limit, "release_time": rel,
                 "integrator_at_0.9s": {aw: float(r["u_integrator"][i09]) for aw, r in runs.items()},
                 "lambda_at_1.5s": {aw: float(r.lam[i15]) for aw, r in runs.items()}},
        figures={"saturation": Plot(saturation_figure(ctx, runs, limit),
                                    "Limited command: lambda(t) (left) and u(t), integrator (right) without "
                                    "anti-windup, with conditional integration and with back-calculation.")},
        claims=findings)


def preload_step(ctx):
    """The smallest preload (reference offset, same final force, contact pre-stress) for Fig. 5."""
    from ...simulate import simulate
    from ...simulate.preload import contact_preload

    k, ki, arm = paper.K_SIM, paper.K_I, ctx.arm
    p = contact_preload(k, ki, 2.0, arm=arm, modes=64 if ctx.quick else 128)
    r = simulate(k, ki, 0.1, arm=arm, modes=128, dt=1e-5, estimate_error=False)
    comp = (f"min lambda = {p.min_lambda:.9f} N at t = {1e3 * p.min_time:.4f} ms (bound of the truncation error "
            f"{p.error_bound:.1e} N); lambda < 0 for {1e3 * sum(b - a for a, b in p.negative):.2f} ms in all, the "
            f"longest {1e3 * p.negative[-1][0]:.3f} .. {1e3 * p.negative[-1][1]:.3f} ms: smallest reference offset "
            f"{p.offset:.9f} N, preload with the same final force {p.same_final:.9f} N, contact pre-stress "
            f"{p.pre_stress:.9f} N" if p.needed else "lambda(t) >= 0 throughout: no preload needed")
    findings = [finding("realloop.preload", "a preload of 0.058 N keeps the contact force of Fig. 5 non-negative; "
                        "while lambda >= 0 the loop is linear, so the smallest preload is minus the exact minimum of "
                        "lambda(t)", comp,
                        evidence={"figure": "preload", "command": "flexarm preload",
                                  "summary": "superposition from a steady state; the minimum of lambda(t) at N, 2N, "
                                             "4N modes, located on a 50 us grid and refined to 1e-9 s "
                                             "(docs/sampled.md Sec. 9); a pre-stress F_0 outside the loop needs the "
                                             "same force and changes neither the manoeuvre nor the steady torque"})]
    return StepResult(summary="The preload that keeps the tip on the surface through Fig. 5: " + comp + ".",
                      numbers=p.to_dict(),
                      tables={"resolution": Table(["modes", "min lambda [N]", "at t [s]"],
                                                  [[row["modes"], row["min_lambda"], row["min_time"]]
                                                   for row in p.table], "The minimum of lambda(t) per resolution")},
                      figures={"preload": Plot(preload_figure(ctx, r, p.offset),
                                               "lambda(t) of Fig. 5 over its first 100 ms, from rest and with the "
                                               "smallest reference offset (touching zero at its minimum).")},
                      claims=findings)


def register(steps) -> None:
    """Append the real-loop steps to ``steps`` (``robustness=True``: they run only with ``--robustness``).

    They are shown under their own heading, ``"Beyond the paper: the real loop"``.
    """
    group = f"{GROUP_BEYOND}: the real loop"
    steps.add("realloop_sampled", "Beyond the paper: the real loop -- a sampled controller at 1 kHz, exact discrete "
              "poles", robustness=True, group=group)(sampled_step)
    steps.add("realloop_rate", "Beyond the paper: the real loop -- the stability boundary in (sample rate, k_I)",
              robustness=True, group=group)(rate_step)
    steps.add("realloop_saturation", "Beyond the paper: the real loop -- a torque limit and its anti-windup",
              robustness=True, group=group)(saturation_step)
    steps.add("realloop_preload", "Beyond the paper: the real loop -- the preload that keeps lambda(t) >= 0",
              robustness=True, group=group)(preload_step)
