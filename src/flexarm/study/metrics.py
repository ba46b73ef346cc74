r"""The metrics of one study point: the exact stability verdicts and, optionally, step-response metrics.

:func:`evaluate_point` gives the exact metrics :data:`BASE_METRICS` of a point (``minimum_phase,
passive, stability_degree, stable, ...``): without implementation errors from G_yu (Eq. 20), the
numbers of ``flexarm closedloop``; otherwise from :class:`flexarm.control.robust.RobustPlant`. ``stable``
means stability degree > 0 (exponentially stable). Extra metrics are :class:`Metric` objects in the
registry :data:`METRICS` (:func:`register_metric`); the built-in ``response`` metric simulates the
response to the reference of Eq. (31) with an engine of :mod:`flexarm.simulate` and reduces it with
:func:`step_metrics` (overshoot, settling time, peak torque; not the report's
:func:`flexarm.simulate.metrics.step_metrics`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model.arm import Arm
from ..validation import InputError, check_count, check_finite

__all__ = ["BASE_METRICS", "ERROR_COLUMN", "METRICS", "Metric", "evaluate_point", "evaluate_points", "metric_columns",
           "register_metric", "step_metrics"]

#: the exact metrics of every point, in the table's column order
BASE_METRICS = ("minimum_phase", "passive", "stability_degree", "stability_degree_per_s", "stable", "attained",
                "limited_by", "k_eff", "gain", "T")
#: the last column of a result table: why a point failed ("" for the points that did not)
ERROR_COLUMN = "error"


@dataclass(frozen=True)
class Metric:
    """A pluggable metric: ``compute(point, options) -> dict`` of the ``columns``; ``check(spec)`` before work."""

    name: str
    columns: tuple
    compute: object
    check: object = lambda spec: None
    description: str = ""


#: the extra metrics a study can ask for, by name (:func:`register_metric`)
METRICS: dict[str, Metric] = {}


def register_metric(metric: Metric) -> None:
    """Make an extra metric available to studies (``metrics=(name,)``)."""
    METRICS[metric.name] = metric


def _arm_of(point: dict) -> Arm:
    return Arm(point["rho"], point["length"], point["EI"], point["hub_inertia"], name="study point",
               tip_mass=point.get("tip_mass", 0.0), tip_inertia=point.get("tip_inertia", 0.0),
               contact_stiffness=point.get("contact_stiffness", float("inf")),
               contact_damping=point.get("contact_damping", 0.0))


def _is_nominal(point: dict) -> bool:
    return (point["delta_inertia"] == 0 and point["g_lambda"] == 1 and point["g_shear"] == 1
            and point["delay"] == 0 and point["damping"] == 0 and point.get("sample_rate", 0.0) == 0)


def _sampled_point(point: dict, arm: Arm) -> dict:
    """The base metrics of a point with a digital controller: the exact sampled loop (average sampler, backward
    Euler; :func:`flexarm.control.sampled.sampled_poles`). ``stability_degree = -ln(rho)/h`` (1/T); ``stable``:
    spectral radius < 1 on a damped arm (an undamped arm's sampled loop is never stable)."""
    from ..control.regime import k_regime
    from ..control.sampled import sampled_poles
    from ..model.sampling import SampleHold

    k, ki = float(point["k"]), float(point["ki"])
    mp, passive, _ = k_regime(k)
    r = sampled_poles(k, ki, SampleHold(float(point["sample_rate"]), "average", float(point["delay"])),
                      damping=float(point["damping"]), arm=arm, certify=False)
    return {"minimum_phase": bool(mp), "passive": bool(passive), "stability_degree": float(r.stability_degree),
            "stability_degree_per_s": float(r.per_second), "stable": bool(r.stable), "attained": True,
            "limited_by": str(r.limited_by), "k_eff": k, "gain": 1.0, "T": float(arm.T)}


def _real_arm_metrics(arm: Arm, point: dict, k: float, ki: float):
    """(minimum phase, passive, stability degree) of a real arm (tip rotary inertia, compliant contact).

    The verdicts are those of the undamped arm (:mod:`flexarm.analysis.realarms`: the passivity interval
    from the residues, the argument-principle minimum-phase verdict on ``|beta| < 20 pi``); the stability
    degree is the exact one of the (damped) arm.
    """
    from ..analysis.realarms import minimum_phase_verdict, passivity_interval
    from ..control.armplant import arm_plant
    from ..control.stability import stability_degree

    a = arm.replace(damping=float(point["damping"]))
    und = a.replace(damping=0.0, contact_damping=0.0)
    passive = passivity_interval(und, 200).contains(k)
    mp = minimum_phase_verdict(und, k, R=20.0 * math.pi + 0.7)["minimum_phase"]
    sd = stability_degree(arm_plant(k, a), ki, arm=a)
    return mp, passive, sd


def evaluate_point(point: dict, metrics=(), options: dict | None = None) -> dict:
    """The metrics of one point ``{name: value}`` (all :data:`~flexarm.study.params.COLUMNS`).

    Without implementation errors the plant is G_yu (Eq. 20) and the numbers
    are those of :func:`flexarm.control.closed_loop_poles` (``flexarm
    closedloop``); otherwise :class:`flexarm.control.robust.RobustPlant`.
    """
    from ..control.regime import k_regime
    from ..control.robust import RobustPlant, robust_stability_degree
    from ..control.stability import stability_degree

    arm = _arm_of(point)
    k, ki = float(point["k"]), float(point["ki"])
    if point.get("sample_rate", 0.0) > 0:
        out = _sampled_point(point, arm)
        for m in metrics:
            out.update(METRICS[m].compute(point, dict((options or {}).get(m, {}))))
        return out
    if not arm.rigid_contact or arm.tip_inertia > 0:  # a real arm (its implementation errors are refused by the spec)
        mp, passive, sd = _real_arm_metrics(arm, point, k, ki)
        ke, g = k, 1.0
    elif _is_nominal(point):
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
        out.update(METRICS[m].compute(point, dict((options or {}).get(m, {}))))
    return out


def evaluate_points(columns: dict, metrics=(), options: dict | None = None, *, group=None) -> list:
    """The metrics of many points at once: ``[evaluate_point(point_i, ...)]`` for the columns given.

    The exact metrics of all points are computed together -- G_yu points by
    :func:`flexarm.control.stability.stability_degrees` (rows of one k continued in k_I from their
    neighbour), perturbed plants by :func:`flexarm.control.robustbatch.robust_stability_degrees` --
    with the numbers of :func:`evaluate_point` (to rounding). Points with a digital controller or on a
    real arm, and the extra metrics, are evaluated point by point. Raises what a point raises
    (:func:`flexarm.study.runner.run_chunks` then evaluates the points alone, to record the failing one).

    Parameters
    ----------
    columns : dict
        ``{name: array}`` of all :data:`~flexarm.study.params.COLUMNS`, one entry per point.
    group : array_like, optional
        Per point (a study's chunk): points are continued from neighbours of their group only, so a
        group's numbers do not depend on the other points of the batch.
    """
    from ..control.regime import K_MINIMUM_PHASE, K_PASSIVE
    from ..control.robust import RobustPlant
    from ..control.robustbatch import robust_stability_degrees
    from ..control.stability import stability_degrees

    names = list(columns)
    n = len(columns[names[0]]) if names else 0
    points = [{name: float(columns[name][i]) for name in names} for i in range(n)]
    out: list = [None] * n
    arms = [_arm_of(p) for p in points]
    # a digital controller or a real arm: point by point (their engines are not batched)
    alone = [i for i, p in enumerate(points) if p.get("sample_rate", 0.0) > 0 or not arms[i].rigid_contact
             or arms[i].tip_inertia > 0]
    single = set(alone)
    batched = [i for i in range(n) if i not in single]
    nominal = [i for i in batched if _is_nominal(points[i])]
    other = [i for i in batched if not _is_nominal(points[i])]
    for i in alone:
        out[i] = evaluate_point(points[i], (), options)
    if nominal:
        ii = np.array(nominal)
        k = np.array([points[i]["k"] for i in ii])
        ki = np.array([points[i]["ki"] for i in ii])
        sd = stability_degrees(k, ki, length=np.array([arms[i].length for i in ii]),
                               T=np.array([arms[i].T for i in ii]), certify=False,
                               group=None if group is None else np.asarray(group)[ii])
        for j, i in enumerate(ii):
            kk = float(k[j])
            out[i] = {"minimum_phase": bool(kk <= K_MINIMUM_PHASE), "passive": bool(kk <= K_PASSIVE),
                      "stability_degree": float(sd.value[j]), "stability_degree_per_s": float(sd.per_second[j]),
                      "stable": bool(sd.value[j] > 0), "attained": bool(sd.attained[j]),
                      "limited_by": str(sd.limited_by[j]), "k_eff": kk, "gain": 1.0, "T": float(arms[i].T)}
    if other:
        plants = [RobustPlant(points[i]["k"], arms[i], points[i]["delta_inertia"], points[i]["g_lambda"],
                              points[i]["g_shear"], points[i]["delay"], points[i]["damping"]) for i in other]
        sds = robust_stability_degrees(plants, np.array([points[i]["ki"] for i in other]),
                                       group=None if group is None else np.asarray(group)[np.array(other)])
        for i, plant, s in zip(other, plants, sds, strict=True):
            out[i] = {"minimum_phase": bool(plant.minimum_phase), "passive": bool(plant.passive),
                      "stability_degree": float(s.value), "stability_degree_per_s": float(s.per_second),
                      "stable": bool(s.value > 0), "attained": bool(s.attained), "limited_by": str(s.limited_by),
                      "k_eff": float(plant.k_eff), "gain": float(plant.gain), "T": float(arms[i].T)}
    for i, p in enumerate(points):
        for m in metrics:
            out[i].update(METRICS[m].compute(p, dict((options or {}).get(m, {}))))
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
    from ..simulate.fem import simulate_fem

    t, yd, step = _reference(opts)
    r = simulate_fem(_arm_of(point), float(point["k"]), float(point["ki"]), t, yd,
                     elements=int(opts.get("elements", 16)), residual_inertia=float(point["delta_inertia"]),
                     estimate_error=False)
    return r["t"], r["lambda"], r["tau"], step


def _engine_modal(point, opts):
    """The modal engine (``flexarm.simulate.simulate(method="modal")``).

    Sensor gain errors are exact through ``G = g G_yu(k')``: the loop ``u = (k_I l/s)(y_d - g y(k'))``
    is the loop of ``(k', k_I g)`` with the reference ``y_d/g`` (so lambda settles at ``step/g``).
    """
    from .. import simulate as sim
    from ..control.robust import effective_weight

    ke, g = effective_weight(point["k"], point["g_lambda"], point["g_shear"])
    t, yd, step = _reference(opts)
    kw = {}
    if point.get("sample_rate", 0.0) > 0:   # the digital controller (average sampler, conditional integration)
        lim = float(point["torque_limit"])
        kw = {"controller": sim.SampledController(float(point["sample_rate"]), delay=float(point["delay"]),
                                                  torque_limit=lim if lim > 0 else None),
              "damping": float(point["damping"])}
    r = sim.simulate(ke, float(point["ki"]) * g, float(t[-1]), arm=_arm_of(point), reference=(t, yd / g),
                     method="modal", modes=int(opts.get("modes", 128)), t=t, estimate_error=False, **kw)
    return r.t, r.lam, r.tau, step / g


def _response_engines() -> dict:
    """Available engines: ``fe`` (flexarm.simulate.fem) and ``modal`` (flexarm.simulate.simulate)."""
    out = {}
    try:
        import flexarm.simulate.fem  # noqa: F401

        out["fe"] = _engine_fe
    except ImportError:  # pragma: no cover
        pass
    try:
        from .. import simulate as _sim
    except ImportError:  # pragma: no cover
        _sim = None
    if _sim is not None and callable(getattr(_sim, "simulate", None)):
        out["modal"] = _engine_modal
    return out


def _unilateral(point, opts):
    """The point's loop with a unilateral contact (:func:`flexarm.simulate.unilateral.simulate_unilateral`; engine
    ``fe`` -> the FE model with a switched contact element, ``modal`` -> mode switching; ``elements``, default 16)."""
    from ..simulate.unilateral import simulate_unilateral

    t, yd, step = _reference(opts)
    engine = "fem" if opts.get("engine") == "fe" else "modal"
    r = simulate_unilateral(_arm_of(point).replace(damping=float(point["damping"])), float(point["k"]),
                            float(point["ki"]), t, yd, engine=engine, elements=int(opts.get("elements", 16)))
    return r, step


def _response_compute(point, opts):
    if point.get("contact_law", 0.0) == 1.0:
        r, step = _unilateral(point, opts)
        return step_metrics(r["t"], r["lambda"], r["tau"], target=step)
    engines = _response_engines()
    name = opts.get("engine") or ("modal" if "modal" in engines else "fe")
    t, lam, tau, step = engines[name](point, opts)
    return step_metrics(t, lam, tau, target=step)


def _contact_compute(point, opts):
    """Separations (count), time separated [s], largest gap [m], largest impact velocity [m/s] and the smallest
    contact force [N] under the point's contact law (bilateral: no separation; min lambda may be < 0)."""
    if point.get("contact_law", 0.0) == 1.0:
        r, _ = _unilateral(point, opts)
        i = r["info"]
        v = i["impact_velocities"]
        return {"separations": float(i["separations"]), "time_separated": i["time_separated"],
                "largest_gap": i["largest_gap"], "impact_velocity": max(v) if v else 0.0,
                "min_lambda": float(np.min(r["lambda"]))}
    engines = _response_engines()
    name = opts.get("engine") or ("modal" if "modal" in engines else "fe")
    _t, lam, _tau, _step = engines[name](point, opts)
    return {"separations": 0.0, "time_separated": 0.0, "largest_gap": 0.0, "impact_velocity": 0.0,
            "min_lambda": float(np.min(lam))}


def _check_contact_law(spec):
    """contact_law is 0 or 1; a unilateral point simulates the continuous loop of k, k_I and the arm (its damping)."""
    cols = spec.points()
    law = cols["contact_law"]
    if np.any((law != 0) & (law != 1)):
        bad = law[(law != 0) & (law != 1)][0]
        raise InputError(f"contact_law must be 0 (bilateral) or 1 (unilateral), got {bad:g}")
    uni = law == 1
    for p, ok in (("sample_rate", 0.0), ("delay", 0.0), ("delta_inertia", 0.0), ("g_lambda", 1.0), ("g_shear", 1.0)):
        if np.any(uni & (cols[p] != ok)):
            raise InputError("a unilateral point (contact_law = 1) simulates the continuous loop of k, k_I and the "
                             f"arm, not {p}")


def _contact_metric_check(spec):
    _check_contact_law(spec)
    if np.any(spec.points()["contact_law"] == 0):
        _response_check(spec)


def _response_check(spec):
    """The options of the response metric and the engine's model, checked on the whole spec (a StudySpec)."""
    engines = _response_engines()
    if not engines:
        raise InputError("the response metric needs flexarm.simulate (not importable)")
    opts = dict(spec.response)
    extra = set(opts) - {"engine", "t_end", "samples", "elements", "modes", "step", "reference"}
    if extra:
        raise InputError(f"[sweep.response]: unknown option(s) {', '.join(sorted(extra))} "
                         "(allowed: engine, t_end, samples, elements, modes, step, reference)")
    _check_contact_law(spec)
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
        cont = (cols["sample_rate"] == 0) & (cols["contact_law"] == 0)
        for p in ("delta_inertia", "delay", "damping"):
            if np.any((cols[p] != 0) & (cont | (p == "delta_inertia"))):
                raise InputError(f"the modal response engine simulates the loop without {p} (sensor gains are "
                                 "exact); use engine = 'fe' for delta_inertia")
    if name == "fe":
        cols = {key: v[spec.points()["contact_law"] == 0] for key, v in spec.points().items()}
        if np.any(cols["sample_rate"] != 0):
            raise InputError("the fe response engine simulates the continuous loop; use engine = 'modal' with "
                             "sample_rate")
        for p in ("g_lambda", "g_shear"):
            if np.any(cols[p] != 1):
                raise InputError(f"the fe response engine models k, ki, the arm and delta_inertia only, not {p}")
        for p in ("delay", "damping"):
            if np.any(cols[p] != 0):
                raise InputError(f"the fe response engine models k, ki, the arm and delta_inertia only, not {p}")


register_metric(Metric("response", ("overshoot", "settling_time", "peak_torque"), _response_compute, _response_check,
                       "response to y_d = 1 - exp(-10 t) N (Eq. 31) from rest: overshoot (fraction), 2% settling "
                       "time [s], peak |tau| [N m]"))


register_metric(Metric("contact", ("separations", "time_separated", "largest_gap", "impact_velocity", "min_lambda"),
                       _contact_compute, _contact_metric_check,
                       "contact under the point's contact_law (Eq. 31 from rest): separations, time separated [s], "
                       "largest gap [m], largest impact velocity [m/s], min lambda [N]"))


def metric_columns(metrics) -> tuple:
    """The metric columns of a result table: :data:`BASE_METRICS`, those of each extra metric, :data:`ERROR_COLUMN`."""
    cols = list(BASE_METRICS)
    for m in metrics:
        cols += list(METRICS[m].columns)
    return tuple(cols) + (ERROR_COLUMN,)
