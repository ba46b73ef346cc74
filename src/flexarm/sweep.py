r"""Parameter studies and Monte-Carlo robustness studies, chunked, on Dask, with Parquet output and resume.

A study is a :class:`StudySpec`: a **grid** (Cartesian product of axes) or a
**Monte-Carlo** sample (distributions per parameter, a seed) over any of

``k, ki, rho, EI, length (l), hub_inertia (I_h)`` and the implementation errors of
:mod:`flexarm.robust`: ``delta_inertia`` (or ``inertia_error_ratio = dI/I_h``),
``g_lambda, g_shear, delay, damping``.

Every point gets the exact metrics ``minimum_phase, passive, stability_degree``
(over all modes, :func:`flexarm.closedloop.stability_degree` or
:func:`flexarm.robust.robust_stability_degree`), ``stable`` and, optionally
(``metrics=("response",)``), step-response metrics from a simulation engine
(:mod:`flexarm.simulate`). A point without implementation errors is computed
exactly as ``flexarm closedloop`` computes it (plant G_yu, Eq. 20).

Execution (:func:`run_study`): the points are cut into chunks; each chunk is a
task on a Dask cluster (default: a local cluster sized to the machine, or an
existing one via ``scheduler=ADDRESS``) or run serially; each finished chunk
is written at once as ``chunks/chunk-NNNNNN.parquet`` (atomically), so an
interrupted study loses nothing and ``resume=True`` computes only the missing
chunks. ``manifest.json`` records the spec and its hash (resuming a different
study is refused); the finished study is ``results.parquet`` plus
``summary.json`` and figures.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import os
import time
import tomllib
import uuid
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import __version__
from .arm import PAPER_ARM, Arm
from .fileio import json_ready, save_figure, write_atomic, write_json
from .validation import InputError, check_count, check_finite

__all__ = [
    "Axis",
    "Distribution",
    "PARAMETERS",
    "StudySpec",
    "SweepError",
    "SweepPointError",
    "SweepResult",
    "canonical_name",
    "evaluate_point",
    "curve_figure",
    "heatmap_figure",
    "histogram_figure",
    "stable_region_figure",
    "step_metrics",
    "load_result",
    "load_spec",
    "make_spec",
    "parse_range",
    "robustness_study",
    "RobustnessStudy",
    "register_metric",
    "run_study",
    "wilson_interval",
]

# ---------------------------------------------------------------------------
# parameters
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Param:
    """A study parameter: name, unit, allowed interval ``(lo, hi)`` (open or closed ends) and default."""

    name: str
    unit: str
    description: str
    lo: float
    hi: float
    lo_open: bool
    hi_open: bool
    default: float | None  # None: from the arm

    def allowed(self) -> str:
        a = "(" if self.lo_open else "["
        b = ")" if self.hi_open else "]"
        return f"{a}{self.lo:g}, {self.hi:g}{b}"

    def contains(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        ok = np.isfinite(x)
        ok &= (x > self.lo) if self.lo_open else (x >= self.lo)
        ok &= (x < self.hi) if self.hi_open else (x <= self.hi)
        return ok


_INF = math.inf
PARAMETERS: dict[str, Param] = {p.name: p for p in [
    Param("k", "", "output weight of Eq. (18)", -_INF, 1.0, True, True, 0.4),
    Param("ki", "", "integral gain k_I of Eq. (28)", 0.0, _INF, True, True, 7.533),
    Param("rho", "kg/m", "mass per unit length", 0.0, _INF, True, True, None),
    Param("length", "m", "link length l", 0.0, _INF, True, True, None),
    Param("EI", "N m^2", "bending stiffness", 0.0, _INF, True, True, None),
    Param("hub_inertia", "kg m^2", "hub inertia I_h", 0.0, _INF, True, True, None),
    Param("delta_inertia", "kg m^2", "residual hub inertia I_h - I_h_hat (<= I_h)", -_INF, _INF, True, True, 0.0),
    Param("inertia_error_ratio", "", "(I_h - I_h_hat)/I_h", -_INF, 1.0, True, False, 0.0),
    Param("g_lambda", "", "contact-force sensor gain", 0.0, _INF, True, True, 1.0),
    Param("g_shear", "", "root-shear sensor gain", 0.0, _INF, True, True, 1.0),
    Param("delay", "s", "loop delay tau_d", 0.0, _INF, False, True, 0.0),
    Param("damping", "", "Kelvin-Voigt damping, damping ratio of mode 1", 0.0, 0.05, False, False, 0.0),
]}
_ALIASES = {"l": "length", "I_h": "hub_inertia", "Ih": "hub_inertia", "i_h": "hub_inertia", "ei": "EI",
            "k_I": "ki", "k_i": "ki", "dI": "delta_inertia", "delta_I": "delta_inertia", "tau_d": "delay",
            "zeta1": "damping", "zeta_1": "damping"}
_ARM_PARAMS = ("rho", "length", "EI", "hub_inertia")
#: the parameter columns of every result table, in this order (inertia_error_ratio is derived)
COLUMNS = ("k", "ki", "rho", "length", "EI", "hub_inertia", "delta_inertia", "inertia_error_ratio",
           "g_lambda", "g_shear", "delay", "damping")


def canonical_name(name: str) -> str:
    """The canonical parameter name for ``name`` (aliases ``l, I_h, k_I, dI, ...``; '-' as '_')."""
    key = str(name).strip()
    key2 = key.replace("-", "_")
    for cand in (key, key2):
        if cand in PARAMETERS:
            return cand
        if cand in _ALIASES:
            return _ALIASES[cand]
    low = {n.lower(): n for n in PARAMETERS}
    if key2.lower() in low:
        return low[key2.lower()]
    raise InputError(f"unknown parameter {name!r} (allowed: {', '.join(PARAMETERS)}; aliases l, I_h, k_I, dI)")


# ---------------------------------------------------------------------------
# axes and distributions
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Axis:
    """One grid axis: parameter ``name`` and its values (``spacing`` 'linear', 'log' or 'list')."""

    name: str
    values: tuple
    spacing: str = "linear"

    def to_dict(self) -> dict:
        return {"name": self.name, "values": list(self.values), "spacing": self.spacing}


def parse_range(name: str, text) -> Axis:
    """Parse ``start:stop:count[:log]``, a comma list ``a,b,c`` or one number into an :class:`Axis`.

    ``count >= 1``; ``count = 1`` gives ``start``. ``log`` spaces geometrically
    (both ends nonzero, same sign). Values are checked against the
    parameter's allowed interval here, before any work.
    """
    name = canonical_name(name)
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        return _checked_axis(Axis(name, (float(text),), "list"))
    if isinstance(text, (list, tuple)):
        if len(text) == 0:
            raise InputError(f"{name}: empty list of values")
        return _checked_axis(Axis(name, tuple(check_finite(name, v) for v in text), "list"))
    if isinstance(text, dict):
        keys = set(text)
        if not {"start", "stop", "count"} <= keys or keys - {"start", "stop", "count", "spacing"}:
            raise InputError(f"{name}: a range table needs start, stop, count (and optional spacing), got {text!r}")
        text = f"{text['start']}:{text['stop']}:{text['count']}" + (f":{text['spacing']}" if "spacing" in text else "")
    s = str(text).strip()
    if not s:
        raise InputError(f"{name}: empty range (use start:stop:count, a,b,c or a number)")
    if ":" in s:
        parts = [p.strip() for p in s.split(":")]
        if len(parts) not in (3, 4) or (len(parts) == 4 and parts[3] not in ("log", "linear", "lin")):
            raise InputError(f"{name}: a range is start:stop:count[:log], got {s!r}")
        a, b = check_finite(f"{name} start", parts[0]), check_finite(f"{name} stop", parts[1])
        try:
            n = int(parts[2])
            if str(n) != parts[2].lstrip("+"):
                raise ValueError
        except ValueError:
            raise InputError(f"{name}: count must be an integer >= 1, got {parts[2]!r} in {s!r}") from None
        if n < 1:
            raise InputError(f"{name}: empty range, count must be >= 1, got {n} in {s!r}")
        if n > 1 and a == b:
            raise InputError(f"{name}: start = stop = {a:g} with count {n} repeats one point; use count 1")
        log = len(parts) == 4 and parts[3] == "log"
        if log:
            if a == 0 or b == 0 or (a > 0) != (b > 0):
                raise InputError(f"{name}: a log range needs nonzero ends of one sign, got {s!r}")
            vals = np.sign(a) * np.geomspace(abs(a), abs(b), n)
        else:
            vals = np.linspace(a, b, n)
        return _checked_axis(Axis(name, tuple(float(v) for v in vals), "log" if log else "linear"))
    parts = [p.strip() for p in s.split(",")]
    if any(not p for p in parts):
        raise InputError(f"{name}: empty value in the list {s!r}")
    return _checked_axis(Axis(name, tuple(check_finite(name, p) for p in parts), "list"))


def _checked_axis(ax: Axis) -> Axis:
    p = PARAMETERS[ax.name]
    ok = p.contains(ax.values)
    if not np.all(ok):
        bad = ax.values[int(np.argmin(ok))]
        what = "a non-positive value" if p.lo == 0 and p.lo_open and bad <= 0 else "a value"
        raise InputError(f"{ax.name}: the range contains {what} {bad:g} outside the allowed {p.allowed()}"
                         + (f" [{p.unit}]" if p.unit else ""))
    return ax


_DISTS = {
    "normal": ("mean", "std"),
    "uniform": ("low", "high"),
    "lognormal": ("median", "sigma"),
    "loguniform": ("low", "high"),
}


@dataclass(frozen=True)
class Distribution:
    """A Monte-Carlo distribution of one parameter.

    kinds: ``normal(mean, std)`` (optionally truncated to ``[low, high]``),
    ``uniform(low, high)``, ``lognormal(median, sigma)`` (sigma of the log),
    ``loguniform(low, high)``.
    """

    name: str
    kind: str
    a: float
    b: float
    low: float = -math.inf
    high: float = math.inf

    def support(self) -> tuple[float, float]:
        if self.kind == "normal":
            return self.low, self.high
        if self.kind in ("uniform", "loguniform"):
            return self.a, self.b
        return 0.0, math.inf  # lognormal: (0, inf)

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        if self.kind == "uniform":
            return rng.uniform(self.a, self.b, n)
        if self.kind == "loguniform":
            return np.exp(rng.uniform(math.log(self.a), math.log(self.b), n))
        if self.kind == "lognormal":
            return self.a * np.exp(self.b * rng.standard_normal(n))
        if math.isinf(self.low) and math.isinf(self.high):
            return self.a + self.b * rng.standard_normal(n)
        from scipy.stats import truncnorm

        lo, hi = (self.low - self.a) / self.b, (self.high - self.a) / self.b
        return truncnorm.ppf(rng.uniform(0.0, 1.0, n), lo, hi, loc=self.a, scale=self.b)

    def to_dict(self) -> dict:
        d = {"name": self.name, "dist": self.kind, _DISTS[self.kind][0]: self.a, _DISTS[self.kind][1]: self.b}
        if self.kind == "normal" and (math.isfinite(self.low) or math.isfinite(self.high)):
            d.update(low=self.low, high=self.high)
        return d


def parse_distribution(name: str, spec) -> Distribution:
    """From ``{dist = "normal", mean = 0, std = 1e-4, [low, high]}`` or the CLI text ``normal:MEAN:STD[:LOW:HIGH]``."""
    name = canonical_name(name)
    if isinstance(spec, str):
        parts = [p.strip() for p in spec.split(":")]
        kind = parts[0].lower()
        if kind not in _DISTS or len(parts) not in ((3, 5) if kind == "normal" else (3,)):
            raise InputError(f"{name}: a distribution is normal:MEAN:STD[:LOW:HIGH], uniform:LOW:HIGH, "
                             f"lognormal:MEDIAN:SIGMA or loguniform:LOW:HIGH, got {spec!r}")
        vals = [check_finite(name, v) for v in parts[1:]]
        d = {"dist": kind, _DISTS[kind][0]: vals[0], _DISTS[kind][1]: vals[1]}
        if len(vals) == 4:
            d.update(low=vals[2], high=vals[3])
        spec = d
    if not isinstance(spec, dict) or "dist" not in spec:
        raise InputError(f"{name}: a distribution table needs 'dist' (one of {', '.join(_DISTS)}), got {spec!r}")
    kind = str(spec["dist"]).lower()
    if kind not in _DISTS:
        raise InputError(f"{name}: unknown distribution {spec['dist']!r} (allowed: {', '.join(_DISTS)})")
    ka, kb = _DISTS[kind]
    extra = set(spec) - {"dist", ka, kb} - ({"low", "high"} if kind == "normal" else set())
    if extra or ka not in spec or kb not in spec:
        raise InputError(f"{name}: {kind} needs {ka} and {kb}" + (" (optional low, high)" if kind == "normal" else "")
                         + f", got {sorted(spec)}")
    a, b = check_finite(f"{name} {ka}", spec[ka]), check_finite(f"{name} {kb}", spec[kb])
    low = check_finite(f"{name} low", spec.get("low", -1e308)) if "low" in spec else -math.inf
    high = check_finite(f"{name} high", spec.get("high", 1e308)) if "high" in spec else math.inf
    if kind in ("normal", "lognormal") and b <= 0:
        raise InputError(f"{name}: {kb} must be > 0, got {b:g}")
    if kind in ("uniform", "loguniform") and not a < b:
        raise InputError(f"{name}: {kind} needs low < high, got {a:g}, {b:g}")
    if kind == "loguniform" and a <= 0:
        raise InputError(f"{name}: loguniform needs low > 0, got {a:g}")
    if kind == "lognormal" and a <= 0:
        raise InputError(f"{name}: lognormal needs median > 0, got {a:g}")
    if kind == "normal" and not low < high:
        raise InputError(f"{name}: truncation needs low < high, got {low:g}, {high:g}")
    dist = Distribution(name, kind, a, b, low, high)
    p = PARAMETERS[name]
    lo, hi = dist.support()
    if lo == -math.inf:
        ok_lo = p.lo == -math.inf
    elif p.lo_open:
        ok_lo = lo > p.lo or (lo == p.lo and kind == "lognormal")  # lognormal never reaches 0
    else:
        ok_lo = lo >= p.lo
    if p.lo != 0:  # only positivity (and non-negativity) is required of the support; other bounds
        ok_lo = True  # (k < 1, dI <= I_h, ratio <= 1, damping <= 0.05) are checked on the drawn samples
    if hi == math.inf:
        ok_hi = p.hi == math.inf
    else:
        ok_hi = hi < p.hi if p.hi_open else hi <= p.hi
    ok_hi = ok_hi or math.isinf(hi)
    if not (ok_lo and ok_hi):
        what = "non-positive values" if (p.lo == 0 and p.lo_open and not ok_lo) else \
            f"values outside the allowed {p.allowed()}"
        hint = " (use lognormal, uniform with low > 0, or a normal truncated with low > 0)" if not ok_lo and \
            p.lo == 0 else " (truncate the normal with low/high, or use uniform)"
        raise InputError(f"{name}: {what} are possible under {kind}({_DISTS[kind][0]}={a:g}, "
                         f"{_DISTS[kind][1]}={b:g}" + (f", low={low:g}, high={high:g}" if kind == "normal" and
                                                       (math.isfinite(low) or math.isfinite(high)) else "")
                         + f"){hint}")
    return dist


# ---------------------------------------------------------------------------
# the study
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class StudySpec:
    """A validated study: grid axes or Monte-Carlo distributions, fixed values, arm, chunking, metrics.

    Create with :func:`make_spec` or :func:`load_spec`; :meth:`points` gives
    the parameter table (all :data:`COLUMNS`), :meth:`hash` its identity.
    """

    kind: str
    axes: tuple = ()
    distributions: tuple = ()
    fixed: dict = field(default_factory=dict)
    samples: int = 0
    seed: int = 0
    arm: Arm = PAPER_ARM
    chunk_size: int = 0
    metrics: tuple = ()
    response: dict = field(default_factory=dict)

    @property
    def n_points(self) -> int:
        if self.kind == "grid":
            return int(np.prod([len(a.values) for a in self.axes])) if self.axes else 1
        return self.samples

    @property
    def n_chunks(self) -> int:
        return -(-self.n_points // self.chunk_size)

    @property
    def varied(self) -> tuple:
        return tuple(a.name for a in self.axes) + tuple(d.name for d in self.distributions)

    def points(self) -> dict:
        """All points as columns ``{name: ndarray}`` (every name of :data:`COLUMNS`), in point order."""
        n = self.n_points
        cols = {}
        if self.kind == "grid":
            mesh = np.meshgrid(*[np.asarray(a.values, float) for a in self.axes], indexing="ij") if self.axes else []
            for a, m in zip(self.axes, mesh, strict=True):
                cols[a.name] = m.ravel()
        else:
            rng = np.random.default_rng(self.seed)
            for d in self.distributions:  # in the order given: part of the spec (and of its hash)
                cols[d.name] = d.sample(rng, n)
        return _complete_columns(cols, self.fixed, self.arm, n)

    def to_dict(self) -> dict:
        return {
            "kind": self.kind, "axes": [a.to_dict() for a in self.axes],
            "distributions": [d.to_dict() for d in self.distributions], "fixed": dict(self.fixed),
            "samples": self.samples, "seed": self.seed,
            "arm": {k: getattr(self.arm, k) for k in _ARM_PARAMS}, "chunk_size": self.chunk_size,
            "metrics": list(self.metrics), "response": dict(self.response),
        }

    def hash(self) -> str:
        """sha256 of the canonical JSON of :meth:`to_dict` (16 hex digits)."""
        txt = json.dumps(json_ready(self.to_dict()), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(txt.encode()).hexdigest()[:16]

    def describe(self) -> str:
        if self.kind == "grid":
            ax = " x ".join(f"{a.name}[{len(a.values)}]" for a in self.axes) or "one point"
            return f"grid {ax} = {self.n_points} points"
        ds = ", ".join(f"{d.name}~{d.kind}" for d in self.distributions)
        return f"Monte Carlo, {self.samples} samples (seed {self.seed}): {ds}"


def _complete_columns(cols: dict, fixed: dict, arm: Arm, n: int) -> dict:
    out = {}
    for name in COLUMNS:
        if name in cols:
            out[name] = np.asarray(cols[name], dtype=float)
        elif name in fixed:
            out[name] = np.full(n, float(fixed[name]))
        elif name in _ARM_PARAMS:
            out[name] = np.full(n, float(getattr(arm, name)))
        elif name not in ("delta_inertia", "inertia_error_ratio"):
            out[name] = np.full(n, float(PARAMETERS[name].default))
    # the inertia error: either column given, the other derived (dI = ratio I_h)
    if "inertia_error_ratio" in cols or "inertia_error_ratio" in fixed:
        r = np.asarray(cols.get("inertia_error_ratio", np.full(n, fixed.get("inertia_error_ratio", 0.0))), float)
        out["inertia_error_ratio"] = r
        out["delta_inertia"] = r * out["hub_inertia"]
    else:
        dI = np.asarray(cols.get("delta_inertia", np.full(n, fixed.get("delta_inertia", 0.0))), float)
        out["delta_inertia"] = dI
        out["inertia_error_ratio"] = dI / out["hub_inertia"]
    return {name: out[name] for name in COLUMNS}


def _default_chunk_size(n: int) -> int:
    return int(min(256, max(4, math.ceil(n / 64))))


def make_spec(*, kind: str = "grid", ranges: dict | None = None, fixed: dict | None = None,
              distributions: dict | None = None, samples: int | None = None, seed: int = 0,
              arm: Arm = PAPER_ARM, chunk_size: int | None = None, metrics=(), response: dict | None = None,
              max_points: int = 10_000_000) -> StudySpec:
    """Build and validate a :class:`StudySpec` (everything is checked here, before any work).

    Parameters
    ----------
    kind : {"grid", "montecarlo"}
    ranges : dict
        ``{name: "start:stop:count[:log]" | "a,b,c" | number | [values] | Axis}`` (grid axes).
    fixed : dict
        ``{name: value}`` held constant (a one-value range is the same).
    distributions : dict
        ``{name: {"dist": ..., ...} | "normal:MEAN:STD" | Distribution}`` (Monte Carlo).
    samples, seed : int
        Monte-Carlo sample count (>= 1) and seed.
    chunk_size : int, optional
        Points per chunk (default ``min(256, max(4, ceil(n/64)))``).
    metrics : sequence of str
        Extra metrics (see :func:`register_metric`), e.g. ``("response",)``.
    """
    if kind not in ("grid", "montecarlo"):
        raise InputError(f"kind must be 'grid' or 'montecarlo', got {kind!r}")
    if not isinstance(arm, Arm):
        raise InputError(f"arm must be a flexarm.Arm, got {type(arm).__name__}")
    axes, fx = [], {}
    for name, v in (fixed or {}).items():
        c = canonical_name(name)
        fx[c] = float(_checked_axis(Axis(c, (check_finite(c, v),), "list")).values[0])
    for name, v in (ranges or {}).items():
        ax = v if isinstance(v, Axis) else parse_range(name, v)
        if len(ax.values) == 1 and ax.spacing == "list":
            fx[ax.name] = ax.values[0]
        else:
            axes.append(ax)
    dists = []
    for name, v in (distributions or {}).items():
        dists.append(v if isinstance(v, Distribution) else parse_distribution(name, v))
    names = [a.name for a in axes] + [d.name for d in dists]
    dup = {n for n in names if names.count(n) > 1} | (set(names) & set(fx))
    if dup:
        raise InputError(f"parameter(s) {', '.join(sorted(dup))} given more than once")
    allnames = set(names) | set(fx)
    if {"delta_inertia", "inertia_error_ratio"} <= allnames:
        raise InputError("give delta_inertia or inertia_error_ratio, not both")
    if kind == "grid":
        if dists:
            raise InputError("distributions belong to a Monte-Carlo study: give samples (--samples N)")
        if samples is not None:
            raise InputError("samples belongs to a Monte-Carlo study (kind 'montecarlo')")
        n = int(np.prod([len(a.values) for a in axes])) if axes else 1
        samples_, seed_ = 0, 0
    else:
        if axes:
            raise InputError(f"a Monte-Carlo study samples distributions; {', '.join(a.name for a in axes)} "
                             "given as a range (fix it to one value or give a distribution)")
        if not dists:
            raise InputError("a Monte-Carlo study needs at least one distribution ([sweep.distributions] or --dist)")
        if samples is None:
            raise InputError("a Monte-Carlo study needs samples >= 1 (--samples N)")
        samples_ = check_count("samples", samples, maximum=max_points)
        if isinstance(seed, bool) or int(seed) != seed or int(seed) < 0:
            raise InputError(f"seed must be an integer >= 0, got {seed!r}")
        seed_ = int(seed)
        n = samples_
    if n > max_points:
        raise InputError(f"the study has {n} points, more than the limit {max_points}")
    cs = _default_chunk_size(n) if chunk_size is None else check_count("chunk_size", chunk_size, maximum=100_000)
    mets = tuple(dict.fromkeys(str(m) for m in metrics))
    for m in mets:
        if m not in _METRICS:
            raise InputError(f"unknown metric {m!r} (available: {', '.join(_METRICS) or 'none'})")
    resp = dict(response or {})
    spec = StudySpec(kind, tuple(axes), tuple(dists), fx, samples_, seed_, arm, cs, mets, resp)
    _check_points(spec)
    for m in mets:
        _METRICS[m].check(spec)
    return spec


def _check_points(spec: StudySpec) -> None:
    """Whole-table checks before any work: the inertia bound dI <= I_h, the sign of the sensor gain g."""
    cols = spec.points()
    for name in spec.varied:
        ok = PARAMETERS[name].contains(cols[name])
        if not np.all(ok):
            i = int(np.argmin(ok))
            p = PARAMETERS[name]
            raise InputError(f"{name} = {cols[name][i]:g} at {'sample' if spec.kind == 'montecarlo' else 'point'} "
                             f"{i} ({int(np.sum(~ok))} of {ok.size}) is outside the allowed {p.allowed()}"
                             + (" (truncate the distribution)" if spec.kind == "montecarlo" else ""))
    dI, Ih = cols["delta_inertia"], cols["hub_inertia"]
    bad = np.flatnonzero(~(dI <= Ih))
    if bad.size:
        i = int(bad[0])
        raise InputError(f"delta_inertia = {dI[i]:g} kg m^2 exceeds I_h = {Ih[i]:g} at point {i} ({bad.size} "
                         "point(s)): the estimate I_h_hat = I_h - delta_inertia must be >= 0")
    k, gl, gs = cols["k"], cols["g_lambda"], cols["g_shear"]
    g = (1.0 - k) * gs + k * gl
    from .robust import MAX_KI_DELAY

    T = np.sqrt(cols["rho"] * cols["length"] ** 4 / cols["EI"])
    kt = cols["ki"] * np.abs(g) * cols["delay"] / T
    bad = np.flatnonzero(kt > MAX_KI_DELAY)
    if bad.size:
        i = int(bad[0])
        raise InputError(f"k_I g delay/T = {kt[i]:.3g} > {MAX_KI_DELAY:g} at point {i} (delay = "
                         f"{cols['delay'][i]:g} s, k_I = {cols['ki'][i]:g}): beyond the delays the exact solver "
                         "verifies")
    bad = np.flatnonzero(~(g > 0))
    if bad.size:
        i = int(bad[0])
        raise InputError(f"the effective sensor gain (1-k) g_shear + k g_lambda = {g[i]:.4g} <= 0 at point {i} "
                         f"(k = {k[i]:g}, g_lambda = {gl[i]:g}, g_shear = {gs[i]:g}): the loop feedback sign flips")


def load_spec(path, *, arm: Arm | None = None, overrides: dict | None = None) -> StudySpec:
    """Read a study from TOML and apply ``overrides`` (the CLI's options).

    Layout::

        [arm]                          # optional (also --params)
        EI = 5.425
        [sweep]
        kind = "grid"                  # or "montecarlo"
        samples = 10000                # Monte Carlo
        seed = 1
        chunk_size = 64                # optional
        metrics = ["response"]         # optional
        [sweep.fixed]
        k = 0.4
        [sweep.grid]
        k = "0.3:0.6:31"               # or {start = 0.3, stop = 0.6, count = 31, spacing = "log"} or [..]
        ki = "1:20:39"
        [sweep.distributions]
        inertia_error_ratio = {dist = "normal", mean = 0.0, std = 0.02}
        EI = {dist = "lognormal", median = 5.425, sigma = 0.05}
        [sweep.response]               # options of the response metric
        engine = "fe"

    ``overrides`` keys: ``kind, ranges, fixed, distributions, samples, seed,
    chunk_size, metrics, response`` (CLI values replace the file's, per parameter).
    """
    data = {}
    if path is not None:
        p = Path(path)
        if not p.is_file():
            raise InputError(f"spec file {str(p)!r} does not exist or is not a file")
        try:
            data = tomllib.loads(p.read_text(encoding="utf-8"))
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
            raise InputError(f"spec file {str(p)!r} is not valid TOML: {e}") from None
        if arm is None and isinstance(data.get("arm"), dict):
            from .arm import load_arm

            arm = load_arm(p)
    sw = data.get("sweep", {})
    if not isinstance(sw, dict):
        raise InputError("[sweep] must be a table")
    allowed = {"kind", "samples", "seed", "chunk_size", "metrics", "fixed", "grid", "distributions", "response"}
    extra = set(sw) - allowed
    if extra:
        raise InputError(f"[sweep]: unknown key(s) {', '.join(sorted(extra))} (allowed: {', '.join(sorted(allowed))})")
    o = dict(overrides or {})
    ranges = {canonical_name(k): v for k, v in dict(sw.get("grid", {})).items()}
    fixed = {canonical_name(k): v for k, v in dict(sw.get("fixed", {})).items()}
    dists = {canonical_name(k): v for k, v in dict(sw.get("distributions", {})).items()}
    for src, dst in ((o.get("ranges") or {}, ranges), (o.get("fixed") or {}, fixed), (o.get("distributions") or {},
                                                                                       dists)):
        for k, v in src.items():
            c = canonical_name(k)
            for d in (ranges, fixed, dists):
                d.pop(c, None)
            dst[c] = v
    samples = o.get("samples", sw.get("samples"))
    kind = o.get("kind") or sw.get("kind") or ("montecarlo" if samples is not None else "grid")
    if kind == "montecarlo":  # one-value "ranges" are fixed values
        for k in list(ranges):
            v = ranges[k]
            if not (isinstance(v, str) and (":" in v or "," in v)) and not isinstance(v, (list, dict)):
                fixed[k] = ranges.pop(k)
    return make_spec(kind=kind, ranges=ranges, fixed=fixed, distributions=dists, samples=samples,
                     seed=o.get("seed", sw.get("seed", 0)), arm=arm or PAPER_ARM,
                     chunk_size=o.get("chunk_size", sw.get("chunk_size")),
                     metrics=o.get("metrics") or sw.get("metrics", ()), response=o.get("response") or
                     sw.get("response", {}))


# ---------------------------------------------------------------------------
# metrics
# ---------------------------------------------------------------------------

#: the exact metrics of every point, in the table's column order
BASE_METRICS = ("minimum_phase", "passive", "stability_degree", "stability_degree_per_s", "stable", "attained",
                "limited_by", "k_eff", "gain", "T")


@dataclass(frozen=True)
class Metric:
    """A pluggable metric: ``compute(point, options) -> dict`` of the ``columns``; ``check(spec)`` before work."""

    name: str
    columns: tuple
    compute: object
    check: object = lambda spec: None
    description: str = ""


_METRICS: dict[str, Metric] = {}


def register_metric(metric: Metric) -> None:
    """Make an extra metric available to studies (``metrics=(name,)``)."""
    _METRICS[metric.name] = metric


def _arm_of(point: dict) -> Arm:
    return Arm(point["rho"], point["length"], point["EI"], point["hub_inertia"], name="study point")


def _is_nominal(point: dict) -> bool:
    return (point["delta_inertia"] == 0 and point["g_lambda"] == 1 and point["g_shear"] == 1
            and point["delay"] == 0 and point["damping"] == 0)


def evaluate_point(point: dict, metrics=(), options: dict | None = None) -> dict:
    """The metrics of one point ``{name: value}`` (all :data:`COLUMNS`).

    Without implementation errors the plant is G_yu (Eq. 20) and the numbers
    are those of :func:`flexarm.closedloop.closed_loop_poles` (``flexarm
    closedloop``); otherwise :class:`flexarm.robust.RobustPlant`.
    """
    from .regime import k_regime
    from .robust import RobustPlant, robust_stability_degree
    from .stability import stability_degree

    arm = _arm_of(point)
    k, ki = float(point["k"]), float(point["ki"])
    if _is_nominal(point):
        mp, passive, _ = k_regime(k)
        sd = stability_degree(k, ki, arm=arm)
        ke, g = k, 1.0
    else:
        plant = RobustPlant(k, arm, point["delta_inertia"], point["g_lambda"], point["g_shear"], point["delay"],
                            point["damping"])
        mp, passive = plant.minimum_phase, plant.passive
        sd = robust_stability_degree(plant, ki)
        ke, g = plant.k_eff, plant.gain
    out = {"minimum_phase": bool(mp), "passive": bool(passive), "stability_degree": float(sd.value),
           "stability_degree_per_s": float(sd.per_second), "stable": bool(sd.value > 0),
           "attained": bool(sd.attained), "limited_by": str(sd.limited_by), "k_eff": float(ke), "gain": float(g),
           "T": float(arm.T)}
    for m in metrics:
        out.update(_METRICS[m].compute(point, dict((options or {}).get(m, {}))))
    return out


# -- the response metric (simulation engines of flexarm.simulate) -------------


def step_metrics(t, lam, tau, *, target: float = 1.0, band: float = 0.02) -> dict:
    """Overshoot, settling time and peak torque of a step response.

    Parameters
    ----------
    t : array_like
        Times [s], increasing.
    lam : array_like
        Contact force lambda(t) [N] for a step of the reference to ``target`` N.
    tau : array_like
        Joint torque tau(t) [N m].
    band : float
        Settling band, fraction of the target (2 %).

    Returns
    -------
    dict
        ``overshoot`` (fraction of the target, >= 0), ``settling_time`` [s]
        (last exit from the band; inf if the response is outside it at the
        end), ``peak_torque`` [N m] (max |tau|).
    """
    t, lam, tau = (np.asarray(v, dtype=float) for v in (t, lam, tau))
    if not (t.ndim == 1 and t.size >= 2 and lam.shape == t.shape and tau.shape == t.shape):
        raise InputError("step_metrics needs 1-D t, lambda, tau of one length >= 2")
    target = check_finite("target", target)
    if target == 0:
        raise InputError("step_metrics: the target must be nonzero")
    e = np.abs(lam - target) > band * abs(target)
    e |= ~np.isfinite(lam)
    if e[-1]:
        ts = math.inf
    else:
        out = np.flatnonzero(e)
        ts = float(t[out[-1] + 1]) if out.size else float(t[0])
    with np.errstate(invalid="ignore"):
        os_ = float(max(0.0, np.nanmax((lam - target) / target))) if np.any(np.isfinite(lam)) else math.inf
    pk = float(np.nanmax(np.abs(tau))) if np.any(np.isfinite(tau)) else math.inf
    return {"overshoot": os_, "settling_time": ts, "peak_torque": pk}


def _reference(opts):
    """Output times and the reference samples: Eq. (31) ``step (1 - exp(-10 t))`` (default) or a step.

    The step from rest excites every mode through the kink of u at t = 0: its peak torque (tau contains
    I_h theta_ddot) depends on the resolution (64 vs 512 modes: 1.97 vs 5.83 N m); with Eq. (31) the
    metrics converge (modal 64/512 modes and FE 32/64 elements agree to 1e-5).
    """
    t = np.linspace(0.0, float(opts.get("t_end", 2.0)), int(opts.get("samples", 2001)))
    step = float(opts.get("step", 1.0))
    if opts.get("reference", "eq31") == "step":
        return t, np.full(t.size, step), step
    return t, step * -np.expm1(-10.0 * t), step


def _engine_fe(point, opts):
    from .simulate.fem import simulate_fem

    t, yd, step = _reference(opts)
    r = simulate_fem(_arm_of(point), float(point["k"]), float(point["ki"]), t, yd,
                     elements=int(opts.get("elements", 16)), residual_inertia=float(point["delta_inertia"]),
                     estimate_error=False)
    return r["t"], r["lambda"], r["tau"], step


def _engine_modal(point, opts):
    """The modal engine (``flexarm.simulate.simulate(method="modal")``, issue 5).

    Sensor gain errors are exact through ``G = g G_yu(k')``: the loop ``u = (k_I l/s)(y_d - g y(k'))``
    is the loop of ``(k', k_I g)`` with the reference ``y_d/g`` (so lambda settles at ``step/g``).
    """
    from . import simulate as sim
    from .robust import effective_weight

    ke, g = effective_weight(point["k"], point["g_lambda"], point["g_shear"])
    t, yd, step = _reference(opts)
    r = sim.simulate(ke, float(point["ki"]) * g, float(t[-1]), arm=_arm_of(point), reference=(t, yd / g),
                     method="modal", modes=int(opts.get("modes", 128)), t=t, estimate_error=False)
    return r.t, r.lam, r.tau, step / g


def _response_engines() -> dict:
    """Available engines: ``fe`` (flexarm.simulate.fem) and ``modal`` (flexarm.simulate.simulate, issue 5)."""
    out = {}
    try:
        import flexarm.simulate.fem  # noqa: F401

        out["fe"] = _engine_fe
    except ImportError:  # pragma: no cover
        pass
    try:
        from . import simulate as _sim
    except ImportError:  # pragma: no cover
        _sim = None
    if _sim is not None and callable(getattr(_sim, "simulate", None)):
        out["modal"] = _engine_modal
    return out


def _response_compute(point, opts):
    engines = _response_engines()
    name = opts.get("engine") or ("modal" if "modal" in engines else "fe")
    t, lam, tau, step = engines[name](point, opts)
    return step_metrics(t, lam, tau, target=step)


def _response_check(spec: StudySpec):
    engines = _response_engines()
    if not engines:
        raise InputError("the response metric needs flexarm.simulate (not importable)")
    opts = dict(spec.response)
    extra = set(opts) - {"engine", "t_end", "samples", "elements", "modes", "step", "reference"}
    if extra:
        raise InputError(f"[sweep.response]: unknown option(s) {', '.join(sorted(extra))} "
                         "(allowed: engine, t_end, samples, elements, modes, step, reference)")
    if opts.get("reference", "eq31") not in ("eq31", "step"):
        raise InputError(f"[sweep.response] reference must be 'eq31' or 'step', got {opts['reference']!r}")
    name = opts.get("engine") or ("modal" if "modal" in engines else "fe")
    if name not in engines:
        raise InputError(f"response engine {name!r} is not available (available: {', '.join(engines)})")
    if "t_end" in opts and not check_finite("t_end", opts["t_end"]) > 0:
        raise InputError(f"[sweep.response] t_end must be > 0 s, got {opts['t_end']!r}")
    check_count("samples", opts.get("samples", 2001), maximum=100_000)
    check_count("elements", opts.get("elements", 16), maximum=512)
    check_count("modes", opts.get("modes", 128), maximum=10_000)
    if name == "modal":
        cols = spec.points()
        for p in ("delta_inertia", "delay", "damping"):
            if np.any(cols[p] != 0):
                raise InputError(f"the modal response engine simulates the loop without {p} (sensor gains are "
                                 "exact); use engine = 'fe' for delta_inertia")
    if name == "fe":
        cols = spec.points()
        for p in ("g_lambda", "g_shear"):
            if np.any(cols[p] != 1):
                raise InputError(f"the fe response engine models k, ki, the arm and delta_inertia only, not {p}")
        for p in ("delay", "damping"):
            if np.any(cols[p] != 0):
                raise InputError(f"the fe response engine models k, ki, the arm and delta_inertia only, not {p}")


register_metric(Metric("response", ("overshoot", "settling_time", "peak_torque"), _response_compute, _response_check,
                       "response to y_d = 1 - exp(-10 t) N (Eq. 31) from rest: overshoot (fraction), 2% settling "
                       "time [s], peak |tau| [N m]"))


def metric_columns(metrics) -> tuple:
    cols = list(BASE_METRICS)
    for m in metrics:
        cols += list(_METRICS[m].columns)
    return tuple(cols)


# ---------------------------------------------------------------------------
# chunks
# ---------------------------------------------------------------------------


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


def run_chunk(chunk: int, start: int, columns: dict, metrics=(), options=None, varied=()) -> dict:
    """Evaluate the points of one chunk (a Dask task): returns the result columns.

    ``columns`` holds the parameter values of the chunk's points (indices
    ``start ..``). A failing point raises :class:`SweepPointError` naming it.
    """
    n = len(next(iter(columns.values())))
    rows = []
    for i in range(n):
        point = {name: float(columns[name][i]) for name in COLUMNS}
        try:
            rows.append(evaluate_point(point, metrics, options))
        except Exception as e:  # reported with the point, never swallowed
            names = tuple(varied) or ("k", "ki")
            raise SweepPointError(f"chunk {chunk}, point {start + i} {_varied_repr(point, names)}: "
                                  f"{type(e).__name__}: {e}", chunk, start + i, point) from e
    out = {"point": np.arange(start, start + n, dtype=np.int64), "chunk": np.full(n, chunk, dtype=np.int32)}
    for name in COLUMNS:
        out[name] = np.asarray(columns[name], dtype=float)
    for c in metric_columns(metrics):
        vals = [r[c] for r in rows]
        out[c] = np.array(vals, dtype=object if isinstance(vals[0] if vals else 0.0, str) else None)
    return out


def _to_parquet_bytes(cols: dict) -> bytes:
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({k: (pa.array(list(v), type=pa.string()) if np.asarray(v).dtype == object else pa.array(v))
                      for k, v in cols.items()})
    buf = io.BytesIO()
    pq.write_table(table, buf)
    return buf.getvalue()


def _read_parquet(path) -> dict:
    import pyarrow.parquet as pq

    t = pq.read_table(path)
    out = {}
    for name in t.column_names:
        col = t.column(name)
        out[name] = np.array(col.to_pylist(), dtype=object) if str(col.type) == "string" else col.to_numpy()
    return out


def _chunk_path(out: Path, c: int) -> Path:
    return out / "chunks" / f"chunk-{c:06d}.parquet"


# ---------------------------------------------------------------------------
# running
# ---------------------------------------------------------------------------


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
    if processes:
        cluster = LocalCluster(n_workers=nw, threads_per_worker=1, processes=True, dashboard_address=None)
    else:
        cluster = LocalCluster(n_workers=1, threads_per_worker=nw, processes=False, dashboard_address=None)
    return Client(cluster, set_as_default=False), cluster


#: default of ``processes`` for the local cluster (chosen from benchmarks/bench_sweep.py; docs/robustness.md)
DEFAULT_PROCESSES = True


def run_study(spec: StudySpec, out=None, *, executor: str = "dask", scheduler: str | None = None,
              workers: int | None = None, processes: bool | None = None, resume: bool = False,
              progress: bool = False, client=None, figures: bool = True) -> SweepResult:
    """Run a study: chunks on Dask (or serially), each written at once; returns a :class:`SweepResult`.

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
        When chunks failed: the message names the first failing point; the
        finished chunks are kept (``out``) and ``--resume`` retries the rest.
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
        done = _prepare_out(outp, spec, cols, resume)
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
            write_atomic(_chunk_path(outp, c), _to_parquet_bytes(table))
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
    table = _concat([results[c] for c in sorted(results)], metric_columns(metrics))
    res = SweepResult(spec, table, [str(e) for e in failures], outp, info, h)
    if outp is not None:
        write_json(outp / "summary.json", res.summary())
        if not failures:
            write_atomic(outp / "results.parquet", _to_parquet_bytes(table))
            if figures:
                res.save_figures(outp / "figures")
        _write_manifest(outp, spec, status="complete" if not failures else "incomplete")
    if failures:
        first = failures[0]
        more = f" ({len(failures)} chunks failed)" if len(failures) > 1 else ""
        keep = f"; {len(results)} of {spec.n_chunks} chunks done" + (f", kept in {outp}, rerun with --resume"
                                                                         if outp is not None else "")
        err = SweepError(f"{first}{more}{keep}")
        err.result = res
        raise err
    return res


def _concat(tables, metric_cols) -> dict:
    names = ("point", "chunk") + COLUMNS + tuple(metric_cols)
    if not tables:
        return {k: np.zeros(0) for k in names}
    out = {}
    for k in names:
        parts = [t[k] for t in tables]
        out[k] = np.concatenate(parts) if parts[0].dtype != object else np.concatenate(parts).astype(object)
    order = np.argsort(out["point"], kind="stable")
    return {k: v[order] for k, v in out.items()}


def _write_manifest(outp: Path, spec: StudySpec, status: str = "running") -> None:
    write_json(outp / "manifest.json", {
        "flexarm_version": __version__, "spec_hash": spec.hash(), "spec": spec.to_dict(),
        "n_points": spec.n_points, "chunk_size": spec.chunk_size, "n_chunks": spec.n_chunks,
        "columns": ["point", "chunk", *COLUMNS, *metric_columns(spec.metrics)], "status": status})


def _prepare_out(outp: Path, spec: StudySpec, cols: dict, resume: bool) -> dict:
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
            p = _chunk_path(outp, c)
            if p.is_file():
                try:
                    t = _read_parquet(p)
                except Exception:  # unreadable: recompute
                    continue
                a, b = c * spec.chunk_size, min(spec.n_points, (c + 1) * spec.chunk_size)
                if len(t.get("point", ())) == b - a and np.array_equal(t["point"], np.arange(a, b)):
                    done[c] = t
    elif outp.is_dir() and any(outp.iterdir()) and not resume:
        raise InputError(f"--out {str(outp)!r} is a non-empty directory without a study manifest; choose another")
    outp.mkdir(parents=True, exist_ok=True)
    _write_manifest(outp, spec)
    if not (outp / "points.parquet").is_file():
        write_atomic(outp / "points.parquet", _to_parquet_bytes({"point": np.arange(spec.n_points), **cols}))
    return done


# ---------------------------------------------------------------------------
# results
# ---------------------------------------------------------------------------


def wilson_interval(failures: int, n: int, confidence: float = 0.95) -> tuple[float, float, float]:
    """``(p, lo, hi)``: failure fraction and its Wilson score interval."""
    from scipy.stats import norm

    n = check_count("n", n)
    if not 0 <= failures <= n:
        raise InputError(f"failures must be in [0, n = {n}], got {failures!r}")
    z = float(norm.ppf(0.5 + confidence / 2.0))
    p = failures / n
    d = 1.0 + z * z / n
    c = (p + z * z / (2 * n)) / d
    w = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    lo = 0.0 if failures == 0 else max(0.0, c - w)  # exact ends (no rounding residue)
    hi = 1.0 if failures == n else min(1.0, c + w)
    return p, lo, hi


@dataclass
class SweepResult:
    """A finished (or partial) study.

    Attributes
    ----------
    spec : StudySpec
    table : dict
        Columns ``point, chunk``, the parameters (:data:`COLUMNS`) and the
        metrics (:data:`BASE_METRICS` + extra), one row per computed point.
    failures : list of str
        Failed chunks (message names the failing point).
    out : Path or None
    info : dict
        Executor, timing (``elapsed_s``, ``points_per_s``), resumed chunks.
    spec_hash : str
    """

    spec: StudySpec
    table: dict
    failures: list
    out: Path | None
    info: dict
    spec_hash: str

    def __len__(self) -> int:
        return len(self.table["point"])

    @property
    def complete(self) -> bool:
        return not self.failures and len(self) == self.spec.n_points

    def column(self, name) -> np.ndarray:
        if name not in self.table:
            name = canonical_name(name)
        return self.table[name]

    def failure_probability(self, confidence: float = 0.95) -> dict:
        """Fraction of points that are not stable, with the Wilson interval (Monte-Carlo estimate)."""
        n = len(self)
        if n == 0:
            return {"n": 0}
        f = int(np.sum(~self.table["stable"].astype(bool)))
        p, lo, hi = wilson_interval(f, n, confidence)
        return {"n": n, "failures": f, "probability": p, "ci_low": lo, "ci_high": hi, "confidence": confidence,
                "method": "Wilson score interval", "failure": "stability degree <= 0 (not exponentially stable)"}

    def points(self, limit: int | None = None) -> list:
        """Rows as dicts with k, ki, the varied/fixed parameters and the main metrics (as ``flexarm closedloop``)."""
        names = ["k", "ki"] + [p for p in self.spec.varied + tuple(self.spec.fixed) if p not in ("k", "ki")]
        names = list(dict.fromkeys(names))
        mets = ["minimum_phase", "passive", "stability_degree", "stability_degree_per_s", "stable", "limited_by"]
        mets += [c for m in self.spec.metrics for c in _METRICS[m].columns]
        n = len(self) if limit is None else min(limit, len(self))
        out = []
        for i in range(n):
            row = {"point": int(self.table["point"][i])}
            for k in names + mets:
                v = self.table[k][i]
                row[k] = v.item() if hasattr(v, "item") else v
            out.append(row)
        return out

    def summary(self, points_limit: int = 200) -> dict:
        sd = np.asarray(self.table["stability_degree"], dtype=float)
        d = {"study": self.spec.describe(), "spec_hash": self.spec_hash, "kind": self.spec.kind,
             "n_points": self.spec.n_points, "n_done": len(self), "n_chunks": self.spec.n_chunks,
             "complete": self.complete, "failures": list(self.failures), "info": dict(self.info),
             "units": "stability_degree in 1/T (s_hat = T s), stability_degree_per_s in 1/s",
             "parameters": {p: {"min": float(np.min(self.table[p])), "max": float(np.max(self.table[p]))}
                            for p in self.spec.varied} if len(self) else {},
             "fixed": dict(self.spec.fixed)}
        if len(self):
            stable = self.table["stable"].astype(bool)
            d["metrics"] = {
                "stable_fraction": float(np.mean(stable)),
                "minimum_phase_fraction": float(np.mean(self.table["minimum_phase"].astype(bool))),
                "passive_fraction": float(np.mean(self.table["passive"].astype(bool))),
                "stability_degree": {"min": float(np.min(sd)), "max": float(np.max(sd)), "mean": float(np.mean(sd)),
                                     "quantiles": {q: float(np.quantile(sd, float(q))) for q in
                                                   ("0.01", "0.05", "0.5", "0.95", "0.99")}},
            }
            i = int(np.argmax(sd))
            d["best"] = self.points()[i] if len(self) <= points_limit else {
                k: (self.table[k][i].item() if hasattr(self.table[k][i], "item") else self.table[k][i])
                for k in ("point",) + COLUMNS + ("stability_degree",)}
            if self.spec.kind == "montecarlo":
                d["failure_probability"] = self.failure_probability()
        if len(self) <= points_limit:
            d["points"] = self.points()
        return d

    def to_dict(self) -> dict:
        d = self.summary(points_limit=10**9)
        d["spec"] = self.spec.to_dict()
        return d

    def __str__(self) -> str:
        s = self.summary(points_limit=0)
        lines = [f"Sweep: {s['study']} ({s['n_done']}/{s['n_points']} points, {s['n_chunks']} chunks, "
                 f"spec {self.spec_hash})"]
        if self.info.get("points_per_s"):
            lines.append(f"  {self.info['executor']}: {self.info['points_computed']} points in "
                         f"{self.info['elapsed_s']:.2f} s ({self.info['points_per_s']:.1f} points/s)")
        if "metrics" in s:
            m = s["metrics"]
            sd = m["stability_degree"]
            lines.append(f"  stable {100 * m['stable_fraction']:.1f} %, minimum phase "
                         f"{100 * m['minimum_phase_fraction']:.1f} %, passive {100 * m['passive_fraction']:.1f} %")
            lines.append(f"  stability degree (1/T): min {sd['min']:.6g}, median {sd['quantiles']['0.5']:.6g}, "
                         f"max {sd['max']:.6g}")
            b = s["best"]
            lines.append("  best point: " + ", ".join(f"{k}={b[k]:.6g}" for k in b
                                                      if k in COLUMNS and k in ("k", "ki") + self.spec.varied)
                         + f" -> {b['stability_degree']:.6g}")
        if "failure_probability" in s:
            f = s["failure_probability"]
            lines.append(f"  failure probability {f['probability']:.4g} ({f['failures']}/{f['n']}), "
                         f"{100 * f['confidence']:.0f} % CI [{f['ci_low']:.4g}, {f['ci_high']:.4g}] ({f['method']})")
        for e in self.failures[:5]:
            lines.append(f"  FAILED: {e}")
        return "\n".join(lines)

    # -- figures ---------------------------------------------------------------
    def plot(self, ax=None):
        """The natural figure: heat map (grid, >= 2 axes), curve (1 axis) or histogram (Monte Carlo)."""
        if self.spec.kind == "montecarlo":
            return histogram_figure(self, ax=ax)
        if len(self.spec.axes) >= 2:
            return heatmap_figure(self, self.spec.axes[1].name, self.spec.axes[0].name, ax=ax)
        return curve_figure(self, ax=ax)

    def save_figures(self, folder) -> list:
        """Write the study's figures (png) into ``folder``; returns the paths."""
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        folder = Path(folder)
        paths = []
        if len(self) == 0:
            return paths
        figs = {"overview": self.plot()}
        inertia = [a.name for a in self.spec.axes if a.name in ("delta_inertia", "inertia_error_ratio", "damping",
                                                                 "delay")]
        if len(self.spec.axes) >= 3 and inertia:
            by = inertia[0]
            xy = [a.name for a in self.spec.axes if a.name != by][:2]
            figs["stable_region"] = stable_region_figure(self, xy[1], xy[0], by)
        for name, fig in figs.items():
            paths.append(save_figure(fig, folder / f"{name}.png"))
            plt.close(fig)
        return paths


def _grid_matrix(res: SweepResult, x: str, y: str, metric: str, reduce: str = "min"):
    """Values of ``metric`` on the (y, x) grid; other axes reduced by min (worst case) or max."""
    x, y = canonical_name(x), canonical_name(y)
    names = [a.name for a in res.spec.axes]
    if x not in names or y not in names or x == y:
        raise InputError(f"heat map axes must be two different grid axes of the study ({', '.join(names)}), "
                         f"got {x!r}, {y!r}")
    shape = tuple(len(a.values) for a in res.spec.axes)
    full = np.full(int(np.prod(shape)), np.nan)
    full[res.table["point"].astype(int)] = np.asarray(res.table[metric], dtype=float)
    full = full.reshape(shape)
    ix, iy = names.index(x), names.index(y)
    others = tuple(i for i in range(len(names)) if i not in (ix, iy))
    if others:
        with np.errstate(all="ignore"):
            full = (np.nanmin if reduce == "min" else np.nanmax)(full, axis=others)
        keep = [i for i in range(len(names)) if i not in others]
        ix, iy = keep.index(ix), keep.index(iy)
    M = full if iy < ix else full.T  # rows: y, columns: x
    return np.asarray(res.spec.axes[names.index(x)].values), np.asarray(res.spec.axes[names.index(y)].values), M


def _scale(ax_obj, axis, values):
    v = np.asarray(values)
    if v.size > 2 and np.all(v > 0) and v.max() / v.min() > 50:
        (ax_obj.set_xscale if axis == "x" else ax_obj.set_yscale)("log")
    elif v.size > 2 and np.all(v < 0) and v.max() / v.min() < 1 / 50:
        (ax_obj.set_xscale if axis == "x" else ax_obj.set_yscale)("symlog", linthresh=float(np.min(np.abs(v))))


def _positions(res: SweepResult, name: str, values):
    """Plot positions of an axis: the values, or indices for an irregular list (labelled with the values)."""
    ax_ = [a for a in res.spec.axes if a.name == canonical_name(name)]
    v = np.asarray(values, dtype=float)
    if ax_ and ax_[0].spacing == "list" and v.size > 2:
        d = np.diff(v)
        if not (np.allclose(d, d[0], rtol=1e-6) or (np.all(v > 0) and np.allclose(np.diff(np.log(v)),
                                                                                  np.log(v[1] / v[0]), rtol=1e-6))):
            return np.arange(v.size, dtype=float), True
    return v, False


def heatmap_figure(res: SweepResult, x: str = "ki", y: str = "k", metric: str = "stability_degree", ax=None):
    """Heat map of ``metric`` over two grid axes (others: worst case), with the contour metric = 0; a Figure.

    The colour scale is centred on 0 (red: unstable, blue: stable) and clipped below at
    ``-5 max(metric)`` so that a few very unstable points do not wash out the map (the colour bar says so).
    """
    import matplotlib.pyplot as plt
    from matplotlib.colors import TwoSlopeNorm

    xs, ys, M = _grid_matrix(res, x, y, metric)
    px, cx = _positions(res, x, xs)
    py, cy = _positions(res, y, ys)
    if ax is None:
        fig, ax = plt.subplots(figsize=(7, 5))
    else:
        fig = ax.figure
    finite = M[np.isfinite(M)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (-1.0, 1.0)
    clip = lo < 0 < hi and lo < -5.0 * hi
    vmin = -5.0 * hi if clip else lo
    norm = TwoSlopeNorm(vcenter=0.0, vmin=min(vmin, -1e-12), vmax=max(hi, 1e-12)) if lo < 0 < hi else None
    pc = ax.pcolormesh(px, py, np.clip(M, vmin, None) if clip else M, shading="nearest",
                       cmap="RdBu" if norm else "viridis", norm=norm)
    label = f"{metric} (1/T)" if metric == "stability_degree" else metric
    fig.colorbar(pc, ax=ax, label=label + (f" (clipped below at {vmin:.3g}; min {lo:.3g})" if clip else ""),
                 extend="min" if clip else "neither")
    contour = px.size > 1 and py.size > 1 and lo < 0 < hi
    if contour:
        ax.contour(px, py, M, levels=[0.0], colors="k", linewidths=1.2)
    for axis, pos, cat, vals in (("x", px, cx, xs), ("y", py, cy, ys)):
        if cat:
            (ax.set_xticks if axis == "x" else ax.set_yticks)(pos)
            (ax.set_xticklabels if axis == "x" else ax.set_yticklabels)([f"{v:.3g}" for v in vals])
        else:
            _scale(ax, axis, vals)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    extra = [a.name for a in res.spec.axes if a.name not in (canonical_name(x), canonical_name(y))]
    ax.set_title(f"{metric} over ({y}, {x})" + (f", worst case over {', '.join(extra)}" if extra else "")
                 + ("; black: 0" if contour else ""), fontsize="medium")
    return fig


def stable_region_figure(res: SweepResult, x: str = "ki", y: str = "k", by: str = "inertia_error_ratio", ax=None):
    """Stable region (stability degree > 0) in the (x, y) plane, one contour per value of ``by``; a Figure."""
    import matplotlib.pyplot as plt

    by = canonical_name(by)
    names = [a.name for a in res.spec.axes]
    if by not in names:
        raise InputError(f"'by' must be a grid axis ({', '.join(names)}), got {by!r}")
    if ax is None:
        fig, ax = plt.subplots(figsize=(7, 5))
    else:
        fig = ax.figure
    axis = res.spec.axes[names.index(by)]
    sub_axes = tuple(a for a in res.spec.axes if a.name != by)
    for j, v in enumerate(axis.values):
        sel = res.table[by] == v
        sub = SweepResult(StudySpec("grid", sub_axes, (), {}, 0, 0, res.spec.arm, 1),
                          _reindex({k: c[sel] for k, c in res.table.items()}, sub_axes), [], None, {}, "")
        xs, ys, M = _grid_matrix(sub, x, y, "stability_degree")
        col = f"C{j % 10}"
        if np.nanmax(M) > 0 and xs.size > 1 and ys.size > 1:
            ax.contourf(xs, ys, M, levels=[0.0, np.inf], colors=[col], alpha=0.12)
        if np.nanmax(M) > 0 > np.nanmin(M):
            ax.contour(xs, ys, M, levels=[0.0], colors=[col], linewidths=1.5)
        note = "" if np.nanmax(M) > 0 > np.nanmin(M) else (" (stable everywhere)" if np.nanmin(M) > 0
                                                            else " (nowhere stable)")
        ax.plot([], [], color=col, label=f"{by} = {v:.3g}{note}")
    _scale(ax, "x", np.asarray(sub_axes[[a.name for a in sub_axes].index(canonical_name(x))].values))
    _scale(ax, "y", np.asarray(sub_axes[[a.name for a in sub_axes].index(canonical_name(y))].values))
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.set_title(f"stable region (shaded; stability degree = 0 contours) by {by}")
    ax.legend(fontsize="small")
    return fig


def _reindex(table: dict, axes) -> dict:
    """Point indices of a sub-grid (``axes``) from the parameter values."""
    idx = np.zeros(len(table["point"]), dtype=np.int64)
    for a in axes:
        vals = np.asarray(a.values)
        pos = np.array([int(np.argmin(np.abs(vals - v))) for v in table[a.name]], dtype=np.int64)
        idx = idx * len(vals) + pos
    t = dict(table)
    t["point"] = idx
    return t


def curve_figure(res: SweepResult, metric: str = "stability_degree", ax=None):
    """``metric`` against the single grid axis; a Figure."""
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=(7, 4.5))
    else:
        fig = ax.figure
    if not res.spec.axes:
        ax.plot([0], [float(res.table[metric][0])], "o")
        return fig
    a = res.spec.axes[0]
    ax.plot(res.table[a.name], np.asarray(res.table[metric], float), ".-")
    ax.axhline(0.0, color="0.4", lw=0.8)
    _scale(ax, "x", a.values)
    ax.set_xlabel(a.name)
    ax.set_ylabel(metric)
    ax.set_title(res.spec.describe())
    return fig


def histogram_figure(res: SweepResult, metric: str = "stability_degree", ax=None, bins: int = 40):
    """Histogram of ``metric`` with the failure probability and its confidence interval; a Figure."""
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=(7, 4.5))
    else:
        fig = ax.figure
    v = np.asarray(res.table[metric], dtype=float)
    v = v[np.isfinite(v)]
    ax.hist(v, bins=bins, color="C0", alpha=0.8)
    ax.axvline(0.0, color="C3", lw=1.2, label="0: stability boundary")
    f = res.failure_probability()
    ax.set_xlabel(f"{metric} (1/T)" if metric == "stability_degree" else metric)
    ax.set_ylabel("samples")
    if f.get("n"):
        ax.set_title(f"{res.spec.describe()}\nP(unstable) = {f['probability']:.3g}, {100 * f['confidence']:.0f} % CI "
                     f"[{f['ci_low']:.3g}, {f['ci_high']:.3g}] (n = {f['n']})", fontsize="small")
    ax.legend(fontsize="small")
    return fig


