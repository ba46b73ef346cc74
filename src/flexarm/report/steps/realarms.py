"""Report steps beyond the paper: real arms -- a tip body, a compliant contact, damping (``reproduce --real-arms``).

The paper proves minimum phase (k <= 0.592; exactly k <= 2 - sqrt 2) and passivity (k < 1/2) for a
massless tip pinned on a rigid surface. These steps compute what survives on a real arm
(``docs/real-arms.md``): a force sensor and an end effector at the tip (mass M, rotary inertia J), a
compliant, dissipative surface (K, c), structural damping -- exactly, with the general boundary-value
engine (:mod:`flexarm.model.bvp`), the Wittrick-Williams-certified eigenvalues
(:mod:`flexarm.model.modes`), the passivity and minimum-phase sets of :mod:`flexarm.analysis.realarms`,
the closed loop of :class:`flexarm.control.ArmPlant` and the FE engine. Results are **findings**;
the paper's claim of a globally stable loop, read for a real arm, is a claim with a verdict
(``realarms_arms.globally_stable``).

Registered before the robustness steps with ``real_arms=True``: they run with ``--real-arms``, and
always for a study of a real arm (``--params`` with a tip body, a contact or damping), with that arm
among the examples.

``realarms_modes``       natural frequencies: textbook checks, FE, the contact mode
``realarms_engine``      the general engine against the paper's closed forms, the 4 x 4 solve and the FE
``realarms_rigid``       a rigid surface: the tip mass has no effect, any rotary inertia moves the sets of k
``realarms_compliant``   a compliant surface: the sets of k over (K l^3/EI, M/(rho l)), the stiff limit
``realarms_output``      the output redefinition with the tip shear (the sensor's force) restores passivity
``realarms_arms``        the example arms (and the study's): the paper's design on them, in time (FE)
"""

from __future__ import annotations

import math

import numpy as np

from ... import paper
from ...model.arm import PAPER_ARM, Arm
from ..claims import finding, qualitative_claim
from ..step import Plot, StepResult, Table

__all__ = ["EXAMPLE_ARMS", "example_arms", "register"]

_SQRT2 = math.sqrt(2.0)
K_PASS_ROBUST = _SQRT2 - 1.0
#: the example arms of ``examples/arms/`` (the same numbers)
EXAMPLE_ARMS = {
    "paper": PAPER_ARM,
    "sensor": PAPER_ARM.replace(tip_mass=0.05, tip_inertia=2e-5, name="50 g sensor, rigid surface"),
    "sensor_compliant": PAPER_ARM.replace(tip_mass=0.05, tip_inertia=2e-5, contact_stiffness=5e4,
                                          contact_damping=2.0, name="50 g sensor, compliant surface"),
}


def example_arms(ctx) -> dict:
    """The example arms, and the study's own arm when it is a real arm (``ctx.shared["real_arm"]``)."""
    out = dict(EXAMPLE_ARMS)
    real = ctx.shared.get("real_arm")
    if real is not None:
        out["study"] = real
    return out


def _undamped(arm: Arm) -> Arm:
    return arm.replace(damping=0.0, contact_damping=0.0)


def _fig(ncols=1, figsize=(7.0, 4.2)):
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.subplots(1, ncols)


