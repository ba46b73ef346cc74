"""``flexarm simulate``: time response of the closed loop (Figs. 5 and 6) with the three engines."""

from __future__ import annotations

import click

from ..fileio import FIGURE_SUFFIXES, save_figure, write_atomic
from ..ranges import (
    ANGLE_RANGE,
    DT_RANGE,
    ELEMENTS_RANGE,
    FORCE_RANGE,
    MODES_RANGE,
    PENALTY_RANGE,
    SIM_KI_RANGE,
    T_END_RANGE,
)
from ..validation import InputError
from ._common import (
    KType,
    arm_options,
    console,
    emit,
    force_option,
    number_option,
    output_path,
    warn,
    within_budget,
    wrote,
)
from ._sampled import controller_options, make_controller

#: above this many mode-samples (modes x samples x runs) a progress bar is shown
PROGRESS_WORK = 2e7


def register(group: click.Group) -> None:
    group.add_command(simulate_cmd)


def _progress_runner(work: float, enabled: bool):
    """A context manager yielding a progress callback (a rich bar on stderr for long runs)."""
    import contextlib

    if not enabled or work < PROGRESS_WORK:
        return contextlib.nullcontext(None)
    con = console()
    if not con.is_terminal:
        return contextlib.nullcontext(None)
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    @contextlib.contextmanager
    def bar():
        with Progress(TextColumn("simulating"), BarColumn(), TextColumn("{task.percentage:>3.0f}%"),
                      TimeElapsedColumn(), console=con, transient=True) as prog:
            task = prog.add_task("sim", total=1.0)
            yield lambda f: prog.update(task, completed=f)

    return bar()


@click.command("simulate", short_help="Closed-loop time responses (Figs. 5, 6) with three engines.")
@click.option("--k", type=KType(), default=0.4, show_default=True,
              help="Output weight k of Eq. (18). Range: [-1e6, 1).")
@number_option("--ki", rng=SIM_KI_RANGE, default=7.533, help="Integral gain k_I of Eq. (28) (0: open loop).")
@number_option("--t-end", "t_end", rng=T_END_RANGE, default=2.0, help="Final time [s].")
@click.option("--method", type=click.Choice(["modal", "product", "fem"]), default="modal", show_default=True,
              help="Engine: exact modal expansion, the paper's truncated products, or finite elements.")
@number_option("--modes", rng=MODES_RANGE, default=128, help="Modes (modal) or pole-zero pairs (product).")
@number_option("--elements", rng=ELEMENTS_RANGE, default=32, help="Finite elements (fem).")
@click.option("--reference", default=None, metavar="EXPR|FILE",
              help="y_d(t) [N]: a formula in t (e.g. '1 - exp(-10*t)', the default) or a CSV file (t, y_d).")
@number_option("--disturbance-theta", "delta_theta", rng=ANGLE_RANGE, default=0.0,
               help="Fig. 6: initial joint-angle offset from the steady state [rad] (paper: -0.2).")
@click.option("--perturbation", type=click.Choice(["input-step", "bumpless", "smooth"]), default="input-step",
              show_default=True, help="Reading of the Fig. 6 offset (docs/simulation.md, section 6).")
@number_option("--steady-lambda", "steady_lambda", rng=FORCE_RANGE, default=None,
               help="Start from the closed-loop steady state with this contact force [N].")
@click.option("--disturbance", "disturbance", default=None, metavar="EXPR|FILE",
              help="Additive input disturbance d(t) [N m] at the plant input.")
@number_option("--dt", rng=DT_RANGE, default=None, help="Output step [s] (default min(1 ms, t_end/1000)).")
@click.option("--csv", "csv_path", type=click.Path(dir_okay=False), default=None, help="Write the signals as CSV.")
@click.option("--plot", "plot_path", type=click.Path(dir_okay=False), default=None,
              help="Save the Fig. 5/6 three-panel figure (.png, .svg, .pdf).")
@click.option("--contact", type=click.Choice(["bilateral", "unilateral"]), default="bilateral", show_default=True,
              help="bilateral: the paper's model (the surface holds the tip); unilateral: the surface only pushes, "
                   "the tip may lift off and hit it again (docs/unilateral.md; methods modal and fem).")
@number_option("--penalty", rng=PENALTY_RANGE, default=None,
               help="Penalty stiffness of a rigid surface under --contact unilateral, fem engine [N/m] (default 1e6).")