def load_result(out) -> SweepResult:
    """Load a study directory written by :func:`run_study` (finished or partial)."""
    outp = Path(out)
    man = outp / "manifest.json"
    if not man.is_file():
        raise InputError(f"{str(outp)!r} holds no study (manifest.json missing)")
    m = json.loads(man.read_text(encoding="utf-8"))
    spec = _spec_from_dict(m["spec"])
    tables = [_read_parquet(p) for p in sorted((outp / "chunks").glob("chunk-*.parquet"))]
    table = _concat(tables, metric_columns(spec.metrics))
    summ = outp / "summary.json"
    info = json.loads(summ.read_text(encoding="utf-8")).get("info", {}) if summ.is_file() else {}
    fails = json.loads(summ.read_text(encoding="utf-8")).get("failures", []) if summ.is_file() else []
    return SweepResult(spec, table, fails if len(table["point"]) < spec.n_points else [], outp, info, m["spec_hash"])


def _spec_from_dict(d: dict) -> StudySpec:
    arm = Arm(**d["arm"], name="study arm")
    axes = tuple(Axis(a["name"], tuple(a["values"]), a.get("spacing", "list")) for a in d["axes"])
    dists = []
    for x in d["distributions"]:
        kind = x["dist"]
        ka, kb = _DISTS[kind]
        dists.append(Distribution(x["name"], kind, x[ka], x[kb], x.get("low", -math.inf), x.get("high", math.inf)))
    return StudySpec(d["kind"], axes, tuple(dists), dict(d["fixed"]), d["samples"], d["seed"], arm, d["chunk_size"],
                     tuple(d["metrics"]), dict(d["response"]))


