r"""The simulation layer: the closed loop in time, with modal, product and finite-element engines.

One entry point, :func:`simulate`, behind which three engines compute the same case:

``"modal"`` (default)
    Exact Mittag-Leffler residues of the transfer functions, N modes, closed with the
    integral controller of Eq. (28) and propagated exactly mode by mode
    (:mod:`~flexarm.simulate.modal`, :mod:`~flexarm.simulate.engine`).
``"product"``
    The paper's N-pair truncated products (Eq. 25 and its companions), same exact
    propagation (:mod:`~flexarm.simulate.product`).
``"fem"``
    Cubic Hermite finite elements of Eqs. (1)-(5) (:mod:`flexarm.simulate.fem`), an
    independent check that does not use the transfer functions.

Beyond the paper's loop: a digital controller (``controller=SampledController(...)``: sample and hold,
delay, torque limit, noise; :mod:`~flexarm.simulate.sampled`) and a surface that only pushes
(``contact="unilateral"``: the tip lifts off and lands; :mod:`~flexarm.simulate.unilateral`).

>>> from flexarm.simulate import simulate
>>> r = simulate(0.4, 7.533, 2.0, modes=32, estimate_error=False)
>>> round(float(r.lam[-1]), 4), round(float(r.theta[-1]), 5)
(1.0, 0.04439)

The conventions (dimensionless time ``t/T``, ``u = EI v_xx(0,t)``, the controller
``u(t) = (k_I l/T) int (y_d - y) dt``) and the derivations are in ``docs/simulation.md``.

What it may import: :mod:`flexarm.model` and the shared modules (:mod:`flexarm.validation`,
:mod:`flexarm.fileio`, :mod:`flexarm.paper`). It is independent of :mod:`flexarm.control` (the same
layer) and of everything above (``pyproject.toml``'s import-linter contracts).
"""

from __future__ import annotations

import math

import numpy as np

from ..model.arm import PAPER_ARM, Arm
from ..model.static import static_solution
from ..ranges import (
    ANGLE_RANGE,
    DT_RANGE,
    ELEMENTS_RANGE,
    FORCE_RANGE,
    MAX_SAMPLES,
    MODES_RANGE,
    MOMENT_RANGE,
    PENALTY_RANGE,
    REAL_ARM_RANGES,
    SIM_KI_RANGE,
    T_END_RANGE,
)
from ..validation import KI_RANGE, InputError, NotFiniteError, check_finite, check_k
from . import sampled as _sampled
from .cost import preload_cost, simulation_cost
from .engine import closed_loop_response
from .initial import READINGS, InitialState, modal_initial
from .metrics import contact_check, peak, step_metrics
from .modal import modal_plant
from .product import product_plant
from .reference import (
    FunctionReference,
    Reference,
    SampledReference,
    as_reference,
    constant,
    exponential,
    expression,
    from_csv,
    ramp,
    samples,
    sinusoid,
    step,
)
from .result import CSV_COLUMNS, SIGNALS, SimulationResult
from .sampled import SampledController
from .unilateral import CONTACT_LAWS
from .unilateral import ENGINES as ENGINES_UNILATERAL

__all__ = [
    "CONTACT_LAWS",
    "CSV_COLUMNS",
    "InitialState",
    "METHODS",
    "READINGS",
    "Reference",
    "SIGNALS",
    "SampledController",
    "SimulationResult",
    "as_reference",
    "constant",
    "exponential",
    "expression",
    "from_csv",
    "preload_cost",
    "ramp",
    "samples",
    "simulate",
    "simulation_cost",
    "sinusoid",
    "step",
    "time_grid",
]

METHODS = ("modal", "product", "fem")
MAX_MODES = int(MODES_RANGE.hi)
_ESTIMATED = ("lambda", "y", "u", "tau", "theta", "shear", "theta_dot", "theta_ddot")


def time_grid(t_end, dt=None) -> np.ndarray:
    """Output times 0..t_end [s] with step <= dt (default min(1 ms, t_end/1000)), t_end included."""
    t_end = T_END_RANGE.check("t_end", t_end)
    default_dt = dt is None
    if default_dt:
        dt = min(1e-3, t_end / 1000)
    dt = DT_RANGE.check("dt", dt)
    if dt > t_end:
        raise InputError(f"dt must be <= t_end = {t_end:g} s, got {dt:g}", "dt")
    ratio = t_end / dt
    if ratio + 1 > MAX_SAMPLES:
        if default_dt:  # the step was not given: the length is what to change (or give a step)
            raise InputError(f"t_end = {t_end:g} s gives {ratio:.3g} samples at the default step dt = {dt:g} s, more "
                             f"than {MAX_SAMPLES}; shorten t_end or give a larger dt", "t_end")
        raise InputError(f"dt = {dt:g} s gives t_end/dt = {ratio:.3g} samples, more than {MAX_SAMPLES}; increase dt "
                         "or shorten t_end", "dt")
    n = math.ceil(ratio - 1e-9)
    return np.linspace(0.0, t_end, n + 1)


