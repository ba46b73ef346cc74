"""Safe output: files appear whole or not at all, and a path that cannot be written is one line of error.

A failing run must never leave a half-written output file or clobber an
earlier result, so every file is written to a temporary sibling first and
moved into place with :func:`os.replace` (atomic on POSIX). Every
:class:`OSError` on the way (a missing or read-only directory, no
permission, a full disk, a name that is too long) becomes an
:class:`OutputError` naming the path and the reason, and the temporary file
is removed. :func:`check_output_path` runs the same checks *before* any work,
so that a command refuses an unusable ``--out`` at once, not after computing.
"""

from __future__ import annotations

import errno
import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np

from .validation import InputError

__all__ = ["OutputError", "check_output_path", "json_ready", "write_atomic", "write_json", "save_figure"]

#: figure formats :func:`save_figure` writes
FIGURE_SUFFIXES = (".png", ".svg", ".pdf")


class OutputError(InputError):
    """An output path cannot be written (the message names the path and the reason)."""


def _reason(e: OSError) -> str:
    if e.errno == errno.ENOSPC:
        return "no space left on the device"
    if e.errno == errno.EROFS:
        return "read-only file system"
    if e.errno in (errno.EACCES, errno.EPERM):
        return "permission denied"
    return e.strerror or str(e)


def _nearest_existing(p: Path) -> Path:
    q = p
    while not q.exists() and q != q.parent:
        q = q.parent
    return q


def check_output_path(path, option: str = "output", *, directory: bool = False, suffixes=None) -> Path:
    """Check, before any work, that ``path`` can be written; return it as a :class:`Path`.

    Refused with :class:`OutputError` naming ``option`` (e.g. ``"--out"``) and the path: an empty name,
    an existing directory where a file is expected (or a file where a directory is expected), a suffix
    outside ``suffixes``, a parent that is not a directory, or a nearest existing ancestor that this
    process cannot write into. The write itself can still fail (a full disk): :func:`write_atomic`
    reports that the same way.
    """
    if path is None or str(path).strip() == "":
        raise OutputError(f"{option} needs a {'directory' if directory else 'file'} name, got {str(path or '')!r}",
                          option)
    p = Path(path)
    label = str(p)
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise OutputError(f"{option} {label!r} must end in {', '.join(suffixes[:-1])} or {suffixes[-1]}", option)
    if p.exists() or p.is_symlink():
        if directory and not p.is_dir():
            raise OutputError(f"{option} {label!r} exists and is not a directory", option)
        if not directory and p.is_dir():
            raise OutputError(f"{option} {label!r} is a directory; give a file name", option)
        target = p if directory else p.parent
    else:
        target = p.parent
    anc = _nearest_existing(target if str(target) else Path("."))
    if not anc.is_dir():
        raise OutputError(f"{option} {label!r}: {str(anc)!r} is not a directory", option)
    try:  # probe: create and remove an empty file where the output (or its first missing parent) will go
        fd, probe = tempfile.mkstemp(dir=anc, prefix=".flexarm-probe-", suffix=".tmp")
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise OutputError(f"{option} {label!r}: cannot write into {str(anc)!r}: {_reason(e)}", option) from None
    return p


def write_atomic(path, data: str | bytes) -> Path:
    """Write ``data`` to ``path`` atomically (temporary file + rename).

    Raises :class:`OutputError` (one line: the path and the reason) for any :class:`OSError`; the
    temporary file is removed and an existing ``path`` is left as it was.
    """
    if path is None or str(path).strip() == "":
        raise OutputError("output file name is empty")
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OutputError(f"cannot write {str(path)!r}: cannot create {str(path.parent)!r}: {_reason(e)}") from None
    mode = "wb" if isinstance(data, bytes) else "w"
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name[:200]}.", suffix=".tmp")
    except OSError as e:
        raise OutputError(f"cannot write {str(path)!r}: {_reason(e)}") from None
    try:
        with os.fdopen(fd, mode, **({} if mode == "wb" else {"encoding": "utf-8", "newline": ""})) as f:
            os.fchmod(f.fileno(), 0o666 & ~_umask())  # mkstemp makes 0600; give the file the usual permissions
            f.write(data)
            f.flush()
        os.replace(tmp, path)
    except OSError as e:
        Path(tmp).unlink(missing_ok=True)
        raise OutputError(f"cannot write {str(path)!r}: {_reason(e)}") from None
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
    t = type(obj)  # the common exact types first: a report converts about 10^5 values
    if t is float:
        return obj if math.isfinite(obj) else (None if math.isnan(obj) else ("inf" if obj > 0 else "-inf"))
    if t is int or t is str or t is bool or obj is None:
        return obj
    if t is list or t is tuple:
        return [json_ready(v) for v in obj]
    if t is np.ndarray and (obj.dtype.kind in "biu" or (obj.dtype.kind == "f" and np.isfinite(obj).all())):
        return obj.tolist()  # plain ints, bools or finite floats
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
        raise OutputError(f"figure file must end in .png, .svg or .pdf, got {str(path)!r}")
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, bbox_inches="tight", dpi=150)
    return write_atomic(path, buf.getvalue())
