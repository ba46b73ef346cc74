"""``flexarm closedloop``, ``flexarm design-ki``, ``flexarm baseline`` and ``flexarm rootlocus gain``."""

from __future__ import annotations

import dataclasses
import math

import click

from ..fileio import save_figure, write_json
from ..validation import InputError, check_count
from ._common import KType, arm_options, emit, warn
from ._sampled import hold_options, make_hold
from .rootlocus import rootlocus_group


def register(group: click.Group) -> None:
    group.add_command(closedloop_cmd)
    group.add_command(design_cmd)
    group.add_command(baseline_cmd)
    rootlocus_group.add_command(gain_cmd)


def _ki(value):
    from ..control.regime import check_ki

    return check_ki(value)


def _warn_k(k):
    from ..control.regime import k_regime

    msg = k_regime(k)[2]
    if msg:
        warn(msg)


def _ints(values, name):
    out = []
    for v in values:
        for part in str(v).split(","):
            if part.strip():
                out.append(check_count(name, part.strip(), maximum=2000))
    return out


@click.command("closedloop")
@click.option("--k", type=KType(), required=True, help="Output weight k of Eq. (18) (k < 1/2 for a passive loop).")
@click.option("--ki", "ki", type=str, required=True, help="Integral gain k_I > 0 of Eq. (28) (dimensionless).")
@click.option("--radius", type=float, default=2000.0, show_default=True, help="List the poles with |s_hat| <= R.")
@click.option("--out", "out", type=click.Path(dir_okay=False), default=None, help="Also write the JSON to this file.")
@click.option("--lowest-stable-rate", "lowest_rate", is_flag=True,
              help="Find the lowest sample rate that keeps the sampled loop stable (scan, then bisection; uses "
                   "--sampler, --integrator, --delay, --damping).")
@click.option("--rate-range", "rate_range", type=str, default="10:1e5", show_default=True, metavar="LOW:HIGH",
              help="Rates [Hz] scanned by --lowest-stable-rate (0 < LOW < HIGH <= 1e7).")
@hold_options
@arm_options
def closedloop_cmd(k, ki, radius, out, lowest_rate, rate_range, arm, as_json, sampled):
    """Exact closed-loop poles of 1 + (k_I l/s_hat) G_yu = 0 (Eq. 29), with the argument-principle count.

    Units: s_hat = T s, T = sqrt(rho l^4/EI); u(t) = (k_I l/T) * integral of (y_d - y) dt.
    With --sample-rate HZ: the exact discrete poles of the sampled loop (zero-order hold, every mode), the
    spectral radius and its certificate (docs/sampled.md); --lowest-stable-rate: the lowest stable rate.
    """
    from ..control.poles import closed_loop_poles

    ki = _ki(ki)
    if not (math.isfinite(radius) and radius > 0):
        raise InputError(f"radius must be a finite number > 0, got {radius!r}")
    if lowest_rate or sampled["sample_rate"] is not None:
        return _sampled_closedloop(k, ki, out, lowest_rate, rate_range, arm, as_json, sampled)
    make_hold(sampled)   # the other sampled-loop options need --sample-rate
    _warn_k(k)
    cl = closed_loop_poles(k, ki, radius=radius, arm=arm)
    d = cl.to_dict()
    if out:
        write_json(out, d)
    if as_json:
        emit(d)
    else:  # the regime warning went to stderr (_warn_k): the table alone on stdout
        click.echo(str(dataclasses.replace(cl, warnings=[])))


