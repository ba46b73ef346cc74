r"""The study layer: parameter studies and Monte-Carlo robustness studies, chunked, on Dask, with Parquet output.

A study is a :class:`StudySpec`: a **grid** (Cartesian product of axes) or a
**Monte-Carlo** sample (distributions per parameter, a seed) over any of

``k, ki, rho, EI, length (l), hub_inertia (I_h)`` and the implementation errors of
:mod:`flexarm.control.robust`: ``delta_inertia`` (or ``inertia_error_ratio = dI/I_h``),
``g_lambda, g_shear, delay, damping``.

Every point gets the exact metrics ``minimum_phase, passive, stability_degree``
(over all modes, :func:`flexarm.control.stability_degree` or
:func:`flexarm.control.robust.robust_stability_degree`), ``stable`` and, optionally
(``metrics=("response",)``), step-response metrics from a simulation engine
(:mod:`flexarm.simulate`). A point without implementation errors is computed
exactly as ``flexarm closedloop`` computes it (plant G_yu, Eq. 20).

Execution (:func:`run_study`): the points are cut into chunks; each chunk is a
task on a Dask cluster (default: a local cluster sized to the machine, or an
existing one via ``scheduler=ADDRESS``) or run serially; each finished chunk
is written at once as ``chunks/chunk-NNNNNN.parquet`` (atomically), so an
interrupted study loses nothing and ``resume=True`` computes only the missing
chunks. ``manifest.json`` records the spec and its hash (resuming a different
study is refused); the finished study is ``results.parquet`` plus
``summary.json`` and figures.

What it holds (imports run down this table, never up)
-----------------------------------------------------
================================  ======================================================================
:mod:`~flexarm.study.params`      the parameters (:data:`PARAMETERS`, :func:`canonical_name`), grid axes
                                  (:class:`Axis`, :func:`parse_range`) and distributions
                                  (:class:`Distribution`, :func:`parse_distribution`)
:mod:`~flexarm.study.metrics`     the metrics of one point (:func:`evaluate_point`) or of many at once
                                  (:func:`evaluate_points`), :data:`BASE_METRICS`, :class:`Metric`,
                                  :func:`register_metric`, the response metric (:func:`step_metrics`)
:mod:`~flexarm.study.spec`        the study: :class:`StudySpec`, :func:`make_spec`, :func:`load_spec`
:mod:`~flexarm.study.figures`     :func:`heatmap_figure`, :func:`stable_region_figure`,
                                  :func:`curve_figure`, :func:`histogram_figure`
:mod:`~flexarm.study.result`      :class:`SweepResult`, :func:`wilson_interval`
:mod:`~flexarm.study.store`       the output directory: Parquet chunks, manifest, resume,
                                  :func:`load_result`
:mod:`~flexarm.study.runner`      :func:`run_study` (batched tasks of chunks on Dask or serially, sized
                                  from a measured cost: :func:`plan_tasks`), :func:`run_chunk`,
                                  :func:`run_chunks`, :class:`SweepPointError`, :class:`SweepError`
:mod:`~flexarm.study.robustness`  the small default study of the report: :func:`robustness_study`,
                                  :class:`RobustnessStudy`
================================  ======================================================================

What it may import
------------------
:mod:`flexarm.control` (the plants and their exact stability degree, the robustness plants),
:mod:`flexarm.simulate` (the response metric), :mod:`flexarm.analysis`, :mod:`flexarm.model` and the
shared modules. Never the report or the command line (``pyproject.toml``'s import-linter contracts).

Examples
--------
>>> from flexarm.study import make_spec, run_study
>>> res = run_study(make_spec(ranges={"k": "0.2,0.4"}, fixed={"ki": 7.533}), executor="serial")
>>> [round(float(v), 6) for v in res.table["stability_degree"]]
[1.680162, 0.934363]
"""

from __future__ import annotations

from .figures import curve_figure, heatmap_figure, histogram_figure, stable_region_figure
from .metrics import (
    BASE_METRICS,
    METRICS,
    Metric,
    evaluate_point,
    evaluate_points,
    metric_columns,
    register_metric,
    step_metrics,
)
from .params import COLUMNS, PARAMETERS, Axis, Distribution, Param, canonical_name, parse_distribution, parse_range
from .result import SweepResult, wilson_interval
from .robustness import RobustnessStudy, robustness_study
from .runner import (
    DEFAULT_PROCESSES,
    SweepError,
    SweepPointError,
    plan_tasks,
    run_chunk,
    run_chunks,
    run_study,
)
from .spec import StudySpec, load_spec, make_spec
from .store import load_result

__all__ = [
    "Axis",
    "BASE_METRICS",
    "COLUMNS",
    "DEFAULT_PROCESSES",
    "Distribution",
    "METRICS",
    "Metric",
    "PARAMETERS",
    "Param",
    "RobustnessStudy",
    "StudySpec",
    "SweepError",
    "SweepPointError",
    "SweepResult",
    "canonical_name",
    "curve_figure",
    "evaluate_point",
    "evaluate_points",
    "heatmap_figure",
    "histogram_figure",
    "load_result",
    "load_spec",
    "make_spec",
    "metric_columns",
    "parse_distribution",
    "parse_range",
    "register_metric",
    "robustness_study",
    "plan_tasks",
    "run_chunk",
    "run_chunks",
    "run_study",
    "stable_region_figure",
    "step_metrics",
    "wilson_interval",
]
