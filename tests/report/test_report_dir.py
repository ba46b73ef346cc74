"""The report directory: a rewrite replaces only what the previous report wrote, and never touches anything else."""

from __future__ import annotations

import json
import os

import pytest

from flexarm import InputError
from flexarm.report import html as htmlreport
from flexarm.report.runner import MARKER, check_out_dir, run_report, write_report
from flexarm.report.step import Plot, StepList, StepResult, Table


def _steps(value=1.0, table=True):
    steps = StepList()

    @steps.add("one", "One number")
    def one(ctx):
        fig, ax = ctx.figure()
        ax.plot([0, 1], [0, value])
        tables = {"t": Table(["a"], [[value]], "a table")} if table else {}
        return StepResult(summary="s", numbers={"x": value}, tables=tables, figures={"line": Plot(fig, "a line")})

    return steps


def _report(tmp_path, value=1.0, table=True):
    out = tmp_path / "rep"
    write_report(run_report(steps=_steps(value, table), progress=False), out)
    return out


def _tree(out):
    return sorted(str(p.relative_to(out)) + ("/" if p.is_dir() and not p.is_symlink() else "")
                  for p in out.rglob("*"))


def _x(out):
    return json.loads((out / "results.json").read_text())["steps"]["one"]["numbers"]["x"]


@pytest.mark.parametrize("make, what", [
    (lambda out: (out / "mine").mkdir(), "a directory"),
    (lambda out: (out / "tables" / "mine").mkdir(), "a directory"),
    (lambda out: os.symlink(out.parent, out / "link"), "a symbolic link"),
    (lambda out: os.symlink("/no/such/target", out / "figures" / "dangling"), "a symbolic link"),
    (lambda out: (out / "notes.txt").write_text("mine"), "a file"),
])
def test_anything_the_report_did_not_write_is_refused_and_kept(tmp_path, make, what):
    out = _report(tmp_path)
    make(out)
    before = _tree(out)
    with pytest.raises(InputError) as e:
        write_report(run_report(steps=_steps(2.0), progress=False), out)
    msg = str(e.value)
    assert what in msg and "did not write" in msg and str(out) in msg
    assert _tree(out) == before and _x(out) == 1.0  # nothing replaced, nothing removed
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]  # no staging directory left


def test_a_listed_file_replaced_by_a_link_is_refused(tmp_path):
    out = _report(tmp_path)
    (out / "index.html").unlink()
    os.symlink("/etc/hostname", out / "index.html")
    with pytest.raises(InputError, match="a symbolic link"):
        check_out_dir(out)
    assert (out / "index.html").is_symlink()


def test_a_file_written_during_the_run_is_kept(tmp_path, monkeypatch):
    out = _report(tmp_path)
    real = htmlreport.render_html

    def meanwhile(report):  # someone writes into the directory while the report is being computed
        (out / "during.txt").write_text("user data")
        return real(report)

    monkeypatch.setattr(htmlreport, "render_html", meanwhile)
    with pytest.raises(InputError, match=r"a file '.*during.txt'"):
        write_report(run_report(steps=_steps(2.0), progress=False), out)
    assert (out / "during.txt").read_text() == "user data" and _x(out) == 1.0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]


def test_a_rewrite_replaces_exactly_what_the_previous_report_wrote(tmp_path):
    out = _report(tmp_path, 1.0, table=True)
    assert "tables/one-t.csv" in json.loads((out / MARKER).read_text())["files"]
    write_report(run_report(steps=_steps(3.0, table=False), progress=False), out)
    assert _x(out) == 3.0
    assert not (out / "tables").exists()  # the old report's table and its now empty directory are gone
    marker = json.loads((out / MARKER).read_text())
    assert sorted(marker["files"]) == sorted(p for p in _tree(out) if not p.endswith("/") and p != MARKER)
    write_report(run_report(steps=_steps(4.0), progress=False), out)  # and back
    assert _x(out) == 4.0 and (out / "tables" / "one-t.csv").is_file()


def test_cli_refuses_a_report_dir_with_a_user_subdirectory_and_symlink(run_cli, tmp_path):
    out = _report(tmp_path)
    (out / "figures" / "keep").mkdir()
    os.symlink(tmp_path, out / "up")
    code, _, err = run_cli("reproduce", "--quick", "--out", out)
    assert code == 2 and err.startswith("Error: ") and err.count("\n") == 1
    assert "figures/keep" in err and "up" in err
    assert (out / "figures" / "keep").is_dir() and (out / "up").is_symlink()