def _rate_range(text):
    parts = str(text).split(":")
    try:
        lo, hi = (float(p) for p in parts)
    except ValueError:
        raise InputError(f"--rate-range must be LOW:HIGH [Hz], got {text!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi <= 1e7):
        raise InputError(f"--rate-range must be 0 < LOW < HIGH <= 1e7 [Hz], got {text!r}")
    return lo, hi


def _sampled_closedloop(k, ki, out, lowest_rate, rate_range, arm, as_json, sampled):
    from ..control.sampled import lowest_stable_rate, sampled_poles

    if lowest_rate:
        lo, hi = _rate_range(rate_range)
        if sampled["sample_rate"] is not None:
            raise InputError("--lowest-stable-rate scans the rate itself; drop --sample-rate")
        probe = make_hold(dict(sampled, sample_rate=hi))   # checks the other options
        _, integrator, damping = probe
        _warn_k(k)
        res = lowest_stable_rate(k, ki, sampler=probe[0].sampler, integrator=integrator, delay=probe[0].delay,
                                 damping=damping, arm=arm, rate_range=(lo, hi))
        text = str(res)
    else:
        hold, integrator, damping = make_hold(sampled)
        _warn_k(k)
        res = sampled_poles(k, ki, hold, integrator=integrator, damping=damping, arm=arm)
        text = str(dataclasses.replace(res, warnings=[w for w in res.warnings if "passive" not in w
                                                      and "minimum-phase" not in w]))
    d = res.to_dict()
    if out:
        write_json(out, d)
    if as_json:
        emit(d)
    else:
        click.echo(text)


@click.command("design-ki")
@click.option("--k", type=KType(), required=True, help="Output weight k (< 1/2).")
@click.option("--modes", "modes", multiple=True, default=("1,2,4,6",), show_default=True,
              help="Truncation orders N (repeatable or comma-separated).")
@click.option("--kind", type=click.Choice(["pairs", "modes"]), default="pairs", show_default=True,
              help="Truncation: N pole-zero pairs (Eq. 25) or N modal terms (Eq. 26).")
@click.option("--ki-min", type=float, default=0.1, show_default=True)
@click.option("--ki-max", type=float, default=200.0, show_default=True)
@hold_options
@arm_options
def design_cmd(k, modes, kind, ki_min, ki_max, arm, as_json, sampled):
    """The k_I maximising the stability degree (exact and N-pair truncations); what 7.533 is.

    With --sample-rate HZ: the k_I maximising the discrete stability degree -ln(rho)/h of the sampled loop.
    """
    from ..control.design import design_ki

    made = make_hold(sampled)
    if made is not None:
        from ..control.sampled import design_ki_sampled

        hold, integrator, damping = made
        lo, hi = _ki(ki_min), _ki(ki_max)
        if not lo < hi:
            raise InputError(f"--ki-min must be < --ki-max, got {lo:g} and {hi:g}")
        _warn_k(k)
        d = design_ki_sampled(k, hold, integrator=integrator, damping=damping, ki_range=(lo, hi), arm=arm)
        if as_json:
            emit(d.to_dict())
        else:
            click.echo(str(dataclasses.replace(d, warnings=[w for w in d.warnings if "passive" not in w
                                                            and "minimum-phase" not in w])))
        return
    _warn_k(k)
    d = design_ki(k, pairs=_ints(modes, "modes"), kind=kind, ki_range=(ki_min, ki_max), arm=arm)
    if as_json:
        emit(d.to_dict())
    else:  # the regime warning went to stderr (_warn_k)
        click.echo(str(dataclasses.replace(d, warnings=[])))


@click.command("baseline")
@click.option("--ki", "ki_values", type=str, multiple=True, help="Gains (repeatable); default 17 from 0.01 to 100.")
@click.option("--radius", type=float, default=500.0, show_default=True)
@arm_options
def baseline_cmd(ki_values, radius, arm, as_json):
    """Direct integral force feedback tau = (k_I l/s)(lambda_d - lambda) through G_lambda_tau (Eq. 16)."""
    from ..control.baseline import baseline_study

    kis = [_ki(v) for v in ki_values] or None
    b = baseline_study(kis, radius=radius, arm=arm)
    if as_json:
        emit(b.to_dict())
    else:
        click.echo(str(b))


@click.command("gain")
@click.option("--k", type=KType(), default=0.4, show_default=True, help="Output weight k.")
@click.option("--out", "out", type=click.Path(dir_okay=False), required=True, help="Figure file (.png, .svg, .pdf).")
@click.option("--ki-min", type=float, default=0.01, show_default=True)
@click.option("--ki-max", type=float, default=1000.0, show_default=True)
@click.option("--points", type=click.IntRange(2, 2000), default=61, show_default=True)
@click.option("--pairs", "pairs", multiple=True, default=("1,2,6",), show_default=True,
              help="Truncations to overlay (N pairs, repeatable or comma-separated).")
@click.option("--radius", type=float, default=400.0, show_default=True)
@arm_options
def gain_cmd(k, out, ki_min, ki_max, points, pairs, radius, arm, as_json):
    """Fig. 4: root locus of the closed loop in k_I, exact and N-pair truncations, with the stability degree."""
    import numpy as np

    from ..control.locus import gain_root_locus

    lo, hi = _ki(ki_min), _ki(ki_max)
    if not lo < hi:
        raise InputError(f"--ki-min must be < --ki-max, got {lo:g} and {hi:g}")
    _warn_k(k)
    loc = gain_root_locus(k, np.geomspace(lo, hi, points), pairs=_ints(pairs, "pairs"), radius=radius, arm=arm)
    fig = loc.figure()
    save_figure(fig, out)
    if as_json:
        d = loc.to_dict()
        d["figure"] = str(out)
        emit(d)
    else:
        click.echo(loc.verdict())
        click.echo(f"wrote {out}")
