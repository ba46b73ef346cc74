r"""The specification of a study: :class:`StudySpec`, built and checked by :func:`make_spec` or :func:`load_spec`.

A study is a **grid** (the Cartesian product of :class:`~flexarm.study.params.Axis` objects) or a
**Monte-Carlo** sample (a :class:`~flexarm.study.params.Distribution` per parameter and a seed), with
values held fixed, the arm, the chunk size and extra metrics. Everything is checked when the spec is
built, before any work: the ranges, the whole point table (``dI <= I_h``, a positive effective
sensor gain, no more delay than the exact solver verifies) and the options of the extra metrics.
:meth:`StudySpec.points` gives the parameter table (all :data:`~flexarm.study.params.COLUMNS`),
:meth:`StudySpec.hash` the study's identity (checked on resume).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..fileio import json_ready
from ..model.arm import PAPER_ARM, Arm
from ..ranges import CHUNK_SIZE_RANGE, SAMPLES_RANGE, SEED_RANGE
from ..validation import InputError, parse_finite, read_toml
from .metrics import METRICS
from .params import (
    ARM_PARAMS,
    COLUMNS,
    PARAMETERS,
    TIP_PARAMS,
    Axis,
    Distribution,
    canonical_name,
    check_axis,
    parse_distribution,
    parse_range,
)

__all__ = ["StudySpec", "estimate_cost", "load_spec", "make_spec"]


@dataclass(frozen=True)
class StudySpec:
    """A validated study: grid axes or Monte-Carlo distributions, fixed values, arm, chunking, metrics.

    Create with :func:`make_spec` or :func:`load_spec`; :meth:`points` gives
    the parameter table (all :data:`~flexarm.study.params.COLUMNS`), :meth:`hash` its identity.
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
        """All points as columns ``{name: ndarray}`` (all of :data:`~flexarm.study.params.COLUMNS`), in point order."""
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
            "arm": _arm_dict(self.arm), "chunk_size": self.chunk_size,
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

    @classmethod
    def from_dict(cls, d: dict) -> StudySpec:
        """The spec of :meth:`to_dict` (a study's ``manifest.json``); not re-validated."""
        arm = Arm(**d["arm"], name="study arm")
        axes = tuple(Axis.from_dict(a) for a in d["axes"])
        dists = tuple(Distribution.from_dict(x) for x in d["distributions"])
        return cls(d["kind"], axes, dists, dict(d["fixed"]), d["samples"], d["seed"], arm, d["chunk_size"],
                   tuple(d["metrics"]), dict(d["response"]))


def _arm_dict(arm: Arm) -> dict:
    """The arm in a spec: the four numbers, and the tip, contact and damping when they are not the paper's
    (so that the identity of a study of the paper's boundary does not change)."""
    d = {k: getattr(arm, k) for k in ARM_PARAMS}
    extra = {k: getattr(arm, k) for k in TIP_PARAMS + ("damping",)}
    if any(v != getattr(PAPER_ARM, k) for k, v in extra.items()):
        d.update(extra)
    return d