# ---------------------------------------------------------------------------
def modes_step(ctx):
    """Natural frequencies: the textbook cases, the example arms against FE, the contact mode."""
    from ...model.modes import eigenvalue_count, eigenvalues, natural_frequencies
    from ...simulate.fem import fe_eigenvalues

    huge = PAPER_ARM.replace(hub_inertia=1e12)
    cases = [
        ("cantilever (clamped-free), mode 1", huge.replace(contact_stiffness=0.0), 0, 1.87510407),
        ("cantilever (clamped-free), mode 2", huge.replace(contact_stiffness=0.0), 1, 4.69409113),
        ("clamped-pinned, mode 1 (beta_2: beta_1 is the hub on the beam)", huge, 1, 3.92660231),
        ("cantilever, tip mass = beam mass, mode 1", huge.replace(contact_stiffness=0.0,
                                                                  tip_mass=huge.rho * huge.length), 0, 1.24791741),
    ]
    E = 32 if ctx.quick else 64
    rows, worst = [], 0.0
    for label, arm, i, ref in cases:
        nf = natural_frequencies(arm, i + 1)
        b = float(nf.beta[i])
        err = abs(b - ref) / ref
        worst = max(worst, err)
        rows.append([label, ref, b, err, nf.rigid_body_modes, nf.count_check["count_below_top"]])
    # the example arms: natural frequencies (Hz) and FE
    ex_rows = []
    fe_worst = 0.0
    for key, arm in example_arms(ctx).items():
        nf = natural_frequencies(arm, 6)
        fe = np.sort(fe_eigenvalues(arm, E, input="tau"))[:6] ** 0.25
        d = float(np.max(np.abs(fe - nf.beta) / nf.beta))
        fe_worst = max(fe_worst, d)
        ex_rows.append([key, arm.describe_tip() or "paper's boundary"] + [float(x) for x in nf.frequency_hz] + [d])
    # the contact mode: u-poles of the sensor arm against the contact stiffness
    sensor = EXAMPLE_ARMS["sensor"]
    Ks = np.geomspace(1e2, 1e8, 13 if ctx.quick else 25)
    nb = 8
    betas = np.array([eigenvalues(sensor.replace(contact_stiffness=K), nb, "u").beta for K in Ks])
    rigid = eigenvalues(sensor, nb, "u").beta
    comp = EXAMPLE_ARMS["sensor_compliant"].replace(contact_damping=0.0)
    bc = (comp.contact_stiffness_ratio / comp.tip_mass_ratio) ** 0.25  # mass on the spring alone
    cnt = int(eigenvalue_count(comp, (1.2 * bc) ** 2, "u")) - int(eigenvalue_count(sensor, (1.2 * bc) ** 2, "u"))
    up = eigenvalues(comp, nb, "u").beta
    i_c = int(np.argmin(np.abs(up - bc)))
    f_c = up[i_c] ** 2 / comp.T / (2 * math.pi)
    fig, ax = _fig(figsize=(7.2, 4.4))
    for n in range(nb):
        ax.loglog(Ks, betas[:, n] ** 2 / sensor.T / (2 * math.pi), "-", lw=1.2)
    ax.loglog(Ks, np.sqrt(Ks / sensor.tip_mass) / (2 * math.pi), "k--", lw=0.8, label="sqrt(K/M)/(2 pi): the tip mass "
              "on the spring")
    for b in rigid:
        ax.axhline(b * b / sensor.T / (2 * math.pi), color="0.8", lw=0.6, zorder=0)
    ax.axvline(comp.contact_stiffness, color="C3", ls=":", lw=1, label=f"K = {comp.contact_stiffness:g} N/m")
    ax.set_xlabel("contact stiffness K (N/m)")
    ax.set_ylabel("poles of G_yu (Hz)")
    ax.set_ylim(1.0, 3e3)
    ax.set_title("50 g sensor: the first 8 poles of G_yu against K (grey: rigid surface)", fontsize=10)
    ax.legend(fontsize=8, loc="upper left")
    summary = (f"The natural frequencies (tau = 0, free hub) and the poles of G_yu (u = 0) of a general arm have no "
               "closed-form bracket: flexarm counts them with the Wittrick-Williams theorem (the exact dynamic "
               "stiffness of the beam on its end degrees of freedom, plus the lumped tip and hub terms), so that no "
               f"root is missed or found twice. Textbook checks: worst relative error {worst:.1e} (the textbook values "
               f"have 9 digits; flexarm's tests hold them to 1e-10 against mpmath roots of the frequency equations). "
               f"The example arms against FE ({E} elements): {fe_worst:.1e} relative. A compliant surface with a tip "
               "mass adds one mode, the contact mode: for the 50 g "
               f"sensor on K = {comp.contact_stiffness:g} N/m it is pole {i_c + 1} of G_yu at {f_c:.1f} Hz (the mass "
               f"on the spring alone: {math.sqrt(comp.contact_stiffness / comp.tip_mass) / (2 * math.pi):.1f} Hz); "
               f"the count of poles below {1.2 * bc:.3g}^2 grows by {cnt}.")
    findings = [
        finding("realarms_modes.textbook", "the certified natural frequencies of the general engine reproduce the "
                "textbook beam eigenvalues (cantilever, clamped-pinned, cantilever with a tip mass)",
                f"worst relative error {worst:.2e} against the 9-digit literature values (1.87510407, 4.69409113, "
                f"3.92660231, 1.24791741); the example arms against FE ({E} elements) within {fe_worst:.1e}",
                evidence={"summary": "flexarm.model.modes.natural_frequencies with I_h = 1e12 kg m^2 (clamped root) "
                          "and K = 0 (free tip) or inf (pinned tip); the cantilever with a tip mass equal to the "
                          "beam's "
                          "mass; FE eigenvalues of the same arms (flexarm.simulate.fem.fe_eigenvalues)",
                          "command": "flexarm modes --params arm.toml --count 4 --json"}),
        finding("realarms_modes.contact_mode", "a compliant surface with a tip mass adds one mode to G_yu (the contact "
                "mode); without a tip mass a spring only lowers the poles", summary.split("A compliant surface with a "
                                                                                           "tip mass adds one mode, ")
                [1].rstrip("."),
                evidence={"figure": "contact_mode", "summary": "poles of G_yu (u = 0) of the 50 g sensor over K, "
                          "Wittrick-Williams counts with and without the tip mass",
                          "command": "flexarm modes --params examples/arms/sensor_compliant.toml --problem u"})]
    return StepResult(
        summary=summary,
        numbers={"textbook_worst_relative_error": worst, "fe_elements": E, "fe_worst_relative": fe_worst,
                 "contact_mode": {"pole": i_c + 1, "beta": float(up[i_c]), "frequency_hz": float(f_c),
                                  "count_added": cnt}},
        tables={"textbook": Table(["case", "literature beta", "flexarm beta", "relative error", "rigid-body modes",
                                   "Wittrick-Williams count at the top"], rows, "Textbook beam eigenvalues"),
                "examples": Table(["arm", "tip and contact"] + [f"f_{n} [Hz]" for n in range(1, 7)]
                                  + [f"FE ({E}) max relative difference (beta)"], ex_rows,
                                  "Natural frequencies (tau = 0) of the example arms (undamped)")},
        figures={"contact_mode": Plot(fig, "The first 8 poles of G_yu (u = 0) of the 50 g sensor against the contact "
                                           "stiffness: the contact mode follows sqrt(K/M) across the beam modes.")},
        claims=findings)


