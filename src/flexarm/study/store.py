r"""A study's output directory: the lock, the Parquet chunks, the manifest, the resume checks, :func:`load_result`.

Layout of ``out/``: ``manifest.json`` (flexarm version, the spec and its hash, the columns, the
status), ``points.parquet`` (every point's parameters), ``chunks/chunk-NNNNNN.parquet`` (one per
finished chunk, written atomically, so an interrupted study loses nothing) and, when complete,
``results.parquet``, ``summary.json`` and ``figures/``. :func:`prepare_out` refuses to overwrite a
study or to resume a different one, and returns the chunks already done.

One writer at a time: :func:`locked_study` holds an exclusive lock (``fcntl.flock``) on
``out/.flexarm-study.lock`` (:data:`LOCK_NAME`, holding the writer's pid) for the whole run, so a
second study into the same directory is refused at once, naming the holder's pid. Every chunk
file carries the hash of the spec it was computed for (Parquet metadata ``flexarm_spec_hash``,
:func:`write_chunk`): on resume a chunk of another spec is recomputed, never used, and
:func:`load_result` refuses a directory that mixes studies.
"""

from __future__ import annotations

import functools
import inspect
import io
import json
import os
import time
import warnings
from pathlib import Path

import numpy as np

from .._version import __version__
from ..fileio import write_atomic, write_json
from ..validation import InputError
from .metrics import metric_columns
from .params import COLUMNS
from .result import SweepResult
from .spec import StudySpec

__all__ = ["LOCK_NAME", "StudyLock", "chunk_path", "chunk_spec_hash", "concat_tables", "load_result", "locked_study",
           "parquet_bytes", "prepare_out", "read_parquet", "write_chunk", "write_manifest"]

#: the lock file of a study directory (holds the pid of the writer)
LOCK_NAME = ".flexarm-study.lock"
#: the Parquet metadata key of a chunk's spec hash
HASH_KEY = b"flexarm_spec_hash"


