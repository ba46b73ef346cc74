"""Truncated models as python-control objects."""

from __future__ import annotations

import numpy as np
import pytest

from flexarm import PAPER_ARM, G_yu, InputError
from flexarm.control.plant import truncated_plant

control = pytest.importorskip("control")

from flexarm.control.export import integral_controller, to_statespace, to_transfer_function  # noqa: E402


@pytest.mark.parametrize("kind", ["pairs", "modes"])
def test_statespace_matches_truncation(kind):
    sys = to_statespace(0.4, 4, kind=kind)
    tp = truncated_plant(0.4, 4, kind=kind)
    s = np.array([0.5 + 3j, 20j + 1, 100.0 + 0j])
    resp = np.array([sys(x)[0, 0] if np.ndim(sys(x)) else sys(x) for x in s])
    np.testing.assert_allclose(resp, tp(s), rtol=1e-10)
    assert control.dcgain(sys) == pytest.approx(1 / PAPER_ARM.length, rel=1e-12)
    np.testing.assert_allclose(np.sort(np.abs(sys.poles().imag))[::2], (np.arange(1, 5) * np.pi) ** 2, rtol=1e-12)


def test_pairs_equal_product_form_and_tf():
    sys = to_transfer_function(0.4, 3)
    s = np.array([0.3 + 5j, 2 + 50j])
    np.testing.assert_allclose([sys(x) for x in s], G_yu(0.4).product(s, 3), rtol=1e-9)


def test_closed_loop_through_control_equals_eigenvalues():
    G = to_statespace(0.4, 3)
    C = integral_controller(7.533)
    cl = control.feedback(C * G, 1)
    p = np.sort_complex(cl.poles())
    ref = np.sort_complex(truncated_plant(0.4, 3).closed_loop_poles(7.533))
    np.testing.assert_allclose(p, ref, rtol=1e-8, atol=1e-8)


def test_physical_time_scaling():
    T = PAPER_ARM.T
    Gs = to_statespace(0.4, 2, time="physical")
    Gh = to_statespace(0.4, 2)
    w = 30.0
    assert Gs(1j * w) == pytest.approx(Gh(1j * w * T), rel=1e-12)
    tfp = to_transfer_function(0.4, 2, time="physical")
    assert tfp(1j * w) == pytest.approx(Gh(1j * w * T), rel=1e-9)
    Cp = integral_controller(2.0, time="physical")
    assert Cp(1j * w) == pytest.approx(2.0 * PAPER_ARM.length / (T * 1j * w))
    with pytest.raises(InputError):
        to_statespace(0.4, 2, time="hours")