# ---------------------------------------------------------------------------
def engine_step(ctx):
    """The general engine against the paper's closed forms, the 4 x 4 linear solve and the FE engine."""
    from ...model.bvp import arm_coefficients, boundary_functions, output_factor, output_num_den
    from ...model.bvpmatrix import solve_outputs
    from ...model.transfer import transfer_function
    from ...simulate.fem import fe_transfer_function

    s = np.concatenate([1j * np.array([0.5, 3.0, 17.3, 55.5, 130.1, 800.7]),
                        np.array([0.3 + 2j, -1 + 40j, 5 - 300j, 20 + 7j])])
    bf = boundary_functions(arm_coefficients(PAPER_ARM), s)
    paper_diff = 0.0
    for out in ("y", "lambda", "shear", "theta", "tau"):
        tf = transfer_function(out, k=paper.K_SIM if out == "y" else None)
        n, d = output_num_den(bf, out, "u", paper.K_SIM, output_factor(out, PAPER_ARM))
        paper_diff = max(paper_diff, float(np.max(np.abs(n / d / tf(s) - 1))))
    rows = []
    for key, arm in example_arms(ctx).items():
        ref = solve_outputs(arm, s, k=paper.K_SIM)
        b2 = boundary_functions(arm_coefficients(arm), s)
        diffs = []
        for out in ("y", "lambda", "shear", "theta", "tau"):
            n, d = output_num_den(b2, out, "u", paper.K_SIM, output_factor(out, arm))
            diffs.append(float(np.max(np.abs(n / d / ref[out] - 1))))
        G = transfer_function("y", k=paper.K_SIM, arm=arm)
        fe = [float(abs(fe_transfer_function(arm, "y", np.array([30j]), elements=E, k=paper.K_SIM)[0]
                        / G(np.array([30j]))[0] - 1)) for E in (8, 16, 32)]
        order = math.log2(fe[1] / fe[2]) if fe[2] > 0 else None
        rows.append([key, max(diffs)] + fe + [order])
    summary = (f"The general engine (the 4 x 4 boundary system reduced exactly in scaled closed form) reproduces the "
               f"paper's closed forms on the paper's arm to {paper_diff:.1e} relative (the paper's arm keeps its own "
               "closed forms: bit-for-bit the numbers of the paper's section); on the example arms it agrees with the "
               f"same boundary system solved as a linear system in a decaying-exponential basis to "
               f"{max(r[1] for r in rows):.1e}, and with the FE engine at s_hat = 30j at the order h^4 "
               f"(observed {min(r[5] for r in rows if r[5]):.2f} .. {max(r[5] for r in rows if r[5]):.2f}).")
    return StepResult(
        summary=summary,
        numbers={"paper_closed_forms_max_relative": paper_diff},
        tables={"agreement": Table(["arm", "closed form vs 4x4 solve (max rel.)", "FE 8 el. at 30j", "FE 16",
                                    "FE 32", "observed FE order"], rows,
                                   "The general engine against the independent 4 x 4 solve and the FE engine")},
        claims=[finding("realarms_engine.agreement", "the general engine agrees with the paper's closed forms, an "
                        "independent 4 x 4 solve and the FE engine", summary,
                        evidence={"summary": "max relative differences at 10 points of the s_hat plane, outputs y, "
                                  "lambda, root shear, theta, tau (tests/model/test_realarm_model.py)"})])