# ---------------------------------------------------------------------------
# the small default study (for the reproduce report, "beyond the paper")
# ---------------------------------------------------------------------------


@dataclass
class RobustnessStudy:
    """The default robustness study: nominal (k, k_I) map, inertia mismatch, damping needed, Monte Carlo.

    Attributes
    ----------
    nominal : SweepResult
        Exact stability degree over a (k, k_I) grid (no implementation errors).
    inertia : flexarm.robust.InertiaStudy
        Exact closed loop for residual hub inertias of both signs (undamped).
    inertia_damping : SweepResult
        Grid over (inertia_error_ratio, damping) at the paper's design.
    montecarlo : SweepResult
        Sensor gains, inertia error and damping sampled at the paper's design.
    thresholds : dict
        Smallest damping zeta_1 making the loop stable, per dI and per delay.
    """

    nominal: SweepResult
    inertia: object
    inertia_damping: SweepResult
    montecarlo: SweepResult
    thresholds: dict
    k: float
    ki: float

    def to_dict(self) -> dict:
        return {"k": self.k, "ki": self.ki, "nominal": self.nominal.summary(points_limit=0),
                "inertia": self.inertia.to_dict(), "inertia_damping": self.inertia_damping.summary(points_limit=0),
                "montecarlo": self.montecarlo.summary(points_limit=0), "thresholds": self.thresholds}

    def __str__(self) -> str:
        f = self.montecarlo.failure_probability()
        lines = ["Robustness of the integral force loop (beyond the paper)", str(self.inertia),
                 "Damping (Kelvin-Voigt, zeta_1 of mode 1) that makes the loop exponentially stable:"]
        for row in self.thresholds["inertia"]:
            z = row["zeta_1"]
            lines.append(f"  dI = {row['delta_inertia']:9.3g} kg m^2: " + (f"zeta_1 >= {z:.3g}" if z is not None
                                                                          else "none <= 0.05 (real unstable pole)"
                                                                          if row["delta_inertia"] < 0
                                                                          else "none <= 0.05"))
        for row in self.thresholds["delay"]:
            lines.append(f"  delay = {row['delay']:.3g} s: zeta_1 >= {row['zeta_1']:.3g}")
        lines.append(f"Monte Carlo ({self.montecarlo.spec.describe()}): P(unstable) = {f['probability']:.3g}, "
                     f"95 % CI [{f['ci_low']:.3g}, {f['ci_high']:.3g}]")
        return "\n".join(lines)

    def figures(self) -> dict:
        """``{name: matplotlib Figure}``: nominal heat map, inertia growth, stable region, MC histogram."""
        import matplotlib.pyplot as plt

        figs = {"nominal_heatmap": heatmap_figure(self.nominal, "ki", "k")}
        fig, ax = plt.subplots(figsize=(7, 4.5))
        self.inertia.plot(ax)
        figs["inertia_growth"] = fig
        figs["inertia_damping"] = heatmap_figure(self.inertia_damping, "damping", "inertia_error_ratio")
        figs["montecarlo"] = histogram_figure(self.montecarlo)
        return figs

    def plot(self):
        """All four panels in one Figure."""
        import matplotlib.pyplot as plt

        fig, axs = plt.subplots(2, 2, figsize=(13, 9.5))
        heatmap_figure(self.nominal, "ki", "k", ax=axs[0, 0])
        self.inertia.plot(axs[0, 1])
        heatmap_figure(self.inertia_damping, "damping", "inertia_error_ratio", ax=axs[1, 0])
        histogram_figure(self.montecarlo, ax=axs[1, 1])
        fig.tight_layout()
        return fig


