"""``flexarm closedloop``, ``flexarm design-ki``, ``flexarm baseline`` and ``flexarm rootlocus gain``."""

from __future__ import annotations

import dataclasses

import click

from ..fileio import FIGURE_SUFFIXES, save_figure, write_json
from ..ranges import KI_RANGE, PAIRS_RANGE, POINTS_RANGE, RADIUS_RANGE, SAMPLE_RATE_RANGE
from ..validation import InputError
from ._common import (
    KType,
    NumberList,
    arm_options,
    emit,
    force_option,
    number_option,
    output_path,
    status,
    warn,
    within_budget,
    wrote,
)
from ._sampled import hold_options, make_hold
from .rootlocus import rootlocus_group

_K_HELP = "Range: [-1e6, 1)."


def register(group: click.Group) -> None:
    group.add_command(closedloop_cmd)
    group.add_command(design_cmd)
    group.add_command(baseline_cmd)
    rootlocus_group.add_command(gain_cmd)


def _warn_k(k, arm=None):
    from ..control.regime import k_regime

    if arm is not None and not arm.uses_paper_model:
        from .modes import warn_general

        return warn_general(k, arm)
    msg = k_regime(k)[2]
    if msg:
        warn(msg)


def _flat(values) -> list:
    out = []
    for v in values:
        out.extend(v if isinstance(v, tuple) else (v,))
    return list(dict.fromkeys(out))


@click.command("closedloop", short_help="Exact closed-loop poles (Eq. 29) and the stability degree.")
@click.option("--k", type=KType(), required=True,
              help=f"Output weight k of Eq. (18) (k < 1/2 for a passive loop). {_K_HELP}")
@number_option("--ki", "ki", rng=KI_RANGE, required=True, help="Integral gain k_I of Eq. (28) (dimensionless).")
@number_option("--radius", rng=RADIUS_RANGE, default=2000.0, help="List the poles with |s_hat| <= R.")
@click.option("--out", "out", type=click.Path(dir_okay=False), default=None, help="Also write the JSON to this file.")
@click.option("--lowest-stable-rate", "lowest_rate", is_flag=True,
              help="Find the lowest sample rate that keeps the sampled loop stable (scan, then bisection; uses "
                   "--sampler, --integrator, --delay, --damping).")
@click.option("--rate-range", "rate_range", type=str, default="10:1e5", show_default=True, metavar="LOW:HIGH",
              help="Rates [Hz] scanned by --lowest-stable-rate (LOW < HIGH). Range: each in "
                   f"{SAMPLE_RATE_RANGE.describe()}.")
@hold_options
@force_option
@arm_options
def closedloop_cmd(k, ki, radius, out, lowest_rate, rate_range, sampled, force, arm, as_json):
    """Exact closed-loop poles of 1 + (k_I l/s_hat) G_yu = 0 (Eq. 29), with the argument-principle count.

    Units: s_hat = T s, T = sqrt(rho l^4/EI); u(t) = (k_I l/T) * integral of (y_d - y) dt.
    """
    from ..control.cost import closed_loop_cost
    from ..control.poles import closed_loop_poles

    output_path(out, "--out")
    if lowest_rate or sampled["sample_rate"] is not None:
        return _sampled_closedloop(k, ki, out, lowest_rate, rate_range, arm, as_json, sampled, force)
    make_hold(sampled)   # the other sampled-loop options need --sample-rate
    cost = within_budget(closed_loop_cost(k, ki, radius, arm=arm), force=force,
                         hint="lower --ki, --radius or |k| (the odd modes' loop gain is k_I (1 - 2k))")
    _warn_k(k, arm)
    with status(cost, "computing the closed-loop poles"):
        cl = closed_loop_poles(k, ki, radius=radius, arm=arm)
    d = cl.to_dict()
    if out:
        write_json(out, d)
    if as_json:
        emit(d)
    else:  # the regime warning went to stderr (_warn_k): the table alone on stdout
        click.echo(str(dataclasses.replace(cl, warnings=[])))
    wrote(out, as_json=as_json)