# ---------------------------------------------------------------------------
def rigid_step(ctx):
    """A rigid surface: the tip mass has no effect; a rotary inertia J > 0 moves both sets of k, however small."""
    from ...analysis.realarms import minimum_phase_set, passivity_interval
    from ...control import stability_degree
    from ...model.bvp import arm_coefficients, boundary_functions

    s = 1j * np.linspace(1.0, 3000.0, 200)
    d0 = boundary_functions(arm_coefficients(PAPER_ARM), s).den
    d1 = boundary_functions(arm_coefficients(PAPER_ARM.replace(tip_mass=5.0)), s).den
    mass_effect = float(np.max(np.abs(d1 - d0)))
    jr = np.geomspace(1e-7, 1e-1, 4 if ctx.quick else 13)
    rows, pmax, pmin, mmax, sdv = [], [], [], [], []
    for r in jr:
        a = PAPER_ARM.replace(tip_inertia=r * PAPER_ARM.rho * PAPER_ARM.length**3)
        pi = passivity_interval(a, 200)
        mp = minimum_phase_set(a, certify=False, R=20 * math.pi + 0.7)
        sd = stability_degree(paper.K_SIM, paper.K_I, arm=a)
        pmax.append(pi.k_max)
        pmin.append(pi.k_min)
        mmax.append(mp.k_max)
        sdv.append(sd.value)
        rows.append([float(r), a.tip_inertia, pi.k_min, pi.k_max, pi.limited_by["k_max"], mp.k_max,
                     mp.limited_by["k_max"], sd.value, sd.limited_by])
    sd0 = stability_degree(paper.K_SIM, paper.K_I).value
    sensor = EXAMPLE_ARMS["sensor"]
    check = minimum_phase_set(sensor)
    fig, (a1, a2) = _fig(2, figsize=(9.5, 4.2))
    a1.semilogx(jr, pmax, "o-", label="passive: k_max")
    a1.semilogx(jr, mmax, "s-", label="minimum phase: k_max")
    for v, lab in ((0.5, "1/2"), (2 - _SQRT2, "2 - sqrt 2"), (K_PASS_ROBUST, "sqrt 2 - 1")):
        a1.axhline(v, color="0.6", lw=0.8, ls=":")
        a1.text(jr[0], v + 0.005, lab, fontsize=7, color="0.4")
    a1.axhline(paper.K_SIM, color="C3", lw=0.8, label=f"paper's k = {paper.K_SIM:g}")
    a1.set_xlabel("J/(rho l^3)")
    a1.set_ylabel("k")
    a1.set_title("rigid surface: the sets of k against J (J = 0: 1/2, 2 - sqrt 2)", fontsize=9)
    a1.legend(fontsize=7)
    a2.semilogx(jr, sdv, "o-")
    a2.axhline(sd0, color="0.5", ls="--", lw=0.8, label=f"J = 0 (paper): {sd0:.4g}")
    a2.axhline(paper.K_I * (1 - paper.K_SIM - _SQRT2 * paper.K_SIM), color="C3", ls=":", lw=0.8,
               label="k_I (1 - k - sqrt2 k): the high modes' limit")
    a2.set_xlabel("J/(rho l^3)")
    a2.set_ylabel("stability degree (1/T)")
    a2.set_title(f"the paper's design k = {paper.K_SIM:g}, k_I = {paper.K_I:g}", fontsize=9)
    a2.legend(fontsize=7)
    comp = (f"on a rigid surface the tip mass never moves (w(l) = 0) and has no effect at all (the denominator of "
            f"G_yu is unchanged to {mass_effect:.1g} for M = 5 kg); a rotary inertia J > 0, however small, blocks "
            f"the tip rotation at high frequency: the high-mode residues tend to l A_n/2 = 1 - k + sqrt2 k (-1)^(n+1), "
            f"so G_yu/s is positive real only for -(1 + sqrt2) <= k <= sqrt2 - 1 = {K_PASS_ROBUST:.6f} (the paper's "
            f"k <= 1/2 for J = 0), and minimum phase only for k <= 1/2 (the paper's 2 - sqrt 2): over "
            f"J/(rho l^3) = {jr[0]:.0e} .. {jr[-1]:.0e} the passive k_max is {min(pmax):.6f} .. {max(pmax):.6f} and "
            f"the minimum-phase k_max {min(mmax):.6f} .. {max(mmax):.6f}; the 50 g sensor (J = 2e-5 kg m^2): passive "
            f"{passivity_interval(sensor, 200).k_min:.6f} <= k <= {passivity_interval(sensor, 200).k_max:.6f}, minimum "
            f"phase k <= {check.k_max:.6f} (argument-principle checks "
            f"{'agree' if check.certified else 'DISAGREE'}). The paper's design k = {paper.K_SIM:g} stays inside, "
            f"but the stability degree at k_I = {paper.K_I:g} falls from {sd0:.4g} (1/T) to {min(sdv):.4g} .. "
            f"{max(sdv):.4g}: the high modes decay only at k_I (1 - k - sqrt2 k) = "
            f"{paper.K_I * (1 - paper.K_SIM - _SQRT2 * paper.K_SIM):.4g}")
    return StepResult(
        summary="Beyond the paper: " + comp + ".",
        numbers={"mass_effect_on_denominator": mass_effect, "passive_k_max": pmax, "passive_k_min": pmin,
                 "minimum_phase_k_max": mmax, "stability_degree": sdv, "stability_degree_paper": sd0,
                 "inertia_ratios": jr, "k_pass_robust": K_PASS_ROBUST},
        tables={"inertia": Table(["J/(rho l^3)", "J [kg m^2]", "passive k_min", "passive k_max", "limited by",
                                  "minimum-phase k_max", "limited by", "stability degree at the design [1/T]",
                                  "limited by"], rows, "Rigid surface: the sets of k and the design's stability "
                                                       "degree against the tip rotary inertia")},
        figures={"inertia": Plot(fig, "Rigid surface: the passive and minimum-phase k_max against the tip rotary "
                                      "inertia, and the stability degree of the paper's design.")},
        claims=[finding("realarms_rigid.inertia", "on a rigid surface a tip mass has no effect, and any tip rotary "
                        "inertia J > 0 shrinks the passive set of k from k <= 1/2 to -(1 + sqrt2) <= k <= sqrt2 - 1 "
                        "and the minimum-phase set from k <= 2 - sqrt2 to k <= 1/2", comp,
                        evidence={"figure": "inertia", "summary": "exact residues at the certified poles (modes 1..N "
                                  "past the crossover) and the high-frequency residue limits; minimum-phase bounds "
                                  "from the double zeros and the high-frequency zeros; argument-principle checks on "
                                  "the 50 g sensor; docs/real-arms.md Sec. 5-6",
                                  "command": "flexarm minphase --params examples/arms/sensor.toml"})])


