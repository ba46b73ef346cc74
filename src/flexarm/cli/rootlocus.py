"""``flexarm rootlocus``: the root-locus figures (Fig. 2 zeros, Fig. 4 gain).

The group is defined here; its subcommands live with their analyses and add
themselves with ``rootlocus_group.add_command(...)``.
"""

from __future__ import annotations

import click


@click.group("rootlocus", short_help="Root loci: zeros in k (Fig. 2), poles in k_I (Fig. 4).")
def rootlocus_group():
    """Root-locus figures: `zeros` (Fig. 2, k from -inf to 1) and `gain` (Fig. 4, k_I from 0 to inf)."""


def register(group: click.Group) -> None:
    group.add_command(rootlocus_group)
