"""``flexarm sweep``: grid and Monte-Carlo studies of the exact closed loop, chunked on Dask."""

from __future__ import annotations

import click

from ..ranges import CHUNK_SIZE_RANGE, SAMPLES_RANGE, SEED_RANGE, TASK_POINTS_RANGE, WORKERS_RANGE
from ..validation import InputError
from ._common import arm_options, emit, force_option, number_option, output_path, within_budget

#: CLI options for parameters: option name -> canonical parameter
_PARAM_OPTIONS = {
    "k": "k", "ki": "ki", "rho": "rho", "EI": "EI", "length": "length", "hub_inertia": "hub_inertia",
    "delta_inertia": "delta_inertia", "inertia_error_ratio": "inertia_error_ratio", "g_lambda": "g_lambda",
    "g_shear": "g_shear", "delay": "delay", "damping": "damping",
    "tip_mass": "tip_mass", "tip_inertia": "tip_inertia", "contact_stiffness": "contact_stiffness",
    "contact_damping": "contact_damping", "sample_rate": "sample_rate",
    "torque_limit": "torque_limit", "contact_law": "contact_law",
}


def register(group: click.Group) -> None:
    group.add_command(sweep_cmd)


def _param_options(func):
    helps = {
        "k": "Output weight k (Eq. 18).", "ki": "Integral gain k_I (Eq. 28).", "rho": "Mass per length [kg/m].",
        "EI": "Bending stiffness [N m^2].", "length": "Link length l [m].", "hub_inertia": "Hub inertia I_h [kg m^2].",
        "delta_inertia": "Residual hub inertia I_h - I_h_hat [kg m^2].",
        "inertia_error_ratio": "(I_h - I_h_hat)/I_h.", "g_lambda": "Contact-force sensor gain.",
        "g_shear": "Root-shear sensor gain.", "delay": "Loop delay [s].",
        "damping": "Kelvin-Voigt damping (damping ratio of mode 1, <= 0.05).",
        "tip_mass": "Tip mass M [kg].", "tip_inertia": "Tip rotary inertia J [kg m^2].",
        "contact_stiffness": "Contact stiffness K [N/m] (> 0).", "contact_damping": "Contact damping c [N s/m].",
        "sample_rate": "Sample rate of a digital controller [Hz] (0 <= HZ <= 1e7; 0: continuous; --delay is then "
                       "its computation delay).",
        "torque_limit": "Limit |u| of the digital controller [N m] (>= 0; 0: none; response metric).",
        "contact_law": "Contact law of the response and contact metrics: 0 bilateral, 1 unilateral (0,1 sweeps both).",
    }
    aliases = {"length": ["--l"], "hub_inertia": ["--I_h", "--I-h"], "ki": ["--k_I"]}
    for name in reversed(list(_PARAM_OPTIONS)):
        decls = [f"--{name.replace('_', '-')}"] + ([f"--{name}"] if "_" in name else []) + aliases.get(name, [])
        func = click.option(*decls, name, type=str, default=None, metavar="RANGE",
                            help=helps[name] + " A value, start:stop:count[:log] or a,b,c.")(func)
    return func


@click.command("sweep", short_help="Grid and Monte-Carlo studies of the exact closed loop, on Dask.")
@click.option("--spec", "spec_path", type=click.Path(dir_okay=False), default=None,
              help="Study file (TOML, [sweep] table; see docs/robustness.md). CLI values override it.")
@_param_options
@number_option("--samples", rng=SAMPLES_RANGE, default=None,
               help="Monte Carlo: number of samples (distributions from --dist or the spec).")
@number_option("--seed", rng=SEED_RANGE, default=None, help="Monte Carlo: seed (default 0).")
@click.option("--dist", "dists", multiple=True, metavar="NAME=KIND:A:B",
              help="Monte-Carlo distribution, repeatable: normal:MEAN:STD[:LOW:HIGH], uniform:LOW:HIGH, "
                   "lognormal:MEDIAN:SIGMA, loguniform:LOW:HIGH.")
@number_option("--chunk-size", rng=CHUNK_SIZE_RANGE, default=None, help="Points per chunk (default from the study "
                                                                       "size).")
