"""The simulation engines on real arms: FE with the tip body and the contact, the modal engine, against the exact."""

from __future__ import annotations

import numpy as np
import pytest

from flexarm import PAPER_ARM, static_solution, transfer_function
from flexarm.model.modes import eigenvalues
from flexarm.simulate import simulate
from flexarm.simulate.fem import assemble, fe_eigenvalues, fe_transfer_function, simulate_fem, tip_terms
from flexarm.validation import InputError

SENSOR = PAPER_ARM.replace(tip_mass=0.05, tip_inertia=2e-5)
COMPLIANT = SENSOR.replace(contact_stiffness=5e4, contact_damping=2.0)
SOFT = PAPER_ARM.replace(tip_mass=0.05, contact_stiffness=2e3)


def test_fe_matrices_expose_the_tip():
    m = assemble(8, tip_terms(COMPLIANT))
    t = m.tip_dof
    assert t == m.free.size - 2 and m.tip_rotation_dof == m.free.size - 1
    assert m.K_contact[t, t] == pytest.approx(COMPLIANT.contact_stiffness_ratio)
    assert m.C_contact[t, t] == pytest.approx(COMPLIANT.contact_damping_ratio)
    assert m.M_tip[t, t] == pytest.approx(COMPLIANT.tip_mass_ratio)
    np.testing.assert_array_equal(m.K, m.K_beam + m.K_contact)
    assert assemble(8).tip_dof is None and tip_terms(PAPER_ARM) is None


@pytest.mark.parametrize("arm", [SENSOR, COMPLIANT, SOFT], ids=["sensor", "compliant", "soft"])
def test_fe_converges_to_the_exact_model_at_h4(arm):
    ex_u, ex_h = eigenvalues(arm, 4, "u").beta ** 4, eigenvalues(arm, 4, "hub").beta ** 4
    s = np.array([30j, 3 + 5j])
    G = transfer_function("y", k=0.4, arm=arm)(s)
    errs = []
    for E in (8, 16):
        errs.append([np.max(np.abs(fe_eigenvalues(arm, E)[:4] / ex_u - 1)),
                     np.max(np.abs(fe_eigenvalues(arm, E, input="tau")[:4] / ex_h - 1)),
                     np.max(np.abs(fe_transfer_function(arm, "y", s, elements=E, k=0.4) / G - 1))])
    ratio = np.array(errs[0]) / np.array(errs[1])
    assert np.all(ratio > 10) and np.all(np.array(errs[1]) < 3e-3), (errs, ratio)


def test_fe_tip_outputs_and_statics():
    a = SOFT
    s = np.array([5j, 40j])
    for out in ("tip_shear", "tip_deflection", "lambda"):
        np.testing.assert_allclose(fe_transfer_function(a, out, s, elements=24),
                                   transfer_function(out, arm=a)(s), rtol=2e-4, err_msg=out)
    t = np.linspace(0.0, 0.05, 51)
    r = simulate_fem(a, 0.4, 7.533, t, np.ones(t.size), elements=8, steady_lambda=1.0, estimate_error=False)
    st = static_solution(1.0, a)
    assert abs(r["theta"][0] - st.theta) < 1e-10 and abs(r["tip_deflection"][0] - st.tip_deflection) < 1e-12
    assert abs(r["lambda"][0] - 1.0) < 1e-9


def test_modal_engine_of_a_real_arm_against_fe():
    rm = simulate(0.4, 7.533, 0.6, arm=SOFT, method="modal", modes=48, estimate_error=False)
    rf = simulate(0.4, 7.533, 0.6, arm=SOFT, method="fem", elements=24, estimate_error=False)
    for key in ("lam", "theta", "u"):
        x, y = getattr(rm, key), getattr(rf, key)
        assert np.max(np.abs(x - y)) < 2e-4 * np.max(np.abs(y)), key
    from flexarm.analysis.realarms import passivity_interval

    passive = passivity_interval(SOFT).contains(0.4)
    assert (rm.info["stability_degree"] > 0) == rf.info["stable"] == passive


def test_engines_refuse_what_they_do_not_model():
    with pytest.raises(InputError, match="paper's boundary"):
        simulate(0.4, 7.533, 0.1, arm=SENSOR, method="product", modes=4, estimate_error=False)
    with pytest.raises(InputError, match="fem"):
        simulate(0.4, 7.533, 0.1, arm=COMPLIANT, method="modal", modes=8, estimate_error=False)
    with pytest.raises(InputError, match="contact_stiffness must be > 0"):
        simulate(0.4, 7.533, 0.1, arm=PAPER_ARM.replace(contact_stiffness=0.0), method="fem", elements=4)


def test_damped_fe_response_is_exact_in_time():
    """The first-order FE propagation of a damped arm: halving the output step changes nothing (exact in time)."""
    t1, t2 = np.linspace(0.0, 0.2, 201), np.linspace(0.0, 0.2, 401)
    a = simulate_fem(COMPLIANT, 0.2, 2.0, t1, 1 - np.exp(-10 * t1), elements=8, estimate_error=False)
    b = simulate_fem(COMPLIANT, 0.2, 2.0, t2, 1 - np.exp(-10 * t2), elements=8, estimate_error=False)
    assert np.max(np.abs(a["lambda"] - b["lambda"][::2])) < 2e-3  # only the interpolation of y_d differs
    assert a["info"]["stable"]
