"""Root families: textbook values, mpmath cross-checks, completeness, n = 10000."""

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexarm.model.roots import (
    breakaway_values,
    clamped_pinned_roots,
    find_roots,
    force_pole_roots,
    force_zero_roots,
    output_zero_roots,
    pinned_roots,
)
from flexarm.model.special import output_zero_function
from flexarm.validation import InputError

mp.mp.dps = 30
K_INF = 2 - np.sqrt(2)


def test_textbook_clamped_pinned():
    # Blevins, Formulas for Natural Frequency and Mode Shape, Table 8-1 (clamped-pinned beam)
    blevins = [3.92660231, 7.06858275, 10.21017612, 13.35176878, 16.49336143]
    np.testing.assert_allclose(clamped_pinned_roots(5).beta, blevins, atol=5e-9)


def test_textbook_force_zeros():
    # a_1 = 2.3650 (tan a + tanh a = 0), and a_n -> (n - 1/4) pi
    a = force_zero_roots(5).beta
    assert a[0] == pytest.approx(2.36502037, abs=5e-9)
    a20 = force_zero_roots(20).beta
    np.testing.assert_allclose(a20[6:], (np.arange(7, 21) - 0.25) * np.pi, rtol=1e-15)  # e^{-2a} < 1e-18
    np.testing.assert_allclose(force_zero_roots(3).omega, 2 * a[:3] ** 2)


def test_pinned():
    np.testing.assert_array_equal(pinned_roots(4).beta, np.arange(1, 5) * np.pi)


@pytest.mark.parametrize("k", [-1000.0, -1.0, 0.0, 0.4, 0.5, 0.58])
def test_output_zeros_match_mpmath(k):
    r = output_zero_roots(40, k)
    c = k / (1 - k)

    def f(b):  # scaled by e^{-b}, as mpmath's residual check needs O(1) values
        return (mp.cosh(b) * mp.sin(b) + mp.cos(b) * mp.sinh(b) + c * (mp.sin(b) + mp.sinh(b))) * mp.exp(-b)

    for i in [0, 1, 2, 7, 20, 39]:
        ref = mp.findroot(f, mp.mpf(r.beta[i]))
        assert abs(r.beta[i] - float(ref)) <= 1e-13 * float(ref)


def test_clamped_pinned_and_force_zeros_match_mpmath():
    c = clamped_pinned_roots(30).beta
    a = force_zero_roots(30).beta
    for i in [0, 3, 29]:
        rc = mp.findroot(lambda x: mp.sin(x) - mp.cos(x) * mp.tanh(x), mp.mpf(c[i]))
        ra = mp.findroot(lambda x: mp.sin(x) + mp.cos(x) * mp.tanh(x), mp.mpf(a[i]))
        assert abs(c[i] - float(rc)) <= 1e-14 * c[i]
        assert abs(a[i] - float(ra)) <= 1e-14 * a[i]


@pytest.mark.parametrize("eps", [1e-4, 0.0529568, 1.0, 100.0])
def test_force_poles_match_mpmath(eps):
    r = force_pole_roots(25, eps)

    def D(b):  # scaled by e^{-b} / (1 + eps b^3)
        d = 2 * mp.sin(b) * mp.sinh(b) - eps * b**3 * (mp.cosh(b) * mp.sin(b) - mp.cos(b) * mp.sinh(b))
        return d * mp.exp(-b) / (1 + eps * b**3)

    for i in [0, 1, 5, 24]:
        ref = mp.findroot(D, mp.mpf(r.beta[i]))
        assert abs(r.beta[i] - float(ref)) <= 1e-13 * float(ref)
    # interlacing c_{n-1} < beta_n < n pi (A4)
    lo, hi = r.bracket
    assert np.all((r.beta > lo) & (r.beta < hi))


def test_force_poles_asymptote_A4():
    eps = 0.0529568
    r = force_pole_roots(2000, eps)
    n = np.arange(1, 2001)
    asym = (n - 0.75) * np.pi + 1 / (eps * ((n - 0.75) * np.pi) ** 3)
    err = np.abs(r.beta - asym)
    corr = 1 / (eps * ((n - 0.75) * np.pi) ** 3)
    # the next asymptotic term is O(corr^2 n^3): the error must be far below the correction itself
    # (up to the rounding of beta, a few ulp)
    assert np.all(err[100:] < 0.05 * corr[100:] + 4 * np.spacing(r.beta[100:]))


def test_force_poles_limits():
    n = np.arange(1, 11)
    np.testing.assert_allclose(force_pole_roots(10, 1e-9).beta, n * np.pi, rtol=1e-6)
    big = force_pole_roots(10, 1e9).beta
    c = np.concatenate([[0.0], clamped_pinned_roots(9).beta])
    np.testing.assert_allclose(big[1:], c[1:], rtol=1e-6)


