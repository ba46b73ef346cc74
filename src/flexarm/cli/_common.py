"""Shared pieces of the ``flexarm`` command line: typed options, the budget, output paths, errors.

Numeric options
---------------
Every numeric option is typed with the :class:`~flexarm.validation.Range` of the
parameter it sets (:class:`Number`, :func:`number_option`): the help text shows the
range, and a value outside it -- NaN, an infinity, too large, too small, not an
integer -- is refused before any work with one line naming the option, e.g.
``Error: --ki must be <= 1e6 (valid range [1e-6, 1e6]; ...), got '1e308'`` (exit 2).
To add an option with a range::

    from ..simulate.limits import T_END_RANGE
    @number_option("--t-end", "t_end", T_END_RANGE, default=2.0, help="Final time [s].")

and check the same range in the API function (``T_END_RANGE.check("t_end", t_end)``), so
that the command line and the API refuse the same values. A new range goes next to the
method it limits (``flexarm.control.limits``, ``flexarm.simulate.limits``, ...), with the
reason in ``why``.

Budget
------
A command estimates its cost from its inputs (:mod:`flexarm.budget`) and calls
:func:`within_budget` before it starts; :func:`force_option` adds ``--force`` (lift the
time limit) where a user may really want a long run.

Output paths
------------
:func:`output_path` checks an ``--out``/``--csv``/``--plot`` path before any work;
:mod:`flexarm.fileio` writes atomically and reports any failure as one line.
:func:`wrote` says in one line what a command wrote.
"""

from __future__ import annotations

import contextlib
import functools
import json

import click

from ..budget import Cost, check_cost
from ..fileio import check_output_path, json_ready
from ..model.arm import load_arm
from ..validation import K_RANGE, K_RANGE_LIMIT, InputError, Range, parse_float

__all__ = ["KType", "Number", "NumberList", "arm_options", "console", "emit", "force_option", "number_option",
           "output_path", "status", "warn", "within_budget", "wrote"]

#: API parameter names whose command-line option is spelled differently
_API_NAMES = {"k_I": "ki", "t_end": "t_end"}


def option_name(param) -> str:
    """The option as the user typed it (``--ki``), or the parameter's name."""
    if param is None:
        return "value"
    opts = [o for o in getattr(param, "opts", ()) if o.startswith("--")]
    return opts[0] if opts else (param.human_readable_name if hasattr(param, "human_readable_name") else param.name)


class Number(click.ParamType):
    """A number in a :class:`~flexarm.validation.Range`, parsed from the command line.

    NaN, infinities (unless the range allows them), values outside the range and, for integer
    ranges, non-integers are refused with :class:`~flexarm.validation.InputError` naming the option.
    """

    def __init__(self, rng: Range):
        self.range = rng
        self.name = "integer" if rng.integer else "number"

    def get_metavar(self, param, ctx=None):  # click >= 8.2 passes ctx
        return "INT" if self.range.integer else "FLOAT"

    def convert(self, value, param, ctx):
        name = option_name(param)
        if isinstance(value, str):
            x = parse_float(name, value)
            shown = value
        else:
            x, shown = value, value
        try:
            return self.range.check(name, x)
        except InputError as e:
            if isinstance(value, str) and str(e).endswith(f", got {x!r}"):  # show the text as typed
                raise InputError(str(e)[: -len(f", got {x!r}")] + f", got {shown!r}", name) from None
            raise

    def __repr__(self) -> str:
        return f"Number({self.range.text()})"


class NumberList(Number):
    """Comma-separated numbers, each in the range (``--modes 1,2,4,6``); converts to a tuple."""

    def get_metavar(self, param, ctx=None):
        return "INT[,INT...]" if self.range.integer else "FLOAT[,FLOAT...]"

    def convert(self, value, param, ctx):
        if isinstance(value, (tuple, list)):
            return tuple(value)
        parts = [p.strip() for p in str(value).split(",")]
        if not any(parts):
            raise InputError(f"{option_name(param)} needs at least one value, got {value!r}", option_name(param))
        return tuple(super(NumberList, self).convert(p, param, ctx) for p in parts if p)