def _check_times(t):
    t = np.asarray(t, dtype=float).ravel()
    if t.size < 2 or not np.all(np.isfinite(t)):
        raise InputError("t must hold at least 2 finite times")
    if t[0] != 0.0:
        raise InputError(f"t must start at 0, got t[0] = {t[0]:g} s")
    if np.any(np.diff(t) <= 0):
        raise InputError("t must be strictly increasing")
    if t.size > MAX_SAMPLES:
        raise InputError(f"t has {t.size} samples, more than {MAX_SAMPLES}")
    return t


def _check_ki(ki, method):
    if method == "fem":
        return KI_RANGE.check("ki", ki)
    return SIM_KI_RANGE.check("ki", ki)


def _check_input(ref, times, name: str, rng) -> None:
    """Every sample of a reference/disturbance on the output grid finite and in ``rng``, before any work."""
    with np.errstate(all="ignore"):
        v = np.asarray(ref(times), dtype=float)
    bad = ~np.isfinite(v) | (v < rng.lo) | (v > rng.hi)
    if np.any(bad):
        i = int(np.argmax(bad))
        raise InputError(f"{name} is {v[i]:.4g} {rng.unit} at t = {times[i]:.6g} s, outside {rng.text()} "
                         f"{rng.unit} ({rng.why})", name)


def _on_grid(ref, dist, times):
    """Reference and disturbance sampled once on the output grid (every resolution sees the same signal), checked
    in their ranges before any work."""
    if isinstance(ref, FunctionReference):
        ref = ref.sampled(times)
    if isinstance(dist, FunctionReference):
        dist = dist.sampled(times)
    _check_input(ref, times, "reference", FORCE_RANGE)
    if dist is not None:
        _check_input(dist, times, "disturbance", MOMENT_RANGE)
    return ref, dist


def _check_output(res, method: str, ki: float) -> None:
    """A result that is not finite is an error naming the signal, when and why -- never data."""
    for key in ("lambda", "tau", "theta", "y", "u", "shear", "theta_dot", "theta_ddot", "vxx0"):
        v = np.asarray(res[key], dtype=float)
        ok = np.isfinite(v)
        if not np.all(ok):
            i = int(np.argmin(ok))
            t = float(res["t"][i])
            sd = res.get("info", {}).get("stability_degree")
            why = (f"the closed loop is unstable (growth rate {-sd:.4g} 1/s), so the response grows without bound"
                   if sd is not None and sd < 0 else "the response or its input grows beyond floating point")
            raise NotFiniteError(f"{key}(t) is not finite from t = {t:.6g} s ({method} engine): {why}; shorten "
                                 "--t-end or change the input", key)


def _positions(x, arm):
    if x is None:
        return None
    xs = np.atleast_1d(np.asarray(x, dtype=float))
    if xs.ndim != 1 or not np.all(np.isfinite(xs)) or np.any(xs < 0) or np.any(xs > arm.length):
        raise InputError(f"x must lie in [0, l] = [0, {arm.length:g}] m, got {x!r}")
    return xs


def _run_series(method, arm, k, ki, t, ref, dist, N, xs, opts, progress):
    """One modal/product run at N modes -> dict of signals."""
    if method == "modal":
        plant = modal_plant(arm, k, N, xs)
    else:
        plant = product_plant(arm, k, N)
    d0 = float(dist(np.zeros(1))[0]) if dist is not None else 0.0
    ini = modal_initial(arm, k, N, steady_lambda=opts["steady_lambda"], delta_theta=opts["delta_theta"],
                        reading=opts["perturbation"], initial=opts["initial"], d0=d0)
    res = closed_loop_response(plant, ki, t, ref, disturbance=dist, initial=ini,
                               tail_correction=opts["tail_correction"] and method == "modal", progress=progress)
    res["mismatch"] = ini.mismatch
    return res


