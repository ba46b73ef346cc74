r"""The parameters of a study, their grid axes and their Monte-Carlo distributions.

:data:`PARAMETERS` lists what a study (:mod:`flexarm.study`) can vary or fix -- ``k, ki``, the arm
``rho, length, EI, hub_inertia``, the implementation errors of :mod:`flexarm.control.robust`
(``delta_inertia`` or ``inertia_error_ratio = dI/I_h``, ``g_lambda, g_shear, delay, damping``), the real arm's
tip and contact (``tip_mass, tip_inertia, contact_stiffness, contact_damping``; ``docs/real-arms.md``) and a
digital controller (``sample_rate``, ``torque_limit``; :mod:`flexarm.control.sampled`) and the contact law of
the simulation metrics (``contact_law``: 0 bilateral, 1 unilateral; :mod:`flexarm.simulate.unilateral`) -- each
with its unit, allowed interval and default; :func:`canonical_name` resolves the aliases
(``l, I_h, k_I, dI, ...``). A grid axis is an :class:`Axis` (:func:`parse_range`:
``start:stop:count[:log]``, ``a,b,c`` or one number), a Monte-Carlo parameter a :class:`Distribution`
(:func:`parse_distribution`: normal, uniform, lognormal, loguniform). Values are checked against the
allowed interval as they are parsed, before any work.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..ranges import (
    ARM_RANGES,
    DELAY_RANGE,
    GAIN_RANGE,
    INERTIA_RATIO_RANGE,
    K_RANGE,
    KI_RANGE,
    REAL_ARM_RANGES,
    SAMPLE_RATE_RANGE,
    TORQUE_LIMIT_RANGE,
)
from ..validation import InputError, Range, format_number, parse_finite

__all__ = [
    "ARM_PARAMS",
    "TIP_PARAMS",
    "Axis",
    "COLUMNS",
    "Distribution",
    "PARAMETERS",
    "Param",
    "canonical_name",
    "check_axis",
    "parse_distribution",
    "parse_range",
]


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

    @classmethod
    def of(cls, name: str, unit: str, description: str, rng: Range, default: float | None) -> Param:
        """The parameter with the valid range of :mod:`flexarm.ranges` (the same as the API's and the CLI's)."""
        return cls(name, unit, description, rng.lo, rng.hi, rng.lo_open, rng.hi_open, default)

    def allowed(self) -> str:
        a = "(" if self.lo_open else "["
        b = ")" if self.hi_open else "]"
        return f"{a}{format_number(self.lo)}, {format_number(self.hi)}{b}"

    def contains(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        ok = np.isfinite(x)
        ok &= (x > self.lo) if self.lo_open else (x >= self.lo)
        ok &= (x < self.hi) if self.hi_open else (x <= self.hi)
        return ok


_INF = math.inf
#: every parameter a study can vary or fix, by canonical name
PARAMETERS: dict[str, Param] = {p.name: p for p in [
    Param.of("k", "", "output weight of Eq. (18)", K_RANGE, 0.4),
    Param.of("ki", "", "integral gain k_I of Eq. (28)", KI_RANGE, 7.533),
    Param.of("rho", "kg/m", "mass per unit length", ARM_RANGES["rho"], None),
    Param.of("length", "m", "link length l", ARM_RANGES["length"], None),
    Param.of("EI", "N m^2", "bending stiffness", ARM_RANGES["EI"], None),
    Param.of("hub_inertia", "kg m^2", "hub inertia I_h", ARM_RANGES["hub_inertia"], None),
    Param("delta_inertia", "kg m^2", "residual hub inertia I_h - I_h_hat (<= I_h)", -_INF, _INF, True, True, 0.0),
    Param.of("inertia_error_ratio", "", "(I_h - I_h_hat)/I_h", INERTIA_RATIO_RANGE, 0.0),
    Param.of("g_lambda", "", "contact-force sensor gain", GAIN_RANGE, 1.0),
    Param.of("g_shear", "", "root-shear sensor gain", GAIN_RANGE, 1.0),
    Param.of("delay", "s", "loop delay tau_d", DELAY_RANGE, 0.0),
    Param.of("damping", "", "Kelvin-Voigt damping, damping ratio of mode 1", REAL_ARM_RANGES["damping"], 0.0),
    Param.of("tip_mass", "kg", "tip mass M (sensor, end effector)", REAL_ARM_RANGES["tip_mass"], None),
    Param.of("tip_inertia", "kg m^2", "tip rotary inertia J", REAL_ARM_RANGES["tip_inertia"], None),
    Param("contact_stiffness", "N/m", "contact stiffness K (the arm's: inf = rigid)", 0.0,
          REAL_ARM_RANGES["contact_stiffness"].hi, True, False, None),
    Param.of("contact_damping", "N s/m", "contact damping c", REAL_ARM_RANGES["contact_damping"], None),
    Param("sample_rate", "Hz", "sample rate of a digital controller (0: continuous; delay is then its computation "
          "delay)", 0.0, SAMPLE_RATE_RANGE.hi, False, False, 0.0),
    Param("torque_limit", "N m", "limit |u| of a digital controller, with conditional integration (0: none)", 0.0,
          TORQUE_LIMIT_RANGE.hi, False, False, 0.0),
    Param("contact_law", "", "contact law of the simulation metrics: 0 bilateral (the paper's), 1 unilateral (the "
          "tip may lift off; docs/unilateral.md)", 0.0, 1.0, False, False, 0.0),
]}
_ALIASES = {"l": "length", "I_h": "hub_inertia", "Ih": "hub_inertia", "i_h": "hub_inertia", "ei": "EI",
            "k_I": "ki", "k_i": "ki", "dI": "delta_inertia", "delta_I": "delta_inertia", "tau_d": "delay",
            "zeta1": "damping", "zeta_1": "damping", "M": "tip_mass", "J": "tip_inertia", "K": "contact_stiffness",
            "c": "contact_damping", "rate": "sample_rate", "fs": "sample_rate", "u_max": "torque_limit"}
#: the parameters taken from the study's arm unless varied or fixed
ARM_PARAMS = ("rho", "length", "EI", "hub_inertia")
#: the real arm's tip and contact, also taken from the study's arm (``damping`` too: the arm's structural damping)
TIP_PARAMS = ("tip_mass", "tip_inertia", "contact_stiffness", "contact_damping")
#: the parameter columns of every result table, in this order (inertia_error_ratio is derived)
COLUMNS = ("k", "ki", "rho", "length", "EI", "hub_inertia", "delta_inertia", "inertia_error_ratio",
           "g_lambda", "g_shear", "delay", "damping") + TIP_PARAMS + ("sample_rate", "torque_limit", "contact_law")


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


# -- axes and distributions -----------------------------------------------------


@dataclass(frozen=True)
class Axis:
    """One grid axis: parameter ``name`` and its values (``spacing`` 'linear', 'log' or 'list')."""

    name: str
    values: tuple
    spacing: str = "linear"

    def to_dict(self) -> dict:
        return {"name": self.name, "values": list(self.values), "spacing": self.spacing}

    @classmethod
    def from_dict(cls, d: dict) -> Axis:
        """The axis of :meth:`to_dict` (a study's manifest); not re-checked."""
        return cls(d["name"], tuple(d["values"]), d.get("spacing", "list"))


def parse_range(name: str, text) -> Axis:
    """Parse ``start:stop:count[:log]``, a comma list ``a,b,c`` or one number into an :class:`Axis`.

    ``count >= 1``; ``count = 1`` gives ``start``. ``log`` spaces geometrically
    (both ends nonzero, same sign). Values are checked against the
    parameter's allowed interval here, before any work.
    """
    name = canonical_name(name)
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        return check_axis(Axis(name, (float(text),), "list"))
    if isinstance(text, (list, tuple)):
        if len(text) == 0:
            raise InputError(f"{name}: empty list of values", name)
        return check_axis(Axis(name, tuple(parse_finite(name, v) for v in text), "list"))
    if isinstance(text, dict):
        keys = set(text)
        if not {"start", "stop", "count"} <= keys or keys - {"start", "stop", "count", "spacing"}:
            raise InputError(f"{name}: a range table needs start, stop, count (and optional spacing), got {text!r}",
                             name)
        text = f"{text['start']}:{text['stop']}:{text['count']}" + (f":{text['spacing']}" if "spacing" in text else "")
    s = str(text).strip()
    if not s:
        raise InputError(f"{name}: empty range (use start:stop:count, a,b,c or a number)", name)
    if ":" in s:
        parts = [p.strip() for p in s.split(":")]
        if len(parts) not in (3, 4) or (len(parts) == 4 and parts[3] not in ("log", "linear", "lin")):
            raise InputError(f"{name}: a range is start:stop:count[:log], got {s!r}", name)
        a, b = parse_finite(f"{name} start", parts[0]), parse_finite(f"{name} stop", parts[1])
        try:
            n = int(parts[2])
            if str(n) != parts[2].lstrip("+"):
                raise ValueError
        except ValueError:
            raise InputError(f"{name}: count must be an integer >= 1, got {parts[2]!r} in {s!r}", name) from None
        if n < 1:
            raise InputError(f"{name}: empty range, count must be >= 1, got {n} in {s!r}", name)
        if n > 1 and a == b:
            raise InputError(f"{name}: start = stop = {a:g} with count {n} repeats one point; use count 1", name)
        log = len(parts) == 4 and parts[3] == "log"
        if log:
            if a == 0 or b == 0 or (a > 0) != (b > 0):
                raise InputError(f"{name}: a log range needs nonzero ends of one sign, got {s!r}", name)
            vals = np.sign(a) * np.geomspace(abs(a), abs(b), n)
        else:
            vals = np.linspace(a, b, n)
        return check_axis(Axis(name, tuple(float(v) for v in vals), "log" if log else "linear"))
    parts = [p.strip() for p in s.split(",")]
    if any(not p for p in parts):
        raise InputError(f"{name}: empty value in the list {s!r}", name)
    return check_axis(Axis(name, tuple(parse_finite(name, p) for p in parts), "list"))


def check_axis(ax: Axis) -> Axis:
    """``ax`` itself if all its values lie in the parameter's allowed interval, else :class:`InputError`.

    The message names the first value outside, the allowed interval and the unit.
    """
    p = PARAMETERS[ax.name]
    ok = p.contains(ax.values)
    if not np.all(ok):
        bad = ax.values[int(np.argmin(ok))]
        what = "a non-positive value" if p.lo >= 0 and bad <= 0 and (p.lo > 0 or p.lo_open) else "a value"
        raise InputError(f"{ax.name}: the range contains {what} {bad:g} outside the allowed {p.allowed()}"
                         + (f" [{p.unit}]" if p.unit else ""), ax.name)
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

    @classmethod
    def from_dict(cls, d: dict) -> Distribution:
        """The distribution of :meth:`to_dict` (a study's manifest); not re-checked."""
        kind = d["dist"]
        ka, kb = _DISTS[kind]
        return cls(d["name"], kind, d[ka], d[kb], d.get("low", -math.inf), d.get("high", math.inf))


def parse_distribution(name: str, spec) -> Distribution:
    """From ``{dist = "normal", mean = 0, std = 1e-4, [low, high]}`` or the CLI text ``normal:MEAN:STD[:LOW:HIGH]``."""
    name = canonical_name(name)
    if isinstance(spec, str):
        parts = [p.strip() for p in spec.split(":")]
        kind = parts[0].lower()
        if kind not in _DISTS or len(parts) not in ((3, 5) if kind == "normal" else (3,)):
            raise InputError(f"{name}: a distribution is normal:MEAN:STD[:LOW:HIGH], uniform:LOW:HIGH, "
                             f"lognormal:MEDIAN:SIGMA or loguniform:LOW:HIGH, got {spec!r}")
        vals = [parse_finite(name, v) for v in parts[1:]]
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
    a, b = parse_finite(f"{name} {ka}", spec[ka]), parse_finite(f"{name} {kb}", spec[kb])
    low = parse_finite(f"{name} low", spec.get("low", -1e308)) if "low" in spec else -math.inf
    high = parse_finite(f"{name} high", spec.get("high", 1e308)) if "high" in spec else math.inf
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
    # only positivity (and non-negativity) is required of the support; the other bounds (k < 1, dI <= I_h,
    # the ends of the ranges) are checked on the drawn samples
    if p.lo < 0:
        ok_lo = True
    elif lo == -math.inf:
        ok_lo = False
    elif kind == "lognormal":
        ok_lo = True  # never reaches 0
    else:
        ok_lo = lo > 0 if (p.lo > 0 or p.lo_open) else lo >= 0
    if hi == math.inf:
        ok_hi = p.hi == math.inf
    else:
        ok_hi = hi < p.hi if p.hi_open else hi <= p.hi
    ok_hi = ok_hi or math.isinf(hi)
    if not (ok_lo and ok_hi):
        positive = p.lo > 0 or (p.lo == 0 and p.lo_open)
        what = "non-positive values" if (positive and not ok_lo) else ("negative values" if not ok_lo else
                                                                       f"values outside the allowed {p.allowed()}")
        hint = " (use lognormal, uniform with low > 0, or a normal truncated with low > 0)" if not ok_lo and \
            positive else " (truncate the normal with low/high, or use uniform)"
        raise InputError(f"{name}: {what} are possible under {kind}({_DISTS[kind][0]}={a:g}, "
                         f"{_DISTS[kind][1]}={b:g}" + (f", low={low:g}, high={high:g}" if kind == "normal" and
                                                       (math.isfinite(low) or math.isfinite(high)) else "")
                         + f"){hint}")
    return dist
