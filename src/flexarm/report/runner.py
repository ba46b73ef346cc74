"""The reproduction report: ordered study steps, run in isolation, written whole or not at all.

A *step* is a function of a :class:`Context` that returns a
:class:`StepResult` -- its numbers, tables (:class:`Table`, written as CSV),
figures (:class:`Plot`, a matplotlib Figure with a caption, written as PNG and
SVG and embedded in the page) and :class:`~flexarm.report.claims.Claim` records.
Steps are registered in order in a :class:`StepList` (the study is
:data:`flexarm.report.steps.STEPS`); ``docs/report.md`` explains how to add one.

:func:`run_steps` runs them with a rich progress display on stderr and
records each step's wall time. A step that raises is marked ``"failed"`` with
its error and traceback; the other steps still run and keep their results.
:func:`write_report` writes ``index.html``, ``results.json``, ``tables/*.csv``
and ``figures/*.png|svg`` into a temporary sibling directory and moves them
into place at the end, so an interrupted run never leaves a half-written
report and never loses the previous one. It replaces only what the previous
report wrote (the files its :data:`MARKER` lists): a directory that exists,
is not empty and holds anything else -- a file, a sub-directory, a symbolic
link -- is refused, naming it, and never touched.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import functools
import io
import json
import math
import multiprocessing
import os
import pickle
import platform
import shutil
import time
import traceback
import uuid
import warnings
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from ..display import TableDisplay
from ..fileio import check_output_path, json_ready
from ..model.arm import PAPER_ARM, Arm
from ..validation import InputError
from .claims import FINDING, VERDICTS, Claim
from .png import png_bytes
from .step import ClaimGrid, Context, Plot, Step, StepRecord, StepResult, Table, _check_name

__all__ = [
    "MARKER",
    "SCHEMA",
    "Report",
    "check_out_dir",
    "report_process",
    "run_report",
    "run_steps",
    "software_versions",
    "write_report",
]

#: marker file that identifies a directory written by ``flexarm reproduce``
MARKER = ".flexarm-report"
#: version of the results.json layout (``docs/user-guide.md`` documents it)
SCHEMA = "flexarm.reproduce/1"
#: PNG resolution of the report's figures
DPI = 120
#: zlib level of the figures' PNG files (:func:`flexarm.report.png.png_bytes`): level 3 encodes them in 60 % of
#: the default level's time (6), in files about 5 % larger
PNG_LEVEL = 3
#: the same for a figure without a layout engine, which ``savefig`` draws and Pillow encodes
PNG_OPTIONS = {"compress_level": PNG_LEVEL}
#: the formats of a figure: the PNG (embedded in the page) and the SVG beside it
FIGURE_FORMATS = ("png", "svg")


def import_matplotlib_without_set_docs() -> bool:
    """Import the parts of matplotlib the report draws with, without the property lists of the ``set`` docstrings.

    matplotlib writes, when its modules are imported, the docstring of every artist class's ``set`` method: a
    list of its properties, each read from the setter's own docstring (about 0.2 s of the import).
    A report never shows those docstrings, so the command that writes one imports matplotlib with the lists
    left empty; everything else of matplotlib is as it is. Returns False, and does nothing, where matplotlib
    is already imported (a user's session: its docstrings are left alone) or has no such function.
    """
    import sys

    if "matplotlib" in sys.modules:
        return False
    import matplotlib.artist

    kwdoc = getattr(matplotlib.artist, "kwdoc", None)
    if kwdoc is None:
        return False
    matplotlib.artist.kwdoc = lambda artist: ""
    try:
        import matplotlib.backends.backend_agg
        import matplotlib.figure  # noqa: F401
    finally:
        matplotlib.artist.kwdoc = kwdoc
    return True


#: the garbage collector's thresholds in the process of ``flexarm reproduce`` (Python's default: 700, 10, 10)
REPORT_GC_THRESHOLDS = (20_000, 50, 10)


@contextlib.contextmanager
def report_process():
    """The setting of the ``flexarm reproduce`` command while it runs and writes its report: matplotlib imported
    (:func:`import_matplotlib_without_set_docs`), and the garbage collector tuned for a run that makes many
    objects and lasts seconds.

    With Python's thresholds, a ``--quick`` report's lanes spent 0.3-0.4 s each in the collector, most of it in
    two full collections that walked every object of the imported modules. Inside this context the objects
    made before it (the modules) are frozen out of the collector's passes (``gc.freeze``) and the youngest
    generation is collected every 20,000 new objects instead of 700: 0.06-0.13 s a lane, for 10-20 MB more at
    the peak. The collector is as before when the context ends; :func:`run_report` alone leaves it as it is.
    """
    import gc

    before = gc.get_threshold()
    gc.set_threshold(*REPORT_GC_THRESHOLDS)
    import_matplotlib_without_set_docs()
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()
        gc.set_threshold(*before)


def _figure_formats(ctx: Context) -> tuple:
    """The formats the report writes its figures in: PNG (embedded in the page) and SVG; ``--quick``
    writes the PNG only (the SVG's draw is about 37 % of the figures' time)."""
    return FIGURE_FORMATS[:1] if ctx.quick else FIGURE_FORMATS


def _render(fig, formats=FIGURE_FORMATS) -> dict:
    """The figure ``fig`` in each of ``formats`` (``"png"``, ``"svg"``), each from one draw.

    A figure with a layout engine (constrained/tight) is laid out once, in the
    PNG's draw, and the SVG reuses that layout. ``savefig`` would draw such a
    figure twice per format (a draw to lay it out, then the output's draw,
    even when the layout engine is off), so the canvases are drawn here
    directly: the same pixels and SVG bytes, a quarter less time. The PNG file
    is written by :func:`~flexarm.report.png.png_bytes` (a third of Pillow's
    time). Only figures without a layout engine go through
    ``savefig(bbox_inches="tight")``. Rendering is most of the report's run time.
    """
    import matplotlib
    import numpy as np
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    out = {}
    with matplotlib.rc_context({"svg.hashsalt": "flexarm"}):  # reproducible SVG ids
        if fig.get_layout_engine() is None:
            for fmt, extra in (("png", {"metadata": {"Software": None}, "pil_kwargs": PNG_OPTIONS}),
                               ("svg", {"metadata": {"Date": None}})):
                if fmt in formats:
                    buf = io.BytesIO()
                    fig.savefig(buf, format=fmt, dpi=DPI, bbox_inches="tight", **extra)
                    out[fmt] = buf.getvalue()
            return out
        fig.dpi = DPI
        canvas = FigureCanvasAgg(fig)
        fixed = _fix_titles(fig)
        canvas.draw()  # runs the layout engine, then draws
        if _title_meets_offset(fixed):  # rare: matplotlib places these titles above the offset text
            for ax in fixed:
                ax._autotitlepos = True
            canvas.draw()
        out["png"] = png_bytes(np.asarray(canvas.buffer_rgba()), dpi=DPI, level=PNG_LEVEL)
        if "svg" in formats:
            from matplotlib.backends.backend_svg import FigureCanvasSVG

            fig.set_layout_engine("none")  # keep the positions computed for the PNG
            buf = io.BytesIO()  # fig.dpi (DPI) is also the resolution of raster artists inside the SVG
            FigureCanvasSVG(fig).print_svg(buf, metadata={"Date": None})
            out["svg"] = buf.getvalue()
    return out


def _fix_titles(fig) -> list:
    """The axes whose titles matplotlib would place at the top of the axes anyway, now placed there.

    Left to itself, each draw (and each pass of the layout engine) measures every axes' top
    decorations and y-axis offset text to see whether the title must move up: 6 % of the instructions
    of the PNGs of ``--quick`` (callgrind). Without top ticks, top labels (:func:`_nothing_on_top`), child
    axes (a secondary axis), twins or aligned titles, only an offset text of the y axis can move a title;
    :func:`_title_meets_offset` checks that after the draw. The image is the same, pixel for pixel (and the
    SVG byte for byte: ``tests/report/test_report.py``). The attributes read are matplotlib's private ones (those of
    3.11); where one is missing, nothing is fixed.
    """
    fixed = []
    try:
        groups = fig._align_label_groups["title"]
        for ax in fig.axes:
            if (ax._autotitlepos and not ax.child_axes and _nothing_on_top(ax.xaxis)
                    and list(ax._twinned_axes.get_siblings(ax)) == [ax] and list(groups.get_siblings(ax)) == [ax]):
                fixed.append(ax)
    except (AttributeError, KeyError, TypeError):  # another matplotlib: leave the titles to it
        return []
    for ax in fixed:
        ax._autotitlepos = False
    return fixed


def _nothing_on_top(xaxis) -> bool:
    """Whether an x axis puts nothing at the top of its axes: its label at the bottom, and its ticks and tick
    labels at the bottom only (matplotlib's ``"bottom"``) or some of them hidden there (``"unknown"``: the
    upper axes of a shared x, their labels off), none of them at the top."""
    if xaxis.get_label_position() != "bottom":
        return False
    where = xaxis.get_ticks_position()
    if where == "bottom":
        return True
    if where != "unknown":
        return False
    return not any(t.tick2line.get_visible() or t.label2.get_visible() for t in (xaxis.majorTicks[0],
                                                                                  xaxis.minorTicks[0]))


def _title_meets_offset(axes) -> bool:
    """Whether one of ``axes`` (drawn) has a title and a visible offset text on its y axis."""
    def titled(ax):
        return any(t.get_text() for t in (ax.title, getattr(ax, "_left_title", ax.title),
                                          getattr(ax, "_right_title", ax.title)))

    return any(titled(ax) and ax.yaxis.offsetText.get_visible() and ax.yaxis.offsetText.get_text() for ax in axes)


def _render_pickled(data: bytes, formats) -> dict:
    return _render(pickle.loads(data), formats)


class _Renderer:
    """Renders step figures to PNG and SVG, in a second process when there is a second core.

    Drawing the figures is about half of the report's run time, so it runs
    beside the computation of the next steps: each figure is pickled to one
    worker process (forked before any display thread starts). With one core,
    no ``fork``, or a figure that cannot be pickled, it renders in-process.
    """

    def __init__(self, parallel: bool | None = None):
        self.pool = None
        if parallel is None:
            parallel = (os.cpu_count() or 1) > 1 and "fork" in multiprocessing.get_all_start_methods()
        if parallel:
            try:
                self.pool = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("fork"))
                self.pool.submit(int).result()  # start the worker now
            except (OSError, ValueError, RuntimeError):  # pragma: no cover - no processes here
                self.pool = None

    def submit(self, fig, formats=FIGURE_FORMATS) -> Future:
        if self.pool is not None:
            try:
                return self.pool.submit(_render_pickled, pickle.dumps(fig), formats)
            except (pickle.PicklingError, TypeError, AttributeError, RuntimeError):
                pass  # not picklable (or the pool is gone): draw it here
        fut: Future = Future()
        try:
            fut.set_result(_render(fig, formats))
        except Exception as e:  # noqa: BLE001 -- reported as the step's failure when collected
            fut.set_exception(e)
        return fut

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)


def _collect_images(rec: StepRecord) -> None:
    """Wait for a step's figures; a figure that fails to render fails its step."""
    for n, im in rec.images.items():
        fut = im.pop("future", None)
        if fut is None:
            continue
        try:
            im.update(fut.result())
        except Exception as e:  # noqa: BLE001
            rec.status, rec.result = "failed", None
            rec.error = f"rendering figure {n!r} failed: {type(e).__name__}: {e}"
            rec.traceback = "".join(traceback.format_exception(e, limit=-8))
    if rec.status == "failed":
        rec.images = {}


