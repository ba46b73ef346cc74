"""The loop gain k_I l G_yu/s_hat on the imaginary axis: every crossover found, the margins, python-control."""

import math

import numpy as np
import pytest

from flexarm import PAPER_ARM, Arm
from flexarm.control.margins import frequency_grid, loop_gain, loop_margins
from flexarm.model.roots import output_zero_roots
from flexarm.model.transfer import G_yu
from flexarm.validation import InputError

K, KI = 0.4, 7.533


def _crossings_on_a_grid(k, ki, w_max, pairs=None):
    """Independent count: sign changes of |L(j w)| - 1 on a dense grid that resolves every pole and zero."""
    w = frequency_grid(k, w_max, points=60_000, per_interval=400)
    L = np.abs(loop_gain(k, ki, pairs=pairs)(1j * w))
    d = np.sign(L - 1.0)
    idx = np.nonzero(d[1:] != d[:-1])[0]
    return w[idx], w[idx + 1]


def test_exact_crossovers_are_all_found_and_solve_the_equation():
    m = loop_margins(K, KI, poles=8)
    assert len(m.crossover) == 16 and np.all(np.diff(m.crossover) > 0)
    G = G_yu(K)
    assert np.allclose(KI * PAPER_ARM.length * np.abs(G(1j * m.crossover)), m.crossover, rtol=1e-12, atol=0)
    assert m.residual < 1e-12 and m.real_part < 1e-14  # L(j w) is imaginary: G_yu(j w) is real
    # one between 0 and the first zero, then one in every interval between a zero and a pole
    z = output_zero_roots(8, k=K).omega
    p = (np.arange(1, 9) * np.pi) ** 2
    ends = np.sort(np.concatenate([[0.0], z, p]))
    assert np.array_equal(np.searchsorted(ends, m.crossover), np.arange(1, 17))
    # the same crossings on a dense grid, one per bracket and nothing else (none missed, none twice)
    lo, hi = _crossings_on_a_grid(K, KI, float(p[-1]) * (1 - 1e-9))
    assert len(lo) == 16 and np.all((lo <= m.crossover) & (m.crossover <= hi))


def test_phase_and_margins():
    m = loop_margins(K, KI, poles=8)
    assert m.phase_deg.tolist() == [-90.0, 90.0] * 8  # X < 0 below each zero, > 0 above it
    assert m.phase_margin_deg == 90.0 and math.isinf(m.gain_margin)
    assert m.modulus_margin == pytest.approx(1.0, abs=1e-12)
    # the delay that reaches -1 at each crossover: pi/(2 w_c) at -90 deg, 3 pi/(2 w_c) at +90 deg
    expect = np.where(m.phase_deg < 0, np.pi / 2, 3 * np.pi / 2) / m.crossover
    assert np.allclose(m.delay_limit, expect, rtol=1e-15)
    # the exact loop has no delay margin: the limits fall to 0 along the crossovers next to the poles
    assert m.delay_margin == 0.0 and np.all(np.diff(m.delay_limit[::2]) < 0)
    assert m.crossover[0] == pytest.approx(5.681, abs=5e-4) and m.crossover[0] / m.T == pytest.approx(33.054, rel=1e-4)
    # it does not depend on the arm (the poles and zeros are dimensionless; k_I l cancels the 1/l of G_yu)
    other = loop_margins(K, KI, poles=8, arm=Arm(0.5, 1.2, 9.0, 0.03))
    assert np.allclose(other.crossover, m.crossover, rtol=1e-12) and other.T != m.T


def test_truncated_models_against_python_control():
    control = pytest.importorskip("control")
    from flexarm.control.export import integral_controller, to_statespace

    for n in (1, 2, 6):
        m = loop_margins(K, KI, pairs=n)
        assert len(m.crossover) == 2 * n + 1 and m.delay_margin > 0
        L = integral_controller(KI) * to_statespace(K, n)
        wgc = np.sort(np.atleast_1d(control.stability_margins(L, returnall=True)[4]))
        assert np.allclose(wgc, m.crossover, rtol=1e-9), n
        resp = control.frequency_response(L, m.crossover).complex.ravel()
        assert np.allclose(np.abs(resp), 1.0, atol=1e-10) and np.allclose(np.degrees(np.angle(resp)), m.phase_deg)
        lo, hi = _crossings_on_a_grid(K, KI, 4.0 * m.crossover[-1], pairs=n)
        assert len(lo) == 2 * n + 1
    # more pairs, smaller promised delay margin; the exact loop has none
    dm = [loop_margins(K, KI, pairs=n).delay_margin for n in (1, 2, 6, 20)]
    assert all(a > b for a, b in zip(dm, dm[1:], strict=False))


def test_bad_input():
    with pytest.raises(InputError, match="k must be < 1/2"):
        loop_margins(0.5, KI)
    with pytest.raises(InputError, match="k_I"):
        loop_margins(K, -1.0)
    with pytest.raises(InputError, match="pairs"):
        loop_margins(K, KI, pairs=0)
    with pytest.raises(InputError, match="poles"):
        loop_margins(K, KI, poles=10_000)
