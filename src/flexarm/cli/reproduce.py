"""``flexarm reproduce``: the whole study as a self-contained, audited HTML report."""

from __future__ import annotations

import click

from ..report.runner import check_out_dir, report_process, run_report, write_report
from ._common import arm_options, emit, warn


def register(group: click.Group) -> None:
    group.add_command(reproduce_cmd)


def _command_line(out_dir, params, quick, certified, robustness=False, real_arms=False) -> str:
    parts = ["flexarm", "reproduce", "--out", str(out_dir)]
    if params:
        parts += ["--params", str(params)]
    if quick:
        parts.append("--quick")
    if certified:
        parts.append("--certified")
    if robustness:
        parts.append("--robustness")
    if real_arms:
        parts.append("--real-arms")
    return " ".join(parts)


def summary_lines(report, out) -> list:
    """What ``flexarm reproduce`` prints at the end: the verdict counts, the errata, the steps, the page."""
    s = report.summary()
    v = ", ".join(f"{n} {k}" for k, n in s["verdicts"].items() if n)
    lines = [f"{s['claims']} claims: {v}"]
    if s["errata"]:
        lines.append(f"{s['errata']} errata (claims that disagree or do not hold): listed in the page's Errata")
    if s["findings"]:
        lines.append(f"{s['findings']} findings beyond the paper")
    failed, skipped = s["steps_failed"], s["steps_skipped"]
    lines.append(f"{s['steps']} steps in {s['seconds']:.1f} s: {s['steps_ok']} ok"
                 + (f", {len(skipped)} skipped" if skipped else "")
                 + (f", {len(failed)} FAILED ({', '.join(failed)})" if failed else ""))
    lines.append(f"report: {out / 'index.html'}")
    return lines


@click.command("reproduce", short_help="Reproduce and audit the paper as one HTML report.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="report", show_default=True,
              help="Report directory (created; a previous report there is replaced, any other directory is refused).")
@click.option("--quick", is_flag=True, help="Smaller grids and fewer modes: the same claims, faster; figures as "
              "PNG only (no SVG).")
@click.option("--certified", is_flag=True,
              help="Also run the certified (interval-arithmetic) steps, where available (results.json says which).")
@click.option("--robustness", is_flag=True,
              help="Also run the steps beyond the paper: the robustness study (hub-inertia mismatch, delay, damping, "
                   "sensor gains, Monte Carlo), in its own section of the report: about 15 s more on a 2-core "
                   "machine, up to 45 s when it is busy.")
@click.option("--real-arms", "real_arms", is_flag=True,
              help="Also run the steps beyond the paper on real arms (tip mass and rotary inertia, compliant "
                   "contact, damping: the sets of k, the contact mode, the output redefinition); always run for a "
                   "real arm in --params.")
@arm_options
def reproduce_cmd(out_dir, quick, certified, robustness, real_arms, arm, as_json):
    """Reproduce and audit the paper: every table, figure and claim, as DIR/index.html.

    Writes DIR/index.html (one self-contained page: summary, claims table with
    verdicts, figures, errata, arm and software versions, timings),
    DIR/results.json (the claims, every computed table and number, the time
    of each step), DIR/tables/*.csv and DIR/figures/*.png|svg (--quick: PNG only). A failing step
    is reported in the page and the exit code is 1; the other steps still run.
    With --params, printed values that depend on the paper's arm are marked
    'not applicable'. With --robustness the page gets a section "Beyond the
    paper: robustness" (findings, not claims of the paper, plus the one paper
    claim they bear on).
    """
    params = click.get_current_context().params.get("params")
    check_out_dir(out_dir)  # refuse a foreign directory before any work
    command = _command_line(out_dir, params, quick, certified, robustness, real_arms)
    with report_process():  # matplotlib imported, the garbage collector tuned: once, before the lanes start
        report = run_report(arm, quick=quick, certified=certified, robustness=robustness, command=command,
                            params=params, real_arms=real_arms)
        if certified and not report.options["certified_steps"]:
            warn("--certified: no certified (interval-arithmetic) step is available yet; all results are floating "
                 "point")
        out = write_report(report, out_dir)
    s = report.summary()
    if as_json:
        emit({"out": str(out), "index": str(out / "index.html"), "results": str(out / "results.json"),
              "summary": s, "certified": report.certified_info(), "robustness": report.robustness_info()})
    else:
        for line in summary_lines(report, out):
            click.echo(line)
    if report.failed:
        raise click.exceptions.Exit(1)
