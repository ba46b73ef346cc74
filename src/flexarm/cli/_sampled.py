"""The options of a sampled (digital) controller, shared by ``simulate``, ``closedloop`` and ``design-ki``.

Every numeric option is typed with its range (:mod:`flexarm.ranges`): ``--help`` shows it, and a value
outside it is refused before any work with a one-line error naming the option. The controller options
other than ``--sample-rate`` need ``--sample-rate``. The structural damping defaults to the arm's
(``[arm] damping``).
"""

from __future__ import annotations

import functools

import click

from ..ranges import (
    COMPUTATION_DELAY_RANGE,
    NOISE_RANGE,
    REAL_ARM_RANGES,
    SAMPLE_RATE_RANGE,
    SEED_RANGE,
    TORQUE_LIMIT_RANGE,
    TRACKING_TIME_RANGE,
)
from ..validation import InputError
from ._common import number_option

__all__ = ["controller_options", "hold_options", "make_controller", "make_hold"]


def hold_options(func):
    """``--sample-rate``, ``--sampler``, ``--integrator``, ``--delay``, ``--damping`` (the linear sampled loop)."""

    @number_option("--sample-rate", "sample_rate", rng=SAMPLE_RATE_RANGE, default=None, metavar="HZ",
                   help="Sample the controller at HZ: zero-order hold on u; default: continuous.")
    @click.option("--sampler", type=click.Choice(["average", "point"]), default=None,
                  help="How y is read each period: its mean over the period (default) or its value at the "
                       "sample instant (needs structural damping > 0).")
    @click.option("--integrator", type=click.Choice(["backward", "forward", "tustin"]), default=None,
                  help="Discretisation of the integrator: backward Euler (default), forward Euler or Tustin.")
    @number_option("--delay", rng=COMPUTATION_DELAY_RANGE, default=None, metavar="S",
                   help="Computation delay [s] from the sample to the held output (at most 1000 periods).")
    @number_option("--damping", rng=REAL_ARM_RANGES["damping"], default=None, metavar="ZETA1",
                   help="Kelvin-Voigt structural damping: damping ratio of the first pinned-pinned mode "
                        "(default: the arm's, [arm] damping; 0 for the paper's undamped arm).")
    @functools.wraps(func)
    def wrapper(*args, sample_rate=None, sampler=None, integrator=None, delay=None, damping=None, **kwargs):
        opts = {"sample_rate": sample_rate, "sampler": sampler, "integrator": integrator, "delay": delay,
                "damping": damping}
        return func(*args, sampled=opts, **kwargs)

    return wrapper


def controller_options(func):
    """:func:`hold_options` plus the limit, anti-windup and noise options of ``simulate``."""

    @hold_options
    @number_option("--torque-limit", "torque_limit", rng=TORQUE_LIMIT_RANGE, default=None, metavar="NM",
                   help="Limit |u| <= NM [N m] of the sampled controller's command.")
    @click.option("--anti-windup", "anti_windup", type=click.Choice(["conditional", "back-calculation", "none"]),
                  default=None, help="Anti-windup with --torque-limit: conditional integration (default), "
                                     "back-calculation, or none.")
    @number_option("--tracking-time", "tracking_time", rng=TRACKING_TIME_RANGE, default=None, metavar="S",
                   help="Back-calculation tracking time T_t [s] (default T/k_I).")
    @click.option("--noise-std", "noise_std", type=str, default=None, metavar="N[,N]",
                  help="Gaussian noise per sample on the force and shear sensors [N]: one value for both or "
                       f"LAMBDA,SHEAR. Range: {NOISE_RANGE.describe()}.")
    @number_option("--seed", rng=SEED_RANGE, default=None, help="Seed of the noise (default 0).")
    @functools.wraps(func)
    def wrapper(*args, sampled, torque_limit=None, anti_windup=None, tracking_time=None, noise_std=None, seed=None,
                **kwargs):
        sampled = dict(sampled, torque_limit=torque_limit, anti_windup=anti_windup, tracking_time=tracking_time,
                       noise_std=noise_std, seed=seed)
        return func(*args, sampled=sampled, **kwargs)

    return wrapper


def _noise(text) -> tuple:
    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) not in (1, 2) or not all(parts):
        raise InputError(f"--noise-std must be N or LAMBDA,SHEAR [N], got {text!r}", "--noise-std")
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        raise InputError(f"--noise-std must be N or LAMBDA,SHEAR [N] (numbers in {NOISE_RANGE.text()}), got "
                         f"{text!r}", "--noise-std") from None
    vals = [NOISE_RANGE.check("--noise-std", v) for v in vals]
    return vals[0], vals[-1]


def _check(opts: dict) -> dict:
    """The noise as numbers, and --sample-rate there when another controller option is given."""
    if opts.get("noise_std") is not None and not isinstance(opts["noise_std"], tuple):
        opts = dict(opts, noise_std=_noise(opts["noise_std"]))
    if opts.get("sample_rate") is None:
        given = [f"--{k.replace('_', '-')}" for k, v in opts.items() if k != "sample_rate" and v is not None]
        if given:
            raise InputError(f"{', '.join(given)} need(s) --sample-rate (they describe a sampled controller)",
                             given[0])
    return opts


def make_hold(opts: dict):
    """``(SampleHold, integrator, damping)`` from :func:`hold_options`, or None without --sample-rate.

    ``damping`` is None when ``--damping`` is not given: the arm's structural damping then.
    """
    from ..model.sampling import SampleHold

    opts = _check(opts)
    if opts["sample_rate"] is None:
        return None
    hold = SampleHold(opts["sample_rate"], opts["sampler"] or "average", opts["delay"] or 0.0)
    return hold, opts["integrator"] or "backward", opts["damping"]


def make_controller(opts: dict):
    """``(SampledController, damping)`` from :func:`controller_options`, or ``(None, None)``."""
    from ..simulate.sampled import SampledController

    made = make_hold(opts)
    if made is None:
        return None, None
    hold, integrator, damping = made
    nl, ns = _check(opts).get("noise_std") or (0.0, 0.0)
    ctrl = SampledController(hold.rate, hold.sampler, integrator, hold.delay, opts.get("torque_limit"),
                             opts.get("anti_windup") or "conditional", opts.get("tracking_time"), nl, ns,
                             opts.get("seed") or 0)
    return ctrl, damping
