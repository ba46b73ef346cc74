"""``flexarm table1``, ``flexarm roots`` and ``flexarm arm``."""

from __future__ import annotations

import click

from ..fileio import write_atomic
from ..model.roots import FAMILIES, find_roots
from ..model.tables import table1
from ._common import KType, arm_options, emit


def register(group: click.Group) -> None:
    group.add_command(table1_cmd)
    group.add_command(roots_cmd)
    group.add_command(arm_cmd)


@click.command("table1")
@click.option("--k", "extra_k", type=KType(allow_minus_inf=True), multiple=True,
              help="Extra k value (repeatable; k < 1 or -inf).")
@click.option("--count", type=click.IntRange(min=1, max=100_000), default=6, show_default=True,
              help="Number of columns (roots per k).")
@click.option("--csv", "csv_path", type=click.Path(dir_okay=False), default=None, help="Also write the table as CSV.")
@arm_options
def table1_cmd(extra_k, count, csv_path, arm, as_json):
    """Table 1: the zeros omega_alpha_n(k) = beta_n^2 of G_yu, compared with the printed table.

    The roots do not depend on the arm (Eq. 22 is dimensionless); --params is
    accepted for uniformity.
    """
    from .modes import refuse_general

    refuse_general(arm, "Table 1", "flexarm minphase --params (the zeros' set of k) or flexarm modes")
    t = table1(extra_k=extra_k, count=count)
    if csv_path:
        write_atomic(csv_path, t.to_csv())
    if as_json:
        emit(t.to_dict())
    else:
        click.echo(str(t))


@click.command("roots")
@click.argument("family", type=click.Choice(FAMILIES))
@click.option("--count", type=click.IntRange(min=1, max=10_000_000), default=10, show_default=True,
              help="Number of roots n = 1..N.")
@click.option("--k", type=KType(allow_minus_inf=True), default=None, help="Output weight (output-zeros only).")
@click.option("--epsilon", type=float, default=None,
              help="Dimensionless hub inertia for force-poles (default: from the arm).")
@arm_options
def roots_cmd(family, count, k, epsilon, arm, as_json):
    """Positive real roots of one family (complete, no root missed or repeated).

    FAMILY: output-zeros (N(beta,k)=0, needs --k), force-zeros (tan a + tanh a = 0),
    clamped-pinned (tan c = tanh c), pinned (sin beta = 0), force-poles (A4, epsilon).
    """
    from .modes import refuse_general

    refuse_general(arm, f"the root family {family!r}", "flexarm modes --params (natural frequencies, --problem u for "
                   "the poles of G_yu)")
    if family == "output-zeros" and k is None:
        raise click.UsageError("output-zeros needs --k (a real number < 1 or -inf)")
    if family == "force-poles" and epsilon is None:
        epsilon = arm.epsilon
    rs = find_roots(family, count, k=k, epsilon=epsilon)
    if as_json:
        emit(rs.to_dict())
    else:
        click.echo(str(rs))
        if not rs.all_real:
            click.echo(f"{len(rs.not_real)} of {count} roots are not real (merged pairs left the axis); "
                       "see --json 'not_real'.")


@click.command("arm")
@arm_options
def arm_cmd(arm, as_json):
    """Show the arm's parameters and derived epsilon = I_h/(rho l^3), T = sqrt(rho l^4/EI)."""
    if as_json:
        emit(arm.to_dict())
    else:
        click.echo(str(arm))
