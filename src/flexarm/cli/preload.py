"""``flexarm preload``: the smallest preload that keeps the contact force >= 0 through a manoeuvre."""

from __future__ import annotations

import click

from ..validation import InputError
from ._common import KType, arm_options, emit
from ._sampled import controller_options, make_controller


def register(group: click.Group) -> None:
    group.add_command(preload_cmd)


@click.command("preload")
@click.option("--k", type=KType(), default=0.4, show_default=True, help="Output weight k of Eq. (18), k < 1.")
@click.option("--ki", type=float, default=7.533, show_default=True, help="Integral gain k_I of Eq. (28) (> 0).")
@click.option("--t-end", "t_end", type=float, default=2.0, show_default=True, help="Length of the manoeuvre [s] (> 0).")
@click.option("--reference", default=None, metavar="EXPR|FILE",
              help="The manoeuvre y_d(t) [N] from rest (default Eq. (31), '1 - exp(-10*t)').")
@click.option("--modes", type=click.IntRange(8, 2500), default=256, show_default=True,
              help="N: the minimum is computed with N, 2N and 4N modes (8 <= N <= 2500).")
@controller_options
@arm_options
def preload_cmd(k, ki, t_end, reference, modes, arm, as_json, sampled):
    """Exact minimum of lambda(t) and the smallest reference offset, same-final preload and contact pre-stress.

    While lambda >= 0 the loop is linear: a manoeuvre from the steady state of force p has lambda(t) = p +
    lambda_r(t), so p >= -min lambda_r keeps the tip on the surface (docs/sampled.md Sec. 9). With
    --sample-rate the sampled (linear) loop is used.
    """
    from ..simulate.preload import contact_preload

    if not ki > 0:
        raise InputError(f"--ki must be > 0, got {ki:g}")
    if not t_end > 0:
        raise InputError(f"--t-end must be > 0 s, got {t_end:g}")
    controller, damping = make_controller(sampled)
    if controller is not None and not controller.linear:
        raise InputError("--torque-limit and --noise-std make the loop nonlinear: the preload follows from "
                         "superposition, give neither")
    p = contact_preload(k, ki, t_end, arm=arm, reference=reference, modes=modes, controller=controller,
                        damping=damping)
    if as_json:
        emit(p.to_dict())
    else:
        click.echo(str(p))