def test_ten_thousand_roots_scaled_residual_and_sign_change():
    k = 0.4
    r = output_zero_roots(10_000, k)
    assert r.all_real and len(r) == 10_000
    b = r.beta
    assert np.all(np.diff(b) > 0)  # increasing: none repeated
    lo, hi = r.bracket
    assert np.all((b > lo) & (b < hi))  # one per monotone piece: none missed
    F, dF = output_zero_function(b, k, derivative=True)
    ulp = np.spacing(b)
    # |F| at the float root: one ulp step of beta plus the evaluation error of F (a few eps)
    assert np.all(np.abs(F) <= 4 * np.abs(dF) * ulp + 4e-16)
    # a sign change within a few ulp on each side
    Fm = output_zero_function(b - 4 * ulp, k)
    Fp = output_zero_function(b + 4 * ulp, k)
    assert np.all(Fm * Fp <= 0)
    # relative accuracy 1e-12 or better (Newton step bound)
    assert np.all(r.residual < 1e-13)


def test_large_n_asymptote_eq23():
    k = 0.3
    c = k / (1 - k)
    r = output_zero_roots(5000, k)
    b = r.beta[-10:]
    # sqrt(2) sin(beta + pi/4) = -c holds to machine precision for large beta (Eq. 23)
    np.testing.assert_allclose(np.sqrt(2) * np.sin(b + np.pi / 4), -c, atol=1e-11)


def test_k_minus_inf_root_at_origin():
    r = output_zero_roots(4, -np.inf)
    assert r.status[0] == "origin" and r.beta[0] == 0.0
    np.testing.assert_allclose(r.beta[1], 2 * np.pi, rtol=1e-12)  # P - Q vanishes at 2 pi


def test_k_half_cancels_odd_poles():
    r = output_zero_roots(6, 0.5)
    np.testing.assert_allclose(r.beta[[0, 2, 4]], [np.pi, 3 * np.pi, 5 * np.pi], rtol=1e-13)


def test_breakaway_values_are_double_roots():
    c, g = breakaway_values(5)
    for j in (1, 3, 5):
        kj = -g[j] / (1 - g[j])
        F, dF = output_zero_function(np.array([c[j]]), kj, derivative=True)
        assert abs(F[0]) < 1e-14 and abs(dF[0]) < 1e-13


@pytest.mark.parametrize("k", [0.59, 0.6, 0.7, 0.8])
def test_merged_roots_reported_not_dropped(k):
    r = output_zero_roots(20, k)
    assert len(r) == 20
    assert not r.all_real
    nr = r.status == "complex"
    # complex roots come in conjugate pairs (n odd with Im > 0, n+1 its conjugate)
    assert np.sum(nr) % 2 == 0
    assert np.all(np.isnan(r.beta[nr]))
    located = r.complex_beta[nr]
    ok = np.isfinite(located)
    assert ok.sum() >= 0.5 * ok.size
    f = output_zero_function(located[ok], k)
    assert np.all(np.abs(f) < 1e-10 * np.abs(located[ok]))
    for e in r.not_real:
        assert "merged" in e["reason"]


def test_all_real_exactly_up_to_the_limit():
    # at the double nearest 2 - sqrt(2) the high pairs are double roots to rounding
    r = output_zero_roots(3000, K_INF)
    assert r.all_real and np.all(r.status[20:] == "double") and np.all(r.residual < 1e-6)
    assert not output_zero_roots(3000, K_INF + 1e-6).all_real
    assert output_zero_roots(3000, K_INF - 1e-6).all_real


@settings(max_examples=40, deadline=None)
@given(st.floats(min_value=-1e4, max_value=K_INF - 1e-9))
def test_random_k_all_real_and_bracketed(k):
    r = output_zero_roots(50, k)
    assert r.all_real
    lo, hi = r.bracket
    assert np.all((r.beta > lo) & (r.beta < hi))
    assert np.all(np.diff(r.beta) > 0)


def test_argument_principle_count_matches():
    """Zeros of N(beta,k)/beta in the z = beta^4 disc |z| < B^4 (winding along beta = B e^{i phi})."""
    for k in (0.4, -5.0):
        r = output_zero_roots(12, k)
        B = r.bracket[1][9]  # c_10: no zero there for these k
        phi = np.linspace(0, np.pi / 2, 40001)
        F = output_zero_function(B * np.exp(1j * phi), k)
        darg = np.unwrap(np.angle(F))
        winding = (darg[-1] - darg[0] - np.pi / 2) / (2 * np.pi)  # minus arg(beta) over the arc
        assert round(winding) == 10
        assert abs(winding - 10) < 1e-6


def test_bad_input():
    with pytest.raises(InputError, match="k must be < 1"):
        output_zero_roots(3, 1.0)
    with pytest.raises(InputError, match="count"):
        output_zero_roots(0, 0.3)
    with pytest.raises(InputError, match="epsilon"):
        force_pole_roots(3, -1.0)
    with pytest.raises(InputError, match="family"):
        find_roots("nope", 3)
    with pytest.raises(InputError, match="k must"):
        output_zero_roots(3, float("nan"))
