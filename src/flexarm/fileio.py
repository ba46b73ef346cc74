"""Safe output: files appear whole or not at all.

A failing run must never leave a half-written output file or clobber an
earlier result, so every file is written to a temporary sibling first and
moved into place with :func:`os.replace` (atomic on POSIX).
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np

__all__ = ["json_ready", "write_atomic", "write_json", "save_figure"]


def write_atomic(path, data: str | bytes) -> Path:
    """Write ``data`` to ``path`` atomically (temporary file + rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the file the usual permissions
        with os.fdopen(fd, mode, **({} if mode == "wb" else {"encoding": "utf-8", "newline": ""})) as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def json_ready(obj):
    """Convert numpy scalars/arrays and non-finite floats into strict-JSON values.

    NaN becomes ``None``; +-inf become the strings ``"inf"`` / ``"-inf"``.
    """
    if isinstance(obj, dict):
        return {str(k): json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_ready(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [json_ready(v) for v in obj.tolist()]
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        if math.isnan(x):
            return None
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return x
    if isinstance(obj, (complex, np.complexfloating)):
        return [json_ready(obj.real), json_ready(obj.imag)]
    if isinstance(obj, np.str_):
        return str(obj)
    return obj


def write_json(path, obj) -> Path:
    """Write strict JSON (see :func:`json_ready`) atomically."""
    return write_atomic(path, json.dumps(json_ready(obj), indent=2) + "\n")


def save_figure(fig, path) -> Path:
    """Save a matplotlib figure atomically; the format follows the suffix (png, svg, pdf)."""
    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    if fmt not in ("png", "svg", "pdf"):
        from .validation import InputError

        raise InputError(f"figure file must end in .png, .svg or .pdf, got {str(path)!r}")
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, bbox_inches="tight", dpi=150)
    return write_atomic(path, buf.getvalue())
