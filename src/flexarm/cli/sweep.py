"""``flexarm sweep``: grid and Monte-Carlo studies of the exact closed loop, chunked on Dask."""

from __future__ import annotations

import click

from ..validation import InputError
from ._common import arm_options, emit

#: CLI options for parameters: option name -> canonical parameter
_PARAM_OPTIONS = {
    "k": "k", "ki": "ki", "rho": "rho", "EI": "EI", "length": "length", "hub_inertia": "hub_inertia",
    "delta_inertia": "delta_inertia", "inertia_error_ratio": "inertia_error_ratio", "g_lambda": "g_lambda",
    "g_shear": "g_shear", "delay": "delay", "damping": "damping",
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
    }
    aliases = {"length": ["--l"], "hub_inertia": ["--I_h", "--I-h"], "ki": ["--k_I"]}
    for name in reversed(list(_PARAM_OPTIONS)):
        decls = [f"--{name.replace('_', '-')}"] + ([f"--{name}"] if "_" in name else []) + aliases.get(name, [])
        func = click.option(*decls, name, type=str, default=None, metavar="RANGE",
                            help=helps[name] + " A value, start:stop:count[:log] or a,b,c.")(func)
    return func


@click.command("sweep")
@click.option("--spec", "spec_path", type=click.Path(dir_okay=False), default=None,
              help="Study file (TOML, [sweep] table; see docs/robustness.md). CLI values override it.")
@_param_options
@click.option("--samples", type=int, default=None, help="Monte Carlo: number of samples (distributions from "
              "--dist or the spec).")
@click.option("--seed", type=int, default=None, help="Monte Carlo: seed (default 0).")
@click.option("--dist", "dists", multiple=True, metavar="NAME=KIND:A:B",
              help="Monte-Carlo distribution, repeatable: normal:MEAN:STD[:LOW:HIGH], uniform:LOW:HIGH, "
                   "lognormal:MEDIAN:SIGMA, loguniform:LOW:HIGH.")
@click.option("--chunk-size", type=int, default=None, help="Points per chunk (default from the study size).")
@click.option("--metric", "metrics", multiple=True, help="Extra metric (repeatable): response "
              "(overshoot, settling time, peak torque from flexarm.simulate).")
@click.option("--out", "out", type=click.Path(file_okay=False), default=None,
              help="Output directory: chunks (Parquet), manifest, results.parquet, summary.json, figures.")
@click.option("--resume", is_flag=True, help="Continue the study in --out (same spec), computing missing chunks.")
@click.option("--scheduler", default=None, metavar="ADDRESS", help="Existing Dask scheduler (used unchanged).")
@click.option("--workers", type=int, default=None, help="Workers of the local cluster (default: the cores).")
@click.option("--threads", "threads", is_flag=True, help="Local cluster: one in-process worker with threads "
              "(default: processes, measured faster for this workload).")
@click.option("--task-points", type=int, default=None, metavar="N",
              help="Points per Dask task (whole chunks; default: planned from the measured cost per point).")
@click.option("--serial", is_flag=True, help="No Dask: run the chunks in this process.")
@click.option("--no-figures", is_flag=True, help="Do not write figures.")
@click.option("--no-progress", is_flag=True, help="No progress bar on stderr.")
@arm_options
def sweep_cmd(spec_path, samples, seed, dists, chunk_size, metrics, out, resume, scheduler, workers, threads,
              task_points, serial, no_figures, no_progress, arm, as_json, **param_ranges):
    """Grid or Monte-Carlo study of the exact closed loop (stability degree over all modes) on Dask.

    Examples: `flexarm sweep --k 0.3:0.6:31 --ki 1:20:39 --out study`;
    `flexarm sweep --dist inertia_error_ratio=normal:0:0.02 --samples 10000 --seed 1 --out mc`.
    """
    from ..model.arm import PAPER_ARM
    from ..study.runner import SweepError, run_study
    from ..study.spec import load_spec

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
    if workers is not None and workers < 1:
        raise InputError(f"--workers must be an integer >= 1, got {workers}")
    if scheduler and (threads or workers):
        raise InputError("--scheduler uses an existing cluster unchanged: drop --workers/--threads")
    if serial and (scheduler or threads or workers):
        raise InputError("--serial runs without Dask: drop --scheduler/--workers/--threads")
    if task_points is not None and task_points < 1:
        raise InputError(f"--task-points must be an integer >= 1, got {task_points}")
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
            click.echo(f"wrote {out}/results.parquet, summary.json" + ("" if no_figures else ", figures/"))