# ---------------------------------------------------------------------------
def _map_figure(m, key, title, levels=(0.0, paper.K_SIM, 0.5)):
    from matplotlib.colors import Normalize

    fig, ax = _fig(figsize=(7.2, 4.6))
    X, Y = np.meshgrid(m["xs"], m["ys"])
    Z = np.clip(m[key], -0.5, 1.0)
    pc = ax.pcolormesh(X, Y, Z, shading="nearest", cmap="viridis", norm=Normalize(-0.5, 1.0))
    fig.colorbar(pc, ax=ax, label=key.replace("_", " ") + " (clipped to [-0.5, 1])")
    cs = ax.contour(X, Y, m[key], levels=list(levels), colors=["w", "r", "orange"], linewidths=1.0)
    ax.clabel(cs, fmt="%.2g", fontsize=7)
    ax.set_xscale("log")
    ax.set_xlabel("K l^3 / EI")
    ax.set_ylabel("M / (rho l)")
    ax.set_title(title, fontsize=9)
    return fig


def compliant_step(ctx):
    """A compliant surface: the passive and minimum-phase k_max over (K l^3/EI, M/(rho l)); the stiff limit."""
    from ...analysis.realarms import _with_ratios, k_bounds_map, minimum_phase_verdict, passivity_interval
    from ...control import arm_plant, stability_degree

    nx, ny = (5, 3) if ctx.quick else (13, 7)
    xs = np.geomspace(1.0, 1e6, nx)
    ys = np.linspace(0.0, 1.0, ny)
    sensor = EXAMPLE_ARMS["sensor"]
    m0 = k_bounds_map(PAPER_ARM, "contact_stiffness_ratio", xs, "tip_mass_ratio", ys)
    mJ = k_bounds_map(PAPER_ARM.replace(tip_inertia=sensor.tip_inertia), "contact_stiffness_ratio", xs,
                      "tip_mass_ratio", ys)
    # the stiff limit of a massless, inertia-free tip
    stiff = []
    for K in ((1e4, 1e8) if ctx.quick else (1e2, 1e4, 1e6, 1e8, 1e10)):
        a = _with_ratios(PAPER_ARM, contact_stiffness_ratio=K)
        pi = passivity_interval(a, 200)
        stiff.append([K, pi.k_min, pi.k_max, pi.limited_by["k_max"]])
    # cross-checks at sample points: the argument principle (minimum phase) and the closed loop (passivity)
    checks, agree = [], True
    pts = [(1e2, 0.0), (1e4, 0.2), (3e3, 1.0), (1e5, 0.4)] if not ctx.quick else [(1e4, 0.2)]
    for K, M in pts:
        a = _with_ratios(PAPER_ARM, contact_stiffness_ratio=K, tip_mass_ratio=M)
        pi = passivity_interval(a, 200)
        for kk in (pi.k_max - 0.03, pi.k_max + 0.03):
            sd = stability_degree(arm_plant(kk, a), 1.0, arm=a).value
            ok = (sd > 0) == (kk <= pi.k_max)
            v = minimum_phase_verdict(a, kk, R=20 * math.pi + 0.7)
            agree &= ok
            checks.append([K, M, kk, pi.contains(kk), sd, ok, v["minimum_phase"], v["rhp_zeros"]])
    comp = EXAMPLE_ARMS["sensor_compliant"]
    pc = passivity_interval(_undamped(comp), 400)
    sd_u = stability_degree(paper.K_SIM, paper.K_I, arm=_undamped(comp))
    sd_c = stability_degree(paper.K_SIM, paper.K_I, arm=comp)
    frac = float(np.mean(m0["passive_max"] >= paper.K_SIM))
    fracJ = float(np.mean(mJ["passive_max"] >= paper.K_SIM))
    text = (f"over K l^3/EI = 1 .. 1e6 and M/(rho l) = 0 .. 1 the passive k_max ranges "
            f"{np.nanmin(m0['passive_max']):.3g} "
            f".. {np.nanmax(m0['passive_max']):.3g} without rotary inertia (k = {paper.K_SIM:g} passive at "
            f"{100 * frac:.0f} % of the grid) and {np.nanmin(mJ['passive_max']):.3g} .. "
            f"{np.nanmax(mJ['passive_max']):.3g} "
            f"with the 50 g sensor's J ({100 * fracJ:.0f} %); the minimum-phase k_max {np.nanmin(m0['mp_max']):.3g} .. "
            f"{np.nanmax(m0['mp_max']):.3g}. A stiffer surface does not bring the paper back: for a massless tip the "
            f"passive k_max tends to sqrt2 - 1 = {K_PASS_ROBUST:.6f}, not 1/2 ("
            + ", ".join(f"K l^3/EI = {r[0]:.0e}: {r[2]:.6f}" for r in stiff)
            + "): near the frequency where the spring matches the beam's tip stiffness, K = EI beta^3/l^3, the "
            "residues "
            "reach 1 - k - sqrt2 k. The 50 g sensor on K = 5e4 N/m (K l^3/EI = "
            f"{comp.contact_stiffness_ratio:.4g}, M/(rho l) = {comp.tip_mass_ratio:.4g}): passive only for "
            f"{pc.k_min:.4f} <= k <= {pc.k_max:.4f} ({pc.limited_by['k_max']}: the contact mode); the paper's design "
            f"k = {paper.K_SIM:g}, k_I = {paper.K_I:g} is unstable, growth {-sd_u.value / comp.T:.3g} 1/s without "
            f"contact damping and {-sd_c.value / comp.T:.3g} 1/s with c = {comp.contact_damping:g} N s/m "
            f"({sd_c.limited_by})")
    figs = {"passive_map": Plot(_map_figure(m0, "passive_max", "passive k_max, J = 0"),
                                "Compliant surface, no rotary inertia: the largest k for which G_yu/s is positive "
                                "real (red: k = 0.4, orange: 1/2)."),
            "passive_map_sensor": Plot(_map_figure(mJ, "passive_max", "passive k_max, J = 2e-5 kg m^2"),
                                       "The same with the 50 g sensor's rotary inertia."),
            "minphase_map": Plot(_map_figure(m0, "mp_max", "minimum-phase k_max, J = 0"),
                                 "Compliant surface: the largest k for which G_yu is minimum phase.")}
    rows = []
    for i, M in enumerate(ys):
        for j, K in enumerate(xs):
            rows.append([float(K), float(M), m0["passive_min"][i, j], m0["passive_max"][i, j], m0["mp_min"][i, j],
                         m0["mp_max"][i, j], mJ["passive_max"][i, j], mJ["mp_max"][i, j]])
    return StepResult(
        summary="Beyond the paper: on a compliant surface " + text + ".",
        numbers={"stiff_limit": stiff, "cross_checks_agree": bool(agree), "sensor_compliant_passive": [pc.k_min,
                                                                                                      pc.k_max],
                 "design_growth_per_s_undamped": -sd_u.value / comp.T,
                 "design_growth_per_s_damped": -sd_c.value / comp.T},
        tables={"map": Table(["K l^3/EI", "M/(rho l)", "passive k_min", "passive k_max", "minimum-phase k_min",
                              "minimum-phase k_max", "passive k_max (J sensor)", "minimum-phase k_max (J sensor)"],
                             rows, "The sets of k over the contact stiffness and the tip mass"),
                "stiff": Table(["K l^3/EI", "passive k_min", "passive k_max", "limited by"], stiff,
                               "A massless tip on a stiffer and stiffer surface"),
                "checks": Table(["K l^3/EI", "M/(rho l)", "k", "passive", "stability degree at k_I = 1 [1/T]",
                                 "agrees", "minimum phase (argument principle)", "RHP zeros"], checks,
                                "Independent cross-checks at sample points: the closed loop is stable just inside the "
                                "passive set and unstable just outside")},
        figures=figs,
        claims=[finding("realarms_compliant.sets", "on a compliant surface the passive and minimum-phase sets of k "
                        "depend on the contact stiffness and the tip mass; they tend to -(1 + sqrt2) <= k <= sqrt2 - 1 "
                        "and k <= 1/2 for a stiff surface, not to the paper's sets", text,
                        evidence={"figure": "passive_map", "summary": "flexarm.analysis.realarms.k_bounds_map "
                                  "(residues at the certified poles, critical values of the double zeros); "
                                  "cross-checked "
                                  "by the exact closed loop and argument-principle counts at sample points "
                                  f"({'all agree' if agree else 'DISAGREEMENT'})",
                                  "command": "flexarm minphase --params examples/arms/sensor_compliant.toml"}),
                finding("realarms_compliant.contact_mode", "the contact mode of a tip mass on a compliant surface "
                        "breaks "
                        "the pole-zero interlacing at the paper's k = 0.4: the design is unstable",
                        f"50 g sensor on K = 5e4 N/m: passive only for {pc.k_min:.4f} <= k <= {pc.k_max:.4f} "
                        f"({pc.limited_by['k_max']}); at k = 0.4, k_I = 7.533 the contact mode grows at "
                        f"{-sd_u.value / comp.T:.3g} 1/s (undamped), {-sd_c.value / comp.T:.3g} 1/s with c = 2 N s/m",
                        evidence={"summary": "exact closed-loop poles of ArmPlant (contact damping by continuation, "
                                  "argument-principle count), the residue of the contact mode",
                                  "command": "flexarm closedloop --k 0.4 --ki 7.533 --params "
                                             "examples/arms/sensor_compliant.toml"})])


