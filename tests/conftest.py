"""Shared test fixtures.

Conventions (keep ``make test`` fast; it aims at 3 minutes on 2 cores):

* An expensive result that several tests read -- a whole report, a study -- is a **session fixture built
  once per test run**, shared by the pytest-xdist workers through :func:`build_once` (the first worker
  builds it into the run's common temporary directory, the others wait and read the same files). Reuse
  ``quick_report`` and ``quick_robustness_report`` instead of running ``flexarm reproduce`` again; treat
  what they return as read-only.
* A new test that needs a report of its own (another arm, a failing step) runs the smallest set of steps
  that shows what it checks (``run_report(steps=[...])``).
* Each script of ``examples/`` runs once, in ``tests/test_examples.py``; a check of an example's results
  goes into its ``EXTRA`` table there, not into another ``runpy`` of the script.
* No test asserts a wall time (the machine is shared); timing belongs in ``benchmarks/``.
"""

import json
import os
import time

import matplotlib
import pytest

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture
def run_cli(capsys):
    """Run the flexarm CLI in-process; returns (exit_code, stdout, stderr)."""
    from flexarm.cli import main

    def run(*args):
        code = main([str(a) for a in args])
        out, err = capsys.readouterr()
        return code, out, err

    return run


def build_once(tmp_path_factory, name: str, build, timeout: float = 1800.0):
    """Run ``build(directory) -> JSON-able`` once per test run (all xdist workers); return ``(value, directory)``.

    The first caller creates ``<run tmp>/<name>.lock`` (``mkdir`` is atomic) and builds into
    ``<run tmp>/<name>``; every other caller waits for ``<name>.json`` and reads the same value. A build
    that raises is reported to every caller.
    """
    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent  # the directory all workers of this run share
    target, lock, value = root / name, root / f"{name}.lock", root / f"{name}.json"
    try:
        os.mkdir(lock)
    except FileExistsError:
        t = time.monotonic()
        while not value.exists():
            if time.monotonic() - t > timeout:
                raise TimeoutError(f"{name} was not built within {timeout:g} s by another worker") from None
            time.sleep(0.2)
        got = json.loads(value.read_text())
    else:
        try:
            got = {"value": build(target)}
        except Exception as e:  # noqa: BLE001 -- every worker sees the failure
            got = {"error": f"{type(e).__name__}: {e}"}
        tmp = value.with_suffix(".tmp")
        tmp.write_text(json.dumps(got))
        tmp.replace(value)
    if "error" in got:
        raise RuntimeError(f"building {name} failed: {got['error']}")
    return got["value"], target


def _report(args):
    def build(out):
        from flexarm.cli import main

        return main(["reproduce", "--out", str(out), *args])

    return build


@pytest.fixture(scope="session")
def quick_report(tmp_path_factory):
    """`flexarm reproduce --quick` once per test run: (exit code, report dir, results.json)."""
    code, out = build_once(tmp_path_factory, "quick-report", _report(["--quick"]))
    return code, out, json.loads((out / "results.json").read_text())


@pytest.fixture(scope="session")
def quick_robustness_report(tmp_path_factory):
    """`flexarm reproduce --quick --robustness` once per test run: (exit code, report dir, results.json).

    Shared by tests/report/test_report.py (the "Beyond the paper" section) and tests/report/test_browser.py (the page).
    """
    code, out = build_once(tmp_path_factory, "quick-robustness-report", _report(["--quick", "--robustness"]))
    return code, out, json.loads((out / "results.json").read_text())
