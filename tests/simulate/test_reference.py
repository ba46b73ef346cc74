"""Reference signals: builders, the safe expression parser, CSV samples, exact convolution."""

import math

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexarm import InputError
from flexarm.simulate.propagate import mode_response, phi
from flexarm.simulate.reference import (
    ExpPolyReference,
    FunctionReference,
    SampledReference,
    Term,
    as_reference,
    constant,
    exponential,
    expression,
    from_csv,
    ramp,
    samples,
    sinusoid,
    step,
)

T = np.linspace(0.0, 3.0, 301)


def test_builders_evaluate_and_limit():
    assert np.allclose(exponential(2.0, 10.0)(T), 2 * (1 - np.exp(-10 * T)), atol=1e-15)
    assert np.allclose(sinusoid(0.5, 2.0, 0.3, 1.0)(T), 1 + 0.5 * np.sin(4 * np.pi * T + 0.3), atol=1e-14)
    assert np.allclose(step(3.0, 1.0)(T), np.where(T >= 1.0, 3.0, 0.0))
    assert np.allclose(ramp(2.0, 0.5)(T), 2 * np.maximum(T - 0.5, 0))
    assert exponential(2.0, 10.0).final_value == pytest.approx(2.0)
    assert step(3.0, 1.0).final_value == pytest.approx(3.0)
    assert constant(0.7).final_value == pytest.approx(0.7)
    assert sinusoid(1.0, 1.0).final_value is None
    assert ramp(1.0).final_value is None
    # a ramp that stops: t H(t) - (t - 1) H(t - 1) -> 1
    assert expression("ramp(t) - ramp(t - 1)").final_value == pytest.approx(1.0)


def test_derivatives():
    e = exponential(1.0, 10.0)
    assert np.allclose(e.derivative(T), 10 * np.exp(-10 * T))
    assert np.allclose(e.derivative(T, 2), -100 * np.exp(-10 * T))
    s = sinusoid(2.0, 1.5, 0.2)
    w = 2 * np.pi * 1.5
    assert np.allclose(s.derivative(T), 2 * w * np.cos(w * T + 0.2))
    r = samples([0, 1, 2], [0, 2, 2])
    assert np.allclose(r.derivative(np.array([0.5, 1.5, 2.5])), [2, 0, 0])


@pytest.mark.parametrize("text, exact", [
    ("1 - exp(-10*t)", True),
    ("2*sin(3*t + 0.1) - cos(t)/2", True),
    ("step(t - 0.5)*(t - 0.5)", True),
    ("t**2*exp(-t) + sinh(0.5*t) - cosh(0.2*t)", True),
    ("heaviside(2*t - 1) + ramp(t - 0.2)", True),
    ("tanh(5*t)", False),
    ("abs(sin(3*t))", False),
    ("min(t, 1) + max(t - 2, 0)", False),
    ("sqrt(t) + log(1 + t)", False),
    ("clip(t, 0.2, 0.8)", False),
])
def test_expression_values(text, exact):
    ref = expression(text)
    assert isinstance(ref, ExpPolyReference) == exact
    if not exact:
        assert isinstance(ref, FunctionReference)
    env = {"t": T, "exp": np.exp, "sin": np.sin, "cos": np.cos, "sinh": np.sinh, "cosh": np.cosh,
           "tanh": np.tanh, "abs": np.abs, "sqrt": np.sqrt, "log": np.log, "min": np.minimum, "max": np.maximum,
           "clip": np.clip, "step": lambda x: (x >= 0) * 1.0, "heaviside": lambda x: (x >= 0) * 1.0,
           "ramp": lambda x: np.maximum(x, 0)}
    expected = eval(text, {"__builtins__": {}}, env)  # the test's own oracle, on trusted text
    assert np.allclose(ref(T), expected, atol=1e-12)


@pytest.mark.parametrize("text, fragment", [
    ("__import__('os').system('ls')", "only plain function calls"),
    ("__import__('os')", "unknown function '__import__'"),
    ("t.real", "not allowed"),
    ("x + 1", "unknown name 'x'"),
    ("lambda: 1", "not allowed"),
    ("exp(t, 2)", "takes 1 argument"),
    ("[1, 2]", "not allowed"),
    ("1 if t else 2", "not allowed"),
    ("open('f')", "unknown function 'open'"),
    ("exp(x=t)", "keyword"),
    ("t +", "not valid"),
    ("", "empty"),
    ("t" + "+t" * 300, "too long"),
    ("'abc'", "not a real number"),
    ("t < 1", "not allowed"),
])
def test_expression_rejects(text, fragment):
    with pytest.raises(InputError) as e:
        expression(text)
    assert fragment in str(e.value)
    assert "\n" not in str(e.value)


def test_expression_not_finite_is_reported_when_evaluated():
    ref = expression("1/(t - 1)")
    with pytest.raises(InputError, match="not finite"):
        ref.sampled(np.array([0.0, 1.0, 2.0]))


