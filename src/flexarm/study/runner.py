r"""Running a study: its chunks of points as Dask tasks (or serially), each written at once; :func:`run_study`.

The points of a :class:`~flexarm.study.spec.StudySpec` are cut into chunks of ``chunk_size``; each
chunk is one task (:func:`run_chunk`, which evaluates its points with
:func:`flexarm.study.metrics.evaluate_point`) on a Dask cluster -- a local one sized to the machine
(processes, :data:`DEFAULT_PROCESSES`) or an existing one (``scheduler=ADDRESS``) -- or in this
process (``executor="serial"``). The driver writes each finished chunk into the output directory
(:mod:`flexarm.study.store`), so ``resume=True`` computes only the missing ones; the study
directory is locked for the whole run (:func:`flexarm.study.store.locked_study`). A point whose
evaluation fails is recorded as failed -- its metrics NaN, the reason in the ``error`` column --
and its chunk completes (:func:`run_chunk`); a chunk that fails as a whole (a lost worker) ends
the study with :class:`SweepError`, keeping the other chunks, and ``resume=True`` retries it.
"""

from __future__ import annotations

import logging
import math
import os
import time
import uuid
from pathlib import Path

import numpy as np

from ..fileio import write_atomic, write_json
from ..validation import InputError, check_count
from .metrics import ERROR_COLUMN, evaluate_point, metric_columns
from .params import COLUMNS
from .result import SweepResult
from .spec import StudySpec
from .store import concat_tables, locked_study, parquet_bytes, prepare_out, write_chunk, write_manifest

__all__ = ["DEFAULT_PROCESSES", "SweepError", "SweepPointError", "run_chunk", "run_study"]


class SweepPointError(RuntimeError):
    """A point of a chunk failed; carries the chunk, the point index and its parameters."""

    def __init__(self, message, chunk=None, index=None, point=None):
        super().__init__(message)
        self.chunk, self.index, self.point = chunk, index, dict(point or {})

    def __reduce__(self):
        return (SweepPointError, (str(self), self.chunk, self.index, self.point))


class SweepError(RuntimeError):
    """The study finished with failed chunks (their results are missing; the rest is kept)."""


def _varied_repr(point: dict, names) -> str:
    return "{" + ", ".join(f"{n}={point[n]:.6g}" for n in names) + "}"


def _failed_row(metrics, reason: str) -> dict:
    """The metrics of a point whose evaluation failed: NaN numbers, False flags, the reason."""
    row = {}
    for c in metric_columns(metrics):
        row[c] = math.nan
    row.update(minimum_phase=False, passive=False, stable=False, attained=False, limited_by="failed")
    row[ERROR_COLUMN] = reason
    return row


def run_chunk(chunk: int, start: int, columns: dict, metrics=(), options=None, varied=()) -> dict:
    """Evaluate the points of one chunk (a Dask task): returns the result columns.

    ``columns`` holds the parameter values of the chunk's points (indices
    ``start ..``). A point whose evaluation raises is recorded, not skipped:
    NaN metrics and, in the ``error`` column, the chunk, the point, its
    parameters and the exception (empty for the points that succeeded).
    """
    n = len(next(iter(columns.values())))
    rows = []
    for i in range(n):
        point = {name: float(columns[name][i]) for name in COLUMNS}
        try:
            row = dict(evaluate_point(point, metrics, options))
            row[ERROR_COLUMN] = ""
        except Exception as e:  # recorded with the point and its reason, never swallowed
            names = tuple(varied) or ("k", "ki")
            row = _failed_row(metrics, f"chunk {chunk}, point {start + i} {_varied_repr(point, names)}: "
                                       f"{type(e).__name__}: {e}")
        rows.append(row)
    out = {"point": np.arange(start, start + n, dtype=np.int64), "chunk": np.full(n, chunk, dtype=np.int32)}
    for name in COLUMNS:
        out[name] = np.asarray(columns[name], dtype=float)
    for c in metric_columns(metrics):
        vals = [r[c] for r in rows]
        text = any(isinstance(v, str) for v in vals)
        out[c] = np.array([str(v) for v in vals] if text else vals, dtype=object if text else None)
    return out


def _progress(total_chunks, total_points, enabled):
    if not enabled:
        return None
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    prog = Progress(TextColumn("[bold]sweep[/]"), BarColumn(), MofNCompleteColumn(), TextColumn("chunks"),
                    TextColumn("{task.fields[rate]}"), TimeElapsedColumn(), console=Console(stderr=True),
                    transient=False)
    return prog


def _make_client(scheduler, workers, processes):
    from distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler, set_as_default=False), None
    nw = workers or (os.cpu_count() or 1)
    # quiet: no INFO logs, and the scheduler's HTTP server on a free port (never "port 8787 is already in use")
    quiet = {"dashboard_address": ":0", "silence_logs": logging.ERROR}
    if processes:
        cluster = LocalCluster(n_workers=nw, threads_per_worker=1, processes=True, **quiet)
    else:
        cluster = LocalCluster(n_workers=1, threads_per_worker=nw, processes=False, **quiet)
    return Client(cluster, set_as_default=False), cluster


#: default of ``processes`` for the local cluster (chosen from benchmarks/bench_sweep.py; docs/robustness.md)
DEFAULT_PROCESSES = True


