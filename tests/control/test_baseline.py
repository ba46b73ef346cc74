"""Baseline: integral control of the contact force through the joint torque (G_lambda_tau, Eq. 16)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from flexarm import PAPER_ARM, G_lambda_tau
from flexarm.control.baseline import LambdaTauPlant, baseline_poles, baseline_study
from flexarm.control.plant import TruncatedPlant
from flexarm.fileio import json_ready


def test_baseline_poles_exact_and_counted():
    cl = baseline_poles(5.0, radius=300)
    assert cl.count_check["agree"]
    assert np.max(cl.residual) < 1e-10
    assert np.any(cl.s_hat.real > 0)  # unstable


def test_unstable_for_small_gain_first_order():
    """Mode n moves by -k_I l A_n / 2; A_1 < 0 so it enters Re s > 0 at once."""
    plant = LambdaTauPlant()
    m = plant.tf.modal(4)
    assert m.A[0] < 0 < m.A[1]
    ki = 1e-4
    cl = baseline_poles(ki, radius=100)
    p1 = cl.s_hat[cl.mode == 1][0]
    assert p1.real > 0
    assert p1.real == pytest.approx(-ki * PAPER_ARM.length * m.A[0] / 2, rel=1e-3)


def test_no_imaginary_axis_crossing():
    """G_lambda_tau(j w) is real, so the loop function k_I l G/(j w) is purely imaginary."""
    w = np.linspace(0.1, 500, 3001)
    g = G_lambda_tau()(1j * w)
    assert np.max(np.abs(g.imag) / (1 + np.abs(g.real))) < 1e-12


def test_study_and_truncation_agree_on_instability():
    b = baseline_study([0.01, 1.0, 30.0], radius=200)
    assert b.critical_gain == 0.0
    assert np.all(b.unstable > 0) and np.all(b.max_re > 0)
    # N = 1 product truncation of Eq. (17): s^3/w^2 - k_I s^2/z + ... has a negative coefficient (Routh)
    m = G_lambda_tau().modal(1)
    tp = TruncatedPlant(m.A0, np.array([m.A[0]]), m.omega, PAPER_ARM.length)
    assert np.max(tp.closed_loop_poles(1.0).real) > 0
    d = b.to_dict()
    json.dumps(json_ready(d))
    assert "critical gain" in str(b)


def test_cli_baseline(run_cli):
    code, out, err = run_cli("baseline", "--ki", "1", "--ki", "10", "--radius", "100", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["critical_gain"] == 0.0 and len(d["gains"]) == 2
    code, out, err = run_cli("baseline", "--ki", "-3")
    assert code == 2 and "k_I" in err