@click.option("--metric", "metrics", multiple=True, help="Extra metric (repeatable): response "
              "(overshoot, settling time, peak torque from flexarm.simulate), contact (separations, time separated, "
              "largest gap, impact velocity, min lambda under the point's contact law).")
@click.option("--out", "out", type=click.Path(file_okay=False), default=None,
              help="Output directory: chunks (Parquet), manifest, results.parquet, summary.json, figures.")
@click.option("--resume", is_flag=True, help="Continue the study in --out (same spec), computing missing chunks.")
@click.option("--scheduler", default=None, metavar="ADDRESS", help="Existing Dask scheduler (used unchanged).")
@number_option("--workers", rng=WORKERS_RANGE, default=None, help="Workers of the local cluster (default: the cores).")
@click.option("--threads", "threads", is_flag=True, help="Local cluster: one in-process worker with threads "
              "(default: processes, measured faster for this workload).")
@number_option("--task-points", rng=TASK_POINTS_RANGE, default=None,
               help="Points per Dask task (whole chunks; default: planned from the measured cost per point).")
@click.option("--serial", is_flag=True, help="No Dask: run the chunks in this process.")
@click.option("--no-figures", is_flag=True, help="Do not write figures.")
@click.option("--no-progress", is_flag=True, help="No progress bar on stderr.")
@force_option
@arm_options
def sweep_cmd(spec_path, samples, seed, dists, chunk_size, metrics, out, resume, scheduler, workers, threads,
              task_points, serial, no_figures, no_progress, force, arm, as_json, **param_ranges):
    """Grid or Monte-Carlo study of the exact closed loop (stability degree over all modes) on Dask.

    Examples: `flexarm sweep --k 0.3:0.6:31 --ki 1:20:39 --out study`;
    `flexarm sweep --dist inertia_error_ratio=normal:0:0.02 --samples 10000 --seed 1 --out mc`.
    """
    import os

    from ..model.arm import PAPER_ARM
    from ..study.runner import SweepError, run_study
    from ..study.spec import estimate_cost, load_spec

    ranges = {}
    for opt, canon in _PARAM_OPTIONS.items():
        v = param_ranges.get(opt)
        if v is not None:
            ranges[canon] = v
    dd = {}
    for d in dists:
        if "=" not in d:
            raise InputError(f"--dist must be NAME=KIND:A:B, got {d!r}")
        name, _, txt = d.partition("=")
        dd[name.strip()] = txt.strip()
    overrides = {"ranges": ranges, "distributions": dd, "chunk_size": chunk_size, "metrics": list(metrics)}
    if samples is not None:
        overrides["samples"] = samples
        overrides["kind"] = "montecarlo"
    if seed is not None:
        overrides["seed"] = seed
    overrides = {k: v for k, v in overrides.items() if v is not None}
    arm_given = arm if arm is not PAPER_ARM else None
    spec = load_spec(spec_path, arm=arm_given, overrides=overrides)
    if resume and out is None:
        raise InputError("--resume needs --out DIR (the study to continue)")
    output_path(out, "--out", directory=True)
    if scheduler and (threads or workers):
        raise InputError("--scheduler uses an existing cluster unchanged: drop --workers/--threads")
    if serial and (scheduler or threads or workers):
        raise InputError("--serial runs without Dask: drop --scheduler/--workers/--threads")
    cores = 1 if serial else (workers or os.cpu_count() or 1)
    within_budget(estimate_cost(spec, workers=cores), force=force, study=True,
                  hint="use fewer points or smaller gains (the study can be interrupted and resumed)")
    try:
        res = run_study(spec, out, executor="serial" if serial else "dask", scheduler=scheduler, workers=workers,
                        processes=False if threads else None, resume=resume, progress=not no_progress,
                        figures=not no_figures, task_points=task_points)
    except SweepError as e:
        raise click.ClickException(str(e)) from None
    if as_json:
        emit(res.summary())
    else:
        click.echo(str(res))
    if out:
        click.echo(f"wrote {out}/results.parquet, summary.json" + ("" if no_figures else ", figures/"), err=as_json)
    failed = res.failed_points
    if failed:
        click.echo(f"Error: {len(failed)} of {len(res)} points failed (their metrics are NaN, the reason is in the "
                   f"'error' column and in summary.json): {failed[0]['error']}", err=True)
        raise click.exceptions.Exit(1)
