"""Exact transfer functions: against mpmath, DC gains, static solution, products, modal sums."""

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexarm import PAPER_ARM, Arm, deflection_tf, static_solution, transfer_function
from flexarm.model.transfer import G_lambda_tau, G_yu
from flexarm.validation import InputError

mp.mp.dps = 40
KEYS = [("y", "u"), ("lambda", "u"), ("shear", "u"), ("theta", "u"), ("tau", "u"), ("lambda", "tau")]


def make(out, inp, arm=PAPER_ARM, k=0.4):
    return transfer_function(out, inp, k=k if out == "y" else None, arm=arm)


def reference(G, sh):
    l, EI, eps = G.arm.length, G.arm.EI, G.arm.epsilon
    b = mp.sqrt(-1j * mp.mpc(sh))
    P = mp.cosh(b) * mp.sin(b) + mp.cos(b) * mp.sinh(b)
    Q = mp.sin(b) + mp.sinh(b)
    R = mp.cosh(b) * mp.sin(b) - mp.cos(b) * mp.sinh(b)
    S = mp.sin(b) * mp.sinh(b)
    D = 2 * S - eps * b**3 * R
    k = G.k if G.k is not None else 0
    return complex({
        "y": b / (2 * l) * ((1 - k) * P + k * Q) / S, "lambda": b / (2 * l) * Q / S, "shear": -b / (2 * l) * P / S,
        "theta": l / (2 * EI * b) * R / S, "tau": D / (2 * S), "lambda/tau": b / l * Q / D,
    }[G.key])


@pytest.mark.parametrize("out,inp", KEYS)
@pytest.mark.parametrize("radius", [1e-5, 0.7, 9.0, 150.0, 5e3])
def test_closed_form_against_mpmath(out, inp, radius):
    G = make(out, inp)
    rng = np.random.default_rng(7)
    s = radius * np.exp(1j * rng.uniform(-np.pi, np.pi, 6))
    got = G(s)
    for i in range(s.size):
        want = reference(G, s[i])
        assert abs(got[i] - want) <= 1e-12 * abs(want)


@pytest.mark.parametrize("out,inp", KEYS)
def test_no_overflow_far_out(out, inp):
    G = make(out, inp)
    s = np.array([1e8j, -1e8j, 1e8, 1e8 * (1 + 1j), 3e7 - 2e8j])
    v = G(s)
    assert np.all(np.isfinite(v))


@settings(max_examples=25, deadline=None)
@given(
    rho=st.floats(0.01, 50), length=st.floats(0.05, 20), EI=st.floats(0.01, 1e5), Ih=st.floats(1e-6, 10),
    k=st.floats(-50, 0.58),
)
def test_dc_gains_and_static_solution_random_arms(rho, length, EI, Ih, k):
    arm = Arm(rho, length, EI, Ih)
    s0 = np.array([0j])  # exactly DC (the series branch); tau/u moves by eps s^2/3 off DC, eps up to 1e7 here
    st_ = static_solution(1.0, arm)
    # u = lambda l for lambda = 1 N; every output per unit u times u must equal the static solution
    u = st_.u
    assert transfer_function("lambda", arm=arm)(s0)[0] * u == pytest.approx(1.0, rel=1e-9)
    assert transfer_function("y", k=k, arm=arm)(s0)[0] * u == pytest.approx(st_.y(k), rel=1e-9)
    assert transfer_function("shear", arm=arm)(s0)[0] * u == pytest.approx(st_.shear, rel=1e-9)
    assert transfer_function("theta", arm=arm)(s0)[0] * u == pytest.approx(st_.theta, rel=1e-9)
    assert transfer_function("tau", arm=arm)(s0)[0] * u == pytest.approx(st_.tau, rel=1e-9)
    assert G_lambda_tau(arm)(s0)[0] * st_.tau == pytest.approx(1.0, rel=1e-9)
    for out, inp in KEYS:
        G = make(out, inp, arm, k)
        assert G(np.array([0.0]))[0].real == pytest.approx(G.dcgain(), rel=1e-13)


