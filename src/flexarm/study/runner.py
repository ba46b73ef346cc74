r"""Running a study: its chunks of points in batched tasks on Dask (or serially), each chunk written at once.

The points of a :class:`~flexarm.study.spec.StudySpec` are cut into chunks of ``chunk_size`` (the
unit that is stored and resumed). A *task* is a run of consecutive chunks evaluated as one batch
(:func:`run_chunks`: the exact metrics of all its points at once,
:func:`flexarm.study.metrics.evaluate_points`), so its size decides how well the points are
vectorised; it is sized from a measured per-point cost (:func:`plan_tasks`):

1. the first tasks run in this process, growing (:data:`PILOT_POINTS` points of whole chunks for the
   exact metrics alone -- they are vectorised, a small batch would overstate their cost -- or one
   chunk with extra metrics, then 4 times larger each) until one takes
   :data:`PILOT_S` seconds or the study is done -- the measured cost per point of the largest (a
   batch's cost per point falls with its size, so this is an upper bound for the larger tasks);
2. the rest goes to Dask -- a local cluster sized to the machine (processes,
   :data:`DEFAULT_PROCESSES`), an existing one (``scheduler=ADDRESS``) or a given ``client`` -- in
   tasks of at least :data:`MIN_TASK_S` seconds, at least :data:`TASKS_PER_WORKER` per worker when the
   study is large enough; a local cluster is started only when the estimate says it finishes sooner
   than this process alone would (start-up :data:`LOCAL_STARTUP_S` included, workers limited to the
   cores the load average leaves idle), otherwise the rest runs here too, so a local cluster is never
   slower than serial. ``executor="serial"`` never uses Dask.

The driver writes each finished chunk into the output directory (:mod:`flexarm.study.store`), so
``resume=True`` computes only the missing ones; the study directory is locked for the whole run
(:func:`flexarm.study.store.locked_study`). A point whose evaluation fails is recorded as failed --
its metrics NaN, the reason in the ``error`` column -- and its chunk completes (:func:`run_chunks`);
a chunk that fails as a whole (a lost worker) ends the study with :class:`SweepError`, keeping the
other chunks, and ``resume=True`` retries it.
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
from .metrics import ERROR_COLUMN, METRICS, evaluate_point, evaluate_points, metric_columns
from .params import COLUMNS
from .result import SweepResult
from .spec import StudySpec
from .store import concat_tables, locked_study, parquet_bytes, prepare_out, write_chunk, write_manifest

__all__ = ["DEFAULT_PROCESSES", "LOCAL_STARTUP_S", "MAX_TASK_POINTS", "MAX_TASK_S", "MIN_TASK_S", "PILOT_POINTS",
           "PILOT_S", "keep_freed_memory",
           "SweepError", "SweepPointError", "TASKS_PER_WORKER", "plan_tasks", "run_chunk", "run_chunks", "run_study"]

#: a pilot task in this process is grown until it takes this long (seconds): the measured cost per point
PILOT_S = 0.5
#: points of the first pilot task when only the exact (vectorised) metrics are asked for
PILOT_POINTS = 2048
#: smallest task sent to Dask (seconds of measured work): scheduling and transfer stay small against it
MIN_TASK_S = 1.0
#: tasks per worker when the study is large enough (load balance, progress)
TASKS_PER_WORKER = 4
#: start-up of a local cluster of processes with flexarm imported in its workers (benchmarks/bench_sweep.py)
LOCAL_STARTUP_S = 3.0
#: most points in one task (memory: a few kB per point in the batch)
MAX_TASK_POINTS = 20_000
#: longest task (seconds of measured work): each finished chunk is written, so this bounds the work lost
MAX_TASK_S = 10.0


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
    """Evaluate the points of one chunk: returns the result columns.

    ``columns`` holds the parameter values of the chunk's points (indices
    ``start ..``). A point whose evaluation raises is recorded, not skipped:
    NaN metrics and, in the ``error`` column, the chunk, the point, its
    parameters and the exception (empty for the points that succeeded).
    """
    (_, out), = run_chunks([(chunk, start, columns)], metrics, options, varied)
    return out


def run_chunks(chunks, metrics=(), options=None, varied=()) -> list:
    """Evaluate several chunks as one batch (a Dask task): ``[(chunk, columns)]``.

    ``chunks`` is a list of ``(chunk, start, columns)``. The exact metrics of all their points are
    computed together (:func:`flexarm.study.metrics.evaluate_points`, each chunk its own group: its
    numbers are the same bits in any task); if that fails, each chunk alone, then its points one by
    one: a point that fails is recorded, not skipped (NaN metrics and, in the ``error`` column, the
    chunk, the point, its parameters and the exception; empty for the points that succeeded).
    """
    keep_freed_memory()
    cols = {name: np.concatenate([np.asarray(c[2][name], dtype=float) for c in chunks]) for name in COLUMNS}
    group = np.concatenate([np.full(len(c[2]["k"]), c[0]) for c in chunks])
    try:
        base = evaluate_points(cols, group=group)  # each chunk's numbers independent of the others in the task
    except Exception:  # some point fails: each chunk alone (the same numbers), then its points alone, to name it
        base = None
    out, pos = [], 0
    names = tuple(varied) or ("k", "ki")
    for chunk, start, columns in chunks:
        n = len(next(iter(columns.values())))
        own = base[pos:pos + n] if base is not None else None
        if own is None:
            try:
                own = evaluate_points({name: np.asarray(columns[name], dtype=float) for name in COLUMNS},
                                      group=np.full(n, chunk))
            except Exception:
                own = None
        rows = []
        for i in range(n):
            point = {name: float(columns[name][i]) for name in COLUMNS}
            try:
                r = evaluate_point(point, (), options) if own is None else dict(own[i])
                for m in metrics:
                    r.update(METRICS[m].compute(point, dict((options or {}).get(m, {}))))
                r[ERROR_COLUMN] = ""
            except Exception as e:  # recorded with the point and its reason, never swallowed
                r = _failed_row(metrics, f"chunk {chunk}, point {start + i} {_varied_repr(point, names)}: "
                                         f"{type(e).__name__}: {e}")
            rows.append(r)
        pos += n
        table = {"point": np.arange(start, start + n, dtype=np.int64), "chunk": np.full(n, chunk, dtype=np.int32)}
        for name in COLUMNS:
            table[name] = np.asarray(columns[name], dtype=float)
        for c in metric_columns(metrics):
            vals = [r[c] for r in rows]
            text = any(isinstance(v, str) for v in vals)
            table[c] = np.array([str(v) for v in vals] if text else vals, dtype=object if text else None)
        out.append((chunk, table))
    return out


_MALLOC_TUNED = [False]


def keep_freed_memory() -> None:
    """glibc: keep freed memory for reuse (trim and mmap thresholds of 256 and 64 MB), once per process.

    The batched computations allocate many temporary arrays of a few MB; by default glibc maps each
    from the system and unmaps it again (and Dask starts its workers with ``MALLOC_TRIM_THRESHOLD_=65536``),
    so every one is faulted in anew: a 6000-sample Monte Carlo took 2.4x longer in this process and
    2-3x longer in a Dask worker than with the memory kept for reuse. Called by the study's tasks and
    the report's runner; nothing happens without glibc.
    """
    if _MALLOC_TUNED[0]:
        return
    _MALLOC_TUNED[0] = True
    try:
        import ctypes
        import ctypes.util

        name = ctypes.util.find_library("c")
        if not name or "libc" not in name:
            return
        libc = ctypes.CDLL(name)
        if hasattr(libc, "mallopt"):
            libc.mallopt(-1, 256 * 1024 * 1024)  # M_TRIM_THRESHOLD
            libc.mallopt(-3, 64 * 1024 * 1024)  # M_MMAP_THRESHOLD
    except (OSError, AttributeError, ValueError):  # pragma: no cover - not glibc
        pass


def timed_run_chunks(chunks, metrics=(), options=None, varied=()):
    """:func:`run_chunks` and the seconds it took (the measured cost of a task)."""
    t = time.perf_counter()
    out = run_chunks(chunks, metrics, options, varied)
    return out, time.perf_counter() - t


def plan_tasks(chunks, chunk_points, seconds_per_point: float, workers: int) -> list:
    """Cut the chunk indices ``chunks`` (in order) into tasks of consecutive chunks for ``workers`` workers.

    ``chunk_points[c]`` is the size of chunk c. With workers (Dask) a task holds at least
    :data:`MIN_TASK_S` seconds of work at the measured ``seconds_per_point`` and, when the study is
    large enough, there are at least :data:`TASKS_PER_WORKER` tasks per worker; in this process
    (``workers=0``) a task is as large as allowed. Always at most :data:`MAX_TASK_S` seconds and
    :data:`MAX_TASK_POINTS` points (but at least one chunk).
    """
    chunks = list(chunks)
    if not chunks:
        return []
    c = max(float(seconds_per_point or 0.0), 1e-9)
    total = sum(chunk_points[k] for k in chunks)
    top = min(MAX_TASK_POINTS, MAX_TASK_S / c)
    if workers <= 0:
        target = top
    else:
        target = min(top, max(MIN_TASK_S / c, total / (TASKS_PER_WORKER * workers)))
    return _fixed_tasks(chunks, chunk_points, max(1, int(target)))


def _idle_cores() -> int:
    """Cores not busy with other work (from the 1-minute load average, this process counted idle): a local
    cluster on a machine that others keep busy only adds its start-up."""
    n = os.cpu_count() or 1
    try:
        load = os.getloadavg()[0]
    except (AttributeError, OSError):  # pragma: no cover - no load average on this platform
        return n
    return max(1, min(n, int(round(n - load + 1.0))))


def _fixed_tasks(chunks, chunk_points, points):
    """Consecutive chunks in tasks of about ``points`` points (at least one chunk each)."""
    tasks, cur, size = [], [], 0
    for c in chunks:
        if cur and size + chunk_points[c] > points:
            tasks.append(cur)
            cur, size = [], 0
        cur.append(c)
        size += chunk_points[c]
    return tasks + ([cur] if cur else [])


def _import_matplotlib():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot  # noqa: F401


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
              progress: bool = False, client=None, figures: bool = True, task_points: int | None = None) -> SweepResult:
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
    task_points : int, optional
        Points per task (whole chunks, at least one) instead of the size planned from the measured
        cost (:func:`plan_tasks`); with Dask every task is then sent to the cluster (no pilot here).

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
    if task_points is not None:
        task_points = check_count("task_points", task_points, maximum=10_000_000)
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
    preload = None
    if outp is not None and figures:  # import matplotlib beside the computation (about 1 s of the command)
        import threading

        preload = threading.Thread(target=_import_matplotlib, daemon=True)
        preload.start()
    t0 = time.perf_counter()
    results, failures = dict(done), []
    prog = _progress(spec.n_chunks, n, progress)
    bar = None
    if prog is not None:
        prog.start()
        bar = prog.add_task("sweep", total=spec.n_chunks, completed=len(done), rate="")
    points_done = [0]

    def finish(c, table):
        results[c] = table
        if outp is not None:
            write_chunk(outp, c, table, h)
        points_done[0] += len(table["point"])
        if prog is not None:
            el = time.perf_counter() - t0
            prog.update(bar, advance=1, rate=f"{points_done[0] / max(el, 1e-9):.1f} points/s")

    chunk_points = {c: min(n, (c + 1) * cs) - c * cs for c in todo}

    def chunk_args(c):
        a, b = c * cs, min(n, (c + 1) * cs)
        return c, a, {name: cols[name][a:b] for name in COLUMNS}

    def collect(res):
        for c, r in res:
            if isinstance(r, SweepPointError):
                failures.append(r)
            else:
                finish(c, r)

    def run_here(task):
        r, sec = timed_run_chunks([chunk_args(c) for c in task], metrics, options, spec.varied)
        collect(r)
        return sec / max(1, sum(chunk_points[c] for c in task))

    remote = client is not None or bool(scheduler)
    info = {"executor": "serial", "requested": executor}
    queue, cost, startup = list(todo), None, 0.0
    try:
        # 1. the pilot: tasks in this process, growing until one takes PILOT_S (an existing cluster: there)
        if queue and not (executor == "dask" and (remote or task_points)):
            c0 = chunk_args(queue[0])  # warm up (imports, caches) on one point, untimed
            evaluate_points({name: c0[2][name][:1] for name in COLUMNS})
            size = 1 if metrics else max(1, PILOT_POINTS // cs)
            while queue:
                tk, queue = queue[:size], queue[size:]
                cost = run_here(tk)
                if cost * sum(chunk_points[c] for c in tk) >= PILOT_S:
                    break
                size *= 4
        # 2. the rest: here, or on Dask when a cluster is given or a local one pays for its start-up
        nw = min(workers or (os.cpu_count() or 1), _idle_cores())
        rest = sum(chunk_points[c] for c in queue)
        pays = remote or bool(task_points) or (nw > 1 and cost is not None
                                               and LOCAL_STARTUP_S + cost * rest / nw < 0.8 * cost * rest)
        if queue and (executor == "serial" or not pays):
            if executor == "dask":
                info["plan"] = (f"a local cluster would not pay: {rest} points left at {cost * 1e3:.3g} ms each, "
                                f"start-up ~{LOCAL_STARTUP_S:g} s, {nw} idle core(s)")
            for tk in (_fixed_tasks(queue, chunk_points, task_points) if task_points else
                       plan_tasks(queue, chunk_points, cost, 0)):
                run_here(tk)
        elif queue:
            own = client is None
            cluster = None
            if own:
                ts = time.perf_counter()
                client, cluster = _make_client(scheduler, workers, processes)
                startup = time.perf_counter() - ts
                info["startup_s"] = startup
            try:
                from distributed import as_completed

                nwk = len(client.scheduler_info().get("workers", {}))
                info.update(executor="dask", scheduler=scheduler or ("local" if own else "client"),
                            processes=None if (scheduler or not own) else processes, workers=nwk)
                run = uuid.uuid4().hex[:8]  # fresh keys: a resumed chunk must not pick up an old erred task

                def submit(task):
                    return client.submit(timed_run_chunks, [chunk_args(c) for c in task], metrics, options,
                                         spec.varied, key=f"flexarm-sweep-{h}-{task[0]}-{task[-1]}-{run}", pure=False)

                pending: dict = {}
                done_chunks = as_completed([], loop=client.loop)
                n_tasks = [0]

                def put(tk):
                    fut = submit(tk)
                    pending[fut] = tk
                    done_chunks.add(fut)
                    n_tasks[0] += 1

                def plan_rest():
                    nonlocal queue
                    tasks = (_fixed_tasks(queue, chunk_points, task_points) if task_points else
                             plan_tasks(queue, chunk_points, cost if cost is not None else 1e-3, max(1, nwk)))
                    queue = []
                    for t in tasks:
                        put(t)

                planned = cost is not None or bool(task_points)
                if planned:
                    plan_rest()
                else:  # no cost measured yet: a pilot task on every worker, each growing until one takes PILOT_S
                    for _ in range(max(1, nwk)):
                        if queue:
                            put(queue[:1])
                            queue = queue[1:]
                try:
                    for fut in done_chunks:
                        tk = pending.pop(fut)
                        sec = None
                        try:
                            r, sec = fut.result()
                            collect(r)
                        except Exception as e:  # a worker died, a cancelled task, ...
                            failures.extend(SweepPointError(f"chunk {c}: {type(e).__name__}: {e}", c) for c in tk)
                        if planned or not queue:
                            continue
                        if sec is not None:
                            cost = sec / max(1, sum(chunk_points[c] for c in tk))
                            if sec < PILOT_S:  # this worker's next pilot task: 4 times larger
                                n4 = 4 * len(tk)
                                put(queue[:n4])
                                queue = queue[n4:]
                                continue
                        plan_rest()  # the cost is known (or a pilot failed): the rest, sized from it
                        planned = True
                except BaseException:
                    for fut in pending:
                        fut.cancel()
                    raise
                info.update(tasks=n_tasks[0])
            finally:
                if own:
                    client.close()
                    if cluster is not None:
                        cluster.close()
    finally:
        if prog is not None:
            prog.stop()
    if cost is not None:
        info["seconds_per_point_measured"] = cost
    elapsed = time.perf_counter() - t0 - startup  # points/s without the cluster start-up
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
                if preload is not None:
                    preload.join()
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
