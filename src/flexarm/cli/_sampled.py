"""The options of a sampled (digital) controller, shared by ``simulate``, ``closedloop`` and ``design-ki``.

Every option has its range in its help and is checked before any work, with a one-line error naming it.
The controller options other than ``--sample-rate`` need ``--sample-rate``.
"""

from __future__ import annotations

import functools
import math

import click

from ..validation import InputError

__all__ = ["controller_options", "hold_options", "make_controller", "make_hold"]

#: the largest sample rate accepted [Hz] (flexarm.model.sampling.MAX_SAMPLE_RATE)
_MAX_RATE = 1.0e7


def hold_options(func):
    """``--sample-rate``, ``--sampler``, ``--integrator``, ``--delay``, ``--damping`` (the linear sampled loop)."""

    @click.option("--sample-rate", "sample_rate", type=float, default=None, metavar="HZ",
                  help="Sample the controller at HZ (0 < HZ <= 1e7): zero-order hold on u; default: continuous.")
    @click.option("--sampler", type=click.Choice(["average", "point"]), default=None,
                  help="How y is read each period: its mean over the period (default) or its value at the "
                       "sample instant (needs --damping > 0).")
    @click.option("--integrator", type=click.Choice(["backward", "forward", "tustin"]), default=None,
                  help="Discretisation of the integrator: backward Euler (default), forward Euler or Tustin.")
    @click.option("--delay", type=float, default=None, metavar="S",
                  help="Computation delay [s] from the sample to the held output (>= 0, at most 1000 periods).")
    @click.option("--damping", type=float, default=None, metavar="ZETA1",
                  help="Kelvin-Voigt structural damping: damping ratio of the first pinned-pinned mode "
                       "(0 <= ZETA1 <= 0.05; default 0, the paper's undamped arm).")
    @functools.wraps(func)
    def wrapper(*args, sample_rate=None, sampler=None, integrator=None, delay=None, damping=None, **kwargs):
        opts = {"sample_rate": sample_rate, "sampler": sampler, "integrator": integrator, "delay": delay,
                "damping": damping}
        return func(*args, sampled=opts, **kwargs)

    return wrapper


def controller_options(func):
    """:func:`hold_options` plus the limit, anti-windup and noise options of ``simulate``."""

    @hold_options
    @click.option("--torque-limit", "torque_limit", type=float, default=None, metavar="NM",
                  help="Limit |u| <= NM [N m] (> 0) of the sampled controller's command.")
    @click.option("--anti-windup", "anti_windup", type=click.Choice(["conditional", "back-calculation", "none"]),
                  default=None, help="Anti-windup with --torque-limit: conditional integration (default), "
                                     "back-calculation, or none.")
    @click.option("--tracking-time", "tracking_time", type=float, default=None, metavar="S",
                  help="Back-calculation tracking time T_t [s] (> 0; default T/k_I).")
    @click.option("--noise-std", "noise_std", type=str, default=None, metavar="N[,N]",
                  help="Gaussian noise per sample on the force and shear sensors [N] (>= 0; one value for both or "
                       "LAMBDA,SHEAR).")
    @click.option("--seed", type=int, default=None, help="Seed of the noise (integer >= 0; default 0).")
    @functools.wraps(func)
    def wrapper(*args, sampled, torque_limit=None, anti_windup=None, tracking_time=None, noise_std=None, seed=None,
                **kwargs):
        sampled = dict(sampled, torque_limit=torque_limit, anti_windup=anti_windup, tracking_time=tracking_time,
                       noise_std=noise_std, seed=seed)
        return func(*args, sampled=sampled, **kwargs)

    return wrapper


def _number(name, value, *, positive=False, unit=""):
    if value is None:
        return None
    if not math.isfinite(value):
        raise InputError(f"--{name} must be finite, got {value!r}")
    if positive and value <= 0:
        raise InputError(f"--{name} must be > 0{unit}, got {value:g}")
    if not positive and value < 0:
        raise InputError(f"--{name} must be >= 0{unit}, got {value:g}")
    return float(value)


def _check(opts: dict) -> dict:
    """Check every given option (ranges, and that --sample-rate is there when another is given)."""
    rate = opts.get("sample_rate")
    if rate is not None:
        _number("sample-rate", rate, positive=True, unit=" Hz")
        if rate > _MAX_RATE:
            raise InputError(f"--sample-rate must be <= {_MAX_RATE:g} Hz, got {rate:g}")
    _number("delay", opts.get("delay"), unit=" s")
    dmp = _number("damping", opts.get("damping"))
    if dmp is not None and dmp > 0.05:
        raise InputError(f"--damping (zeta_1) must be <= 0.05, got {dmp:g}")
    _number("torque-limit", opts.get("torque_limit"), positive=True, unit=" N m")
    _number("tracking-time", opts.get("tracking_time"), positive=True, unit=" s")
    noise = opts.get("noise_std")
    if noise is not None:
        parts = [p.strip() for p in str(noise).split(",")]
        if len(parts) not in (1, 2) or not all(parts):
            raise InputError(f"--noise-std must be N or LAMBDA,SHEAR [N], got {noise!r}")
        try:
            vals = [float(p) for p in parts]
        except ValueError:
            raise InputError(f"--noise-std must be N or LAMBDA,SHEAR [N] (numbers >= 0), got {noise!r}") from None
        for v in vals:
            _number("noise-std", v, unit=" N")
        opts = dict(opts, noise_std=(vals[0], vals[-1]))
    seed = opts.get("seed")
    if seed is not None and seed < 0:
        raise InputError(f"--seed must be an integer >= 0, got {seed}")
    if rate is None:
        given = [f"--{k.replace('_', '-')}" for k, v in opts.items() if k != "sample_rate" and v is not None]
        if given:
            raise InputError(f"{', '.join(given)} need(s) --sample-rate (they describe a sampled controller)")
    return opts


def make_hold(opts: dict):
    """``(SampleHold, integrator, damping)`` from :func:`hold_options`, or None without --sample-rate."""
    from ..model.sampling import SampleHold

    opts = _check(opts)
    if opts["sample_rate"] is None:
        return None
    hold = SampleHold(opts["sample_rate"], opts["sampler"] or "average", opts["delay"] or 0.0)
    damping = opts["damping"] or 0.0
    if hold.sampler == "point" and damping == 0.0:
        raise InputError("--sampler point needs --damping > 0: the point samples of y of the undamped arm under a "
                         "held u are divergent series (docs/sampled.md Sec. 2)")
    return hold, opts["integrator"] or "backward", damping


def make_controller(opts: dict):
    """``(SampledController, damping)`` from :func:`controller_options`, or ``(None, 0.0)``."""
    from ..simulate.sampled import SampledController

    made = make_hold(opts)
    if made is None:
        return None, 0.0
    hold, integrator, damping = made
    noise = opts.get("noise_std")
    if isinstance(noise, str):
        noise = _check({"noise_std": noise, "sample_rate": hold.rate})["noise_std"]
    nl, ns = noise if noise is not None else (0.0, 0.0)
    ctrl = SampledController(hold.rate, hold.sampler, integrator, hold.delay, opts.get("torque_limit"),
                             opts.get("anti_windup") or "conditional", opts.get("tracking_time"), nl, ns,
                             opts.get("seed") or 0)
    return ctrl, damping
