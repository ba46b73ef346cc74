"""What a report step is and what it returns: :class:`Table`, :class:`Plot`, :class:`StepResult`, the registry.

A *step* is a function of a :class:`Context` that returns a :class:`StepResult` -- its numbers,
tables (:class:`Table`, written as CSV), figures (:class:`Plot`, a matplotlib Figure with a caption,
written as PNG and SVG and embedded in the page) and :class:`~flexarm.report.claims.Claim` records.
Steps are registered in order in a :class:`StepList` (the study is :data:`flexarm.report.steps.STEPS`);
``docs/report.md`` explains how to add one. :mod:`flexarm.report.runner` runs them.
"""

from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass, field

from ..fileio import json_ready
from ..model.arm import PAPER_ARM, Arm

__all__ = [
    "SECTION_BEYOND",
    "SECTION_PAPER",
    "Context",
    "Plot",
    "Step",
    "StepDependencyError",
    "StepList",
    "StepRecord",
    "StepResult",
    "Table",
]

#: ``section`` of a step in results.json: a step of the paper, or one beyond it (``robustness=True``)
SECTION_PAPER = "paper"
SECTION_BEYOND = "beyond the paper"

_NAME = re.compile(r"^[a-z][a-z0-9_]*$")


def _check_name(kind: str, name: str) -> str:
    if not isinstance(name, str) or not _NAME.match(name):
        raise ValueError(f"{kind} name must match [a-z][a-z0-9_]* (it names files and anchors), got {name!r}")
    return name


# ---------------------------------------------------------------------------
# what a step returns
# ---------------------------------------------------------------------------


@dataclass
class Table:
    """A table of a step: written as ``tables/<step>-<name>.csv`` and shown in the page.

    Parameters
    ----------
    columns : list of str
        Column names (put units in the name: ``"T [s]"``).
    rows : list of list
        Row values (numbers, strings, None).
    caption : str
        One line shown above the table.
    in_json : bool
        Also copy the rows into ``results.json`` (default). Set False for
        long time series: they are only written as CSV (results.json records
        the file and the shape).
    """

    columns: list
    rows: list
    caption: str = ""
    in_json: bool = True

    def __post_init__(self):
        self.columns = [str(c) for c in self.columns]
        self.rows = [list(r) for r in self.rows]
        for i, r in enumerate(self.rows):
            if len(r) != len(self.columns):
                raise ValueError(f"table row {i} has {len(r)} values for {len(self.columns)} columns")

    @classmethod
    def from_columns(cls, data: dict, caption: str = "", in_json: bool = True) -> Table:
        """Build from ``{column: sequence}`` (equal lengths; numpy arrays welcome)."""
        cols = list(data)
        values = [list(json_ready(data[c])) for c in cols]
        lengths = {len(v) for v in values}
        if len(lengths) > 1:
            sizes = {c: len(v) for c, v in zip(cols, values, strict=True)}
            raise ValueError(f"columns have different lengths: {sizes}")
        return cls(cols, [list(r) for r in zip(*values, strict=True)], caption, in_json)

    def to_csv(self) -> str:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(self.columns)
        for r in self.rows:
            w.writerow(["" if v is None else (repr(v) if isinstance(v, float) else v) for v in json_ready(r)])
        return buf.getvalue()


@dataclass
class Plot:
    """A figure of a step: a matplotlib Figure and a short caption.

    Written as ``figures/<step>-<name>.png`` and ``.svg``; the PNG is embedded
    in ``index.html``. Create the figure with :meth:`Context.figure` (or any
    ``matplotlib.figure.Figure``; pyplot is not needed).
    """

    figure: object
    caption: str


@dataclass
class StepResult:
    """What a step returns.

    Attributes
    ----------
    summary : str
        A short paragraph shown at the top of the step's section.
    numbers : dict
        Named computed values (JSON-ready: numbers, strings, lists, dicts).
    tables : dict of Table
    figures : dict of Plot
    claims : list of Claim
        A claim's ``evidence["figure"]`` may name a figure of this step
        (``"name"``) or of an earlier one (``"step/name"``). Findings beyond
        the paper (:func:`flexarm.claims.finding`, kind ``"finding"``) go here
        too; the report lists them apart from the paper's claims.
    """

    summary: str = ""
    numbers: dict = field(default_factory=dict)
    tables: dict = field(default_factory=dict)
    figures: dict = field(default_factory=dict)
    claims: list = field(default_factory=list)


# ---------------------------------------------------------------------------
# steps and their registry
# ---------------------------------------------------------------------------


class StepDependencyError(RuntimeError):
    """A step asked for the result of a step that did not run successfully."""