def test_static_values_paper_arm():
    s = static_solution(1.0)
    assert s.tau == pytest.approx(0.85)
    assert s.vxx0 == pytest.approx(0.85 / 5.425)  # 0.1567: printed 0.157
    assert s.theta == pytest.approx(0.85**2 / (3 * 5.425))  # 0.044393: printed 4.439e-2
    x = np.linspace(0, 0.85, 7)
    np.testing.assert_allclose(s.w(x)[[0, -1]], 0.0, atol=1e-15)
    assert s.v(0.85) == pytest.approx(0.85 * s.theta)


@pytest.mark.parametrize("out,inp", KEYS)
def test_products_against_closed_forms(out, inp):
    """The N-factor product (A1-A5, Eq. 25) converges to the closed form at random complex s_hat."""
    G = make(out, inp)
    rng = np.random.default_rng(3)
    s = rng.uniform(-40, 40, 8) + 1j * rng.uniform(-80, 80, 8)
    exact = G(s)
    e200 = np.max(np.abs(G.product(s, 200) - exact) / np.abs(exact))
    e3000 = np.max(np.abs(G.product(s, 3000) - exact) / np.abs(exact))
    assert e3000 < 1e-8
    assert e3000 < e200 / 50  # truncation error falls like N^-3


@pytest.mark.parametrize("out,inp", [k for k in KEYS if k != ("tau", "u")])
def test_modal_expansion_converges(out, inp):
    G = make(out, inp)
    s = np.array([0.3 + 2j, -5 + 30j, 12.0])
    exact = G(s)
    err = np.max(np.abs(G.modal(3000)(s) - exact) / np.abs(exact))
    assert err < 1e-8


def test_modal_residues_closed_form_y():
    G = G_yu(0.3)
    A = G.modal(5).A
    np.testing.assert_allclose(A, (2 / 0.85) * (1 - 0.3 + 0.3 * (-1.0) ** np.arange(1, 6)))
    # residue = lim (s^2 + w_i^2) G / s^2 at the pole, numerically
    for i in (1, 2, 3):
        w = (i * np.pi) ** 2
        s = 1j * w * (1 + 1e-7)
        num = (s**2 + w**2) * G(np.array([s]))[0] / s**2
        assert num.real == pytest.approx(A[i - 1], rel=1e-5)


def test_deflection_tf():
    x = np.linspace(0, 0.85, 9)
    d = deflection_tf(x)
    s = np.array([1e-8, 0.4j, 2 + 3j, 60j])
    w = d.w(s)
    np.testing.assert_allclose(w[0].real, d.static_w(), rtol=1e-9, atol=1e-18)
    np.testing.assert_allclose(w[:, 0], 0, atol=1e-14)
    np.testing.assert_allclose(w[:, -1], 0, atol=1e-14)
    w0, A = d.modal_w(4000)
    for j, sj in enumerate(s):
        modal = w0 + np.sum(A * (sj**2 / (sj**2 + ((np.arange(1, 4001) * np.pi) ** 2) ** 2)), axis=1)
        np.testing.assert_allclose(w[j], modal, rtol=1e-7, atol=1e-12)
    # theta = w_x(0)
    th = transfer_function("theta")(s)
    h = 1e-6
    wx = (deflection_tf([h]).w(s)[:, 0] - deflection_tf([0.0]).w(s)[:, 0]) / h
    np.testing.assert_allclose(wx, th, rtol=1e-4)


def test_bad_input():
    with pytest.raises(InputError, match="k"):
        transfer_function("y")
    with pytest.raises(InputError, match="k must be < 1"):
        G_yu(1.0)
    with pytest.raises(InputError, match="output"):
        transfer_function("nope")
    with pytest.raises(InputError, match="tau"):
        transfer_function("tau", "tau")
    with pytest.raises(InputError, match="input"):
        transfer_function("theta", "torque")
    with pytest.raises(InputError, match="x must lie"):
        deflection_tf([2.0])
