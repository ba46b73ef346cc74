"""``flexarm reproduce``: reproduce the paper (for now: Table 1)."""

from __future__ import annotations

from pathlib import Path

import click

from ..fileio import write_atomic, write_json
from ..tables import table1
from ._common import arm_options, emit


def register(group: click.Group) -> None:
    group.add_command(reproduce_cmd)


@click.command("reproduce")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="report", show_default=True,
              help="Output directory.")
@arm_options
def reproduce_cmd(out_dir, arm, as_json):
    """Reproduce the paper on the arm: Table 1 with every printed entry checked."""
    out = Path(out_dir)
    t = table1()
    write_atomic(out / "table1.csv", t.to_csv())
    write_json(out / "results.json", {"arm": arm.to_dict(), "table1": t.to_dict()})
    if as_json:
        emit({"out": str(out), "table1": t.to_dict()["summary"]})
    else:
        click.echo(str(t))
        click.echo(f"\nwritten: {out / 'table1.csv'}, {out / 'results.json'}")