def _check_number(path: str, v):
    if isinstance(v, dict):
        for k, x in v.items():
            _check_number(f"{path}.{k}", x)
    elif isinstance(v, (list, tuple)):
        for i, x in enumerate(v):
            _check_number(f"{path}[{i}]", x)
    elif isinstance(v, float) and math.isnan(v):
        raise ValueError(f"number {path} is NaN")
    elif hasattr(v, "tolist") and not isinstance(v, (str, bytes)):  # numpy arrays and scalars
        _check_number(path, v.tolist())


def _validate(step: Step, res, seen_claims: dict, records: dict, deferred: list | None = None) -> None:
    if not isinstance(res, StepResult):
        raise TypeError(f"step {step.name!r} must return a StepResult, got {type(res).__name__}")
    for kind, items, cls in (("table", res.tables, Table), ("figure", res.figures, Plot)):
        for n, item in items.items():
            _check_name(kind, n)
            if not isinstance(item, cls):
                raise TypeError(f"{kind} {n!r} must be a {cls.__name__}, got {type(item).__name__}")
    for n, v in res.numbers.items():
        _check_number(n, v)
    ids = set()
    for c in res.claims:
        if not isinstance(c, Claim):
            raise TypeError(f"claims must be Claim records, got {type(c).__name__}")
        if c.verdict not in VERDICTS and c.verdict != FINDING:
            raise ValueError(f"claim {c.id!r} has an unknown verdict {c.verdict!r}")
        if c.id in ids or c.id in seen_claims:
            other = step.name if c.id in ids else seen_claims[c.id]
            raise ValueError(f"claim id {c.id!r} is already used by step {other!r}")
        ids.add(c.id)
        fig = c.evidence.get("figure")
        if fig:
            owner, _, fname = fig.rpartition("/")
            owner = owner or step.name
            if deferred is not None and owner != step.name and owner not in records:
                deferred.append((c.id, fig, owner, fname))  # a step of the other lane: checked when both are in
            else:
                ok = (fname in res.figures) if owner == step.name else (
                    owner in records and fname in records[owner].images)
                if not ok:
                    raise ValueError(f"claim {c.id!r} refers to figure {fig!r}, which does not exist")
            c.evidence["figure"] = f"{owner}/{fname}"
        c.step = step.name
    for n, grid in res.grids.items():
        _check_name("grid", n)
        if not isinstance(grid, ClaimGrid):
            raise TypeError(f"grid {n!r} must be a ClaimGrid, got {type(grid).__name__}")
        unknown = sorted(set(grid.cells.values()) - ids)
        if unknown:
            raise ValueError(f"grid {n!r} shows claims that this step does not return: {unknown[:3]}")


