"""The report's real-arm steps (``reproduce --real-arms``): findings, figures, the claim, and a real arm in --params."""

from __future__ import annotations

import json
import math

from flexarm import PAPER_ARM
from flexarm.report.claims import DOES_NOT_HOLD, FINDING
from flexarm.report.runner import run_report, write_report
from flexarm.report.step import Context
from flexarm.report.steps import STEPS
from flexarm.report.steps import realarms as R

REAL = [s for s in STEPS if s.name.startswith("realarms_")]


def test_real_arm_steps_are_their_own_group(tmp_path):
    assert [s.name for s in REAL] == ["realarms_modes", "realarms_engine", "realarms_rigid", "realarms_compliant",
                                      "realarms_output", "realarms_arms"]
    assert all(s.real_arms and not s.robustness and s.section == "beyond the paper" for s in REAL)
    rep = run_report(PAPER_ARM, quick=True, steps=REAL, progress=False)
    assert all(r.status == "skipped" and "--real-arms" in r.note for r in rep.records)
    cheap = [STEPS.get("realarms_engine")]
    rep = run_report(PAPER_ARM, quick=True, steps=cheap, progress=False, real_arms=True)
    assert not rep.failed and rep.records[0].section == "beyond the paper"
    out = write_report(rep, tmp_path / "rep")
    res = json.loads((out / "results.json").read_text())
    assert res["options"]["real_arms"] is True and res["findings"][0]["id"] == "realarms_engine.agreement"


def test_real_arm_steps_quick():
    """Each step's numbers, findings and claim (the step functions on a quick context; figures not rendered)."""
    ctx = Context(quick=True, real_arms=True)
    res = {f.__name__: f(ctx) for f in (R.modes_step, R.engine_step, R.rigid_step, R.compliant_step, R.output_step,
                                         R.arms_step)}
    claims = [c for r in res.values() for c in r.claims]
    by = {c.id: c for c in claims}
    assert by["realarms_arms.globally_stable"].verdict == DOES_NOT_HOLD  # the compliant example is unstable
    assert sum(c.verdict == FINDING for c in claims) == 7
    num = {k: r.numbers for k, r in res.items()}
    assert num["modes_step"]["textbook_worst_relative_error"] < 1e-8
    assert num["modes_step"]["contact_mode"]["count_added"] == 1
    assert num["engine_step"]["paper_closed_forms_max_relative"] < 1e-13
    assert abs(min(num["rigid_step"]["passive_k_max"][:2]) - (math.sqrt(2) - 1)) < 1e-6
    assert num["compliant_step"]["cross_checks_agree"]
    assert num["output_step"]["stability_degree_y_tip"] > 0 > num["output_step"]["stability_degree_y"]
    assert all(r.figures for k, r in res.items() if k != "engine_step")


def test_a_real_arm_in_params_audits_the_paper_model():
    arm = PAPER_ARM.replace(tip_mass=0.05, tip_inertia=2e-5, name="sensor")
    rep = run_report(arm, quick=True, steps=[STEPS.get("arm")], progress=False)
    assert not rep.failed and rep.options["real_arm"] and rep.options["real_arms"]
    rec = rep.records[0]
    assert rec.result.numbers["is_paper_arm"] and "real arm" in rec.result.summary and not rep.arm.is_paper_arm
    ctx = Context(arm=arm.paper_model(), quick=True, real_arms=True, shared={"real_arm": arm})
    assert "study" in R.arms_step(ctx).numbers["arms"]