def _write(tmp_path, text, name="ref.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_csv_good_files(tmp_path):
    r = from_csv(_write(tmp_path, "t,y_d\n0,0\n0.5,1\n2,1\n"))
    assert isinstance(r, SampledReference)
    assert np.allclose(r(np.array([0.25, 1.0, 3.0])), [0.5, 1.0, 1.0])
    r2 = from_csv(_write(tmp_path, "0,0\n1,2\n", "noheader.csv"))
    assert np.allclose(r2(np.array([0.5])), [1.0])
    r3 = from_csv(_write(tmp_path, "# comment\ntime,other,y_d\n-1,5,0\n1,5,1\n", "three.csv"))
    assert np.allclose(r3(np.array([0.0])), [0.5])
    assert isinstance(as_reference(str(tmp_path / "three.csv")), SampledReference)


@pytest.mark.parametrize("text, fragment", [
    ("t,y_d\n0,0\n0.5,\n1,1\n", "missing y_d in row 3"),
    ("t,y_d\n0,0\n0.5,nan\n1,1\n", "NaN y_d in row 3"),
    ("t,y_d\n0,0\n0.5,1\n0.4,1\n", "not strictly increasing in row 4"),
    ("t,y_d\n0,0\n0.5,abc\n", "non-numeric y_d 'abc' in row 3"),
    ("t,y_d\n0,0\n", "at least 2 samples"),
    ("t,y_d\n0.1,0\n0.5,1\n", "must start at t <= 0"),
    ("a,b\n0,0\n1,1\n", "no time column"),
    ("t,y_d\n0,0\n,1\n", "missing t in row 3"),
    ("", "empty"),
])
def test_csv_bad_files(tmp_path, text, fragment):
    with pytest.raises(InputError) as e:
        from_csv(_write(tmp_path, text))
    assert fragment in str(e.value)
    assert "\n" not in str(e.value)


def test_csv_missing_file(tmp_path):
    with pytest.raises(InputError, match="does not exist"):
        from_csv(tmp_path / "nope.csv")


def test_samples_validation():
    with pytest.raises(InputError, match="NaN value at sample 2"):
        samples([0, 1], [0, np.nan])
    with pytest.raises(InputError, match="not strictly increasing"):
        samples([0, 1, 1], [0, 1, 2])


# ------------------------------------------------------------------------------------------ exact convolution
def test_phi_functions():
    mp.mp.dps = 50
    w = np.array([0.0, 1e-8, 0.3 + 0.4j, -5.0, 3j, -40 + 10j, 20.0, 1.9, 2.1])
    for k in range(4):
        ref = []
        for x in w:
            z = mp.mpc(complex(x))
            if z == 0:
                ref.append(1.0 / math.factorial(k))
            else:
                ref.append(complex((mp.exp(z) - mp.fsum(z**n / mp.factorial(n) for n in range(k))) / z**k))
        assert np.allclose(phi(k, w), ref, rtol=1e-13, atol=0)


@settings(max_examples=25, deadline=None)
@given(re=st.floats(-30, 1), im=st.floats(-200, 200), zr=st.floats(-20, 0), zi=st.floats(-30, 30),
       m=st.integers(0, 2), t0=st.floats(0, 1), tt=st.floats(0.01, 3))
def test_term_convolution_matches_quadrature(re, im, zr, zi, m, t0, tt):
    p = complex(re, im)
    term = Term(1.0, t0, m, complex(zr, zi))
    ref = ExpPolyReference((term,))
    got = mode_response(np.array([p]), ref, np.array([0.0, tt]), 1.0)[0, 1]
    mp.mp.dps = 20  # Gauss-Legendre at 20 digits on pieces of ~3 radians: the reference to ~1e-25
    if tt <= t0:
        assert got == 0
        return
    f = lambda s: mp.exp(mp.mpc(p) * (tt - s)) * (s - t0) ** m * mp.exp(mp.mpc(term.rate) * (s - t0))  # noqa: E731
    n = max(2, int(abs(im) * (tt - t0) / 3))
    want = complex(mp.quad(f, mp.linspace(t0, tt, n + 1), method="gauss-legendre"))
    assert abs(got - want) <= 1e-11 * max(abs(want), 1e-3)


def test_first_order_hold_is_exact_for_piecewise_linear_signals():
    # the same signal as samples (FOH) and as a sum of delayed ramps (exact terms)
    tk = np.array([0.0, 0.3, 0.7, 1.1, 2.0])
    yk = np.array([0.0, 1.0, 0.4, 0.4, 1.5])
    slope = np.diff(yk) / np.diff(tk)
    ds = np.diff(np.concatenate([[0.0], slope]))
    terms = tuple(Term(d, t0, 1, 0j) for d, t0 in zip(ds, tk[:-1], strict=True))
    ramps = ExpPolyReference(terms + (Term(-slope[-1], tk[-1], 1, 0j),))  # held after the last sample
    sam = samples(tk, yk)
    th = np.linspace(0, 2.5, 37)
    assert np.allclose(sam(th), ramps(th), atol=1e-14)
    p = np.array([-0.9 + 9j, -10.0 + 0j, -1.5 + 3000j, 0j, 2j])
    a = mode_response(p, sam, th, 1.0)
    b = mode_response(p, ramps, th, 1.0)
    assert np.max(np.abs(a - b)) < 1e-12
    # non-uniform output grid through the same knots
    th2 = np.sort(np.concatenate([th, [0.31, 1.999]]))
    assert np.max(np.abs(mode_response(p, sam, th2, 1.0) - mode_response(p, ramps, th2, 1.0))) < 1e-12


def test_scaled_terms():
    e = exponential(1.0, 10.0)
    T0 = 0.2
    for tm in e.terms:
        s = tm.scaled(T0)
        assert s.rate == tm.rate * T0 and s.delay == tm.delay / T0
    assert math.isclose(expression("t").terms[0].scaled(T0).coef.real, T0)