def _complete_columns(cols: dict, fixed: dict, arm: Arm, n: int) -> dict:
    out = {}
    for name in COLUMNS:
        if name in cols:
            out[name] = np.asarray(cols[name], dtype=float)
        elif name in fixed:
            out[name] = np.full(n, float(fixed[name]))
        elif name in ARM_PARAMS or name in TIP_PARAMS or (name == "damping" and arm.damping):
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
              max_points: int = int(SAMPLES_RANGE.hi)) -> StudySpec:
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
        Extra metrics (see :func:`flexarm.study.metrics.register_metric`), e.g. ``("response",)``.
    """
    if kind not in ("grid", "montecarlo"):
        raise InputError(f"kind must be 'grid' or 'montecarlo', got {kind!r}")
    if not isinstance(arm, Arm):
        raise InputError(f"arm must be a flexarm.Arm, got {type(arm).__name__}")
    axes, fx = [], {}
    for name, v in (fixed or {}).items():
        c = canonical_name(name)
        fx[c] = float(check_axis(Axis(c, (parse_finite(c, v),), "list")).values[0])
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
        samples_ = SAMPLES_RANGE.with_hi(max_points).check("samples", samples)
        seed_ = SEED_RANGE.check("seed", seed)
        n = samples_
    if n > max_points:
        raise InputError(f"the study has {n} points, more than the limit {max_points} ({SAMPLES_RANGE.why})")
    cs = _default_chunk_size(n) if chunk_size is None else CHUNK_SIZE_RANGE.check("chunk_size", chunk_size)
    mets = tuple(dict.fromkeys(str(m) for m in metrics))
    for m in mets:
        if m not in METRICS:
            raise InputError(f"unknown metric {m!r} (available: {', '.join(METRICS) or 'none'})")
    resp = dict(response or {})
    spec = StudySpec(kind, tuple(axes), tuple(dists), fx, samples_, seed_, arm, cs, mets, resp)
    _check_points(spec)
    if np.any(spec.points()["contact_law"] != 0) and not {"response", "contact"} & set(mets):
        raise InputError("contact_law sets the contact of the simulation metrics; add metrics response or contact "
                         "(the exact metrics are those of the linear, bilateral loop)", "contact_law")
    for m in mets:
        METRICS[m].check(spec)
    return spec


def _check_sampled(cols: dict) -> None:
    """Points of a digital controller: its model (G_yu, damping, delay) and the limit only with a sample rate."""
    from ..model.sampling import MAX_DELAY_SAMPLES

    fs = cols["sample_rate"]
    on = fs > 0
    checks = [(~on & (cols["torque_limit"] > 0), "torque_limit needs sample_rate > 0 (a limit of the digital "
               "controller)"),
              (on & ((cols["delta_inertia"] != 0) | (cols["g_lambda"] != 1) | (cols["g_shear"] != 1)),
               "a sampled point models k, k_I, the arm, damping, its computation delay and torque limit, not "
               "delta_inertia or sensor gains"),
              (on & (cols["delay"] * fs > MAX_DELAY_SAMPLES), f"the computation delay must be <= "
               f"{MAX_DELAY_SAMPLES} sample periods")]
    for bad, why in checks:
        idx = np.flatnonzero(bad)
        if idx.size:
            i = int(idx[0])
            raise InputError(f"point {i} (sample_rate = {fs[i]:g} Hz, {idx.size} point(s)): {why}")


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
    real = ((cols["tip_inertia"] > 0) | np.isfinite(cols["contact_stiffness"]))
    errs = ((cols["delta_inertia"] != 0) | (cols["g_lambda"] != 1) | (cols["g_shear"] != 1) | (cols["delay"] != 0))
    bad = np.flatnonzero(real & errs)
    if bad.size:
        i = int(bad[0])
        raise InputError(f"point {i}: implementation errors (delta_inertia, g_lambda, g_shear, delay) are modelled on "
                         "the paper's boundary only, not with a tip rotary inertia or a compliant contact "
                         f"({bad.size} point(s))")
    bad = np.flatnonzero(cols["contact_stiffness"] == 0)
    if bad.size:
        raise InputError(f"contact_stiffness = 0 at point {int(bad[0])}: the force loop needs a contact spring K > 0")
    dI, Ih = cols["delta_inertia"], cols["hub_inertia"]
    bad = np.flatnonzero(~(dI <= Ih))
    if bad.size:
        i = int(bad[0])
        raise InputError(f"delta_inertia = {dI[i]:g} kg m^2 exceeds I_h = {Ih[i]:g} at point {i} ({bad.size} "
                         "point(s)): the estimate I_h_hat = I_h - delta_inertia must be >= 0")
    k, gl, gs = cols["k"], cols["g_lambda"], cols["g_shear"]
    g = (1.0 - k) * gs + k * gl
    from ..control.robust import MAX_KI_DELAY

    T = np.sqrt(cols["rho"] * cols["length"] ** 4 / cols["EI"])
    kt = cols["ki"] * np.abs(g) * cols["delay"] / T
    _check_sampled(cols)
    kt = np.where(cols["sample_rate"] > 0, 0.0, kt)   # a sampled loop's delay is its computation delay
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
        data = read_toml(p, "spec file")
        if arm is None and isinstance(data.get("arm"), dict):
            from ..model.arm import load_arm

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


#: bytes per point of a study held in memory (the parameter table, the results, the manifest's values)
STUDY_BYTES_PER_POINT = 400.0
#: seconds per point of a batched study beyond the continuation in k_I (the batch's Newton and tail bounds, the
#: table, the chunk's Parquet; measured 0.15 ms for a 100 x 100 grid, 0.17 ms for the 10,000-sample Monte Carlo
#: with damping and an inertia error, 0.32 ms for undamped inertia errors)
STUDY_SECONDS_PER_POINT = 1e-3
#: seconds per point evaluated alone -- a digital controller, a real arm -- beyond its own estimate
#: (the point's plant and verdicts; measured 0.04-0.09 s per point)
STUDY_SECONDS_PER_ALONE_POINT = 0.1
#: seconds per point with a loop delay beyond its continuation in k_I, by how the batch solves it (measured in
#: 100-point Monte Carlo studies of delays, k_I = 7.533):
#: without an inertia error or damping and with ``k_I g tau_d/T <= DELAY_RETARDED_GAIN``, the closed-form count and
#: the proven tail enclosures (0.6 ms a point for delays 0.1-2 ms);
STUDY_SECONDS_PER_LAMBERT_POINT = 0.002
#: with an inertia error or damping, the search box's count and thousands of tail modes, or one by one (43 ms a
#: point for delays 0.1-1 ms and an inertia error ratio ~ N(0, 0.001); 14 ms with damping zeta_1 = 2e-3);
STUDY_SECONDS_PER_DELAY_POINT = 0.06
#: above DELAY_RETARDED_GAIN a retarded root may be in the search box: the one-by-one region search (97 ms a point
#: for delays 3-5 ms, 202 ms with an inertia error)
STUDY_SECONDS_PER_RETARDED_POINT = 0.3
DELAY_RETARDED_GAIN = 0.1  # k_I g tau_d/T (the first retarded pair enters the box near 0.13)
#: the loop gain up to which a batch's continuation costs no more than its per-point overhead (measured: a
#: 100 x 100 grid with k_I up to 20 at 0.15 ms a point)
BATCH_FREE_GAIN = 20.0


def _point_cost(cols, i, nominal) -> tuple:
    """Estimated ``(seconds, bytes)`` of point ``i`` of a study (as :func:`flexarm.study.metrics.evaluate_points`
    solves it; the bytes those of its stability degree)."""
    from ..control.cost import sampled_poles_cost, stability_degree_cost
    from ..model.sampling import SampleHold
    from .metrics import _arm_of

    k = float(cols["k"][i])
    g = (1.0 - k) * cols["g_shear"][i] + k * cols["g_lambda"][i]
    ki = float(min(max(cols["ki"][i] * g, 1e-6), 1e6))
    point = {name: float(cols[name][i]) for name in cols}
    arm = _arm_of(point)
    sd = stability_degree_cost(k, ki)
    if point.get("sample_rate", 0.0) > 0:  # a digital controller: the sampled loop, point by point
        hold = SampleHold(point["sample_rate"], "average", point["delay"])
        c = sampled_poles_cost(k, hold, damping=point["damping"], arm=arm, certify=False)
        return c.seconds + STUDY_SECONDS_PER_ALONE_POINT, max(c.bytes, sd.bytes)
    if not arm.rigid_contact or arm.tip_inertia > 0:  # a real arm: its general engine, point by point
        return stability_degree_cost(k, ki, arm=arm).seconds + STUDY_SECONDS_PER_ALONE_POINT, sd.bytes
    if point["delay"] > 0 and ki * point["delay"] / arm.T > DELAY_RETARDED_GAIN:  # alone, the region search
        return sd.seconds + STUDY_SECONDS_PER_RETARDED_POINT, sd.bytes
    # batched: the continuation in k_I beyond what the batch absorbs (three times for a perturbed plant)
    extra = sd.seconds - stability_degree_cost(k, min(ki, BATCH_FREE_GAIN)).seconds
    if point["delay"] > 0:  # a loop delay: thousands of modes to its Lambert limit
        plain = point["delta_inertia"] == 0 and point["damping"] == 0
        return max(extra, 0.0) * 3.0 + (STUDY_SECONDS_PER_LAMBERT_POINT if plain else STUDY_SECONDS_PER_DELAY_POINT), \
            sd.bytes
    return max(extra, 0.0) * (1.0 if nominal else 3.0) + STUDY_SECONDS_PER_POINT, sd.bytes


def estimate_cost(spec: StudySpec, *, workers: int = 1):
    """Estimated cost of running ``spec`` on ``workers`` cores: a :class:`flexarm.budget.Cost` (wall seconds).

    As :func:`flexarm.study.metrics.evaluate_points` solves them: the points of the paper's boundary without
    a digital controller are solved in batches, each at :data:`STUDY_SECONDS_PER_POINT` plus its
    continuation in k_I beyond :data:`BATCH_FREE_GAIN` (:func:`flexarm.control.cost.stability_degree_cost`;
    three times that under implementation errors); a point with a digital controller
    (:func:`flexarm.control.cost.sampled_poles_cost`) or on a real arm is solved alone, at its own estimate plus
    :data:`STUDY_SECONDS_PER_ALONE_POINT`; a point with a delay at its continuation beyond the batch's plus
    :data:`STUDY_SECONDS_PER_LAMBERT_POINT` (no inertia error or damping: the closed-form count and tail
    enclosures), :data:`STUDY_SECONDS_PER_DELAY_POINT` (its search box and thousands of tail modes) or, above
    ``k_I g tau_d/T = DELAY_RETARDED_GAIN`` where a retarded root may be in its search box,
    :data:`STUDY_SECONDS_PER_RETARDED_POINT` (alone, with the region search). The response metric adds one
    simulation per point (:func:`flexarm.simulate.cost.simulation_cost`). The cost is estimated on up to 64
    points spread over the study and scaled to all of them.
    """
    from ..budget import Cost
    from ..simulate.cost import simulation_cost

    cols = spec.points()
    n = spec.n_points
    idx = np.unique(np.linspace(0, n - 1, min(n, 64)).astype(int))
    nominal = ((cols["delta_inertia"] == 0) & (cols["g_lambda"] == 1) & (cols["g_shear"] == 1)
               & (cols["delay"] == 0) & (cols["damping"] == 0))
    per, peak = [], 0.0
    for i in idx:
        sec, size = _point_cost(cols, i, bool(nominal[i]))
        per.append(sec)
        peak = max(peak, size)
    seconds = float(np.mean(per)) * n if per else 0.0
    for metric in ("response", "contact"):
        if metric not in spec.metrics:
            continue
        opts = spec.response
        engine = opts.get("engine") or "modal"
        uni = int(np.sum(cols["contact_law"][idx] == 1)) if len(idx) else 0
        for law, count in (("bilateral", len(idx) - uni), ("unilateral", uni)):
            if count == 0:
                continue
            sim = simulation_cost("fem" if engine == "fe" else "modal", modes=int(opts.get("modes", 128)),
                                  elements=int(opts.get("elements", 16)), samples=int(opts.get("samples", 2001)),
                                  estimate_error=False, contact=law)
            seconds += sim.seconds * n * count / max(len(idx), 1)
            peak = max(peak, sim.bytes)
    workers = max(int(workers), 1)
    what = f"{n} points on {workers} worker{'s' if workers > 1 else ''}"
    return Cost(seconds / workers, STUDY_BYTES_PER_POINT * n + peak * workers, what)
