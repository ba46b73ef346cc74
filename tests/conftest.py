import os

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


@pytest.fixture(scope="session")
def quick_report(tmp_path_factory):
    """`flexarm reproduce --quick` once per session: (exit code, report dir, results.json).

    Shared by tests/report/test_report.py (the report's content) and tests/report/test_browser.py (the page).
    """
    import json

    from flexarm.cli import main

    out = tmp_path_factory.mktemp("quick") / "report"
    code = main(["reproduce", "--out", str(out), "--quick"])
    return code, out, json.loads((out / "results.json").read_text())


@pytest.fixture(scope="session")
def quick_robustness_report(tmp_path_factory):
    """`flexarm reproduce --quick --robustness` once per session: (exit code, report dir, results.json).

    Shared by tests/report/test_report.py (the "Beyond the paper" section) and tests/report/test_browser.py (the page).
    """
    import json

    from flexarm.cli import main

    out = tmp_path_factory.mktemp("robustness") / "report"
    code = main(["reproduce", "--out", str(out), "--quick", "--robustness"])
    return code, out, json.loads((out / "results.json").read_text())
