"""Input checking shared by the API and the CLI.

Every public function checks its inputs first and raises :class:`InputError`
(a :class:`ValueError`) whose message names the parameter, what is allowed and
what was received, in one line. The CLI turns it into ``Error: ...`` and exit
code 2.
"""

from __future__ import annotations

import math
import numbers
import tomllib
from pathlib import Path

__all__ = [
    "InputError",
    "check_count",
    "check_finite",
    "check_k",
    "check_positive",
    "read_toml",
]


class InputError(ValueError):
    """A parameter is outside what is allowed; the message says which and why."""


def _as_float(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, str)):
        raise InputError(f"{name} must be a real number, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a real number, got {value!r}") from None


def check_finite(name: str, value) -> float:
    """Return ``value`` as a finite float or raise :class:`InputError`."""
    x = _as_float(name, value)
    if not math.isfinite(x):
        raise InputError(f"{name} must be finite, got {value!r}")
    return x


def check_positive(name: str, value) -> float:
    """Return ``value`` as a finite float > 0 or raise :class:`InputError`."""
    x = check_finite(name, value)
    if x <= 0:
        raise InputError(f"{name} must be > 0 (finite), got {value!r}")
    return x


def check_k(value, *, allow_minus_inf: bool = False) -> float:
    """Check the output weight ``k`` of Eq. (18): finite and ``k < 1``.

    ``k = 1`` gives y = lambda (the non-minimum-phase force itself) and k > 1
    is outside the paper's range. ``-inf`` is accepted where the limit makes
    sense (root families, Table 1).
    """
    if isinstance(value, str) and value.strip().lower() in ("-inf", "-infinity"):
        value = -math.inf
    x = _as_float("k", value)
    if math.isnan(x):
        raise InputError(f"k must be a real number < 1, got {value!r}")
    if x == -math.inf and allow_minus_inf:
        return x
    if not math.isfinite(x):
        allowed = "a real number < 1 or -inf" if allow_minus_inf else "a finite real number < 1"
        raise InputError(f"k must be {allowed}, got {value!r}")
    if x >= 1:
        raise InputError(f"k must be < 1 (k = 1 is the contact force itself), got {value!r}")
    return x


def check_count(name: str, value, *, maximum: int | None = None) -> int:
    """Return ``value`` as an int >= 1 (and <= maximum) or raise :class:`InputError`."""
    if isinstance(value, bool):
        raise InputError(f"{name} must be an integer >= 1, got {value!r}")
    try:
        n = int(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be an integer >= 1, got {value!r}") from None
    if n != value and not (isinstance(value, str) and str(n) == value.strip()):
        if not (isinstance(value, float) and value.is_integer()):
            raise InputError(f"{name} must be an integer >= 1, got {value!r}")
    if n < 1:
        raise InputError(f"{name} must be an integer >= 1, got {value!r}")
    if maximum is not None and n > maximum:
        raise InputError(f"{name} must be <= {maximum}, got {value!r}")
    return n


def read_toml(path, what: str) -> dict:
    """Parse the TOML file ``path``; ``what`` names it in the one-line error ("params file", "spec file")."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{what} {str(p)!r} does not exist or is not a file")
    try:
        return tomllib.loads(p.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise InputError(f"{what} {str(p)!r} is not valid TOML: {e}") from None