# ---------------------------------------------------------------------------
def output_step(ctx):
    """The output redefinition with the tip shear (the force a sensor between beam and end effector measures)."""
    from ...analysis.realarms import k_bounds_map, passivity_interval
    from ...control import ArmPlant, stability_degree

    comp = EXAMPLE_ARMS["sensor_compliant"]
    und = _undamped(comp)
    py = passivity_interval(und, 400, "y")
    pt = passivity_interval(und, 400, "y_tip")
    nres = 10
    ry, rt = py.residues(paper.K_SIM)[:nres], pt.residues(paper.K_SIM)[:nres]
    sd_y = stability_degree(ArmPlant(paper.K_SIM, comp, "y"), paper.K_I)
    sd_t = stability_degree(ArmPlant(paper.K_SIM, comp, "y_tip"), paper.K_I)
    sd_tu = stability_degree(ArmPlant(paper.K_SIM, und, "y_tip"), paper.K_I)
    nx, ny = (5, 3) if ctx.quick else (13, 7)
    xs = np.geomspace(1.0, 1e6, nx)
    ys = np.linspace(0.05, 1.0, ny)
    mt = k_bounds_map(PAPER_ARM.replace(tip_inertia=comp.tip_inertia), "contact_stiffness_ratio", xs,
                      "tip_mass_ratio", ys, output="y_tip")
    frac = float(np.mean(mt["passive_max"] >= paper.K_SIM))
    rows = [[n + 1, float(py.beta[n] ** 2), float(ry[n]), float(rt[n])] for n in range(nres)]
    fig, ax = _fig(figsize=(7.0, 4.0))
    n = np.arange(1, nres + 1)
    ax.axhline(0, color="k", lw=0.6)
    ax.plot(n - 0.1, ry, "o", label="y = k lambda + (k-1) EI v_xxx(0)")
    ax.plot(n + 0.1, rt, "s", label="y_tip = k EI w_xxx(l) + (k-1) EI v_xxx(0)")
    ax.set_xlabel("pole n of G_yu")
    ax.set_ylabel("l A_n / 2 at k = 0.4")
    ax.set_title("50 g sensor on K = 5e4 N/m: the residues of G/s (negative: not passive)", fontsize=9)
    ax.legend(fontsize=8)
    text = (f"measuring the tip shear EI w_xxx(l) = lambda + M w_tt(l) (the force a sensor between the beam and the "
            f"end effector measures, the tip mass's inertia force included) instead of the contact force: for the 50 g "
            f"sensor on K = 5e4 N/m the passive set grows from {py.k_min:.4f} <= k <= {py.k_max:.4f} to "
            f"{pt.k_min:.4f} <= k <= {pt.k_max:.6f} ({pt.limited_by['k_max']}: the rigid surface's sqrt2 - 1 with "
            f"J > 0); all residues at k = {paper.K_SIM:g} are positive ({int(np.sum(pt.residues(paper.K_SIM) < 0))} "
            f"negative of {pt.modes}, against {int(np.sum(py.residues(paper.K_SIM) < 0))} with lambda), and the "
            f"paper's design becomes stable: stability degree {sd_t.value:.4g} (1/T) = {sd_t.value / comp.T:.4g} 1/s "
            f"with c = 2 N s/m ({sd_t.limited_by}), {sd_tu.value:.4g} (1/T) without (with lambda: {sd_y.value:.4g}). "
            f"Why: the beam's two end shears are the outputs the paper's proof uses; the tip body then sits outside "
            f"the measured forces, and at high frequency the mass pins the tip, so the residues tend to the rigid "
            f"surface's (docs/real-arms.md Sec. 7). Over the grid K l^3/EI = 1 .. 1e6, M/(rho l) = 0.05 .. 1 (J of "
            f"the sensor) k = {paper.K_SIM:g} is passive with y_tip at {100 * frac:.0f} % of the points (passive k_max "
            f"{np.nanmin(mt['passive_max']):.3g} .. {np.nanmax(mt['passive_max']):.3g}); it is no cure-all: "
            f"a heavy tip on a soft surface still breaks the interlacing at low modes")
    return StepResult(
        summary="Beyond the paper: " + text + ".",
        numbers={"passive_y": [py.k_min, py.k_max], "passive_y_tip": [pt.k_min, pt.k_max],
                 "stability_degree_y": sd_y.value, "stability_degree_y_tip": sd_t.value,
                 "stability_degree_y_tip_undamped": sd_tu.value, "grid_fraction_passive_at_design": frac},
        tables={"residues": Table(["n", "omega_hat_n", "l A_n/2 (y)", "l A_n/2 (y_tip)"], rows,
                                  "Residues of G/s at k = 0.4, the 50 g sensor on K = 5e4 N/m (undamped)"),
                "map": Table(["K l^3/EI", "M/(rho l)", "passive k_min (y_tip)", "passive k_max (y_tip)",
                              "minimum-phase k_max (y_tip)"],
                             [[float(xs[j]), float(ys[i]), mt["passive_min"][i, j], mt["passive_max"][i, j],
                               mt["mp_max"][i, j]] for i in range(ys.size) for j in range(xs.size)],
                             "The sets of k with the tip-shear output, J of the 50 g sensor")},
        figures={"residues": Plot(fig, "Residues l A_n/2 of G/s at k = 0.4 for the contact-force output y and the "
                                       "tip-shear output y_tip (50 g sensor, K = 5e4 N/m)."),
                 "passive_map_tip": Plot(_map_figure(mt, "passive_max", "passive k_max, output y_tip, J = 2e-5"),
                                         "With the tip-shear output: the largest passive k (red: 0.4).")},
        claims=[finding("realarms_output.tip_shear", "an output with the tip shear (contact force plus the tip mass's "
                        "inertia force) in place of the contact force restores passivity at the paper's k = 0.4 for "
                        "the 50 g sensor on a compliant surface", text,
                        evidence={"figure": "residues", "summary": "residue signs at the certified poles and the "
                                  "high-frequency limits (flexarm.analysis.realarms.passivity_interval, output "
                                  "'y_tip'), closed-loop poles of ArmPlant(output='y_tip')"})])