@dataclass
class Step:
    """One registered step: ``func(ctx) -> StepResult``.

    Attributes
    ----------
    name : str
        Short identifier (file names, anchors, results.json key).
    title : str
        Section heading in the report.
    func : callable
    needs : tuple of str
        Earlier steps whose results ``func`` reads with ``ctx.result(name)``;
        if one failed this step fails too, if one was skipped it is skipped.
    certified : bool
        Runs only with ``--certified`` (interval-arithmetic enclosures).
    skip_quick : bool
        Not run with ``--quick`` (use ``ctx.quick`` to run a smaller case instead
        where possible).
    robustness : bool
        Runs only with ``--robustness``: a step beyond the paper, shown in the
        page's "Beyond the paper: robustness" section.
    """

    name: str
    title: str
    func: object
    needs: tuple = ()
    certified: bool = False
    skip_quick: bool = False
    robustness: bool = False

    @property
    def section(self) -> str:
        return SECTION_BEYOND if self.robustness else SECTION_PAPER


class StepList(list):
    """The ordered steps of a study; :meth:`add` registers a step function.

    Examples
    --------
    >>> steps = StepList()
    >>> @steps.add("demo", "A demo step")
    ... def demo(ctx):
    ...     return StepResult(numbers={"answer": 42})
    >>> [s.name for s in steps]
    ['demo']
    """

    def add(self, name: str, title: str, *, needs=(), certified: bool = False, skip_quick: bool = False,
            robustness: bool = False):
        """Decorator: append ``func`` as step ``name`` (order of registration = order in the report)."""
        _check_name("step", name)
        if name in self.names():
            raise ValueError(f"step {name!r} is already registered")
        for n in needs:
            if n not in self.names():
                raise ValueError(f"step {name!r} needs {n!r}, which is not registered before it")

        def deco(func):
            self.append(Step(name, title, func, tuple(needs), certified, skip_quick, robustness))
            return func

        return deco

    def names(self) -> list:
        return [s.name for s in self]

    def get(self, name: str) -> Step:
        for s in self:
            if s.name == name:
                return s
        raise KeyError(f"no step {name!r} (steps: {', '.join(self.names())})")


# ---------------------------------------------------------------------------
# running
# ---------------------------------------------------------------------------


@dataclass
class Context:
    """What a step gets: the arm, the options and the results of earlier steps.

    Attributes
    ----------
    arm : Arm
        The arm of the study (``--params``; default the paper's).
    quick : bool
        ``--quick``: use smaller grids / fewer modes (same outputs).
    certified : bool
        ``--certified`` was given.
    robustness : bool
        ``--robustness`` was given.
    records : dict
        ``name -> StepRecord`` of the steps run so far.
    shared : dict
        Objects a step hands to later steps of the same run (not JSON: e.g. a
        study result that several steps present); ``ctx.result(name)`` is the
        way to read another step's reported results.
    """

    arm: Arm = PAPER_ARM
    quick: bool = False
    certified: bool = False
    records: dict = field(default_factory=dict)
    robustness: bool = False
    shared: dict = field(default_factory=dict)

    @property
    def is_paper_arm(self) -> bool:
        """True for the paper's arm: printed arm-dependent values apply."""
        return self.arm.is_paper_arm

    def result(self, name: str) -> StepResult:
        """The result of an earlier step; :class:`StepDependencyError` if it did not succeed."""
        rec = self.records.get(name)
        if rec is None or rec.status != "ok":
            state = "has not run" if rec is None else f"is {rec.status}"
            raise StepDependencyError(f"needs the result of step {name!r}, which {state}")
        return rec.result

    @staticmethod
    def figure(nrows: int = 1, ncols: int = 1, *, figsize=(7.0, 4.2), **subplot_kw):
        """A new ``matplotlib.figure.Figure`` and its axes (no pyplot, no GUI backend)."""
        from matplotlib.figure import Figure

        fig = Figure(figsize=figsize, layout="constrained")
        axes = fig.subplots(nrows, ncols, **subplot_kw)
        return fig, axes


@dataclass
class StepRecord:
    """The outcome of one step: status (``ok``, ``failed``, ``skipped``), time, result or error."""

    name: str
    title: str
    status: str = "pending"
    seconds: float = 0.0
    result: StepResult | None = None
    error: str | None = None
    traceback: str | None = None
    note: str | None = None
    warnings: list = field(default_factory=list)
    images: dict = field(default_factory=dict)  # figure name -> {"png": bytes, "svg": bytes, "caption": str}
    section: str = SECTION_PAPER

    def to_dict(self) -> dict:
        d = {"title": self.title, "section": self.section, "status": self.status, "seconds": self.seconds,
             "error": self.error, "traceback": self.traceback, "note": self.note, "warnings": self.warnings}
        r = self.result
        if r is not None:
            d["summary"] = r.summary
            d["numbers"] = json_ready(r.numbers)
            d["tables"] = {}
            for n, t in r.tables.items():
                td = {"csv": f"tables/{self.name}-{n}.csv", "caption": t.caption, "columns": t.columns,
                      "shape": [len(t.rows), len(t.columns)]}
                if t.in_json:
                    td["rows"] = json_ready(t.rows)
                d["tables"][n] = td
            d["figures"] = {n: {"png": f"figures/{self.name}-{n}.png", "svg": f"figures/{self.name}-{n}.svg",
                                "caption": im["caption"]} for n, im in self.images.items()}
            d["claims"] = [c.id for c in r.claims if not c.is_finding]
            d["findings"] = [c.id for c in r.claims if c.is_finding]
        return d
