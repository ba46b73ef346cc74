r"""A study's output directory: the Parquet chunks, the manifest, the resume checks, :func:`load_result`.

Layout of ``out/``: ``manifest.json`` (flexarm version, the spec and its hash, the columns, the
status), ``points.parquet`` (every point's parameters), ``chunks/chunk-NNNNNN.parquet`` (one per
finished chunk, written atomically, so an interrupted study loses nothing) and, when complete,
``results.parquet``, ``summary.json`` and ``figures/``. :func:`prepare_out` refuses to overwrite a
study or to resume a different one, and returns the chunks already done.
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np

from .._version import __version__
from ..fileio import write_atomic, write_json
from ..validation import InputError
from .metrics import metric_columns
from .params import COLUMNS
from .result import SweepResult
from .spec import StudySpec

__all__ = ["chunk_path", "concat_tables", "load_result", "parquet_bytes", "prepare_out", "read_parquet",
           "write_manifest"]


def parquet_bytes(cols: dict) -> bytes:
    """Columns ``{name: array}`` as the bytes of a Parquet file (object arrays as strings)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({k: (pa.array(list(v), type=pa.string()) if np.asarray(v).dtype == object else pa.array(v))
                      for k, v in cols.items()})
    buf = io.BytesIO()
    pq.write_table(table, buf)
    return buf.getvalue()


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
        for c in range(spec.n_chunks):
            p = chunk_path(outp, c)
            if p.is_file():
                try:
                    t = read_parquet(p)
                except Exception:  # unreadable: recompute
                    continue
                a, b = c * spec.chunk_size, min(spec.n_points, (c + 1) * spec.chunk_size)
                if len(t.get("point", ())) == b - a and np.array_equal(t["point"], np.arange(a, b)):
                    done[c] = t
    elif outp.is_dir() and any(outp.iterdir()) and not resume:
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
    tables = [read_parquet(p) for p in sorted((outp / "chunks").glob("chunk-*.parquet"))]
    table = concat_tables(tables, metric_columns(spec.metrics))
    summ = outp / "summary.json"
    info = json.loads(summ.read_text(encoding="utf-8")).get("info", {}) if summ.is_file() else {}
    fails = json.loads(summ.read_text(encoding="utf-8")).get("failures", []) if summ.is_file() else []
    return SweepResult(spec, table, fails if len(table["point"]) < spec.n_points else [], outp, info, m["spec_hash"])