def run_steps(ctx: Context, steps, *, progress: bool = True, lanes: int | None = None) -> list:
    """Run ``steps`` in order; return their :class:`StepRecord` list.

    Each step's exceptions are caught (status ``"failed"``, error and
    traceback kept) so the other steps still run; warnings raised in a step
    are recorded with it. ``KeyboardInterrupt`` stops the run.

    With a second core (and ``fork``) the steps run in two *lanes*: this process and one forked
    worker take *units* -- the steps of one module of :mod:`flexarm.report.steps` with the steps
    they need, in report order -- from a shared counter, and each lane draws its own figures. The
    records are then checked across lanes in report order (claim ids, figures named by claims,
    failed dependencies), so the report is the one a single lane would produce. ``lanes=1`` runs
    everything here, with the figures drawn in a second process (:class:`_Renderer`).
    """
    from ..model.roots import remembered_roots
    from ..study.runner import keep_freed_memory

    keep_freed_memory()  # before the second lane is forked: both keep their temporaries' memory
    steps = list(steps)
    units = _units(steps)
    if lanes is None:
        lanes = 2 if (os.cpu_count() or 1) > 1 and "fork" in multiprocessing.get_all_start_methods() else 1
    display = None

    def show():  # the progress display starts after every fork (its thread must not be forked)
        nonlocal display
        if progress:
            display = _Progress(len(steps))
        return display

    try:
        with remembered_roots():  # the steps share the roots they ask for more than once
            if lanes > 1 and len(units) > 1:
                from threadpoolctl import threadpool_limits

                # one BLAS thread per lane: the lanes fill the cores, and idle BLAS threads only spin
                with threadpool_limits(limits=1, user_api="blas"):
                    records = _run_lanes(ctx, steps, units, show)
            else:
                records = _run_here(ctx, steps, show)
    finally:
        if display:
            display.stop()
    return records


