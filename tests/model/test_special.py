"""Scaled transcendental functions against 40-digit mpmath, from |beta| = 1e-4 to 1e5."""

import mpmath as mp
import numpy as np
import pytest

from flexarm.model.special import SERIES_RADIUS, beta_from_shat, output_zero_function, terms, terms_real

mp.mp.dps = 40
FIELDS = ["P", "Q", "R", "S", "C", "Qp", "Qpp", "Pr", "Qr", "Rr", "Sr", "Pr2", "Qr2"]


def reference(b):
    b = mp.mpc(b)
    sc = mp.exp(-(abs(b.real) + abs(b.imag)))
    P = mp.cosh(b) * mp.sin(b) + mp.cos(b) * mp.sinh(b)
    Q = mp.sin(b) + mp.sinh(b)
    R = mp.cosh(b) * mp.sin(b) - mp.cos(b) * mp.sinh(b)
    S = mp.sin(b) * mp.sinh(b)
    return {
        "P": P * sc, "Q": Q * sc, "R": R * sc, "S": S * sc, "C": mp.cosh(b) * mp.cos(b) * sc,
        "Qp": (mp.cos(b) + mp.cosh(b)) * sc, "Qpp": (mp.sinh(b) - mp.sin(b)) * sc,
        "Pr": P / b * sc, "Qr": Q / b * sc, "Rr": R / b**3 * sc, "Sr": S / b**2 * sc,
        "Pr2": (P / b - 2) * sc, "Qr2": (Q / b - 2) * sc,
    }


@pytest.mark.parametrize("radius", [1e-4, 0.05, 0.9, SERIES_RADIUS * 0.999, SERIES_RADIUS * 1.001, 3.0, 37.0,
                                    800.0, 1e4, 1e5])
def test_complex_terms_full_relative_accuracy(radius):
    rng = np.random.default_rng(int(radius * 1000) % 2**32)
    beta = radius * np.exp(1j * rng.uniform(-np.pi, np.pi, 12))
    beta[0] = radius  # real axis
    beta[1] = radius * np.exp(1j * np.pi / 4)  # the real-s_hat direction
    t = terms(beta)
    for i, b in enumerate(beta):
        ref = reference(b)
        for f in FIELDS:
            got = complex(getattr(t, f)[i])
            want = complex(ref[f])
            assert np.isfinite(got)
            # Qpp = sinh - sin loses ~1 digit by cancellation near |Re b| ~ 10
            assert abs(got - want) <= 5e-14 * abs(want), (f, b, got, want)


@pytest.mark.parametrize("beta", [1e-5, 0.3, 1.99, 2.01, 7.0, 40.0, 710.0, 3.2e4])
def test_real_fast_path_matches_complex_path(beta):
    tr = terms_real(np.array([beta]))
    tc = terms(np.array([beta + 0j]))
    for f in FIELDS:
        assert getattr(tr, f)[0] == pytest.approx(getattr(tc, f)[0].real, rel=1e-14, abs=1e-300)


def test_no_overflow_for_huge_beta():
    beta = np.array([1e6, 1e6 * (1 + 1j), 1e6j, -1e6 + 3j])
    t = terms(beta)
    for f in FIELDS:
        assert np.all(np.isfinite(getattr(t, f)))


def test_differential_algebra():
    """S' = P, P' = 2C, C' = -R, R' = 2S (checked by central differences on the unscaled functions)."""
    b = np.array([0.7, 2.5, 5.0]) + 0.3j
    h = 1e-6

    def raw(x, f):
        t = terms(x)
        return getattr(t, f) * np.exp(t.log_scale)

    pairs = [("S", "P", 1), ("P", "C", 2), ("C", "R", -1), ("R", "S", 2)]
    for f, g, c in pairs:
        d = (raw(b + h, f) - raw(b - h, f)) / (2 * h)
        np.testing.assert_allclose(d, c * raw(b, g), rtol=1e-8)


def test_beta_branch_real_on_imaginary_axis():
    w = np.array([0.1, 1.0, 1e4])
    b = beta_from_shat(1j * w)
    np.testing.assert_allclose(b.real, np.sqrt(w), rtol=1e-15)
    np.testing.assert_allclose(b.imag, 0.0, atol=1e-12)
    s = np.array([1 + 2j, -3 + 0.5j])
    np.testing.assert_allclose(beta_from_shat(s) ** 4, -(s**2), rtol=1e-14)


def test_output_zero_function_k_minus_inf_no_cancellation():
    # P - Q = -beta^5/12 + ... near 0 (k = -inf): must keep relative accuracy
    b = np.array([1e-3, 1e-2, 0.1])
    F = output_zero_function(b, -np.inf) * np.exp(b)
    ref = [complex(mp.cosh(x) * mp.sin(x) + mp.cos(x) * mp.sinh(x) - mp.sin(x) - mp.sinh(x)).real for x in b]
    np.testing.assert_allclose(F, ref, rtol=1e-12)


def test_polyval_rows_is_numpy_polyval_row_by_row():
    """The stacked Horner evaluation gives numpy.polyval's values to the bit, short rows padded with zeros."""
    from flexarm.model.special import polyval_rows, series_matrix

    rng = np.random.default_rng(3)
    rows = [rng.normal(size=16), rng.normal(size=15), np.array([1.0]), rng.normal(size=3)]
    M = series_matrix(rows)
    assert M.shape == (4, 16) and np.all(M[1, :1] == 0) and np.all(M[2, :15] == 0)
    for z in (rng.normal(size=50) + 1j * rng.normal(size=50), rng.uniform(0, 16, size=(4, 5)), np.array(0.3 - 2j)):
        got = polyval_rows(M, z)
        assert got.shape == (4, *np.shape(z))
        for r, g in zip(rows, got, strict=True):
            assert np.array_equal(g, np.polyval(r, z))