def robustness_study(k: float = 0.4, ki: float = 7.533, *, arm: Arm = PAPER_ARM, executor: str = "serial",
                     samples: int = 200, seed: int = 1) -> RobustnessStudy:
    """The small default robustness study (a few seconds serially), for the ``reproduce --robustness`` report."""
    from .robust import damping_threshold, inertia_mismatch_study

    nominal = run_study(make_spec(ranges={"k": "-0.5:0.45:8", "ki": "0.5:30:8:log"}, arm=arm), executor=executor)
    # the residual inertias are fractions of the arm's I_h (the values below are for the paper's I_h = 0.01 kg m^2):
    # absolute values would exceed the hub inertia of a lighter hub (dI <= I_h), and every step would be refused
    rel = arm.hub_inertia / PAPER_ARM.hub_inertia
    inertia = inertia_mismatch_study(k, ki, [v * rel for v in (-1e-2, -1e-3, -1e-4, -1e-6, 1e-8, 1e-6, 1e-5, 1e-4,
                                                               1e-3, 1e-2)], arm=arm)
    grid = make_spec(ranges={"inertia_error_ratio": "-0.01,-0.0001,0.0001,0.001,0.01,0.1",
                             "damping": "1e-6:0.05:7:log"}, fixed={"k": k, "ki": ki}, arm=arm)
    inertia_damping = run_study(grid, executor=executor)
    mc = make_spec(kind="montecarlo", samples=samples, seed=seed, fixed={"k": k, "ki": ki, "damping": 2e-3},
                   distributions={"inertia_error_ratio": "uniform:-0.02:0.02", "g_lambda": "lognormal:1:0.02",
                                  "g_shear": "lognormal:1:0.02"}, arm=arm)
    montecarlo = run_study(mc, executor=executor)
    thr = {"inertia": [], "delay": []}
    for dI in (-1e-4 * rel, 1e-6 * rel, 1e-4 * rel, 1e-3 * rel, 1e-2 * rel):
        r = damping_threshold(k, ki, arm=arm, delta_inertia=dI)
        thr["inertia"].append({"delta_inertia": dI, **r})
    for tau in (1e-4, 1e-3):
        r = damping_threshold(k, ki, arm=arm, delay=tau)
        thr["delay"].append({"delay": tau, **r})
    return RobustnessStudy(nominal, inertia, inertia_damping, montecarlo, thr, k, ki)
