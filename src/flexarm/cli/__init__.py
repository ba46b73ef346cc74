"""The ``flexarm`` command: one entry point, one subcommand per analysis.

Every subcommand accepts ``--params arm.toml`` (default: the paper's arm) and
``--json``. Bad input prints ``Error: <one line>`` on stderr and exits with
code 2, never a traceback.

The command-line layer, the top of the package: it may import every layer below it (report, study,
control, simulate, analysis, model and the shared modules); nothing imports it but ``__main__``.
"""

from __future__ import annotations

import gc
import importlib
import os
import sys
import warnings

import click

from .._version import __version__
from ..validation import InputError

#: modules under flexarm.cli that define commands (each exposes ``register(group)``)
COMMAND_MODULES = [
    "roots",
    "rootlocus",
    "closedloop",
    "reproduce",
    "minphase",
    "simulate",
    "sweep",
    "modes",
    "export",
    "preload",
]


@click.group(context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100})
@click.version_option(__version__, prog_name="flexarm")
def cli():
    """Exact analysis, design and simulation of force control for a constrained flexible arm.

    Reproduces and audits Liu & Lin (2013), Trans. CSME 37(3). Start with
    `flexarm reproduce` (the whole paper) or `flexarm table1`.
    """


for _name in COMMAND_MODULES:
    importlib.import_module(f"{__name__}.{_name}").register(cli)


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _show_warning(message, category, filename, lineno, file=None, line=None):
    click.echo(f"Warning: {_one_line(message)}", err=True)


def main(argv=None) -> int:
    """Run the CLI; map :class:`InputError` and usage errors to exit code 2.

    Floating-point warnings of numpy are not printed (a result that is not finite is an error of its
    own); an unexpected exception is one ``Error:`` line with exit code 1 (``FLEXARM_TRACEBACK=1``
    shows the traceback).
    """
    import numpy as np

    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore", RuntimeWarning)
            warnings.showwarning = _show_warning  # flexarm's own warnings: one line each
            rv = cli.main(args=argv, prog_name="flexarm", standalone_mode=False)
    except InputError as e:
        click.echo(f"Error: {_one_line(e)}", err=True)
        return 2
    except click.exceptions.UsageError as e:
        hint = f" (see '{e.ctx.command_path} --help')" if e.ctx is not None and e.ctx.parent else ""
        click.echo(f"Error: {_one_line(e.format_message())}{hint}", err=True)
        return 2
    except click.exceptions.Abort:
        click.echo("Aborted.", err=True)
        return 1
    except click.exceptions.Exit as e:
        return e.exit_code
    except click.ClickException as e:
        e.show()
        return e.exit_code
    except BrokenPipeError:  # pragma: no cover
        return 1
    except RecursionError as e:
        click.echo(f"Error: input nested too deeply ({e})", err=True)
        return 2
    except Exception as e:  # a failure of flexarm itself: one line, not a traceback
        if os.environ.get("FLEXARM_TRACEBACK"):
            raise
        click.echo(f"Error: {type(e).__name__}: {_one_line(e)} (an unexpected failure; FLEXARM_TRACEBACK=1 "
                   "shows where)", err=True)
        return 1
    # a command that raises click.exceptions.Exit(code) (e.g. reproduce after a failed step) returns its code here
    return rv if isinstance(rv, int) and not isinstance(rv, bool) else 0


def run() -> None:  # pragma: no cover - the console script (a process of its own)
    """The ``flexarm`` command: :func:`main`, then the exit.

    The objects of the run (figures, roots, results) are left to the end of the process: ``gc.freeze``
    keeps the interpreter's final garbage collection from traversing them (about 0.25 s after a report).
    """
    rc = main()
    gc.freeze()
    sys.exit(rc)


if __name__ == "__main__":  # pragma: no cover
    run()