def _run_here(ctx: Context, steps, show) -> list:
    """Every step in this process, the figures drawn beside (:class:`_Renderer`)."""
    seen_claims: dict = {}
    records = []
    renderer = _Renderer()
    display = show()
    try:
        for st in steps:
            rec = StepRecord(st.name, st.title, section=st.section, group=st.group)
            if display:
                display.start(st)
            _run_one(st, rec, ctx, seen_claims, renderer)
            ctx.records[st.name] = rec
            records.append(rec)
            if display:
                display.done(rec)
        for rec in records:
            _collect_images(rec)
    finally:
        renderer.close()
    return records


def _units(steps) -> list:
    """The steps in groups that run in one lane: one module's steps and the steps they need (report order)."""
    unit_of: dict = {}
    groups: list = []
    by_module: dict = {}
    for i, st in enumerate(steps):
        mod = getattr(st.func, "__module__", None)
        join = {unit_of[n] for n in st.needs if n in unit_of}
        if mod in by_module:
            join.add(by_module[mod])
        if join:
            u = min(join)
            for v in sorted(join - {u}):  # merge (a step needs steps of two groups)
                groups[u] += groups[v]
                for j in groups[v]:
                    unit_of[steps[j].name] = u
                groups[v] = []
                by_module.update({m: u for m, x in by_module.items() if x == v})
        else:
            u = len(groups)
            groups.append([])
        groups[u].append(i)
        unit_of[st.name] = u
        by_module[mod] = u
    return [sorted(g) for g in groups if g]


class _Drawn:
    """A figure drawn in the lane that computed it, when its step's images are collected (after the step's time)."""

    def __init__(self, fig, formats):
        self.fig, self.formats = fig, formats

    def result(self) -> dict:
        fig, self.fig = self.fig, None
        return _render(fig, self.formats)


class _InLane:
    """The renderer of a lane (:func:`_run_unit`)."""

    @staticmethod
    def submit(fig, formats=FIGURE_FORMATS) -> _Drawn:
        return _Drawn(fig, formats)


def _run_unit(ctx: Context, steps, unit, display=None) -> list:
    """The steps of one unit, in order, with their figures drawn: ``[(index, record, deferred refs)]``."""
    seen_claims: dict = {}
    out = []
    for i in unit:
        st = steps[i]
        rec = StepRecord(st.name, st.title, section=st.section, group=st.group)
        deferred: list = []
        if display:
            display.start(st)
        _run_one(st, rec, ctx, seen_claims, _InLane, deferred)
        _collect_images(rec)
        if rec.result is not None:  # the tables' files too, while the other lane works
            rec.csv = {n: t.to_csv() for n, t in rec.result.tables.items()}
        ctx.records[st.name] = rec
        out.append((i, rec, deferred))
    return out


def _lane(ctx, steps, units, counter, results):  # pragma: no cover - runs in the forked worker
    try:
        while True:
            u = _take(counter, len(units))
            if u is None:
                break
            try:
                results.put((u, _run_unit(ctx, steps, units[u])))
            except BaseException as e:  # noqa: BLE001 -- the main lane marks the unit failed
                results.put((u, f"{type(e).__name__}: {e}"))
    finally:
        results.put(("done", None))


def _take(counter, n):
    with counter.get_lock():
        u = counter.value
        counter.value += 1
    return u if u < n else None


def _longest_first(ctx: Context, steps, units) -> list:
    """The units in the order the lanes take them: the longest first (the expected seconds of the steps that
    will run, :attr:`Step.seconds`), so that the two lanes end together; ties in report order."""
    cost = [sum(steps[i].seconds for i in u if steps[i].runs(ctx)) for u in units]
    return [units[j] for j in sorted(range(len(units)), key=lambda j: (-cost[j], j))]


