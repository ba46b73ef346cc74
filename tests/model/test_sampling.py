"""The exact one-period maps of a damped mode (flexarm.model.sampling) against 40-digit mpmath, and SampleHold."""

import math

import mpmath as mp
import numpy as np
import pytest

from flexarm.model.sampling import SampleHold, jump_response, jump_vector, modal_damping, oscillator_maps
from flexarm.validation import InputError

# (omega, damping ratio, t): light, none, critical (and +-1e-9 around it), heavy, very heavy; short and long times
CASES = [(w, z, t) for w in (1.0, 3.9e3, 1e6) for z in (0.0, 1e-4, 0.3, 1 - 1e-9, 1.0, 1 + 1e-9, 1e4)
         for t in (0.0, 1e-7, 1e-3, 0.7) if w * t < 3e3]


def _mp_maps(a, b, t):
    mp.mp.dps = 40
    M = mp.zeros(4, 4)
    M[0, 1] = t
    M[1, 0] = -b * t
    M[1, 1] = -a * t
    M[0, 2] = M[1, 3] = t
    E = mp.expm(M)
    return (np.array([[float(E[i, j]) for j in range(2)] for i in range(2)]),
            np.array([[float(E[i, j + 2]) for j in range(2)] for i in range(2)]))


def _scaled_error(X, Y, w):
    """Error in the scaled basis (zeta, zeta'/omega), relative to the largest scaled entry."""
    S = np.array([[1.0, w], [1.0 / w, 1.0]])
    Ys, Xs = Y * S, X * S
    return float(np.max(np.abs(Xs - Ys)) / max(np.max(np.abs(Ys)), 1e-300))


def test_oscillator_maps_against_mpmath():
    a = np.array([2 * z * w for w, z, _ in CASES])
    b = np.array([w * w for w, _, _ in CASES])
    t = np.array([t for _, _, t in CASES])
    Phi, Psi = oscillator_maps(a, b, t)
    worst = 0.0
    for i, (w, _z, ti) in enumerate(CASES):
        P, Q = _mp_maps(mp.mpf(a[i]), mp.mpf(b[i]), mp.mpf(ti))
        if np.max(np.abs(P)) < 1e-250:
            continue
        worst = max(worst, _scaled_error(Phi[i], P, w), _scaled_error(Psi[i], Q, w) if ti > 0 else 0.0)
    assert worst < 1e-10, worst


def test_jump_response_is_phi_g_without_cancellation():
    # heavy damping: Phi g cancels in double precision, the closed forms do not (reference: 40 digits)
    mp.mp.dps = 40
    w, t = 1e3, 1e-3
    for z in (0.01, 50.0, 5e3):
        a, b = 2 * z * w, w * w
        zeta, dzeta, integral = jump_response(a, b, t)
        F = mp.matrix([[0, 1], [-mp.mpf(b), -mp.mpf(a)]])
        g = mp.matrix([1, -mp.mpf(a)])
        ref = mp.expm(F * t) * g
        M = mp.zeros(3, 3)
        M[0, 1], M[1, 0], M[1, 1], M[2, 0] = 1, -mp.mpf(b), -mp.mpf(a), 1   # (zeta, zeta', int zeta)
        acc = mp.expm(M * t) * mp.matrix([1, -mp.mpf(a), 0])
        assert float(zeta) == pytest.approx(float(ref[0]), rel=1e-11)
        assert float(dzeta) == pytest.approx(float(ref[1]), rel=1e-9)
        assert float(integral) == pytest.approx(float(acc[2]), rel=1e-11)


def test_jump_vector_and_damping_convention():
    a = modal_damping(np.array([np.pi**2, 4 * np.pi**2]), 0.01)
    # zeta_n = c_hat omega_n / 2 with zeta_1 = c_hat pi^2 / 2
    assert a[0] / (2 * np.pi**2) == pytest.approx(0.01)
    assert a[1] / (2 * 4 * np.pi**2) == pytest.approx(0.04)
    assert np.allclose(jump_vector(a), np.stack([[1.0, 1.0], -a], axis=-1))


def test_sample_hold_checks_and_delay_split():
    h = SampleHold(1000.0, "average", 2.5e-3)
    assert h.delay_split == (2, pytest.approx(0.5))
    assert SampleHold(1000.0, "point", 3e-3).delay_split == (3, 0.0)
    assert h.period_hat(0.2) == pytest.approx(1 / 200)
    for bad, msg in [(dict(rate=0.0), "sample_rate must be > 0"), (dict(rate=-5.0), "sample_rate must be > 0"),
                     (dict(rate=math.inf), "sample_rate must be finite"), (dict(rate=1e8), "sample_rate must be <="),
                     (dict(rate=100.0, delay=-1e-3), "delay must be >= 0"),
                     (dict(rate=100.0, delay=11.0), "delay must be <= 1000 sample periods"),
                     (dict(rate=100.0, sampler="hold"), "sampler must be one of")]:
        with pytest.raises(InputError, match=msg):
            SampleHold(**bad)
