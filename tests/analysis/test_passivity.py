"""Passivity of G_yu/s_hat: residues, Eq. (27), interlacing, positive-real test, verdicts at the boundaries."""

import json

import numpy as np
import pytest

from flexarm.analysis.minphase import K_LIMIT
from flexarm.analysis.passivity import (
    PASSIVE_K_MAX,
    interlacing,
    passivity,
    positive_real_test,
    residue_convergence,
    residues,
    residues_eq27,
    residues_numeric,
)
from flexarm.model.arm import PAPER_ARM

L = PAPER_ARM.length


@pytest.mark.parametrize("k", [-1000.0, -1.0, 0.0, 0.3, 0.5, 0.55, 0.7])
def test_exact_residues_match_the_closed_form_function(k):
    A0, A = residues(k, 12)
    assert A0 == pytest.approx(1 / L)
    i = np.arange(1, 13)
    np.testing.assert_allclose(A, (2 / L) * (1 - k + k * (-1.0) ** i), rtol=1e-15)
    # independent: the limit (s^2 + w_i^2) G/s^2 of the closed-form G_yu near each pole
    num = residues_numeric(k, 12)
    assert np.max(np.abs(num - A)) <= 1e-7 * np.max(np.abs(A))  # O(h^2) + O(eps/h), h = 1e-5


def test_passivity_verdict_just_inside_and_outside_the_boundary():
    b = PASSIVE_K_MAX
    for k in (b - 1e-9, b):
        r = passivity(k)
        assert r.passive and r.minimum_phase
    r = passivity(b + 1e-9)
    assert not r.passive and r.minimum_phase
    # the numerical positive-real test and the numerical residues see the same boundary (at +-1e-6)
    assert positive_real_test(b - 1e-6)["passes"] and not positive_real_test(b + 1e-6)["passes"]
    assert np.all(residues_numeric(b - 1e-6, 8)[0::2] > 0) and np.all(residues_numeric(b + 1e-6, 8)[0::2] < 0)


def test_minimum_phase_flag_just_inside_and_outside_its_boundary():
    assert passivity(K_LIMIT - 1e-9).minimum_phase
    r = passivity(K_LIMIT + 1e-9)
    assert not r.minimum_phase and not r.passive


def test_interlacing():
    for k in (-1000.0, -1.0, 0.0, 0.3, 0.4999):
        il = interlacing(k, 30)
        assert il["strict"] and il["zeros_between_poles"] == [1] * 30
    il = interlacing(0.5, 30)  # zeros at n pi (odd n) cancel the poles
    assert not il["strict"] and il["after_cancellation"]
    assert il["cancelled_poles"] == list(range(1, 30, 2))
    il = interlacing(0.55, 30)  # minimum phase but not passive: two zeros between poles 2m-1 and 2m
    assert not il["strict"] and not il["after_cancellation"]
    assert il["zeros_between_poles"] == [0, 2] * 15


def test_reasons_and_json():
    r = passivity(0.55)
    d = json.loads(json.dumps(r.to_dict()))
    assert {"k", "minimum_phase", "passive", "interlacing", "residues", "reason"} <= set(d)
    assert d["minimum_phase"] and not d["passive"] and "two zeros" in d["reason"]
    assert d["residues"][0] == pytest.approx(1 / L) and d["residues"][1] < 0
    assert "cancel" in passivity(0.5).reason
    assert "neither" in passivity(0.7).reason


def test_eq27_converges_at_fourth_order_and_the_printed_prefactor_does_not():
    for k in (0.0, 0.4, -10.0):
        conv = residue_convergence(k, pairs=(12, 25, 50, 100, 200, 400))
        assert -4.4 < conv["slope"] < -3.6, conv
        assert conv["rows"][-1]["max_rel_error"] < 1e-7
        assert conv["rows"][-1]["max_rel_error_printed"] > 0.5  # the printed 1/w_ai^2 prefactor is wrong


def test_eq27_stable_for_many_pairs():
    A = residues_eq27(0.3, 20000, [1, 2, 3])
    np.testing.assert_allclose(A, residues(0.3, 3)[1], rtol=1e-12)


def test_cli_passivity(run_cli):
    code, out, err = run_cli("passivity", "--k", "0.4", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["passive"] and d["interlacing"] and d["k"] == 0.4
    assert len(d["residues"]) == 11
    code, out, err = run_cli("passivity", "--k", "0.55")
    assert code == 0 and "passive = False" in out
