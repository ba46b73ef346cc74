"""The report's real-arm steps (``reproduce --real-arms``): findings, figures, the claim, and a real arm in --params."""

from __future__ import annotations

import json
import math

from flexarm import PAPER_ARM
from flexarm.report.claims import DOES_NOT_HOLD, FINDING
from flexarm.report.runner import run_report, write_report
from flexarm.report.steps import STEPS

REAL = [s for s in STEPS if s.name.startswith("realarms_")]


def test_real_arm_steps_are_their_own_group():
    assert [s.name for s in REAL] == ["realarms_modes", "realarms_engine", "realarms_rigid", "realarms_compliant",
                                      "realarms_output", "realarms_arms"]
    assert all(s.real_arms and not s.robustness and s.section == "beyond the paper" for s in REAL)
    rep = run_report(PAPER_ARM, quick=True, steps=REAL, progress=False)
    assert all(r.status == "skipped" and "--real-arms" in r.note for r in rep.records)


def test_real_arm_steps_quick(tmp_path):
    rep = run_report(PAPER_ARM, quick=True, steps=REAL, progress=False, real_arms=True)
    assert not rep.failed, [(r.name, r.error) for r in rep.records]
    by = {c.id: c for c in rep.claims + rep.findings}
    assert by["realarms_arms.globally_stable"].verdict == DOES_NOT_HOLD  # the compliant example is unstable
    assert all(f.verdict == FINDING for f in rep.findings) and len(rep.findings) == 7
    num = {r.name: r.result.numbers for r in rep.records}
    assert num["realarms_modes"]["textbook_worst_relative_error"] < 1e-8
    assert num["realarms_modes"]["contact_mode"]["count_added"] == 1
    assert num["realarms_engine"]["paper_closed_forms_max_relative"] < 1e-13
    assert abs(min(num["realarms_rigid"]["passive_k_max"][:2]) - (math.sqrt(2) - 1)) < 1e-6
    assert num["realarms_compliant"]["cross_checks_agree"]
    assert num["realarms_output"]["stability_degree_y_tip"] > 0 > num["realarms_output"]["stability_degree_y"]
    out = write_report(rep, tmp_path / "rep")
    res = json.loads((out / "results.json").read_text())
    assert res["options"]["real_arms"] is True
    assert (out / "figures" / "realarms_compliant-passive_map.png").is_file()


def test_a_real_arm_in_params_audits_the_paper_model(tmp_path):
    arm = PAPER_ARM.replace(tip_mass=0.05, tip_inertia=2e-5, name="sensor")
    steps = [STEPS.get("arm"), STEPS.get("realarms_arms")]
    rep = run_report(arm, quick=True, steps=steps, progress=False)
    assert not rep.failed and rep.options["real_arm"] and rep.options["real_arms"]
    arm_rec = rep.records[0]
    assert arm_rec.result.numbers["is_paper_arm"] and "real arm" in arm_rec.result.summary
    assert "study" in rep.records[1].result.numbers["arms"]