class KType(Number):
    """The output weight k: a real number in [-1e6, 1) (``-inf`` where allowed)."""

    def __init__(self, allow_minus_inf: bool = False):
        self.allow_minus_inf = allow_minus_inf
        super().__init__(K_RANGE_LIMIT if allow_minus_inf else K_RANGE)
        self.name = "K"

    def get_metavar(self, param, ctx=None):
        return "K"


def number_option(*decls, rng: Range, help: str, **kwargs):
    """``click.option`` typed :class:`Number` (``rng``), its range appended to the help text."""
    kwargs.setdefault("show_default", kwargs.get("default") is not None and not kwargs.get("multiple"))
    return click.option(*decls, type=Number(rng), help=f"{help} Range: {rng.describe()}.", **kwargs)


def force_option(func):
    """Add ``--force``: run even when the estimated time exceeds the budget (memory is always limited)."""
    return click.option("--force", "force", is_flag=True,
                        help="Run even if the estimated time exceeds the budget (60 s; the 8 GB memory limit "
                             "always holds).")(func)


def within_budget(cost: Cost, *, force: bool = False, hint: str = "", study: bool = False) -> Cost:
    """Refuse (exit 2, the estimate and the limit) a computation beyond the budget; see :mod:`flexarm.budget`."""
    return check_cost(cost, force=force, hint=hint, study=study)


def output_path(path, option: str, *, directory: bool = False, suffixes=None):
    """Check an output path before any work (None passes); see :func:`flexarm.fileio.check_output_path`."""
    if path is None:
        return None
    return check_output_path(path, option, directory=directory, suffixes=suffixes)


def _rename(e: InputError, ctx) -> InputError:
    """Name the command-line option in an error the API raised with its parameter name (``t_end`` -> ``--t-end``)."""
    p = getattr(e, "param", None)
    if not p or ctx is None or str(e).startswith("-"):
        return e
    target = _API_NAMES.get(p, p)
    for q in ctx.command.params:
        if isinstance(q, click.Option) and q.name in (target, p):
            opt = option_name(q)
            msg = str(e)
            if msg.startswith(p + " ") or msg.startswith(p + ":"):
                new = type(e)(opt + msg[len(p):], opt)
                return new
    return e


def arm_options(func):
    """Add ``--params FILE`` and ``--json`` to a command; pass ``arm`` and ``as_json``.

    Errors the API raises with its parameter names are reported with the option names.
    """

    @click.option("--params", "params", type=click.Path(dir_okay=False), default=None,
                  help="TOML file with the arm (rho, length, EI, hub_inertia); default: the paper's arm.")
    @click.option("--json", "as_json", is_flag=True, help="Print machine-readable JSON on stdout.")
    @functools.wraps(func)
    def wrapper(*args, params=None, as_json=False, **kwargs):
        try:
            arm = load_arm(params)
            return func(*args, arm=arm, as_json=as_json, **kwargs)
        except InputError as e:
            renamed = _rename(e, click.get_current_context(silent=True))
            if renamed is e:
                raise
            raise renamed from None

    return wrapper


def emit(obj) -> None:
    """Print strict JSON on stdout (NaN as null, infinities as "inf"/"-inf"; see :func:`flexarm.fileio.json_ready`)."""
    click.echo(json.dumps(json_ready(obj), indent=2, allow_nan=False))


def console():
    """A rich console on stderr (progress, warnings) that never pollutes --json output."""
    from rich.console import Console

    return Console(stderr=True)


def warn(message: str) -> None:
    """A one-line warning on stderr."""
    click.echo(f"Warning: {message}", err=True)


def wrote(*paths, as_json: bool = False) -> None:
    """One line saying which files a command wrote (stdout; stderr with ``--json``, which keeps stdout JSON)."""
    shown = [str(p) for p in paths if p is not None]
    if shown:
        click.echo(f"wrote {', '.join(shown)}", err=as_json)


@contextlib.contextmanager
def status(cost: Cost, what: str, *, threshold: float = 3.0):
    """A spinner with the estimate on stderr while a long computation runs (terminal only)."""
    con = console()
    if cost.seconds < threshold or not con.is_terminal:
        yield
        return
    with con.status(f"{what} (estimated {cost.seconds:.0f} s)"):
        yield
