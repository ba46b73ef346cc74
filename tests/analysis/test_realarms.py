"""Minimum phase and passivity of real arms (flexarm.analysis.realarms): the sets of k, certified."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexarm import PAPER_ARM
from flexarm.analysis.realarms import (
    _with_ratios,
    arm_zeros,
    crossover_beta,
    k_bounds_map,
    minimum_phase_set,
    minimum_phase_verdict,
    passivity_interval,
)
from flexarm.control import arm_plant, stability_degree
from flexarm.validation import InputError

SQ2 = math.sqrt(2.0)
SENSOR = PAPER_ARM.replace(tip_mass=0.05, tip_inertia=2e-5)
COMPLIANT = SENSOR.replace(contact_stiffness=5e4)


def test_the_general_analysis_reproduces_the_paper():
    """On the paper's boundary the residue and zero analysis give exactly k <= 1/2 and k <= 2 - sqrt 2."""
    pi = passivity_interval(PAPER_ARM.replace(tip_mass=0.1), 60)
    assert pi.k_min == -math.inf and abs(pi.k_max - 0.5) < 1e-12
    mp = minimum_phase_set(PAPER_ARM)
    assert mp.certified and abs(mp.k_max - (2 - SQ2)) < 1e-8 and mp.k_min == -math.inf


def test_rotary_inertia_on_a_rigid_surface():
    """Any J > 0: passive iff -(1 + sqrt2) <= k <= sqrt2 - 1 (the high modes), minimum phase for k < 1/2."""
    for ratio in (1e-6, 1e-3):
        a = PAPER_ARM.replace(tip_inertia=ratio * PAPER_ARM.rho * PAPER_ARM.length**3)
        pi = passivity_interval(a)
        assert abs(pi.k_max - (SQ2 - 1)) < 1e-9 and abs(pi.k_min + (1 + SQ2)) < 1e-9
        assert pi.limited_by["k_max"] == "high-mode limit"
        assert np.all(np.array(pi.tail["upper_bounds_last"]) > SQ2 - 1)  # approached from above
    mp = minimum_phase_set(SENSOR)
    assert mp.certified and mp.k_max == 0.5
    assert minimum_phase_verdict(SENSOR, 0.49)["minimum_phase"]


def test_stiff_spring_tends_to_sqrt2_minus_1():
    """A massless tip on a spring: the worst residue 1 - k - sqrt2 k sits where K = EI beta^3/l^3."""
    ks = [passivity_interval(_with_ratios(PAPER_ARM, contact_stiffness_ratio=K)).k_max for K in (1e4, 1e6, 1e8)]
    assert all(SQ2 - 1 < k < SQ2 - 1 + 2e-3 for k in ks)  # how close a mode comes to K = EI beta^3/l^3 varies
    assert ks[2] - (SQ2 - 1) < 1e-4
    assert math.isclose(crossover_beta(_with_ratios(PAPER_ARM, contact_stiffness_ratio=1e6)), 100.0, rel_tol=1e-9)


def test_passivity_predicts_the_closed_loop():
    """Just inside the passive set the loop is stable for a small k_I, just outside a mode grows."""
    pi = passivity_interval(COMPLIANT)
    assert pi.limited_by["k_max"] == "mode 5"  # the contact mode
    for k, stable in ((pi.k_max - 0.02, True), (pi.k_max + 0.02, False), (pi.k_min + 0.02, True),
                      (pi.k_min - 0.02, False)):
        assert (stability_degree(arm_plant(k, COMPLIANT), 0.5).value > 0) == stable, k
    res = pi.residues(0.4)
    assert res[4] < 0 and np.all(res[:4] > 0)


def test_tip_shear_output_restores_passivity():
    py, pt = passivity_interval(COMPLIANT), passivity_interval(COMPLIANT, output="y_tip")
    assert not py.contains(0.4) and pt.contains(0.4)
    assert abs(pt.k_max - (SQ2 - 1)) < 1e-9
    assert stability_degree(arm_plant(0.4, COMPLIANT, "y_tip"), 7.533).value > 0


def test_minimum_phase_set_is_certified_by_the_argument_principle():
    mp = minimum_phase_set(COMPLIANT)
    assert mp.certified and -1 < mp.k_min < 0 < mp.k_max < 0.5
    inside = minimum_phase_verdict(COMPLIANT, mp.k_max - 1e-3)
    outside = minimum_phase_verdict(COMPLIANT, mp.k_max + 1e-3)
    assert inside["minimum_phase"] and not outside["minimum_phase"] and outside["rhp_zeros"] >= 1
    z = arm_zeros(COMPLIANT, 0.3, 12)
    assert z.complete and z.rhp == 0 and z.beta.size == 12 and np.all(np.diff(z.beta) > 0)


def test_map_and_bad_input():
    m = k_bounds_map(PAPER_ARM, "contact_stiffness_ratio", [1e2, 1e4], "tip_mass_ratio", [0.0, 0.5])
    assert m["passive_max"].shape == (2, 2) and np.all(m["passive_max"] <= m["mp_max"] + 1e-12)
    with pytest.raises(InputError, match="undamped"):
        passivity_interval(COMPLIANT.replace(contact_damping=1.0))
    with pytest.raises(InputError, match="contact_stiffness must be > 0"):
        minimum_phase_set(PAPER_ARM.replace(contact_stiffness=0.0))
    with pytest.raises(InputError, match="map parameter"):
        k_bounds_map(PAPER_ARM, "stiffness", [1.0], "tip_mass_ratio", [0.0])