@locked_study
def run_study(spec: StudySpec, out=None, *, executor: str = "dask", scheduler: str | None = None,
              workers: int | None = None, processes: bool | None = None, resume: bool = False,
              progress: bool = False, client=None, figures: bool = True) -> SweepResult:
    """Run a study: chunks on Dask (or serially), each written at once; returns a SweepResult.

    Parameters
    ----------
    spec : StudySpec
    out : path, optional
        Output directory (chunks, manifest, results.parquet, summary.json,
        figures). Without it nothing is written (small studies).
    executor : {"dask", "serial"}
        ``serial`` runs the same chunks in this process without Dask.
    scheduler : str, optional
        Address of an existing Dask scheduler (used unchanged).
    workers : int, optional
        Size of the local cluster (default: the number of cores).
    processes : bool, optional
        Local cluster of processes (one thread each) or one in-process worker
        with threads (default :data:`DEFAULT_PROCESSES`).
    resume : bool
        Continue the study in ``out`` (same spec hash), computing only missing chunks.
    client : distributed.Client, optional
        Use this client (not closed).

    Raises
    ------
    SweepError
        When chunks failed as a whole (a lost worker): the finished chunks are
        kept (``out``) and ``--resume`` retries the rest. Points that failed
        inside a chunk are in the result (``error`` column,
        :attr:`~flexarm.study.result.SweepResult.failed_points`), not raised.
    InputError
        When ``out`` holds another study, or another process is writing into it.
    """
    if not isinstance(spec, StudySpec):
        raise InputError(f"spec must be a StudySpec, got {type(spec).__name__}")
    if executor not in ("dask", "serial"):
        raise InputError(f"executor must be 'dask' or 'serial', got {executor!r}")
    if workers is not None:
        workers = check_count("workers", workers, maximum=4096)
    processes = DEFAULT_PROCESSES if processes is None else bool(processes)
    cols = spec.points()
    n, cs = spec.n_points, spec.chunk_size
    outp = Path(out) if out is not None else None
    done = {}
    h = spec.hash()
    if outp is not None:
        done = prepare_out(outp, spec, cols, resume)
    todo = [c for c in range(spec.n_chunks) if c not in done]
    metrics, options = spec.metrics, {m: spec.response for m in spec.metrics}
    t0 = time.perf_counter()
    results, failures = dict(done), []
    prog = _progress(spec.n_chunks, n, progress)
    task = None
    if prog is not None:
        prog.start()
        task = prog.add_task("sweep", total=spec.n_chunks, completed=len(done), rate="")
    points_done = [0]

    def finish(c, table):
        results[c] = table
        if outp is not None:
            write_chunk(outp, c, table, h)
        points_done[0] += len(table["point"])
        if prog is not None:
            el = time.perf_counter() - t0
            prog.update(task, advance=1, rate=f"{points_done[0] / max(el, 1e-9):.1f} points/s")

    def args(c):
        a, b = c * cs, min(n, (c + 1) * cs)
        return c, a, {name: cols[name][a:b] for name in COLUMNS}, metrics, options, spec.varied

    info = {"executor": executor}
    try:
        if executor == "serial" or not todo:
            for c in todo:
                try:
                    finish(c, run_chunk(*args(c)))
                except SweepPointError as e:
                    failures.append(e)
        else:
            own = client is None
            cluster = None
            if own:
                ts = time.perf_counter()
                client, cluster = _make_client(scheduler, workers, processes)
                info["startup_s"] = time.perf_counter() - ts
            t0 = time.perf_counter()  # points/s without the cluster start-up
            try:
                from distributed import as_completed

                info.update(scheduler=scheduler or "local", processes=None if scheduler else processes,
                            workers=len(client.scheduler_info().get("workers", {})))
                run = uuid.uuid4().hex[:8]  # fresh keys: a resumed chunk must not pick up an old erred task
                futs = {client.submit(run_chunk, *args(c), key=f"flexarm-sweep-{h}-{c}-{run}", pure=False): c
                        for c in todo}
                try:
                    for fut in as_completed(list(futs), loop=client.loop):
                        c = futs[fut]
                        try:
                            finish(c, fut.result())
                        except SweepPointError as e:
                            failures.append(e)
                        except Exception as e:  # a worker died, a cancelled task, ...
                            failures.append(SweepPointError(f"chunk {c}: {type(e).__name__}: {e}", c))
                except BaseException:
                    for fut in futs:
                        fut.cancel()
                    raise
            finally:
                if own:
                    client.close()
                    if cluster is not None:
                        cluster.close()
    finally:
        if prog is not None:
            prog.stop()
    elapsed = time.perf_counter() - t0
    computed = sum(len(results[c]["point"]) for c in results if c not in done)
    info.update(elapsed_s=elapsed, points_computed=computed, chunks_resumed=len(done),
                points_per_s=computed / elapsed if elapsed > 0 and computed else None)
    table = concat_tables([results[c] for c in sorted(results)], metric_columns(metrics))
    res = SweepResult(spec, table, [str(e) for e in failures], outp, info, h)
    if outp is not None:
        write_json(outp / "summary.json", res.summary())
        if not failures:
            write_atomic(outp / "results.parquet", parquet_bytes(table))
            if figures:
                res.save_figures(outp / "figures")
        write_manifest(outp, spec, status="complete" if not failures else "incomplete")
    if failures:
        first = failures[0]
        more = f" ({len(failures)} chunks failed)" if len(failures) > 1 else ""
        keep = f"; {len(results)} of {spec.n_chunks} chunks done" + (f", kept in {outp}, rerun with --resume"
                                                                         if outp is not None else "")
        err = SweepError(f"{first}{more}{keep}")
        err.result = res
        raise err
    return res