def _while_waiting() -> None:
    """Work for the report that this lane does while the other lane finishes its units: the page's templates
    and the software versions (``importlib.metadata``)."""
    from .html import load_templates

    software_versions()
    try:
        load_templates()
    except Exception:  # noqa: BLE001, S110 -- a broken template is reported by render_html, where it is used
        pass


def _run_lanes(ctx: Context, steps, units, show) -> list:
    """Two lanes (this process and a forked worker) take the units, longest first, from a shared counter."""
    units = _longest_first(ctx, steps, units)
    mp = multiprocessing.get_context("fork")
    counter = mp.Value("i", 0)
    results = mp.Queue()
    # not a daemon: a step may start processes of its own; stopped in the finally below in any case
    worker = mp.Process(target=_lane, args=(ctx, steps, units, counter, results))
    worker.start()
    display = show()
    got: dict = {}
    try:
        while True:
            u = _take(counter, len(units))
            if u is None:
                break
            for i, rec, deferred in _run_unit(ctx, steps, units[u], display):
                got[i] = (rec, deferred)
                if display:
                    display.done(rec)
        _while_waiting()
        done = False
        while not done:
            try:
                u, payload = results.get(timeout=1.0)
            except Exception:  # noqa: BLE001 -- queue.Empty: is the worker still alive?
                if not worker.is_alive():
                    break
                continue
            if u == "done":
                done = True
                continue
            if isinstance(payload, str):  # the unit itself broke (not a step: those are recorded)
                for i in units[u]:
                    got[i] = (_lost(steps[i], payload), [])
                continue
            for i, rec, deferred in payload:
                got[i] = (rec, deferred)
                if display:
                    display.done(rec)
    finally:
        if worker.is_alive():
            worker.join(timeout=5.0)
        if worker.is_alive():
            worker.kill()
            worker.join()
    for i, st in enumerate(steps):  # a unit the worker took and never returned (the process died)
        if i not in got:
            got[i] = (_lost(st, f"the second lane ended (exit code {worker.exitcode}) before this step"), [])
    return _check_across_lanes(ctx, steps, got)


def _lost(st, why) -> StepRecord:
    rec = StepRecord(st.name, st.title, section=st.section, group=st.group)
    rec.status, rec.error = "failed", f"RuntimeError: {why}"
    return rec


def _check_across_lanes(ctx: Context, steps, got) -> list:
    """In report order: claim ids unique across lanes, figures named by claims present, failed dependencies."""
    seen: dict = {}
    records = []
    ctx.records.clear()
    for i, st in enumerate(steps):
        rec, deferred = got[i]
        if rec.status == "ok":
            try:
                for n in st.needs:
                    ctx.result(n)
                for c in rec.result.claims:
                    if c.id in seen:
                        raise ValueError(f"claim id {c.id!r} is already used by step {seen[c.id]!r}")
                for cid, fig, owner, fname in deferred:
                    if not (owner in ctx.records and fname in ctx.records[owner].images):
                        raise ValueError(f"claim {cid!r} refers to figure {fig!r}, which does not exist")
            except Exception as e:  # noqa: BLE001 -- as if the step had raised it
                rec.status, rec.result, rec.images = "failed", None, {}
                rec.error, rec.traceback = f"{type(e).__name__}: {e}", None
            else:
                for c in rec.result.claims:
                    seen[c.id] = st.name
        ctx.records[st.name] = rec
        records.append(rec)
    return records


def _run_one(st: Step, rec: StepRecord, ctx: Context, seen_claims: dict, renderer, deferred=None) -> None:
    reason = st.skip_reason(ctx)
    if reason:
        rec.status, rec.note = "skipped", reason
        return
    for n in st.needs:
        dep = ctx.records.get(n)
        if dep is not None and dep.status == "skipped":
            rec.status, rec.note = "skipped", f"needs step {n!r}, which was skipped ({dep.note})"
            return
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            for n in st.needs:
                ctx.result(n)
            res = st.func(ctx)
            _validate(st, res, seen_claims, ctx.records, deferred)
            formats = _figure_formats(ctx)
            images = {n: {"future": renderer.submit(p.figure, formats), "caption": p.caption}
                      for n, p in res.figures.items()}
        except Exception as e:  # noqa: BLE001 -- isolation is the point: record it, go on
            rec.status = "failed"
            rec.error = f"{type(e).__name__}: {e}"
            rec.traceback = traceback.format_exc(limit=-8)
        else:
            rec.status, rec.result, rec.images = "ok", res, images
            for n in res.figures:
                res.figures[n].figure = None  # rendered; let matplotlib free it
            for c in res.claims:
                seen_claims[c.id] = st.name
    rec.seconds = time.perf_counter() - t0
    msgs = []
    for w in caught:
        m = f"{w.category.__name__}: {w.message} ({Path(w.filename).name}:{w.lineno})"
        if m not in msgs:
            msgs.append(m)
    rec.warnings = msgs