# ---------------------------------------------------------------------------
def arms_step(ctx):
    """The example arms (and the study's): the sets of k, the paper's design, its response in time (FE)."""
    from ...analysis.realarms import minimum_phase_set, passivity_interval
    from ...control import stability_degree
    from ...simulate import simulate

    rows, holds_all = [], True
    T_end = 0.4 if ctx.quick else 0.6
    E = 8 if ctx.quick else 16
    fig, axs = _fig(2, figsize=(9.5, 4.0))
    for key, arm in example_arms(ctx).items():
        und = _undamped(arm)
        if arm.uses_paper_model:
            lo, hi, mlo, mhi = -math.inf, 0.5, -math.inf, 2 - _SQRT2
        else:
            pi = passivity_interval(und, 400)
            mp = minimum_phase_set(und)
            lo, hi, mlo, mhi = pi.k_min, pi.k_max, mp.k_min, mp.k_max
        sd = stability_degree(paper.K_SIM, paper.K_I, arm=arm)
        holds_all &= sd.value > 0
        r = simulate(paper.K_SIM, paper.K_I, T_end, arm=arm, method="fem", elements=E, estimate_error=False)
        axs[0].plot(r.t, r.lam, label=key)
        axs[1].plot(r.t, r.tau, label=key)
        rows.append([key, arm.describe_tip() or "paper's boundary", lo, hi, mlo, mhi, sd.value, sd.value / arm.T,
                     sd.limited_by, float(np.max(np.abs(r.lam))), bool(r.contact["lost"])])
    axs[0].set_ylim(-1.0, 3.0)
    axs[0].set_xlabel("t (s)")
    axs[0].set_ylabel("contact force lambda (N)")
    axs[1].set_ylim(-3.0, 6.0)
    axs[1].set_xlabel("t (s)")
    axs[1].set_ylabel("joint torque tau (N m)")
    axs[0].legend(fontsize=8)
    axs[0].set_title(f"Fig. 5 case (y_d = 1 - exp(-10 t), k = {paper.K_SIM:g}, k_I = {paper.K_I:g}), FE", fontsize=9)
    bad = [r[0] for r in rows if not r[6] > 0]
    computed = ("unstable on " + ", ".join(bad) if bad else "stable on every example arm") + " (" + "; ".join(
        f"{r[0]}: stability degree {r[6]:.4g} (1/T), {r[8]}" for r in rows) + ")"
    claim = qualitative_claim(
        "realarms_arms.globally_stable", "the passivity-based integral controller gives a globally stable closed "
        "loop (read for a real arm: the paper's design k = 0.4, k_I = 7.533 on the example arms)", "Sec. 1, Sec. 4",
        "globally stable", computed, holds_all,
        evidence={"figure": "response", "summary": "exact closed-loop poles over all modes (flexarm.control.ArmPlant, "
                  "the argument-principle count, the asymptotic tail) and the FE response",
                  "command": "flexarm closedloop --k 0.4 --ki 7.533 --params examples/arms/sensor_compliant.toml"})
    summary = ("The example arms of examples/arms/ (the paper's, a 50 g force sensor at the tip, the same on a "
               "compliant surface K = 5e4 N/m, c = 2 N s/m" + (", and this study's arm" if "study" in example_arms(ctx)
                                                             else "") + f"): {computed}.")
    return StepResult(
        summary=summary,
        numbers={"arms": {r[0]: {"passive": [r[2], r[3]], "minimum_phase": [r[4], r[5]], "stability_degree": r[6]}
                          for r in rows}},
        tables={"arms": Table(["arm", "tip and contact", "passive k_min", "passive k_max", "minimum-phase k_min",
                               "minimum-phase k_max", "stability degree at the design [1/T]", "[1/s]", "limited by",
                               f"max |lambda| in {T_end:g} s [N]", "contact lost"], rows,
                              "The example arms: the sets of k (undamped) and the paper's design")},
        figures={"response": Plot(fig, f"The Fig. 5 case on the example arms (FE, {E} elements): the paper's design "
                                       "on the compliant surface diverges.")},
        claims=[claim])


def register(steps) -> None:
    """Append the real-arm steps (``real_arms=True``: they run with ``--real-arms``, or for a real arm)."""
    steps.add("realarms_modes", "Beyond the paper, real arms: natural frequencies, textbook checks, the contact mode",
              real_arms=True)(modes_step)
    steps.add("realarms_engine", "Beyond the paper, real arms: the general engine against three others",
              real_arms=True)(engine_step)
    steps.add("realarms_rigid", "Beyond the paper, real arms: a tip body on a rigid surface", real_arms=True)(
        rigid_step)
    steps.add("realarms_compliant", "Beyond the paper, real arms: a compliant surface", real_arms=True)(
        compliant_step)
    steps.add("realarms_output", "Beyond the paper, real arms: an output with the tip shear restores passivity",
              real_arms=True)(output_step)
    steps.add("realarms_arms", "Beyond the paper, real arms: the example arms and the paper's design",
              real_arms=True)(arms_step)