@click.option("--compare", is_flag=True, help="Run all three engines on the case and print their largest differences.")
@click.option("--no-error-estimate", "no_estimate", is_flag=True,
              help="Skip the runs at doubled/halved resolution (faster; no error estimate).")
@force_option
@controller_options
@arm_options
def simulate_cmd(k, ki, t_end, method, modes, elements, reference, delta_theta, perturbation, steady_lambda,
                 disturbance, dt, csv_path, plot_path, contact, penalty, compare, no_estimate, force, arm, as_json,
                 sampled):
    """Closed-loop time response: contact force, joint torque, root moment, joint angle.

    Defaults reproduce Fig. 5 (y_d = 1 - exp(-10 t), k = 0.4, k_I = 7.533, 0..2 s).
    `--disturbance-theta -0.2` gives Fig. 6 (start at the 1 N steady state with the
    joint angle offset). JSON has the final values, metrics (rise time, 2% settling
    time, overshoot, peak torque, steady-state error), the contact-loss flag and the
    engine's error estimate (change when the resolution is doubled).
    `--sample-rate HZ` runs a digital controller instead (zero-order hold; sampler, integrator, delay,
    torque limit with anti-windup, sensor noise, structural damping: docs/sampled.md).
    """
    from ..simulate import simulate, simulation_cost, time_grid
    from ..simulate.compare import compare_engines

    output_path(csv_path, "--csv")
    output_path(plot_path, "--plot", suffixes=FIGURE_SUFFIXES)
    if (compare or method == "fem") and ki == 0:
        raise click.UsageError("--ki 0 (the open loop) needs the modal or product engine, without --compare")
    times = time_grid(t_end, dt)  # checks t_end and dt first
    controller, damping = make_controller(sampled)
    if controller is not None and compare:
        raise InputError("--compare runs the continuous engines; drop it with --sample-rate")
    unilateral = contact == "unilateral"
    if unilateral:
        if method == "product":
            raise InputError("--contact unilateral needs --method modal (mode switching) or fem, not product")
        if delta_theta != 0.0:
            raise InputError("--contact unilateral starts from rest or --steady-lambda; drop --disturbance-theta")
    elif penalty is not None:
        raise InputError("--penalty sets the regularised rigid surface of --contact unilateral")
    case = dict(k=k, ki=ki, arm=arm, reference=reference, modes=modes, elements=elements, t=times,
                steady_lambda=steady_lambda, delta_theta=delta_theta, perturbation=perturbation,
                disturbance=disturbance, estimate_error=not no_estimate)
    periods = controller.rate * float(times[-1]) if controller is not None else 0.0
    cost = simulation_cost(method, modes=modes, elements=elements, samples=max(times.size, int(periods))
                           if unilateral else times.size,
                           estimate_error=not no_estimate, compare=compare, periods=periods, contact=contact)
    within_budget(cost, force=force, hint="lower --modes/--elements, raise --dt, shorten --t-end, lower "
                                          "--sample-rate or pass --no-error-estimate")
    if controller is not None:
        case.update(controller=controller, damping=damping)
    if unilateral:
        case.update(contact=contact, penalty=penalty)
    runs = 3.5 if not no_estimate else 1.0
    work = (modes if method != "fem" else 4 * elements) * times.size * runs * (3 if compare else 1)
    with _progress_runner(work, not as_json) as prog:
        if compare:
            cmp = compare_engines(methods=("modal", "fem") if unilateral else ("modal", "product", "fem"), **case)
            results = cmp["results"]
            res = results.get(method) or results["modal"]
        else:
            res = simulate(method=method, progress=prog, **case)
            cmp = None
    if csv_path:
        write_atomic(csv_path, res.to_csv())
    if plot_path:
        import matplotlib

        matplotlib.use("Agg", force=False)
        fig = None
        for r in (cmp["results"].values() if cmp else [res]):
            fig = r.plot(fig)
        save_figure(fig, plot_path)
    if as_json:
        d = res.to_dict()
        if cmp:
            d["compare"] = {"differences": cmp["differences"],
                            "engines": {m: {"resolution": r.resolution, "final": r.final,
                                            "error_estimate": r.error_estimate}
                                        for m, r in cmp["results"].items()}}
        emit(d)
    else:
        click.echo(res.summary(warnings=False))
        if cmp:
            click.echo("\nLargest differences between engines:")
            for pair, diffs in cmp["differences"].items():
                click.echo(f"  {pair:<15} " + "  ".join(f"{key} {v:.3e}" for key, v in diffs.items()))
    for w in res.warnings:
        warn(w)
    wrote(csv_path, plot_path, as_json=as_json)
