"""``flexarm table1``, ``flexarm roots`` and ``flexarm arm``."""

from __future__ import annotations

import click

from ..budget import Cost
from ..fileio import write_atomic
from ..model.roots import FAMILIES, find_roots
from ..model.tables import table1
from ..ranges import EPSILON_RANGE, ROOT_COUNT_RANGE, TABLE1_COUNT_RANGE
from ._common import KType, arm_options, emit, force_option, number_option, output_path, within_budget, wrote

#: measured cost of one root (find it, format it): seconds and bytes, text and JSON output
ROOT_COST = {"text": (3e-6, 250.0), "json": (1.5e-5, 800.0)}


def roots_cost(count: int, rows: int = 1, as_json: bool = False) -> Cost:
    """Estimated cost of ``rows`` root families of ``count`` roots each, printed as text or JSON."""
    sec, byt = ROOT_COST["json" if as_json else "text"]
    n = count * rows
    return Cost(0.2 + sec * n, byt * n, f"{n} roots{' as JSON' if as_json else ''}")


def register(group: click.Group) -> None:
    group.add_command(table1_cmd)
    group.add_command(roots_cmd)
    group.add_command(arm_cmd)


@click.command("table1", short_help="Table 1: every printed entry against the exact roots.")
@click.option("--k", "extra_k", type=KType(allow_minus_inf=True), multiple=True,
              help="Extra k value (repeatable). Range: [-1e6, 1) or -inf.")
@number_option("--count", rng=TABLE1_COUNT_RANGE, default=6, help="Number of columns (roots per k).")
@click.option("--csv", "csv_path", type=click.Path(dir_okay=False), default=None, help="Also write the table as CSV.")
@force_option
@arm_options
def table1_cmd(extra_k, count, csv_path, force, arm, as_json):
    """Table 1: the zeros omega_alpha_n(k) = beta_n^2 of G_yu, compared with the printed table.

    The roots do not depend on the arm (Eq. 22 is dimensionless); --params is
    accepted for uniformity.
    """
    from .. import paper
    from .modes import refuse_general

    refuse_general(arm, "Table 1", "flexarm minphase --params (the zeros' set of k) or flexarm modes")
    output_path(csv_path, "--csv")
    within_budget(roots_cost(count, len(paper.TABLE1) + len(extra_k), as_json or bool(csv_path)), force=force,
                  hint="lower --count")
    t = table1(extra_k=extra_k, count=count)
    if csv_path:
        write_atomic(csv_path, t.to_csv())
    if as_json:
        emit(t.to_dict())
    else:
        click.echo(str(t))
    wrote(csv_path, as_json=as_json)


@click.command("roots", short_help="A complete family of roots: zeros and poles of the arm.")
@click.argument("family", type=click.Choice(FAMILIES))
@number_option("--count", rng=ROOT_COUNT_RANGE, default=10, help="Number of roots n = 1..N.")
@click.option("--k", type=KType(allow_minus_inf=True), default=None,
              help="Output weight (output-zeros only). Range: [-1e6, 1) or -inf.")
@number_option("--epsilon", rng=EPSILON_RANGE, default=None,
               help="Dimensionless hub inertia for force-poles (default: from the arm).")
@force_option
@arm_options
def roots_cmd(family, count, k, epsilon, force, arm, as_json):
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
    within_budget(roots_cost(count, 1, as_json), force=force, hint="lower --count")
    rs = find_roots(family, count, k=k, epsilon=epsilon)
    if as_json:
        emit(rs.to_dict())
    else:
        click.echo(str(rs))
        if not rs.all_real:
            click.echo(f"{len(rs.not_real)} of {count} roots are not real (merged pairs left the axis); "
                       "see --json 'not_real'.")


@click.command("arm", short_help="The arm's parameters and the derived epsilon and T.")
@arm_options
def arm_cmd(arm, as_json):
    """Show the arm's parameters and derived epsilon = I_h/(rho l^3), T = sqrt(rho l^4/EI)."""
    if as_json:
        emit(arm.to_dict())
    else:
        click.echo(str(arm))
