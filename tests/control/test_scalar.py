"""Brent's root finder and minimiser: the steps and numbers of scipy.optimize's, and their stops."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from flexarm.control.scalar import RTOL_MIN, brent_minimum, brent_root


def _root_cases():
    rng = np.random.default_rng(7)
    cases = [
        (lambda x: x**3 - 2 * x - 5, 2.0, 3.0, 1e-12, RTOL_MIN),  # Wallis's cubic
        (math.cos, 0.0, 3.0, 1e-15, RTOL_MIN),
        (lambda x: math.exp(x) - 10.0, -5.0, 5.0, 1e-14, 1e-12),
        (lambda x: x - 1e-300, -1.0, 1.0, 1e-320, RTOL_MIN),  # a root near the underflow
        (lambda x: math.tan(x) - x, 4.0, 4.7, 1e-14, RTOL_MIN),  # a pole beside the root
        (lambda x: (x - 0.3) ** 9, -1.0, 2.0, 1e-14, RTOL_MIN),  # a flat root: bisection steps
    ]
    for _ in range(200):
        c = rng.normal(size=4)
        r = rng.uniform(-2, 2)
        s = rng.uniform(0.1, 3)

        def f(x, c=c, r=r):
            return (x - r) * (1 + c[0] ** 2 + c[1] ** 2 * (x - c[2]) ** 2) + 0.1 * c[3] * (x - r) ** 3

        cases.append((f, r - s, r + rng.uniform(0.1, 3), 10 ** rng.uniform(-15, -6), RTOL_MIN * rng.uniform(1, 1e6)))
    return cases


def test_root_is_scipys_brentq_bit_for_bit():
    for f, a, b, xtol, rtol in _root_cases():
        calls, ours = [], []
        want = brentq(lambda x, f=f, calls=calls: calls.append(x) or f(x), a, b, xtol=xtol, rtol=rtol, maxiter=200)
        got = brent_root(lambda x, f=f, ours=ours: ours.append(x) or f(x), a, b, xtol=xtol, rtol=rtol, maxiter=200)
        assert got == want
        assert ours == calls  # the same points, in the same order


def test_root_stops_within_its_tolerance():
    x = brent_root(lambda x: x * x - 2.0, 0.0, 2.0, xtol=1e-13)
    assert abs(x - math.sqrt(2.0)) <= 1e-13 + RTOL_MIN * math.sqrt(2.0)
    assert brent_root(lambda x: x, 0.0, 5.0) == 0.0  # a root at an end is returned as it is
    assert brent_root(lambda x: x - 5.0, 0.0, 5.0) == 5.0


def test_root_refuses_what_it_cannot_do():
    with pytest.raises(ValueError, match="different signs"):
        brent_root(lambda x: x * x + 1.0, -1.0, 1.0)
    with pytest.raises(ValueError, match="NaN"):
        brent_root(lambda x: math.nan if x > 0.5 else x - 0.7, 0.0, 1.0)
    with pytest.raises(ValueError, match="xtol"):
        brent_root(lambda x: x, -1.0, 1.0, xtol=0.0)
    with pytest.raises(ValueError, match="rtol"):
        brent_root(lambda x: x, -1.0, 1.0, rtol=1e-17)
    with pytest.raises(RuntimeError, match="no convergence after 3"):
        brent_root(lambda x: x**3 - 2 * x - 5, 2.0, 3.0, maxiter=3)


def _min_cases():
    rng = np.random.default_rng(11)
    cases = [
        (lambda x: (x - 2.0) ** 2, 0.0, 5.0, 1e-5),
        (lambda x: -math.sin(x) * math.exp(-0.1 * x), 0.0, 3.0, 1e-12),
        (lambda x: abs(x - 0.123456789), -1.0, 1.0, 1e-10),  # a kink
        (lambda x: x, 1.0, 2.0, 1e-8),  # the minimum at an end
        (lambda x: -x, 1.0, 2.0, 1e-8),
        (lambda x: (x - 7.559) ** 4, 5.0, 10.0, 1e-9),  # flat: golden sections
    ]
    for _ in range(200):
        c = rng.normal(size=3)
        m = rng.uniform(-3, 3)

        def f(x, c=c, m=m):
            return (x - m) ** 2 * (1 + 0.3 * c[0] ** 2) + 0.2 * c[1] * math.sin(3 * x + c[2])

        cases.append((f, m - rng.uniform(0.1, 4), m + rng.uniform(0.1, 4), 10 ** rng.uniform(-12, -4)))
    return cases


def test_minimum_is_scipys_bounded_minimize_scalar_bit_for_bit():
    for f, a, b, xatol in _min_cases():
        calls, ours = [], []
        want = minimize_scalar(lambda x, f=f, calls=calls: calls.append(x) or f(x), bounds=(a, b), method="bounded",
                               options={"xatol": xatol})
        x, fx = brent_minimum(lambda x, f=f, ours=ours: ours.append(x) or f(x), a, b, xatol=xatol)
        assert (x, fx) == (float(want.x), float(want.fun))
        assert ours == [float(c) for c in calls]


def test_minimum_is_found_to_its_tolerance():
    x, fx = brent_minimum(lambda x: (x - 2.0) ** 2 + 1.0, 0.0, 5.0, xatol=1e-9)
    assert abs(x - 2.0) < 1e-7  # sqrt(eps) of the quadratic's flat bottom
    assert fx == pytest.approx(1.0, abs=1e-14)
    x, _ = brent_minimum(lambda x: x, 1.0, 2.0, xatol=1e-10)
    assert 1.0 <= x <= 1.0 + 3 * (math.sqrt(2.2e-16) * x + 1e-10 / 3)  # the minimum at an end, to the stop rule


def test_minimum_refuses_what_it_cannot_do():
    with pytest.raises(ValueError, match="finite"):
        brent_minimum(lambda x: x, 0.0, math.inf)
    with pytest.raises(ValueError, match="lower end"):
        brent_minimum(lambda x: x, 2.0, 1.0)
    with pytest.raises(RuntimeError, match="no convergence after 5"):
        brent_minimum(lambda x: math.cos(x), 0.0, 6.0, xatol=1e-12, maxiter=5)
    with pytest.raises(ValueError, match="NaN"):
        brent_minimum(lambda x: math.nan, 0.0, 1.0)
