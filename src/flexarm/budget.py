"""The time and memory budget of a computation, estimated from its inputs before it starts.

Every command of the command line estimates what it will cost (a :class:`Cost`:
seconds and bytes, with what dominates it) from its inputs alone -- the number of
modes the pole finder will continue, the size of the matrices the simulation
engines decompose, the number of roots or points -- and :func:`check_cost` refuses
with :class:`BudgetError` (an :class:`~flexarm.validation.InputError`, exit code
2) what would exceed the budget: :data:`MEMORY_LIMIT` bytes always, and
:data:`TIME_LIMIT` seconds unless the user passes ``--force`` (parameter studies have
their own :data:`STUDY_TIME_LIMIT`, also 60 s: a longer study, resumable and with progress,
needs ``--force``). The
estimators are next to the methods they estimate (:mod:`flexarm.control.limits`,
:mod:`flexarm.simulate.limits`, :func:`flexarm.study.spec.estimate_cost`); their
constants were measured on the 2-core development machine and err on the high side.

The limits can be changed with the environment variables ``FLEXARM_TIME_LIMIT``,
``FLEXARM_STUDY_TIME_LIMIT`` (seconds) and ``FLEXARM_MEMORY_LIMIT`` (bytes).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

from .validation import InputError

__all__ = ["BudgetError", "Cost", "MEMORY_LIMIT", "STUDY_TIME_LIMIT", "TIME_LIMIT", "check_cost", "limits"]

#: the largest memory a command may need [bytes] (the test machines have 24 GB, shared)
MEMORY_LIMIT = 8e9
#: the longest estimated run of an interactive command [s] without ``--force``
TIME_LIMIT = 60.0
#: the longest estimated parameter study [s] without ``--force`` (a longer one is resumable, with progress: --force)
STUDY_TIME_LIMIT = 60.0


class BudgetError(InputError):
    """The estimated time or memory of a computation exceeds the budget (the message gives both)."""


@dataclass(frozen=True)
class Cost:
    """An estimate of a computation's cost.

    Attributes
    ----------
    seconds : float
        Estimated CPU time [s] (one core).
    bytes : float
        Estimated peak memory [bytes] beyond the interpreter's.
    what : str
        What dominates it, in words ("continuation of 3800 modes", "eigen-decomposition of a 4097-state FE model").
    """

    seconds: float = 0.0
    bytes: float = 0.0
    what: str = ""

    def __add__(self, other: Cost) -> Cost:
        what = self.what if self.seconds >= other.seconds else other.what
        return Cost(self.seconds + other.seconds, max(self.bytes, other.bytes), what or self.what or other.what)

    def times(self, n: float, what: str | None = None) -> Cost:
        """``n`` runs one after another (time adds up, memory does not)."""
        return Cost(self.seconds * n, self.bytes, self.what if what is None else what)

    def to_dict(self) -> dict:
        return {"seconds": self.seconds, "bytes": self.bytes, "what": self.what}

    def __str__(self) -> str:
        return f"~{_seconds(self.seconds)} and ~{_bytes(self.bytes)} ({self.what})" if self.what else \
            f"~{_seconds(self.seconds)} and ~{_bytes(self.bytes)}"


def _seconds(s: float) -> str:
    if not math.isfinite(s):
        return "forever"
    if s < 120:
        return f"{s:.3g} s"
    if s < 7200:
        return f"{s / 60:.3g} min"
    if s < 2 * 86400:
        return f"{s / 3600:.3g} h"
    return f"{s / 86400:.3g} days"


def _bytes(b: float) -> str:
    if not math.isfinite(b):
        return "unbounded memory"
    for unit, size in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if b >= size:
            return f"{b / size:.3g} {unit}"
    return f"{b:.0f} B"


def _env(name: str, default: float) -> float:
    v = os.environ.get(name)
    if not v:
        return default
    try:
        x = float(v)
    except ValueError:
        raise InputError(f"environment variable {name} must be a number, got {v!r}") from None
    if not (x > 0 and math.isfinite(x)):
        raise InputError(f"environment variable {name} must be a finite number > 0, got {v!r}")
    return x


def limits(study: bool = False) -> tuple[float, float]:
    """``(seconds, bytes)`` of the current budget (the environment variables override the defaults)."""
    t = _env("FLEXARM_STUDY_TIME_LIMIT", STUDY_TIME_LIMIT) if study else _env("FLEXARM_TIME_LIMIT", TIME_LIMIT)
    return t, _env("FLEXARM_MEMORY_LIMIT", MEMORY_LIMIT)


def check_cost(cost: Cost, *, force: bool = False, study: bool = False, hint: str = "") -> Cost:
    """``cost`` itself if it fits the budget, else :class:`BudgetError` with the estimate and the limit.

    Parameters
    ----------
    cost : Cost
    force : bool
        Lift the time limit (``--force``); the memory limit always holds.
    study : bool
        Use :data:`STUDY_TIME_LIMIT` instead of :data:`TIME_LIMIT`.
    hint : str
        What the user can change (``"lower --ki or --radius"``), added to the message.
    """
    t_lim, m_lim = limits(study)
    over_m = not cost.bytes <= m_lim
    over_t = not cost.seconds <= t_lim and not force
    if not (over_m or over_t):
        return cost
    parts = []
    if over_m:
        parts.append(f"memory ~{_bytes(cost.bytes)} exceeds the limit of {_bytes(m_lim)}")
    if over_t:
        parts.append(f"time ~{_seconds(cost.seconds)} exceeds the limit of {_seconds(t_lim)}")
    msg = f"estimated cost: {' and '.join(parts)} ({cost.what})" if cost.what else \
        f"estimated cost: {' and '.join(parts)}"
    if hint:
        msg += f"; {hint}"
    if over_t and not over_m:
        msg += "; pass --force to run it anyway"
    raise BudgetError(msg)
