"""The report layer: the reproduction study of ``flexarm reproduce``, run step by step and written as one page.

What it holds
-------------
:mod:`~flexarm.report.claims`
    A :class:`~flexarm.report.claims.Claim` of the paper with its printed and computed value and a verdict.
:mod:`~flexarm.report.step`
    What a step is and returns: :class:`Step`, :class:`StepList`, :class:`Context`, :class:`StepResult`,
    :class:`Table`, :class:`Plot`.
:mod:`~flexarm.report.steps`
    The study itself, one module per part of the paper (the arm, Table 1, minimum phase, passivity,
    certified enclosures, the closed loop, the simulations, robustness beyond the paper);
    :data:`~flexarm.report.steps.STEPS` in report order.
:mod:`~flexarm.report.figures`
    The report's figures (matplotlib, no pyplot).
:mod:`~flexarm.report.png`
    The figures' PNG files (8-bit RGBA, unfiltered rows, one zlib stream).
:mod:`~flexarm.report.html`
    The self-contained HTML page.
:mod:`~flexarm.report.runner`
    Running the steps in isolation (:func:`run_report`) and writing the report atomically
    (:func:`write_report`).

Imports run up this list: ``runner -> html, steps -> figures -> step -> claims, mathml, png``.

What it may import
------------------
Every layer below it: :mod:`flexarm.study`, :mod:`flexarm.control`, :mod:`flexarm.simulate`,
:mod:`flexarm.analysis`, :mod:`flexarm.model` and the shared modules. Never the command line
(``pyproject.toml``'s import-linter contracts).
"""

from .claims import Claim
from .runner import MARKER, SCHEMA, Report, check_out_dir, run_report, run_steps, software_versions, write_report
from .step import Context, Plot, Step, StepDependencyError, StepList, StepRecord, StepResult, Table

__all__ = [
    "MARKER",
    "SCHEMA",
    "Claim",
    "Context",
    "Plot",
    "Report",
    "Step",
    "StepDependencyError",
    "StepList",
    "StepRecord",
    "StepResult",
    "Table",
    "check_out_dir",
    "run_report",
    "run_steps",
    "software_versions",
    "write_report",
]