class _Progress:
    """rich progress on stderr: a bar over the steps and one line per finished step."""

    def __init__(self, total: int):
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            SpinnerColumn,
            TextColumn,
            TimeElapsedColumn,
        )

        self.console = Console(stderr=True, highlight=False)
        self.progress = Progress(SpinnerColumn(), TextColumn("{task.description}"), BarColumn(),
                                 MofNCompleteColumn(), TimeElapsedColumn(), console=self.console, transient=True)
        self.task = self.progress.add_task("reproduce", total=total)
        self.progress.start()

    def start(self, st: Step) -> None:
        self.progress.update(self.task, description=f"{st.name}: {st.title}")

    def done(self, rec: StepRecord) -> None:
        from rich.markup import escape

        mark = {"ok": "[green]ok[/]     ", "failed": "[bold red]FAILED[/] ",
                "skipped": "[yellow]skipped[/]"}[rec.status]
        if rec.status == "ok":
            claims = [c for c in rec.result.claims if not c.is_finding]
            bad = sum(c.is_erratum for c in claims)
            found = len(rec.result.claims) - len(claims)
            figs = len(rec.result.figures)
            what = ", ".join(p for p in (f"{len(claims)} claim{'s' if len(claims) != 1 else ''}" if claims else "",
                                         f"[red]{bad} errat{'a' if bad != 1 else 'um'}[/]" if bad else "",
                                         f"{found} finding{'s' if found != 1 else ''}" if found else "") if p)
            what = what or (f"{figs} figure{'s' if figs != 1 else ''}, no claim of the paper" if figs else "")
        else:
            what = escape(rec.error or rec.note or "")
        self.progress.console.print(f"  {mark} {rec.name:<18} {rec.seconds:6.2f} s  {what}")
        self.progress.advance(self.task)

    def stop(self) -> None:
        self.progress.stop()


# ---------------------------------------------------------------------------
# the report
# ---------------------------------------------------------------------------


def software_versions() -> dict:
    """Versions of Python, the numerical stack, flexarm and the platform (read once per process)."""
    return dict(_software_versions())