def _rate_range(text):
    parts = str(text).split(":")
    try:
        lo, hi = (float(p) for p in parts)
    except ValueError:
        raise InputError(f"--rate-range must be LOW:HIGH [Hz], got {text!r}", "--rate-range") from None
    lo, hi = (SAMPLE_RATE_RANGE.check("--rate-range", v) for v in (lo, hi))
    if not lo < hi:
        raise InputError(f"--rate-range must be LOW < HIGH [Hz], got {text!r}", "--rate-range")
    return lo, hi


def _sampled_closedloop(k, ki, out, lowest_rate, rate_range, arm, as_json, sampled, force):
    from ..control.cost import lowest_rate_cost, sampled_poles_cost
    from ..control.sampled import lowest_stable_rate, sampled_poles

    if lowest_rate:
        lo, hi = _rate_range(rate_range)
        if sampled["sample_rate"] is not None:
            raise InputError("--lowest-stable-rate scans the rate itself; drop --sample-rate", "--sample-rate")
        probe = make_hold(dict(sampled, sample_rate=hi))   # checks the other options
        _, integrator, damping = probe
        cost = within_budget(lowest_rate_cost(k, sampler=probe[0].sampler, delay=probe[0].delay, damping=damping,
                                              arm=arm, rate_range=(lo, hi)), force=force,
                             hint="lower the top of --rate-range or raise --damping")
        _warn_k(k, arm)
        with status(cost, "scanning the sample rate"):
            res = lowest_stable_rate(k, ki, sampler=probe[0].sampler, integrator=integrator,
                                     delay=probe[0].delay, damping=damping, arm=arm, rate_range=(lo, hi))
        text = str(res)
    else:
        hold, integrator, damping = make_hold(sampled)
        cost = within_budget(sampled_poles_cost(k, hold, damping=damping, arm=arm), force=force,
                             hint="lower --sample-rate or raise --damping")
        _warn_k(k, arm)
        with status(cost, "computing the sampled loop's poles"):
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
    wrote(out, as_json=as_json)


@click.command("design-ki", short_help="The k_I that maximises the stability degree; what 7.533 is.")
@click.option("--k", type=KType(), required=True, help=f"Output weight k (< 1/2). {_K_HELP}")
@click.option("--modes", "modes", type=NumberList(PAIRS_RANGE), multiple=True, default=("1,2,4,6",),
              show_default=True, help="Truncation orders N (repeatable or comma-separated). Range: integers in "
                                      f"{PAIRS_RANGE.text()}.")
@click.option("--kind", type=click.Choice(["pairs", "modes"]), default="pairs", show_default=True,
              help="Truncation: N pole-zero pairs (Eq. 25) or N modal terms (Eq. 26).")
@number_option("--ki-min", rng=KI_RANGE, default=0.1, help="Lower end of the k_I search.")
@number_option("--ki-max", rng=KI_RANGE, default=200.0, help="Upper end of the k_I search.")
@hold_options
@force_option
@arm_options
def design_cmd(k, modes, kind, ki_min, ki_max, sampled, force, arm, as_json):
    """The k_I maximising the stability degree (exact and N-pair truncations); what the paper's 7.533 is.

    With --sample-rate HZ: the k_I maximising the discrete stability degree -ln(rho)/h of the sampled loop.
    """
    from ..control.cost import design_cost
    from ..control.design import design_ki

    if not ki_min < ki_max:
        raise InputError(f"--ki-min must be < --ki-max, got {ki_min:g} and {ki_max:g}", "--ki-min")
    made = make_hold(sampled)
    if made is not None:
        from ..control.cost import sampled_design_cost
        from ..control.sampled import design_ki_sampled

        hold, integrator, damping = made
        cost = within_budget(sampled_design_cost(k, hold, damping=damping, arm=arm), force=force,
                             hint="lower --sample-rate or raise --damping")
        _warn_k(k, arm)
        with status(cost, "designing k_I for the sampled loop"):
            d = design_ki_sampled(k, hold, integrator=integrator, damping=damping, ki_range=(ki_min, ki_max),
                                  arm=arm)
        if as_json:
            emit(d.to_dict())
        else:
            click.echo(str(dataclasses.replace(d, warnings=[w for w in d.warnings if "passive" not in w
                                                            and "minimum-phase" not in w])))
        return
    if k >= 0.5:  # no stabilising gain: say so before estimating anything
        from ..control.regime import k_regime

        raise InputError(f"--k {k:g} >= 1/2: {k_regime(k)[2]}; there is no stabilising k_I to design", "--k")
    pairs = _flat(modes)
    cost = within_budget(design_cost(k, pairs, (ki_min, ki_max), arm=arm), force=force,
                         hint="lower --ki-max or the largest of --modes")
    _warn_k(k, arm)
    with status(cost, "designing k_I"):
        d = design_ki(k, pairs=pairs, kind=kind, ki_range=(ki_min, ki_max), arm=arm)
    if as_json:
        emit(d.to_dict())
    else:  # the regime warning went to stderr (_warn_k)
        click.echo(str(dataclasses.replace(d, warnings=[])))


