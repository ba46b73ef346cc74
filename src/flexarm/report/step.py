"""What a report step is and what it returns: :class:`Table`, :class:`Plot`, :class:`StepResult`, the registry.

A *step* is a function of a :class:`Context` that returns a :class:`StepResult` -- its numbers,
tables (:class:`Table`, written as CSV), figures (:class:`Plot`, a matplotlib Figure with a caption,
written as PNG and SVG and embedded in the page) and :class:`~flexarm.report.claims.Claim` records.
Steps are registered in order in a :class:`StepList` (the study is :data:`flexarm.report.steps.STEPS`);
``docs/report.md`` explains how to add one. :mod:`flexarm.report.runner` runs them.
"""

from __future__ import annotations

import contextlib
import csv
import io
import re
from dataclasses import dataclass, field

from ..fileio import json_ready
from ..model.arm import PAPER_ARM, Arm
from .mathml import typeset

__all__ = [
    "GROUP_BEYOND",
    "GROUP_PAPER",
    "SECTION_BEYOND",
    "SECTION_PAPER",
    "ClaimGrid",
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
#: the group (a heading of the page) of a step registered without one, by its section
GROUP_PAPER = "Results"
GROUP_BEYOND = "Beyond the paper"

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
    ``matplotlib.figure.Figure``; pyplot is not needed). Its labels may use
    flexarm's ASCII notation (``s_hat``, ``beta_n^2``, ``k_I``): they are
    typeset as mathtext (:func:`flexarm.report.mathml.typeset`).
    """

    figure: object
    caption: str

    def __post_init__(self):
        if self.figure is not None and hasattr(self.figure, "axes"):
            typeset(self.figure)  # the notation of its labels as mathtext (flexarm.report.mathml)


@dataclass
class ClaimGrid:
    """A step's claims shown as one grid of cells (rows x columns) instead of one row each: e.g. Table 1.

    The page draws each cell as the printed value over the computed one, coloured by the claim's verdict;
    the claims themselves are unchanged (results.json lists them as usual).

    Parameters
    ----------
    caption : str
        One line above the grid.
    row_label, col_label : str
        What the rows and the columns are (``"k"``, ``"n"``).
    rows, cols : list of str
        Row and column labels, in order.
    cells : dict
        ``(row label, column label) -> claim id`` (a claim of the same step); missing cells are empty.
    """

    caption: str
    row_label: str
    col_label: str
    rows: list
    cols: list
    cells: dict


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
    grids : dict of ClaimGrid
        Optional: claims of this step that the page shows as a grid (Table 1)
        instead of one row each. Presentation only: not in results.json.
    """

    summary: str = ""
    numbers: dict = field(default_factory=dict)
    tables: dict = field(default_factory=dict)
    figures: dict = field(default_factory=dict)
    claims: list = field(default_factory=list)
    grids: dict = field(default_factory=dict)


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
        page's part "Beyond the paper".
    group : str
        The heading under which the page shows the step, with the other steps
        of the same group and their claims (``"Passivity (Sec. 2.3)"``); groups
        appear in the order of their first step. Default: :data:`GROUP_PAPER`,
        or :data:`GROUP_BEYOND` ``+ ": robustness"`` for a robustness step (``+ ": real arms"`` for a
        real-arm step).
    real_arms : bool
        Runs only with ``--real-arms`` (or for a real arm in ``--params``): a step beyond the paper
        (tip body, compliant contact, damping), in the part "Beyond the paper".
    seconds : float
        How long the step is expected to take (with its figures): the two lanes of the runner take the
        longest units first. The report does not depend on it, only how soon it is done.
    """

    name: str
    title: str
    func: object
    needs: tuple = ()
    certified: bool = False
    skip_quick: bool = False
    robustness: bool = False
    group: str = ""
    real_arms: bool = False
    seconds: float = 0.5

    def skip_reason(self, ctx) -> str:
        """Why the options of ``ctx`` do not run this step (its note in the report), or ``""`` if they do."""
        if self.certified and not ctx.certified:
            return "runs only with --certified"
        if self.robustness and not ctx.robustness:
            return "runs only with --robustness"
        if self.real_arms and not ctx.real_arms:
            return "runs only with --real-arms (or for a real arm in --params)"
        if self.skip_quick and ctx.quick:
            return "not run with --quick"
        return ""

    def runs(self, ctx) -> bool:
        """Whether the options of ``ctx`` run this step (else it is listed as skipped)."""
        return not self.skip_reason(ctx)

    def __post_init__(self):
        if not self.group:
            self.group = (f"{GROUP_BEYOND}: robustness" if self.robustness else
                          f"{GROUP_BEYOND}: real arms" if self.real_arms else GROUP_PAPER)

    @property
    def section(self) -> str:
        return SECTION_BEYOND if self.robustness or self.real_arms else SECTION_PAPER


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
            robustness: bool = False, group: str | None = None, real_arms: bool = False):
        """Decorator: append ``func`` as step ``name`` (order of registration = order in the report).

        ``group`` is the page heading the step is shown under (see :class:`Step`); without it the
        group of the enclosing :meth:`group` block, else the default of its section.
        """
        _check_name("step", name)
        if name in self.names():
            raise ValueError(f"step {name!r} is already registered")
        for n in needs:
            if n not in self.names():
                raise ValueError(f"step {name!r} needs {n!r}, which is not registered before it")

        group = group or getattr(self, "_group", "") or ""

        def deco(func):
            self.append(Step(name, title, func, tuple(needs), certified, skip_quick, robustness, group, real_arms))
            return func

        return deco

    @contextlib.contextmanager
    def group(self, title: str):
        """``with steps.group("Sec. 3: the simulations"): ...``: steps registered inside get this group."""
        before = getattr(self, "_group", "")
        self._group = str(title)
        try:
            yield self
        finally:
            self._group = before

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
    real_arms : bool
        ``--real-arms`` was given, or the study's arm is a real arm.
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
    real_arms: bool = False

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
    csv: dict = field(default_factory=dict)  # table name -> its CSV text, where made before the report is written
    section: str = SECTION_PAPER
    group: str = GROUP_PAPER

    def to_dict(self) -> dict:
        d = {"title": self.title, "section": self.section, "group": self.group, "status": self.status,
             "seconds": self.seconds,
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
            d["figures"] = {n: {"png": f"figures/{self.name}-{n}.png",
                                "svg": f"figures/{self.name}-{n}.svg" if "svg" in im else None,
                                "caption": im["caption"]} for n, im in self.images.items()}
            d["claims"] = [c.id for c in r.claims if not c.is_finding]
            d["findings"] = [c.id for c in r.claims if c.is_finding]
        return d