@functools.lru_cache(maxsize=1)
def _software_versions() -> dict:
    from importlib import metadata

    from .._version import __version__

    out = {"python": platform.python_version(), "flexarm": __version__}
    for dist in ("numpy", "scipy", "matplotlib", "rich", "click", "control", "python-flint", "dask", "mpmath"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            if dist in ("numpy", "scipy", "matplotlib"):
                out[dist] = "unknown"
    out["platform"] = platform.platform()
    out["machine"] = platform.machine()
    out["cpu_count"] = os.cpu_count()
    return out


@dataclass
class Report(TableDisplay):
    """A finished run: options, arm, step records and the claims they produced."""

    def _display_table(self):
        s = self.summary()
        rows = [[v, n] for v, n in s["verdicts"].items() if n] + [["errata", s["errata"]],
                                                                  ["findings beyond the paper", s["findings"]]]
        return (f"{s['claims']} claims checked in {s['steps']} steps ({s['steps_ok']} ok, "
                f"{len(s['steps_failed'])} failed) in {s['seconds']:.1f} s; write_report() writes the page",
                ["verdict", "claims"], rows)

    arm: Arm
    records: list
    options: dict
    created: str
    seconds: float
    software: dict
    command: str

    def _all_claims(self) -> list:
        out = []
        for r in self.records:
            if r.result is not None:
                out.extend(r.result.claims)
        return out

    @property
    def claims(self) -> list:
        """The claims of the paper (with their verdicts), in report order; findings excluded."""
        return [c for c in self._all_claims() if not c.is_finding]

    @property
    def findings(self) -> list:
        """Results beyond the paper (kind ``"finding"``), in report order."""
        return [c for c in self._all_claims() if c.is_finding]

    @property
    def failed(self) -> list:
        return [r for r in self.records if r.status == "failed"]

    def summary(self) -> dict:
        claims = self.claims
        verdicts = {v: sum(c.verdict == v for c in claims) for v in VERDICTS}
        return {
            "claims": len(claims),
            "verdicts": verdicts,
            "errata": sum(c.is_erratum for c in claims),
            "findings": len(self.findings),
            "steps": len(self.records),
            "steps_ok": sum(r.status == "ok" for r in self.records),
            "steps_failed": [r.name for r in self.failed],
            "steps_skipped": [r.name for r in self.records if r.status == "skipped"],
            "seconds": self.seconds,
        }

    def certified_info(self) -> dict:
        avail = self.options.get("certified_steps", [])
        info = {"requested": bool(self.options.get("certified")), "steps": avail}
        if not avail:
            info["note"] = "no certified (interval-arithmetic) step is available yet; all results are floating point"
        return info

    def robustness_info(self) -> dict:
        """Whether the steps beyond the paper (``--robustness``) were requested, and which exist."""
        return {"requested": bool(self.options.get("robustness")), "steps": self.options.get("robustness_steps", [])}

    def to_json(self) -> dict:
        return json_ready({
            "schema": SCHEMA,
            "title": "Reproduction and audit of Liu & Lin (2013), Trans. CSME 37(3)",
            "created": self.created,
            "command": self.command,
            "options": {k: v for k, v in self.options.items() if k not in ("certified_steps", "robustness_steps")},
            "arm": {**self.arm.to_dict(), "is_paper_arm": self.arm.is_paper_arm},
            "software": self.software,
            "summary": self.summary(),
            "certified": self.certified_info(),
            "robustness": self.robustness_info(),
            "claims": [c.to_dict() for c in self.claims],
            "findings": [c.to_dict() for c in self.findings],
            "steps": {r.name: r.to_dict() for r in self.records},
            "timings": [{"step": r.name, "status": r.status, "seconds": r.seconds} for r in self.records],
            "total_seconds": self.seconds,
        })


def run_report(arm: Arm = PAPER_ARM, *, quick: bool = False, certified: bool = False, robustness: bool = False,
               steps=None, progress: bool = True, command: str = "", params: str | None = None,
               real_arms: bool = False) -> Report:
    """Run the study (default :data:`flexarm.report.steps.STEPS`) and return the :class:`Report`.

    ``certified`` / ``robustness`` / ``real_arms`` also run the steps registered with
    ``certified=True`` / ``robustness=True`` / ``real_arms=True`` (otherwise they are listed as
    skipped; a real arm, ``not arm.uses_paper_model``, runs the real-arm steps and audits the paper on
    the paper's model of it). Nothing is written; see :func:`write_report`.
    """
    if steps is None:
        from .steps import STEPS as steps
    steps = list(steps)
    # a real arm (tip rotary inertia, compliant contact, damping): the paper's steps audit the paper's model of it
    # (its rho, l, EI, I_h), the steps beyond the paper analyse the arm itself (docs/real-arms.md)
    real = not arm.uses_paper_model
    ctx = Context(arm=arm.paper_model() if real else arm, quick=quick, certified=certified,
                  robustness=robustness, real_arms=real_arms or real)
    if real:
        ctx.shared["real_arm"] = arm
    created = _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat().replace("+00:00", "Z")
    t0 = time.perf_counter()
    records = run_steps(ctx, steps, progress=progress)
    seconds = time.perf_counter() - t0
    options = {"quick": quick, "certified": certified, "robustness": robustness, "params": params,
               "real_arms": bool(real_arms or real), "real_arm": real,
               "certified_steps": [s.name for s in steps if s.certified],
               "robustness_steps": [s.name for s in steps if s.robustness]}
    return Report(arm, records, options, created, seconds, software_versions(),
                  command or "flexarm reproduce")


# ---------------------------------------------------------------------------
# writing: refuse foreign directories, stage, swap
# ---------------------------------------------------------------------------


def _marker_files(out: Path) -> list | None:
    m = out / MARKER
    if m.is_symlink() or not m.is_file():
        return None
    try:
        data = json.loads(m.read_text(encoding="utf-8"))
        files = data["files"]
        if data.get("generator") != "flexarm reproduce" or not isinstance(files, list):
            return None
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return [str(f) for f in files]


def _report_dirs(files) -> set:
    """The sub-directories a report with these files creates (``tables``, ``figures``, ...)."""
    out = set()
    for f in files:
        parts = Path(f).parts[:-1]
        for i in range(1, len(parts) + 1):
            out.add(str(Path(*parts[:i])))
    return out


def _foreign_entries(out: Path, files) -> list:
    """What in ``out`` the previous report did not write: files, sub-directories, symbolic links, others.

    Returns ``[(relative path, what)]``; a listed file that is now a link or a directory counts too.
    """
    known = set(files) | {MARKER}
    dirs = _report_dirs(files)
    found = []
    for root, dnames, fnames in os.walk(out, followlinks=False):
        for name in sorted(dnames) + sorted(fnames):
            p = Path(root) / name
            rel = str(p.relative_to(out))
            if p.is_symlink():
                found.append((rel, "a symbolic link"))
            elif p.is_dir():
                if rel not in dirs:
                    found.append((rel, "a directory"))
            elif not p.is_file():
                found.append((rel, "a special file"))
            elif rel not in known:
                found.append((rel, "a file"))
        dnames[:] = [d for d in dnames if not (Path(root) / d).is_symlink()]
    return found


def check_out_dir(out) -> Path:
    """Check that ``out`` may be (re)written; raise :class:`InputError` otherwise.

    Allowed: a path that does not exist, an empty directory, or a directory
    written by a previous report holding nothing else (its :data:`MARKER` lists
    every file it wrote). Refused, naming the path: a file, a symbolic link, a
    non-empty directory without the marker, a report directory holding any
    file, sub-directory, symbolic link or special file the report did not
    write, the current directory or one of its parents. Nothing is touched.
    """
    if str(out).strip() in ("", "."):
        raise InputError(f"--out {str(out)!r} is the current directory; choose a subdirectory such as 'report'")
    out = Path(out)
    label = str(out)
    if not (out.exists() or out.is_symlink()):
        check_output_path(out, "--out", directory=True)  # a new directory: can it be created at all?
    if out.exists() or out.is_symlink():
        if out.is_symlink():
            raise InputError(f"--out {label!r} is a symbolic link; give the real directory")
        if not out.is_dir():
            raise InputError(f"--out {label!r} exists and is not a directory; choose a directory for the report")
        cwd = Path.cwd().resolve()
        res = out.resolve()
        if res == cwd or res in cwd.parents:
            raise InputError(f"--out {label!r} is the current directory or contains it; choose a subdirectory "
                             "such as 'report'")
        try:
            entries = list(out.iterdir())
        except OSError as e:
            raise InputError(f"--out {label!r} cannot be read: {e.strerror or e}") from None
        if not entries:
            return out
        files = _marker_files(out)
        if files is None:
            raise InputError(f"--out {label!r} is an existing directory that is not a flexarm report (no valid "
                             f"{MARKER} marker); refusing to overwrite it: choose a new or empty directory")
        extra = _foreign_entries(out, files)
        if extra:
            shown = ", ".join(f"{what} {str(out / rel)!r}" for rel, what in extra[:5]) + \
                (f" and {len(extra) - 5} more" if len(extra) > 5 else "")
            raise InputError(f"--out {label!r} holds what the previous report did not write ({shown}); refusing "
                             "to touch it: move it away or choose another directory")
    return out


def write_report(report: Report, out) -> Path:
    """Write the report into directory ``out``, replacing only what a previous report wrote there.

    Layout: ``index.html``, ``results.json``, ``tables/<step>-<name>.csv``,
    ``figures/<step>-<name>.png|svg`` and the :data:`MARKER` file (the list of
    files written). Everything is written into a temporary sibling directory
    first, so an interrupted run leaves the previous report untouched. Then,
    after :func:`check_out_dir` once more (anything that appeared in ``out``
    meanwhile is refused, naming it, and nothing is replaced), the new files
    are moved in one by one (``os.replace``), the previous report's files that
    the new one does not have are removed, and the marker is rewritten -- no
    other file, directory or link in ``out`` is ever removed. A new ``out`` is
    renamed into place whole.
    """
    from .html import render_html

    out = check_out_dir(out)
    parent = out.parent if str(out.parent) else Path(".")
    stage = parent / f".{out.name}.new-{os.getpid()}-{uuid.uuid4().hex[:8]}"
    try:
        parent.mkdir(parents=True, exist_ok=True)
        stage.mkdir()
    except OSError as e:
        raise InputError(f"cannot write the report in {str(parent)!r}: {e.strerror or e}") from None
    try:
        files = []

        def put(rel: str, data) -> None:
            p = stage / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            if isinstance(data, bytes):
                p.write_bytes(data)
            else:
                p.write_text(data, encoding="utf-8", newline="")
            files.append(rel)

        for rec in report.records:
            if rec.result is None:
                continue
            for n, t in rec.result.tables.items():
                put(f"tables/{rec.name}-{n}.csv", rec.csv[n] if n in rec.csv else t.to_csv())
            for n, im in rec.images.items():
                put(f"figures/{rec.name}-{n}.png", im["png"])
                if "svg" in im:
                    put(f"figures/{rec.name}-{n}.svg", im["svg"])
        put("results.json", json.dumps(report.to_json(), indent=2) + "\n")
        put("index.html", render_html(report))
        marker = {"generator": "flexarm reproduce", "schema": SCHEMA, "created": report.created,
                  "files": sorted(files)}
        (stage / MARKER).write_text(json.dumps(marker, indent=2) + "\n", encoding="utf-8")
        _commit(stage, out, marker)
    except OSError as e:
        raise InputError(f"cannot write the report in {str(out)!r}: {e.strerror or e}") from None
    finally:
        shutil.rmtree(stage, ignore_errors=True)  # our own staging directory (empty after a commit)
    return out


def _commit(stage: Path, out: Path, marker: dict) -> None:
    """Move the staged report into ``out``: whole if ``out`` is new, else file by file (see :func:`write_report`)."""
    if not out.exists():
        try:
            os.rename(stage, out)
            return
        except OSError:  # created meanwhile: check it like any other
            pass
    check_out_dir(out)  # anything that appeared during the computation is refused, nothing is replaced
    old = _marker_files(out) or []
    new = list(marker["files"])
    union = dict(marker, files=sorted(set(old) | set(new)))
    # while files move, the marker lists the old and the new ones: an interruption leaves a directory that the next
    # run recognises as a report
    _write_marker(out, union)
    for rel in sorted(_report_dirs(new)):
        (out / rel).mkdir(exist_ok=True)
    for rel in new:
        os.replace(stage / rel, out / rel)
    for rel in sorted(set(old) - set(new)):
        p = out / rel
        if p.is_file() and not p.is_symlink():
            p.unlink()
    for rel in sorted(_report_dirs(old) - _report_dirs(new), key=len, reverse=True):
        try:
            (out / rel).rmdir()  # only if empty
        except OSError:
            pass
    _write_marker(out, marker)


def _write_marker(out: Path, marker: dict) -> None:
    tmp = out / f".{MARKER}.tmp-{os.getpid()}"
    tmp.write_text(json.dumps(marker, indent=2) + "\n", encoding="utf-8")
    os.replace(tmp, out / MARKER)