@click.command("baseline", short_help="Integral control of the contact force itself (Eq. 16): unstable.")
@number_option("--ki", "ki_values", rng=KI_RANGE, multiple=True,
               help="Gains (repeatable); default 17 from 0.01 to 100.")
@number_option("--radius", rng=RADIUS_RANGE, default=500.0, help="List the poles with |s_hat| <= R.")
@force_option
@arm_options
def baseline_cmd(ki_values, radius, force, arm, as_json):
    """Direct integral force feedback tau = (k_I l/s)(lambda_d - lambda) through G_lambda_tau (Eq. 16)."""
    import numpy as np

    from ..control.baseline import baseline_study
    from ..control.cost import baseline_cost
    from .modes import refuse_general

    refuse_general(arm, "the baseline (direct force feedback through G_lambda_tau)", "flexarm closedloop --params")
    kis = list(dict.fromkeys(ki_values)) or None
    grid = np.geomspace(0.01, 100.0, 17) if kis is None else kis
    cost = within_budget(baseline_cost(grid, radius, arm=arm), force=force, hint="lower --ki or --radius")
    with status(cost, "computing the baseline loop"):
        b = baseline_study(kis, radius=radius, arm=arm)
    if as_json:
        emit(b.to_dict())
    else:
        click.echo(str(b))


@click.command("gain", short_help="Fig. 4: the root locus in k_I, exact and N-pair truncations.")
@click.option("--k", type=KType(), default=0.4, show_default=True, help=f"Output weight k. {_K_HELP}")
@click.option("--out", "out", type=click.Path(dir_okay=False), required=True, help="Figure file (.png, .svg, .pdf).")
@number_option("--ki-min", rng=KI_RANGE, default=0.01, help="Smallest gain.")
@number_option("--ki-max", rng=KI_RANGE, default=1000.0, help="Largest gain.")
@number_option("--points", rng=POINTS_RANGE, default=61, help="Gains, log-spaced.")
@click.option("--pairs", "pairs", type=NumberList(PAIRS_RANGE), multiple=True, default=("1,2,6",), show_default=True,
              help=f"Truncations to overlay (N pairs, repeatable or comma-separated). Range: integers in "
                   f"{PAIRS_RANGE.text()}.")
@number_option("--radius", rng=RADIUS_RANGE, default=400.0, help="Exact poles drawn in |s_hat| <= R.")
@force_option
@arm_options
def gain_cmd(k, out, ki_min, ki_max, points, pairs, radius, force, arm, as_json):
    """Fig. 4: root locus of the closed loop in k_I, exact and N-pair truncations, with the stability degree."""
    import numpy as np

    from ..control.cost import locus_cost
    from ..control.locus import gain_root_locus

    output_path(out, "--out", suffixes=FIGURE_SUFFIXES)
    if not ki_min < ki_max:
        raise InputError(f"--ki-min must be < --ki-max, got {ki_min:g} and {ki_max:g}", "--ki-min")
    kis = np.geomspace(ki_min, ki_max, points)
    npairs = _flat(pairs)
    cost = within_budget(locus_cost(k, kis, npairs, radius, arm=arm), force=force,
                         hint="lower --ki-max, --points, --radius or --pairs")
    _warn_k(k, arm)
    with status(cost, "computing the root locus"):
        loc = gain_root_locus(k, kis, pairs=npairs, radius=radius, arm=arm)
        fig = loc.figure()
    save_figure(fig, out)
    if as_json:
        d = loc.to_dict()
        d["figure"] = str(out)
        emit(d)
    else:
        click.echo(loc.verdict())
    wrote(out, as_json=as_json)