def _run_sampled(arm, k, ki, t, ref, N, opts, progress):
    """One run of the sampled-data loop (:mod:`~flexarm.simulate.sampled`) with N modes -> dict of signals."""
    from .sampled import ModalHoldPlant, loop_monodromy, run_sampled

    ctrl = opts["controller"]
    plant = ModalHoldPlant(arm.replace(damping=0.0), k, N, opts["damping"])
    u0 = y0 = 0.0
    if opts["steady_lambda"] is not None:
        s = static_solution(opts["steady_lambda"], arm)
        u0, y0 = s.u, s.y(k)
    res = run_sampled(plant, ctrl, k, ki, t, ref, u0=u0, y0=y0, progress=progress)
    res["vxx0"] = res["u"] / arm.EI
    res["mismatch"] = 0.0
    res["extra"] = {"y_sample": res.pop("y_sample"), "u_integrator": res.pop("u_integrator")}
    standard = {"t", "lambda", "y", "y_d", "u", "tau", "theta", "shear", "theta_dot", "theta_ddot", "vxx0", "info"}
    for key in [k_ for k_ in res if k_ not in standard and k_ not in ("mismatch", "extra")]:
        res["extra"][key] = res.pop(key)   # further outputs of the plant (e.g. a contact state) as extra columns
    info = dict(res.pop("info"))
    if opts.get("monodromy", True) and N <= 400 and ki > 0:
        import dataclasses

        lin = dataclasses.replace(ctrl, torque_limit=None, noise_lambda=0.0, noise_shear=0.0)
        rho = float(np.max(np.abs(np.linalg.eigvals(loop_monodromy(plant, lin, k, ki)))))
        info["spectral_radius"] = rho
        info["stability_degree"] = -math.log(rho) * ctrl.rate
    res["info"] = info
    return res


def _run_fem(arm, k, ki, t, ref, dist, E, xs, opts):
    from .fem import simulate_fem

    if opts["initial"] is not None:
        raise InputError("the fem engine starts from rest, a steady state or the Fig. 6 perturbation only; "
                         "a custom initial state needs method 'modal'")
    steady, dth = opts["steady_lambda"], opts["delta_theta"]
    if dth != 0.0 and opts["perturbation"] == "bumpless":
        steady = (0.0 if steady is None else steady) + 3 * arm.EI * dth / arm.length**2
        dth = 0.0
    elif dth != 0.0 and opts["perturbation"] == "smooth":
        raise InputError("the fem engine implements the 'input-step' and 'bumpless' Fig. 6 readings, not 'smooth'")
    yd = ref(t)
    d = dist(t) if dist is not None else None
    # the error estimate (E/2, E/4) is made by simulate() itself, not by the engine
    out = simulate_fem(arm, k, ki, t, yd, elements=E, steady_lambda=steady, delta_theta=dth, disturbance=d,
                       residual_inertia=opts["residual_inertia"], x=xs, estimate_error=False)
    out = dict(out)
    if "theta_ddot" not in out:
        out["theta_ddot"] = (out["tau"] - out["u"]) / (arm.hub_inertia - opts["residual_inertia"])
    out["mismatch"] = -3 * arm.EI * dth / arm.length if dth != 0.0 else 0.0
    return out


def _estimate(runs, keys):
    """Per-signal change between resolutions: runs = [coarse, main, fine] (coarse may be None)."""
    coarse, main, fine = runs
    est = {}
    for key in keys:
        if key not in main or key not in fine:
            continue
        a, b = np.asarray(main[key]), np.asarray(fine[key])
        c1 = float(np.max(np.abs(a - b)))
        scale = float(np.max(np.abs(a))) or 1.0
        e = {"max_abs_change": c1, "relative": c1 / scale}
        if coarse is not None and key in coarse:
            c0 = float(np.max(np.abs(np.asarray(coarse[key]) - a)))
            tiny = 1e-12 * scale
            e["observed_order"] = (math.log2(c0 / c1) if c1 > tiny and c0 > tiny else None)
            e["converging"] = bool(c1 <= tiny or c1 < 0.7 * c0)
        est[key] = e
    return est


