"""Shared pieces of the ``flexarm`` command line: options, output, errors."""

from __future__ import annotations

import functools
import json

import click

from ..fileio import json_ready
from ..model.arm import load_arm

__all__ = ["KType", "arm_options", "console", "emit", "warn"]


class KType(click.ParamType):
    """The output weight k: a real number < 1 (``-inf`` where allowed)."""

    name = "K"

    def __init__(self, allow_minus_inf: bool = False):
        self.allow_minus_inf = allow_minus_inf

    def convert(self, value, param, ctx):
        from ..validation import InputError, check_k

        try:
            return check_k(value, allow_minus_inf=self.allow_minus_inf)
        except InputError as e:
            self.fail(str(e), param, ctx)


def arm_options(func):
    """Add ``--params FILE`` and ``--json`` to a command; pass ``arm`` and ``as_json``."""

    @click.option("--params", "params", type=click.Path(dir_okay=False), default=None,
                  help="TOML file with the arm (rho, length, EI, hub_inertia); default: the paper's arm.")
    @click.option("--json", "as_json", is_flag=True, help="Print machine-readable JSON on stdout.")
    @functools.wraps(func)
    def wrapper(*args, params=None, as_json=False, **kwargs):
        arm = load_arm(params)
        return func(*args, arm=arm, as_json=as_json, **kwargs)

    return wrapper


def emit(obj) -> None:
    """Print strict JSON on stdout."""
    click.echo(json.dumps(json_ready(obj), indent=2))


def console():
    """A rich console on stderr (progress, warnings) that never pollutes --json output."""
    from rich.console import Console

    return Console(stderr=True)


def warn(message: str) -> None:
    """A one-line warning on stderr."""
    click.echo(f"Warning: {message}", err=True)


