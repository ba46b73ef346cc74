"""The integral force loop on a real arm (flexarm.control.armplant): plants, poles, tail, the stiff limit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexarm import PAPER_ARM
from flexarm.control import ArmPlant, RobustPlant, YuPlant, arm_plant, closed_loop_poles, stability_degree
from flexarm.control.armplant import residue_limits
from flexarm.control.plant import truncated_plant
from flexarm.simulate.fem import fe_closed_loop_poles
from flexarm.validation import InputError

SENSOR = PAPER_ARM.replace(tip_mass=0.05, tip_inertia=2e-5)
COMPLIANT = SENSOR.replace(contact_stiffness=5e4, contact_damping=2.0)


def test_the_factory_chooses_the_plant():
    assert isinstance(arm_plant(0.4, PAPER_ARM), YuPlant)
    assert isinstance(arm_plant(0.4, PAPER_ARM.replace(tip_mass=1.0)), YuPlant)  # no effect on a rigid surface
    p = arm_plant(0.4, PAPER_ARM.replace(damping=0.01))
    assert isinstance(p, RobustPlant) and p.damping == 0.01
    assert isinstance(arm_plant(0.4, SENSOR), ArmPlant)
    with pytest.raises(InputError, match="YuPlant is G_yu of the paper's boundary"):
        YuPlant(0.4, SENSOR)
    with pytest.raises(InputError, match="RobustPlant models the paper's boundary"):
        RobustPlant(0.4, COMPLIANT)
    with pytest.raises(InputError, match="contact_stiffness must be > 0"):
        ArmPlant(0.4, PAPER_ARM.replace(contact_stiffness=0.0))
    with pytest.raises(InputError, match="differs from the arm's structural damping"):
        RobustPlant(0.4, PAPER_ARM.replace(damping=0.01), damping=0.02)


def test_tip_mass_on_a_rigid_surface_changes_nothing():
    a = closed_loop_poles(0.4, 7.533, radius=200)
    b = closed_loop_poles(0.4, 7.533, radius=200, arm=PAPER_ARM.replace(tip_mass=0.3))
    np.testing.assert_array_equal(a.s_hat, b.s_hat)


def test_stiff_contact_recovers_the_paper_poles():
    """The closed-loop poles of the general engine tend to the paper's as K -> inf (like 1/K)."""
    ref = closed_loop_poles(0.4, 7.533, radius=150).s_hat
    errs = []
    for K in (1e7, 1e10):
        cl = closed_loop_poles(0.4, 7.533, radius=150, arm=PAPER_ARM.replace(contact_stiffness=K))
        assert cl.count_check["agree"]
        got = cl.s_hat[: ref.size]
        errs.append(float(np.max(np.abs(got - ref) / np.abs(ref))))
    assert errs[1] < 2e-6 and 300 < errs[0] / errs[1] < 3000


def test_general_arm_poles_agree_with_fe_and_are_counted():
    for arm in (SENSOR, COMPLIANT):
        cl = closed_loop_poles(0.4, 7.533, radius=160, arm=arm)
        assert cl.count_check["agree"]
        fe = fe_closed_loop_poles(arm, 0.4, 7.533, 32)
        for p in cl.s_hat:
            assert np.min(np.abs(fe - p)) <= 3e-5 * abs(p)


def test_the_paper_design_on_real_arms():
    """The 50 g sensor on a rigid surface: stable, the high modes' limit k_I (1 - k - sqrt2 k) nearly reached;
    on the compliant surface the contact mode grows (with and without contact damping)."""
    sd = stability_degree(0.4, 7.533, arm=SENSOR)
    lim = 7.533 * (1 - 0.4 - math.sqrt(2) * 0.4)
    assert 0 < sd.value < lim and lim - sd.value < 1e-3 * lim
    assert sd.modes_computed < 2000
    und = stability_degree(0.4, 7.533, arm=COMPLIANT.replace(contact_damping=0.0))
    dam = stability_degree(0.4, 7.533, arm=COMPLIANT)
    assert und.value < dam.value < 0 and und.limited_by == dam.limited_by == "mode 5"
    assert stability_degree(0.2, 1.0, arm=COMPLIANT).value > 0  # inside the passive set


def test_residue_limits_against_high_modes():
    """l A_n/2 at high modes against the limits of residue_limits (docs/real-arms.md Sec. 5)."""
    for arm, output in ((SENSOR, "y"), (COMPLIANT.replace(contact_damping=0.0), "y"),
                        (COMPLIANT.replace(contact_damping=0.0), "y_tip")):
        p = ArmPlant(0.3, arm, output)
        n = np.arange(1500, 1508)
        A = p.modal_residues(n) * arm.length / 2
        L = residue_limits(arm, 0.3, output)
        beta = p._beta(1508)[n - 1]
        sg = np.sign(np.sin(beta)) if (arm.rigid_contact or output == "y_tip") else np.ones(n.size)
        ref = np.where(sg > 0, L["sigma=+1"], L["sigma=-1"])
        assert np.max(np.abs(A - ref)) < 5e-3, (output, A, ref)


def test_truncations_of_a_real_arm():
    arm = COMPLIANT.replace(contact_damping=0.0)
    for kind in ("modes", "pairs"):
        tp = truncated_plant(0.2, 6, kind=kind, arm=arm)
        assert tp.size == 6 and np.all(np.diff(tp.omega) > 0)
    with pytest.raises(InputError, match="damping"):
        truncated_plant(0.2, 6, arm=COMPLIANT)
