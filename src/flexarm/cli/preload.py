"""``flexarm preload``: the smallest preload that keeps the contact force >= 0 through a manoeuvre."""

from __future__ import annotations

import click

from ..ranges import K_RANGE, KI_RANGE, T_END_RANGE, Range
from ..validation import InputError, NotFiniteError
from ._common import KType, arm_options, emit, force_option, number_option, within_budget
from ._sampled import controller_options, make_controller

#: N of the preload: the minimum of lambda(t) with N, 2N and 4N modes
PRELOAD_MODES_RANGE = Range(8, 2500, integer=True, why="the minimum is computed with N, 2N and 4N modes (up to "
                                                       "10^4, the modal engine's limit)")


def register(group: click.Group) -> None:
    group.add_command(preload_cmd)


@click.command("preload", short_help="The smallest preload that keeps the contact force >= 0 (Fig. 5).")
@click.option("--k", type=KType(), default=0.4, show_default=True,
              help=f"Output weight k of Eq. (18). Range: {K_RANGE.describe()}.")
@number_option("--ki", rng=KI_RANGE, default=7.533, help="Integral gain k_I of Eq. (28).")
@number_option("--t-end", "t_end", rng=T_END_RANGE, default=2.0, help="Length of the manoeuvre [s].")
@click.option("--reference", default=None, metavar="EXPR|FILE",
              help="The manoeuvre y_d(t) [N] from rest (default Eq. (31), '1 - exp(-10*t)').")
@number_option("--modes", rng=PRELOAD_MODES_RANGE, default=256,
               help="N: the minimum is computed with N, 2N and 4N modes.")
@controller_options
@force_option
@arm_options
def preload_cmd(k, ki, t_end, reference, modes, arm, as_json, sampled, force):
    """Exact minimum of lambda(t) and the smallest reference offset, same-final preload and contact pre-stress.

    While lambda >= 0 the loop is linear: a manoeuvre from the steady state of force p has lambda(t) = p +
    lambda_r(t), so p >= -min lambda_r keeps the tip on the surface (docs/sampled.md Sec. 9). With
    --sample-rate the sampled (linear) loop is used.
    """
    from ..simulate import preload_cost
    from ..simulate.preload import contact_preload

    controller, damping = make_controller(sampled)
    if controller is not None and not controller.linear:
        raise InputError("--torque-limit and --noise-std make the loop nonlinear: the preload follows from "
                         "superposition, give neither")
    within_budget(preload_cost(modes=modes, t_end=t_end, rate=controller.rate if controller is not None else 0.0),
                  force=force, hint="shorten --t-end, lower --modes or --sample-rate")
    try:
        p = contact_preload(k, ki, t_end, arm=arm, reference=reference, modes=modes, controller=controller,
                            damping=damping)
    except NotFiniteError as e:
        if controller is None:
            raise
        zeta = arm.damping if damping is None else damping
        raise InputError(f"--sample-rate {controller.rate:g} Hz (--delay {controller.delay:g} s, --damping "
                         f"{zeta:g}): the sampled loop grows beyond floating point within --t-end {t_end:g} s "
                         f"({e}); raise --sample-rate or --damping, or shorten --t-end", "--sample-rate") from None
    if as_json:
        emit(p.to_dict())
    else:
        click.echo(str(p))