def parquet_bytes(cols: dict, *, spec_hash: str | None = None) -> bytes:
    """Columns ``{name: array}`` as the bytes of a Parquet file (object arrays as strings).

    ``spec_hash`` is stored in the file's metadata (``flexarm_spec_hash``).
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({k: (pa.array(list(v), type=pa.string()) if np.asarray(v).dtype == object else pa.array(v))
                      for k, v in cols.items()})
    if spec_hash is not None:
        table = table.replace_schema_metadata({**(table.schema.metadata or {}), HASH_KEY: spec_hash.encode()})
    buf = io.BytesIO()
    pq.write_table(table, buf)
    return buf.getvalue()


def write_chunk(outp: Path, c: int, table: dict, spec_hash: str) -> Path:
    """Write chunk ``c`` atomically, with the hash of the spec it was computed for."""
    return write_atomic(chunk_path(outp, c), parquet_bytes(table, spec_hash=spec_hash))


def chunk_spec_hash(path) -> str | None:
    """The spec hash a chunk file was computed for (None: not recorded, or unreadable)."""
    import pyarrow.parquet as pq

    try:
        md = pq.read_schema(path).metadata or {}
    except Exception:  # noqa: BLE001 - an unreadable chunk is recomputed
        return None
    v = md.get(HASH_KEY)
    return v.decode() if v is not None else None


class StudyLock:
    """An exclusive lock on a study directory (``fcntl.flock`` on :data:`LOCK_NAME`), holding the pid.

    :meth:`acquire` refuses with :class:`~flexarm.validation.InputError` naming the holder's pid when
    another process holds it. The lock is released by :meth:`release`, when the object is collected, or
    when the process ends (the kernel drops flock locks with the file descriptor).
    """

    def __init__(self, outp: Path):
        self.outp = Path(outp)
        self.path = self.outp / LOCK_NAME
        self.fd = None

    def acquire(self) -> StudyLock:
        import fcntl

        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as e:
            raise InputError(f"--out {str(self.outp)!r}: cannot create the lock file {LOCK_NAME}: "
                             f"{e.strerror or e}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            pid = ""
            for _ in range(20):  # the holder writes its pid right after locking
                pid = os.pread(fd, 64, 0).decode(errors="replace").strip()
                if pid:
                    break
                time.sleep(0.05)
            os.close(fd)
            raise InputError(f"--out {str(self.outp)!r} is in use by another flexarm sweep (pid {pid or 'unknown'}); "
                             "wait for it to finish or choose another --out") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self.fd = fd
        return self

    def release(self) -> None:
        if self.fd is None:
            return
        import fcntl

        try:
            os.ftruncate(self.fd, 0)
            fcntl.flock(self.fd, fcntl.LOCK_UN)
        finally:
            os.close(self.fd)
            self.fd = None

    def __del__(self):  # pragma: no cover - a safety net; run_study releases explicitly
        try:
            self.release()
        except Exception:  # noqa: BLE001
            pass


def _entries(outp: Path) -> list:
    return [p for p in outp.iterdir() if p.name != LOCK_NAME]


def _precheck(outp: Path, resume: bool) -> None:
    """The checks of :func:`prepare_out` that need no lock (nothing is created)."""
    if outp.is_symlink() and not outp.is_dir():
        raise InputError(f"--out {str(outp)!r} is a symbolic link that is not a directory")
    if outp.exists() and not outp.is_dir():
        raise InputError(f"--out {str(outp)!r} exists and is not a directory")
    if outp.is_dir() and not (outp / "manifest.json").is_file() and _entries(outp) and not resume:
        raise InputError(f"--out {str(outp)!r} is a non-empty directory without a study manifest; choose another")


def locked_study(func):
    """Decorate :func:`flexarm.study.runner.run_study`: hold the study directory's lock for the whole run.

    Nothing is created in a directory the checks refuse. The lock file is never removed (removing it
    would let a process that opened it before go on holding a lock nobody else sees); a directory
    holding nothing but it counts as empty.
    """
    sig = inspect.signature(func)

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        bound = sig.bind(*args, **kwargs)
        out = bound.arguments.get("out")
        if out is None:
            return func(*args, **kwargs)
        outp = Path(out)
        _precheck(outp, bool(bound.arguments.get("resume", False)))
        try:
            outp.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise InputError(f"--out {str(outp)!r}: cannot create the directory: {e.strerror or e}") from None
        lock = StudyLock(outp).acquire()
        try:
            return func(*args, **kwargs)
        finally:
            lock.release()

    return wrapper


def read_parquet(path) -> dict:
    """The columns of a Parquet file as ``{name: ndarray}`` (strings as object arrays)."""
    import pyarrow.parquet as pq

    t = pq.read_table(path)
    out = {}
    for name in t.column_names:
        col = t.column(name)
        out[name] = np.array(col.to_pylist(), dtype=object) if str(col.type) == "string" else col.to_numpy()
    return out


def chunk_path(out: Path, c: int) -> Path:
    """Where chunk ``c`` of the study in ``out`` is written."""
    return out / "chunks" / f"chunk-{c:06d}.parquet"


def concat_tables(tables, metric_cols) -> dict:
    """One table from chunk tables, rows in point order (empty columns when there are none)."""
    names = ("point", "chunk") + COLUMNS + tuple(metric_cols)
    if not tables:
        return {k: np.zeros(0) for k in names}
    out = {}
    for k in names:
        parts = [t[k] for t in tables]
        out[k] = np.concatenate(parts) if parts[0].dtype != object else np.concatenate(parts).astype(object)
    order = np.argsort(out["point"], kind="stable")
    return {k: v[order] for k, v in out.items()}


def write_manifest(outp: Path, spec: StudySpec, status: str = "running") -> None:
    """Write ``manifest.json``: flexarm version, the spec and its hash, chunking, columns, ``status``."""
    write_json(outp / "manifest.json", {
        "flexarm_version": __version__, "spec_hash": spec.hash(), "spec": spec.to_dict(),
        "n_points": spec.n_points, "chunk_size": spec.chunk_size, "n_chunks": spec.n_chunks,
        "columns": ["point", "chunk", *COLUMNS, *metric_columns(spec.metrics)], "status": status})


def prepare_out(outp: Path, spec: StudySpec, cols: dict, resume: bool) -> dict:
    """Check/prepare the output directory; return the finished chunks ``{c: table}`` (resume)."""
    man = outp / "manifest.json"
    if outp.exists() and not outp.is_dir():
        raise InputError(f"--out {str(outp)!r} exists and is not a directory")
    done = {}
    if man.is_file():
        try:
            m = json.loads(man.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as e:
            raise InputError(f"{str(man)!r} is unreadable ({e}); choose another --out") from None
        if not resume:
            raise InputError(f"{str(outp)!r} already holds a study (spec hash {m.get('spec_hash')}); pass --resume "
                             "to continue it or choose another --out")
        if m.get("spec_hash") != spec.hash():
            raise InputError(f"refusing to resume: {str(outp)!r} holds a different study (spec hash "
                             f"{m.get('spec_hash')}, this study {spec.hash()})")
        h = spec.hash()
        for c in range(spec.n_chunks):
            p = chunk_path(outp, c)
            if p.is_file():
                ch = chunk_spec_hash(p)
                if ch != h:  # computed for another spec (or not recorded): never used, recomputed
                    warnings.warn(f"{str(p)!r} was computed for " + (f"another study (spec hash {ch})" if ch else
                                                                     "an unknown study (no spec hash)")
                                  + "; recomputing it", stacklevel=2)
                    continue
                try:
                    t = read_parquet(p)
                except Exception:  # unreadable: recompute
                    continue
                a, b = c * spec.chunk_size, min(spec.n_points, (c + 1) * spec.chunk_size)
                if len(t.get("point", ())) == b - a and np.array_equal(t["point"], np.arange(a, b)):
                    done[c] = t
    elif outp.is_dir() and _entries(outp) and not resume:
        raise InputError(f"--out {str(outp)!r} is a non-empty directory without a study manifest; choose another")
    outp.mkdir(parents=True, exist_ok=True)
    write_manifest(outp, spec)
    if not (outp / "points.parquet").is_file():
        write_atomic(outp / "points.parquet", parquet_bytes({"point": np.arange(spec.n_points), **cols}))
    return done


def load_result(out) -> SweepResult:
    """Load a study directory written by :func:`flexarm.study.runner.run_study` (finished or partial)."""
    outp = Path(out)
    man = outp / "manifest.json"
    if not man.is_file():
        raise InputError(f"{str(outp)!r} holds no study (manifest.json missing)")
    m = json.loads(man.read_text(encoding="utf-8"))
    spec = StudySpec.from_dict(m["spec"])
    paths = sorted((outp / "chunks").glob("chunk-*.parquet"))
    for p in paths:
        ch = chunk_spec_hash(p)
        if ch != m["spec_hash"]:
            raise InputError(f"{str(p)!r} was computed for " + (f"another study (spec hash {ch})" if ch else
                                                                "an unknown study (no spec hash)")
                             + f", not this one ({m['spec_hash']}); rerun with --resume to recompute it")
    tables = [read_parquet(p) for p in paths]
    table = concat_tables(tables, metric_columns(spec.metrics))
    summ = outp / "summary.json"
    info = json.loads(summ.read_text(encoding="utf-8")).get("info", {}) if summ.is_file() else {}
    fails = json.loads(summ.read_text(encoding="utf-8")).get("failures", []) if summ.is_file() else []
    return SweepResult(spec, table, fails if len(table["point"]) < spec.n_points else [], outp, info, m["spec_hash"])