def simulate(k: float = 0.4, ki: float = 7.533, t_end: float = 2.0, *, arm: Arm = PAPER_ARM, reference=None,
             method: str = "modal", modes: int = 128, elements: int = 32, dt: float | None = None, t=None,
             steady_lambda: float | None = None, delta_theta: float = 0.0, perturbation: str = "input-step",
             initial: InitialState | None = None, disturbance=None, residual_inertia: float = 0.0, x=None,
             estimate_error: bool = True, tail_correction: bool = True, progress=None,
             controller: SampledController | None = None, damping: float | None = None,
             contact: str = "bilateral", penalty: float | None = None) -> SimulationResult:
    r"""Simulate the closed loop of Eq. (28) on the arm.

    Parameters
    ----------
    k : float
        Output weight of Eq. (18), k < 1 (paper: 0.4).
    ki : float
        Integral gain k_I of Eq. (28) (paper: 7.533); ``u(t) = (k_I l/T) int (y_d - y) dt``.
        0 gives the open loop (modal/product only).
    t_end : float
        Final time [s] (> 0).
    arm : Arm
    reference : number, str, Reference or (t, y), optional
        y_d(t) [N]: a formula in t (``"1 - exp(-10*t)"``), a CSV file name, samples, or a
        :class:`Reference`. Default: Eq. (31), ``1 - exp(-10 t)``; with ``steady_lambda``
        or ``delta_theta`` the constant steady force.
    method : {"modal", "product", "fem"}
    modes : int
        N modes (modal) or pole-zero pairs (product), 1..10000.
    elements : int
        Finite elements (fem).
    dt : float, optional
        Output step [s] (default min(1 ms, t_end/1000)); or give the times ``t`` directly.
    steady_lambda : float, optional
        Start from the closed-loop steady state with this contact force [N] instead of rest.
    delta_theta : float
        Fig. 6: initial joint-angle offset from the steady state [rad] (paper: -0.2).
    perturbation : {"input-step", "bumpless", "smooth"}
        How the offset is realised (``docs/simulation.md`` §6,
        :mod:`~flexarm.simulate.initial`); "input-step" carries the offset by the static shape of a root moment
        and leaves the integrator unchanged, which acts as a step of the input.
    initial : InitialState, optional
        Any initial beam shape, velocity and integrator state (modal/product).
    disturbance : number, str, Reference or (t, d), optional
        Additive input disturbance d(t) [N m] at the plant input (u = u_c + d).
    residual_inertia : float
        ``I_h - I_h_hat`` [kg m^2] (fem only; the transfer-function engines assume 0).
    x : array_like, optional
        Positions [m] for the deflection v(x, t) (modal, fem).
    estimate_error : bool
        Also run with 2N and N/2 modes (fem: E/2 and E/4 elements) and report the change
        per signal (:attr:`SimulationResult.error_estimate`).
    tail_correction : bool
        Static correction for the modes beyond N (modal).
    progress : callable, optional
        ``progress(fraction)`` while computing.
    controller : SampledController, optional
        A digital controller (sample rate, sampler, integrator, delay, torque limit with anti-windup,
        sensor noise; :mod:`~flexarm.simulate.sampled`) instead of the continuous Eq. (28); N damped modes,
        propagated exactly over each period (``method="modal"`` only; ``docs/sampled.md``).
    damping : float, optional
        Kelvin-Voigt damping of the sampled controller's plant, the damping ratio zeta_1 of the first
        pinned-pinned mode (0..0.05; with a ``controller`` only). Default: the arm's structural damping
        (``Arm.damping``, the arm file's ``[arm] damping``), which is also what the continuous engines use.
    contact : {"bilateral", "unilateral"}
        ``"bilateral"`` (the paper's model: the surface holds the tip, lambda may be negative) or
        ``"unilateral"``: the surface pushes and never pulls, the tip may separate, fly and hit it again
        (:mod:`~flexarm.simulate.unilateral`, ``docs/unilateral.md``; methods "modal" -- mode switching -- and
        "fem" on ``elements`` cubic elements; ``modes`` caps the modes per phase of the modal engine).
    penalty : float, optional
        Penalty stiffness [N/m] of a rigid surface under a unilateral contact, fem engine (default 1e6).

    Returns
    -------
    SimulationResult
    """
    if method not in METHODS:
        raise InputError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    if not isinstance(arm, Arm):
        raise InputError(f"arm must be a flexarm.Arm, got {type(arm).__name__}")
    if contact not in CONTACT_LAWS:
        raise InputError(f"contact must be one of {', '.join(CONTACT_LAWS)}, got {contact!r}", "contact")
    if penalty is not None:
        penalty = PENALTY_RANGE.check("penalty", penalty)
        if contact != "unilateral":
            raise InputError("penalty sets the regularised rigid surface of a unilateral contact", "penalty")
    if contact == "unilateral":
        return _simulate_unilateral(k, ki, t_end, arm=arm, reference=reference, method=method, modes=modes,
                                    elements=elements, dt=dt, t=t, steady_lambda=steady_lambda,
                                    delta_theta=delta_theta, initial=initial, disturbance=disturbance,
                                    residual_inertia=residual_inertia, x=x, estimate_error=estimate_error,
                                    controller=controller, damping=damping, penalty=penalty, progress=progress)
    k = check_k(k)
    ki = _check_ki(ki, method)
    times = _check_times(t) if t is not None else time_grid(t_end, dt)
    N = MODES_RANGE.check("modes", modes)
    E = ELEMENTS_RANGE.check("elements", elements)
    if perturbation not in READINGS:
        raise InputError(f"perturbation must be one of {', '.join(READINGS)}, got {perturbation!r}")
    dth = ANGLE_RANGE.check("delta_theta", delta_theta)
    dI = check_finite("residual_inertia", residual_inertia)
    if dI != 0.0 and method != "fem":
        raise InputError("residual_inertia is modelled by the fem engine only (the transfer-function engines "
                         "assume the control law cancels the hub inertia exactly)")
    if steady_lambda is not None:
        steady_lambda = FORCE_RANGE.check("steady_lambda", steady_lambda)
    damping = _check_sampled(controller, damping, method, ki, disturbance, dth, initial, x, dI, arm)
    xs = _positions(x, arm)
    custom = initial is not None or (dth != 0.0 and perturbation == "smooth")
    if not arm.uses_paper_model and method != "fem" and custom:
        raise InputError("for a real arm (tip body, compliant contact, damping) the modal engine starts from rest, a "
                         "steady state or the 'input-step'/'bumpless' Fig. 6 perturbation; use method 'fem'")
    if xs is not None and method == "product":
        raise InputError("v(x, t) is not available from the product engine (the paper gives no product form "
                         "for the deflection); use method 'modal'")
    if reference is None:
        if steady_lambda is None and dth == 0.0:
            ref = exponential(1.0, 10.0)
        else:
            ref = constant(1.0 if steady_lambda is None else steady_lambda)
    else:
        ref = as_reference(reference, name="reference")
    dist = None if disturbance is None else as_reference(disturbance, name="disturbance")
    if dth != 0.0 and steady_lambda is None and initial is None:
        steady_lambda = float(ref(np.zeros(1))[0])
    opts = {"steady_lambda": steady_lambda, "delta_theta": dth, "perturbation": perturbation, "initial": initial,
            "tail_correction": bool(tail_correction), "residual_inertia": dI, "controller": controller,
            "damping": damping}
    if controller is not None:
        work = controller.rate * float(times[-1]) * N * (3.5 if estimate_error else 1.0)
        if controller.rate * float(times[-1]) > _sampled.MAX_PERIODS or work > _sampled.MAX_WORK:
            raise InputError(f"{controller.rate:g} Hz over {float(times[-1]):g} s with {N} modes is "
                             f"{controller.rate * float(times[-1]):.3g} periods, {work:.3g} mode-periods: more than "
                             f"{_sampled.MAX_PERIODS:.0e} periods or {_sampled.MAX_WORK:.0e} mode-periods; lower the "
                             "rate, t_end or modes")
    ref, dist = _on_grid(ref, dist, times)

    weights = [1.0, 2.0, 0.5] if estimate_error else [1.0]
    total = sum(weights)
    done = [0.0]

    def sub(wt):
        if progress is None:
            return None
        return lambda f: progress(min(1.0, (done[0] + wt * f) / total))

    if controller is not None:
        main = _run_sampled(arm, k, ki, times, ref, N, opts, sub(1.0))
        done[0] += 1.0
        resolution = {"modes": N}
        runs = None
        if estimate_error:
            quiet = dict(opts, monodromy=False)
            fine = _run_sampled(arm, k, ki, times, ref, 2 * N, quiet, sub(2.0))
            done[0] += 2.0
            coarse = _run_sampled(arm, k, ki, times, ref, N // 2, quiet, sub(0.5)) if N >= 2 else None
            runs = [coarse, main, fine]
        cl_info = {"sampled": dict(main["info"], controller=controller.to_dict(), damping=damping)}
        if "stability_degree" in main["info"]:
            cl_info["stability_degree"] = main["info"]["stability_degree"]
    elif method == "fem":
        main = _run_fem(arm, k, ki, times, ref, dist, E, xs, opts)
        resolution = {"elements": E}
        runs = None
        if estimate_error and E >= 2:
            half = _run_fem(arm, k, ki, times, ref, dist, max(1, E // 2), xs, opts)
            quarter = _run_fem(arm, k, ki, times, ref, dist, E // 4, xs, opts) if E >= 4 else None
            runs = [quarter, half, main]  # change from E/2 to E estimates the error of E/2 -> conservative
        cl_info = dict(main.get("info", {}))
    else:
        main = _run_series(method, arm, k, ki, times, ref, dist, N, xs, opts, sub(1.0))
        done[0] += 1.0
        resolution = {"modes": N}
        runs = None
        if estimate_error:
            fine = _run_series(method, arm, k, ki, times, ref, dist, 2 * N, xs, opts, sub(2.0))
            done[0] += 2.0
            coarse = (_run_series(method, arm, k, ki, times, ref, dist, N // 2, xs, opts, sub(0.5))
                      if N >= 2 else None)
            runs = [coarse, main, fine]
        cl = main["modes"]
        slow = cl.p[np.argmax(cl.p.real)]
        cl_info = {"stability_degree": -float(np.max(cl.p.real)) / arm.T, "slowest_pole": complex(slow) / arm.T,
                   # a check that does not apply (one root: no separation) is None, not inf
                   "root_checks": {k_: ((float(v) if math.isfinite(v) else None)
                                        if isinstance(v, (float, np.floating)) else v)
                                   for k_, v in cl.checks.items()},
                   "closed_loop_modes": int(np.sum(cl.weight))}
    if progress is not None:
        progress(1.0)
    keys = _ESTIMATED + (("v",) if xs is not None else ())
    est = None
    if runs is not None:
        if method == "fem":
            est = _estimate([runs[0], runs[1], runs[2]], keys)
            for e in est.values():
                e["note"] = "change from E/2 to E elements"
        else:
            est = _estimate(runs, keys)
    lost_all = None
    if runs is not None:
        lost_all = [contact_check(r["t"], r["lambda"])["lost"] for r in runs if r is not None]
    res = _finish(method, arm, k, ki, ref, dist, main, resolution, est, cl_info, opts, xs, lost_all)
    _check_output({key: res[key] for key in ("t", "lambda", "tau", "theta", "y", "u", "shear", "theta_dot",
                                             "theta_ddot", "vxx0")} | {"info": res.info}, method, ki)
    return res


def _simulate_unilateral(k, ki, t_end, *, arm, reference, method, modes, elements, dt, t, steady_lambda,
                         delta_theta, initial, disturbance, residual_inertia, x, estimate_error, controller, damping,
                         penalty, progress):
    """:func:`simulate` with ``contact="unilateral"``: inputs checked first, then one or two switched runs."""
    from .unilateral import simulate_unilateral

    if method not in ENGINES_UNILATERAL:
        raise InputError(f"a unilateral contact is simulated with method 'modal' (mode switching) or 'fem', not "
                         f"{method!r}", "method")
    for name, bad in (("delta_theta", ANGLE_RANGE.check("delta_theta", delta_theta) != 0.0),
                      ("initial", initial is not None), ("x", x is not None),
                      ("residual_inertia", check_finite("residual_inertia", residual_inertia) != 0.0)):
        if bad:
            raise InputError(f"{name} is not supported with a unilateral contact (it starts from rest or a steady "
                             "state of contact)", name)
    k = check_k(k)
    ki = KI_RANGE.check("ki", ki)
    times = _check_times(t) if t is not None else time_grid(t_end, dt)
    N = MODES_RANGE.check("modes", modes)
    E = ELEMENTS_RANGE.check("elements", elements)
    if steady_lambda is not None:
        steady_lambda = FORCE_RANGE.check("steady_lambda", steady_lambda)
        if steady_lambda < 0:
            raise InputError(f"steady_lambda must be >= 0 with a unilateral contact, got {steady_lambda!r}",
                             "steady_lambda")
    if reference is None:
        ref = exponential(1.0, 10.0) if steady_lambda is None else constant(steady_lambda)
    else:
        ref = as_reference(reference, name="reference")
    dist = None if disturbance is None else as_reference(disturbance, name="disturbance")
    ref, dist = _on_grid(ref, dist, times)
    yd = ref(times)
    d = None if dist is None else dist(times)
    z = None
    if controller is not None:
        z = _check_sampled(controller, damping, "modal", ki, disturbance, 0.0, None, None, 0.0, arm)
        if controller.rate * float(times[-1]) > _sampled.MAX_PERIODS:
            raise InputError(f"{controller.rate:g} Hz over {float(times[-1]):g} s is more than "
                             f"{_sampled.MAX_PERIODS:.0e} periods; lower the rate or t_end")

    def run(E_):
        if controller is None:
            return simulate_unilateral(arm, k, ki, times, yd, engine=method, elements=E_, modes=N, penalty=penalty,
                                       steady_lambda=steady_lambda, disturbance=d)
        return _run_sampled_unilateral(arm.replace(damping=z), k, ki, times, ref, controller, method, E_, N, penalty,
                                       steady_lambda)

    main = run(E)
    est = None
    if estimate_error and E >= 2:
        half = run(E // 2)
        est = _estimate([None, half, main], _ESTIMATED)
        for e in est.values():
            e["note"] = "change from E/2 to E elements"
    if progress is not None:
        progress(1.0)
    main = dict(main)
    events = main.pop("events")
    uni = dict(main["info"])
    uni["events"] = events
    if est is not None:
        uni["separations_at_half_elements"] = half["info"]["separations"]
    main["extra"] = {"contact": main.pop("contact"), "gap": main.pop("gap"), **main.pop("extra_sampled", {})}
    main.pop("tip_deflection", None)
    cl_info = {"unilateral": uni, "energy": uni.get("energy")}
    if controller is not None:
        cl_info["sampled"] = dict(uni.pop("sampled"), controller=controller.to_dict(), damping=z)
    opts = {"steady_lambda": steady_lambda, "delta_theta": 0.0, "perturbation": "input-step", "initial": None,
            "tail_correction": False, "residual_inertia": 0.0, "controller": controller, "damping": z}
    res = _finish(method, arm, k, ki, ref, dist, main, {"elements": E, **({"modes": N} if method == "modal" else {})},
                  est, cl_info, opts, None)
    res.info["engine"] = uni["engine"]
    res.info["contact_law"] = "unilateral"
    if uni["separations"]:
        res.warnings.append(f"the tip separated {uni['separations']} times: at each landing lambda and tau are "
                            "impact forces whose samples depend on the mesh and the impact law (see error_estimate); "
                            "the flights, the gap, u and theta converge (docs/unilateral.md)")
    res.contact.update({key: uni[key] for key in ("separations", "time_separated", "largest_gap",
                                                  "impact_velocities", "separation_times", "contact_times",
                                                  "touch_times")})
    _check_output({key: res[key] for key in ("t", "lambda", "tau", "theta", "y", "u", "shear", "theta_dot",
                                             "theta_ddot", "vxx0")} | {"info": res.info}, method, ki)
    return res


def _run_sampled_unilateral(arm, k, ki, times, ref, controller, method, E, N, penalty, steady_lambda):
    """A sampled controller on the unilateral plant (:class:`~flexarm.simulate.unilateral.UnilateralHoldPlant`)."""
    from .sampled import run_sampled
    from .unilateral import UnilateralHoldPlant, summarise_events

    plant = UnilateralHoldPlant(arm, k, engine=method, elements=E, modes=N, penalty=penalty)
    u0 = y0 = 0.0
    if steady_lambda is not None:
        s = static_solution(steady_lambda, arm)
        u0, y0 = s.u, s.y(k)
    res = run_sampled(plant, controller, k, ki, times, ref, u0=u0, y0=y0)
    events = plant.sw.events
    info = {"engine": f"{method}, unilateral, sampled", "elements": E, "energy": None,
            "sampled": dict(res.pop("info")),
            **summarise_events(events, times, res["contact"], res["gap"])}
    info["largest_gap"] = max(info["largest_gap"], plant.sw.gmax * arm.length)
    res["vxx0"] = res["u"] / arm.EI
    res["events"] = events
    res["info"] = info
    res["extra_sampled"] = {"y_sample": res.pop("y_sample"), "u_integrator": res.pop("u_integrator")}
    return res


def _check_sampled(controller, damping, method, ki, disturbance, dth, initial, x, dI, arm):
    """The options of a sampled controller, checked before any work; returns its plant's damping zeta_1."""
    from .sampled import SampledController as _SC

    if controller is None:
        if damping is not None and REAL_ARM_RANGES["damping"].check("damping", damping) != arm.damping:
            raise InputError("damping= sets the plant of a sampled controller; the continuous engines use the arm's "
                             "structural damping (Arm(damping=...), the arm file's [arm] damping)", "damping")
        return arm.damping
    if not isinstance(controller, _SC):
        raise InputError(f"controller must be a flexarm.simulate.SampledController, got {type(controller).__name__}")
    z = arm.damping if damping is None else REAL_ARM_RANGES["damping"].check("damping", damping)
    if arm.damping and z != arm.damping:
        raise InputError(f"damping = {z:g} differs from the arm's structural damping {arm.damping:g}; give one",
                         "damping")
    if not arm.replace(damping=0.0).uses_paper_model:
        raise InputError("a sampled controller is simulated on the paper's boundary (rigid contact, no tip rotary "
                         f"inertia); this arm has {arm.describe_tip()}: use the continuous engines for it",
                         "controller")
    if method != "modal":
        raise InputError(f"a sampled controller is simulated with method 'modal' (N damped modes), not {method!r}")
    if controller.sampler == "point" and z == 0.0:
        raise InputError("point sampling of the undamped arm is not defined: the samples of y under a held u are "
                         "divergent series (docs/sampled.md Sec. 2); give damping > 0 or use the 'average' sampler")
    for name, bad in (("disturbance", disturbance is not None), ("delta_theta", dth != 0.0),
                      ("initial", initial is not None), ("x", x is not None), ("residual_inertia", dI != 0.0)):
        if bad:
            raise InputError(f"{name} is not supported with a sampled controller (it starts from rest or a steady "
                             "state, with the reference as its only input)")
    if ki <= 0:
        raise InputError(f"ki must be > 0 with a sampled controller, got {ki!r}")
    return z


def _finish(method, arm, k, ki, ref, dist, out, resolution, est, cl_info, opts, xs, lost_all=None):
    t = np.asarray(out["t"], dtype=float)
    sig = {key: np.asarray(out[key], dtype=float) for key in
           ("lambda", "y", "y_d", "u", "tau", "theta", "shear", "theta_dot", "theta_ddot", "vxx0")}
    warnings = []
    info = {"engine": method, **cl_info, "tail_correction": opts["tail_correction"] and method == "modal"
            and opts.get("controller") is None}
    ctrl = opts.get("controller")
    if ctrl is not None:
        info["engine"] = "modal, sampled"
        rho = cl_info.get("sampled", {}).get("spectral_radius")
        if rho is not None and rho >= 1.0:
            warnings.append(f"the sampled loop of this {resolution['modes']}-mode model is unstable: spectral radius "
                            f"{rho:.6f} per period (growth {math.log(rho) * ctrl.rate:.3g} 1/s)")
        if opts.get("damping", 0.0) == 0.0:
            warnings.append("undamped arm: every sampled loop is unstable through modes near and above the Nyquist "
                            "frequency (docs/sampled.md Sec. 4); this N-mode result depends on N")
        lim = cl_info.get("sampled", {}).get("limited_samples", 0)
        if lim:
            info["limited_fraction"] = lim / max(cl_info["sampled"]["samples"], 1)
    if opts["delta_theta"] != 0.0:
        info["fig6_reading"] = opts["perturbation"]
    if isinstance(ref, SampledReference):
        info["reference_hold"] = "linear between samples, held after the last sample"
    mismatch = float(out.get("mismatch", 0.0))
    if abs(mismatch) > 1e-9 * (abs(arm.EI / arm.length) + 1):
        info["initial_moment_mismatch"] = mismatch
        warnings.append(f"the initial state violates the boundary condition u = -EI w_xx(0) by {mismatch:.4g} N m: "
                        "lambda, y, the root shear and tau have no pointwise limit as the resolution grows")
    if est is not None:
        bad = [key for key, e in est.items() if e.get("converging") is False]
        if bad:
            warnings.append(f"not converging with the resolution: {', '.join(bad)} (see error_estimate)")
    if "stability_degree" in cl_info and cl_info["stability_degree"] <= 0:
        warnings.append(f"the closed loop is not asymptotically stable (stability degree "
                        f"{cl_info['stability_degree']:.3g} 1/s)")
    final = {key: float(v[-1]) for key, v in sig.items()}
    static = None
    lam_f = ref.final_value
    d_f = None if dist is None else dist.final_value
    stable = cl_info.get("stability_degree", 1.0) > 0
    if lam_f is not None and (dist is None or d_f is not None) and stable and ki > 0:
        s = static_solution(lam_f, arm)
        static = {"lambda": s.lam, "y": s.y(k), "u": s.u, "tau": s.tau, "vxx0": s.vxx0, "shear": s.shear,
                  "theta": s.theta, "theta_dot": 0.0, "theta_ddot": 0.0}
    lam = sig["lambda"]
    target = static["lambda"] if static is not None else float(lam[-1])
    metrics = step_metrics(t, lam, final=target, initial=float(lam[0]))
    pk = peak(t, sig["tau"])
    metrics.update({"peak_torque": pk["abs"], "peak_torque_time": pk["time"],
                    "steady_state_error": float(sig["y_d"][-1] - lam[-1])})
    contact = contact_check(t, lam)
    if contact["lost"]:
        msg = (f"lambda(t) < 0 (min {contact['min_lambda']:.4g} N at t = {contact['min_time']:.4g} s): "
               "a real arm would lose contact with the surface")
        if lost_all and all(lost_all):
            msg += f" -- for every resolution tested ({len(lost_all)})"
        if est is not None and est.get("lambda", {}).get("converging") is False:
            msg += "; lambda does not converge here, the exact response is not a function"
        warnings.append(msg)
    return SimulationResult(
        t=t, lam=lam, y=sig["y"], y_d=sig["y_d"], u=sig["u"], tau=sig["tau"], theta=sig["theta"],
        shear=sig["shear"], theta_dot=sig["theta_dot"], theta_ddot=sig["theta_ddot"], vxx0=sig["vxx0"],
        method=method, arm=arm, k=k, ki=ki, resolution=resolution, reference=str(ref) or "y_d",
        v=None if xs is None else np.asarray(out["v"], dtype=float), x=xs, error_estimate=est, metrics=metrics,
        contact=contact, final=final, static=static, warnings=warnings, info=info,
        extra={key: np.asarray(v, dtype=float) for key, v in out.get("extra", {}).items()})
