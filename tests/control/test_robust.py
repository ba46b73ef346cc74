"""Robustness model: perturbed plants in the closed-loop protocol, exact."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import lambertw

from flexarm import PAPER_ARM, InputError
from flexarm.analysis.contour import winding_number
from flexarm.control.continuation import solve_modes as _solve_modes
from flexarm.control.plant import YuPlant
from flexarm.control.poles import closed_loop_poles
from flexarm.control.robust import (
    RobustPlant,
    asymptotic_decay,
    damping_threshold,
    effective_weight,
    inertia_mismatch_study,
    mismatch_asymptotics,
    perturbed_plant,
    robust_poles,
    robust_stability_degree,
)
from flexarm.control.stability import stability_degree
from flexarm.model.special import beta_from_shat, terms

K, KI = 0.4, 7.533


def _den_direct(dI, s):
    """den of y/u with a residual inertia, from the closed forms (independent of the plant class)."""
    de = dI / (PAPER_ARM.rho * PAPER_ARM.length**3)
    b = beta_from_shat(np.asarray(s, complex))
    t = terms(b)
    return (2.0 * t.S - de * b**3 * t.R) / b**2  # scaled D/beta^2


@pytest.mark.parametrize("dI", [-1e-2, -1e-4, 1e-6, 1e-3, 1e-2])
def test_open_loop_poles_are_roots_and_complete(dI):
    p = RobustPlant(K, PAPER_ARM, dI)
    lab = np.arange(1, p.mode_count(3000.0) + 1)
    poles = p.poles(lab)
    assert np.all(np.abs(_den_direct(dI, poles[np.abs(poles) < 3000])) < 1e-11)
    # argument principle on den: every open-loop pole in |s| < R is in the list (conjugates included)
    R = 2500.0
    w = winding_number(lambda z: p.num_den(z)[1], lambda t: R * np.exp(2j * np.pi * np.asarray(t)), n0=2048)
    inside = poles[np.abs(poles) < R]
    assert w.count == 2 * np.sum(inside.imag > 0) + np.sum(inside.imag == 0)
    if dI < 0:  # one real pair +-sigma, sigma ~ (sqrt 2/|d_eps|)^(2/3)
        sig = p.real_pole()
        assert poles[0] == sig and poles[1] == -sig
        s0 = (math.sqrt(2) / abs(p.delta_eps)) ** (2 / 3)
        assert abs(sig / s0 - 1) < (0.2 if dI == -1e-2 else 0.02)
    else:  # interlacing with the pinned poles: beta_n in (c_{n-1}, n pi)
        b = np.sqrt(poles.imag)
        n = np.arange(1, b.size + 1)
        assert np.all(b < n * np.pi) and np.all(b > (n - 0.75) * np.pi - 1e-9)


def test_negative_inertia_real_pole_value():
    # the finite-element developer's number (docs/fem.md, FE error 1.5e-9 at E = 128)
    assert RobustPlant(K, PAPER_ARM, -1e-3).real_pole() == pytest.approx(41.434, abs=5e-4)


def test_rightmost_poles_against_the_finite_element_model():
    from flexarm.simulate.fem import fe_closed_loop_poles

    for dI in (-1e-3, 1e-3, 1e-2):
        sd = robust_stability_degree(RobustPlant(K, PAPER_ARM, dI), KI)
        lab = int(sd.limited_by.split()[-1])
        p = RobustPlant(K, PAPER_ARM, dI)
        exact = _solve_modes(p, KI, np.array([lab]))[0][0]
        assert -exact.real == pytest.approx(sd.value, rel=1e-12)
        errs = []
        for E in (16, 32):
            fe = fe_closed_loop_poles(PAPER_ARM, K, KI, E, residual_inertia=dI)
            errs.append(np.min(np.abs(fe - exact)) / abs(exact))
        assert errs[1] < errs[0] / 8  # O(h^4) convergence towards the exact pole
        assert errs[1] < 1e-4


@pytest.mark.parametrize("kw", [dict(delta_inertia=-1e-3), dict(delta_inertia=1e-6), dict(delta_inertia=1e-3),
                                dict(g_lambda=1.1, g_shear=0.95), dict(delay=1e-3), dict(damping=1e-3),
                                dict(damping=0.01, delta_inertia=-1e-2), dict(delta_inertia=1e-4, damping=1e-3)])
def test_closed_loop_poles_counted(kw):
    p = RobustPlant(K, PAPER_ARM, **kw)
    cl = robust_poles(p, KI, radius=500.0)
    assert cl.count_check["agree"]
    assert np.max(cl.residual) < 1e-10
    assert cl.stability_degree.value <= -np.max(cl.s_hat.real) + 1e-12


def test_sensor_gain_errors_are_an_effective_weight_and_gain():
    ke, g = effective_weight(K, 1.1, 0.9)
    assert g == pytest.approx(0.6 * 0.9 + 0.4 * 1.1) and ke == pytest.approx(0.4 * 1.1 / g)
    p = RobustPlant(K, PAPER_ARM, g_lambda=1.1, g_shear=0.9)
    a = closed_loop_poles(p, KI, radius=400.0).s_hat
    b = closed_loop_poles(YuPlant(ke), KI * g, radius=400.0).s_hat
    assert a.size == b.size and np.max(np.abs(a - b)) < 1e-9
    assert robust_stability_degree(p, KI).value == pytest.approx(stability_degree(ke, KI * g).value, abs=1e-10)
    assert p.minimum_phase and p.passive  # k' = 0.4778 < 1/2
    q = RobustPlant(0.45, PAPER_ARM, g_lambda=1.3)  # k' = 0.515
    assert q.k_eff > 0.5 and not q.passive and q.minimum_phase
    assert robust_stability_degree(q, KI).value < 0  # the odd modes grow (k' > 1/2)


def test_nominal_plant_reproduces_closedloop():
    assert robust_stability_degree(RobustPlant(K), KI).value == pytest.approx(stability_degree(K, KI).value,
                                                                              abs=1e-13)


@pytest.mark.parametrize("dI", [1e-6, 1e-4, -1e-4])
def test_high_mode_asymptotics(dI):
    p = RobustPlant(K, PAPER_ARM, dI)
    m = np.arange(1, 600)
    exact = -_solve_modes(p, KI, m + p.n_real)[0].real
    asym = asymptotic_decay(p, KI, m)
    b = p.mode_beta(m)
    hi = b > 3 * KI
    # error O(1/beta) relative, well inside the tail margin (6 + 4 k_I)/beta used by RobustPlant.tail
    rel = np.abs(exact - asym)[hi] * b[hi] / np.maximum(np.abs(asym[hi]), 1e-300)
    assert np.max(rel) < 5.0 < 6 + 4 * KI
    # the tail bound from any mode on is below every exact decay beyond it
    for lab in (20, 100, 400):
        tb = p.tail(KI, lab + p.n_real)
        assert tb.infimum <= np.min(exact[lab - 1:]) + 1e-12


def test_any_positive_mismatch_destabilises_and_the_growth_has_a_limit():
    a = mismatch_asymptotics(K)
    g_lim = a["growth_per_ki"] * KI
    assert a["growth_per_ki"] == pytest.approx(1.02855, abs=1e-5)
    prev = 0.0
    for dI in (1e-3, 1e-5, 1e-7, 1e-9, 1e-11):
        p = RobustPlant(K, PAPER_ARM, dI)
        sd = robust_stability_degree(p, KI)
        growth = -sd.value
        assert 0 < growth < g_lim and growth > prev  # increases towards the limit as dI -> 0+
        prev = growth
        lab = int(sd.limited_by.split()[-1])
        bstar = (2 * a["odd"]["x_most_unstable"] / p.delta_eps) ** (1 / 3)
        if dI <= 1e-7:  # the most unstable mode sits where the asymptotics put it
            assert abs(p.mode_beta(np.array([lab]))[0] / bstar - 1) < 0.05
            # and the first unstable mode is the first odd one past the crossing x_c
            m = np.arange(1, lab + 1)
            d = -_solve_modes(p, KI, m)[0].real
            first = int(m[np.argmax(d < 0)])
            bc = (2 * a["odd"]["x_crossing"] / p.delta_eps) ** (1 / 3)
            assert first % 2 == 1 and abs(p.mode_beta(np.array([first]))[0] - bc) < 2 * math.pi
    assert growth > 0.99 * g_lim


def test_negative_mismatch_unstable_real_pole_and_damping_does_not_help():
    for dI in (-1e-2, -1e-6):
        sd0 = robust_stability_degree(RobustPlant(K, PAPER_ARM, dI), KI)
        sd1 = robust_stability_degree(RobustPlant(K, PAPER_ARM, dI, damping=0.02), KI)
        sig = RobustPlant(K, PAPER_ARM, dI).real_pole()
        assert sd0.limited_by == "mode 1" and -sd0.value > sig  # closed loop more unstable than the plant
        assert sd1.value < sd0.value < 0
    assert damping_threshold(K, KI, delta_inertia=-1e-4)["zeta_1"] is None


def test_damping_makes_a_small_positive_mismatch_harmless():
    r = damping_threshold(K, KI, delta_inertia=1e-4)
    z = r["zeta_1"]
    assert 1e-3 < z < 2e-3
    lo = r["bracket"][0]
    assert robust_stability_degree(RobustPlant(K, PAPER_ARM, 1e-4, damping=z), KI).value > 0
    assert robust_stability_degree(RobustPlant(K, PAPER_ARM, 1e-4, damping=0.99 * lo), KI).value < 0


@pytest.mark.parametrize("kw", [dict(delta_inertia=1e-6, damping=1e-5), dict(delta_inertia=1e-6, damping=1e-6),
                                dict(delay=1e-3, damping=1e-4), dict(delta_inertia=1e-4, damping=0.01)])
def test_damped_stability_degree_equals_brute_force(kw):
    p = RobustPlant(K, PAPER_ARM, **kw)
    sd = robust_stability_degree(p, KI)
    n = np.arange(1, p.max_modes + 1)
    allp = _solve_modes(p, KI, n, integrator=True)[0][0]
    assert sd.value == pytest.approx(float(np.min(-allp.real)), abs=1e-10)


def test_delay_destabilises_the_undamped_loop_lambert_limit():
    p = RobustPlant(K, PAPER_ARM, delay=1e-3)
    sd = robust_stability_degree(p, KI)
    th = p.tau_hat
    lim = -float(np.real(lambertw(KI * th))) / th  # the even modes: c = 1
    assert sd.value == pytest.approx(lim, rel=1e-9) and not sd.attained and sd.value < 0
    m = np.arange(1, 20001)
    d = -_solve_modes(p, KI, m)[0].real
    assert d.min() > lim - 1e-3 and d.min() < lim + 1e-3  # modes come arbitrarily close to the limit
    assert lim > -KI  # the delay lowers the growth below the first-order k_I


def test_inertia_study_object():
    s = inertia_mismatch_study(K, KI, [-1e-3, 1e-4, 1e-3])
    assert np.all(s.stability_degree < 0)
    assert s.rightmost[0].imag == 0 and s.rightmost[0].real == pytest.approx(52.780629, abs=1e-6)
    assert s.rightmost[2] == pytest.approx(4.633901 + 60.3485j, abs=1e-4)
    assert s.first_unstable_mode[1] > 0 and np.isnan(s.open_loop_real_pole[1])
    d = s.to_dict()
    assert d["asymptotics"]["growth_per_ki"] > 1
    assert "every dI != 0 is unstable" in str(s)
    import matplotlib.pyplot as plt

    fig = s.plot()
    assert fig.axes[0].get_xscale() == "log"
    plt.close("all")


def test_bad_input():
    with pytest.raises(InputError, match="delta_inertia"):
        RobustPlant(K, PAPER_ARM, 0.02)  # > I_h: negative estimate
    with pytest.raises(InputError, match="delay"):
        RobustPlant(K, PAPER_ARM, delay=-1e-3)
    with pytest.raises(InputError, match="damping"):
        RobustPlant(K, PAPER_ARM, damping=0.2)
    with pytest.raises(InputError, match="g_lambda"):
        RobustPlant(K, PAPER_ARM, g_lambda=0.0)
    with pytest.raises(InputError, match="not both"):
        perturbed_plant(K, delta_inertia=1e-3, inertia_error_ratio=0.1)
    assert perturbed_plant(K, inertia_error_ratio=0.1).delta_inertia == pytest.approx(1e-3)
    with pytest.raises(InputError, match="effective sensor gain"):
        effective_weight(-1.0, 2.0, 1.0)


def test_large_delay_every_root_in_the_box_accounted_for():
    from flexarm.control.robust import _box_count, _search_box

    p = RobustPlant(K, PAPER_ARM, delay=1e-2)  # k_I tau/T = 0.44: a retarded root meets a mode
    sd = robust_stability_degree(p, KI)
    assert sd.value < 0 and "region search" in sd.limited_by
    X, Xr, Y, _ = _search_box(p, KI)
    assert _box_count(p, KI, (-sd.value + 1e-3, Xr, -Y, Y)).count == 0  # nothing right of -SD
    assert _box_count(p, KI, (-sd.value - 1e-3, Xr, -Y, Y)).count == 2  # the limiting pair


def test_a_mode_above_the_box_that_meets_a_retarded_root():
    """k' = -0.9, k_I = 27.3, 1 ms: the continuation of a mode above the first box meets a retarded root. The box
    grows to the modes whose shift is not small, and its right edge is right of the fastest growth (the odd
    modes grow at up to K|1 - 2k'|, here ~97 1/T): the same pole as at k_I = 27.6, where the first box works."""
    from flexarm.control.robust import _search_box

    p = RobustPlant(-0.9949011670110126, PAPER_ARM, delay=0.0010297052928898707, g_lambda=0.9602760601377553,
                    g_shear=1.0101357876593149)
    a, b = robust_stability_degree(p, 27.29836057607351), robust_stability_degree(p, 27.6)
    assert -100.0 < b.value < a.value < -95.0  # grows with k_I, continuously
    assert "region search" in a.limited_by and "+420.8" in a.limited_by and "+420.9" in b.limited_by
    assert _search_box(p, 27.3)[1] > -a.value


@pytest.mark.parametrize("dI", [1e-6, 1e-4, -1e-4])
def test_mechanism_negative_residue_iff_pole_below_its_zero(dI):
    from flexarm.model.roots import output_zero_roots

    p = RobustPlant(K, PAPER_ARM, dI)
    m = np.arange(1, 200)
    A = p.modal_residues(m)
    z = output_zero_roots(200, K).beta[:199]  # the zeros of G (N) do not depend on dI
    below = p.mode_beta(m) < z
    assert np.array_equal(A < 0, below)  # broken interlacing <=> negative residue
    assert (dI < 0) == (not np.any(below))
    exact = -_solve_modes(p, KI, m + p.n_real)[0].real
    hi = m > 40
    assert np.array_equal(np.sign(exact[hi]), np.sign(A[hi]))  # and the closed-loop decay has its sign


def test_time_domain_growth_matches_the_exact_stability_degree():
    # independent check with the finite-element engine: the step response grows at -SD/T
    from flexarm.simulate.fem import simulate_fem

    t = np.linspace(0.0, 2.0, 401)
    r = simulate_fem(PAPER_ARM, K, KI, t, np.ones_like(t), elements=16, residual_inertia=1e-3, estimate_error=False)
    env = np.array([np.max(np.abs(r["lambda"][i:i + 40])) for i in range(0, 360, 40)])
    rate = np.polyfit(t[0:360:40][3:], np.log(env[3:]), 1)[0]
    sd = robust_stability_degree(RobustPlant(K, PAPER_ARM, 1e-3), KI)
    assert rate == pytest.approx(-sd.per_second, rel=0.02)  # 26.96 1/s


def test_passive_edge_agrees_with_passivity():
    """k' = 1/2 is passive as in flexarm.analysis.passivity (odd residues vanish), stability degree 0 (not 'stable')."""
    from flexarm.analysis.passivity import passivity

    edge = [RobustPlant(0.5, PAPER_ARM), RobustPlant(K, PAPER_ARM, g_lambda=1.5),  # k' = 0.4 * 1.5 / 1.2
            RobustPlant(K, PAPER_ARM, g_shear=2.0 / 3.0)]  # k' = 0.4 / 0.8
    for p in edge:
        assert p.k_eff == 0.5 and passivity(p.k_eff).passive
        assert p.passive and p.minimum_phase
        sd = robust_stability_degree(p, KI)
        assert abs(sd.value) < 1e-12  # on the axis: passive, not exponentially stable
        assert sd.value == pytest.approx(stability_degree(p.k_eff, KI * p.gain).value, abs=1e-12)
    above = RobustPlant(0.5 + 1e-9, PAPER_ARM)
    below = RobustPlant(0.5 - 1e-9, PAPER_ARM)
    assert not above.passive and not passivity(above.k_eff).passive
    assert below.passive and passivity(below.k_eff).passive
    assert not RobustPlant(K, PAPER_ARM, g_lambda=1.5 + 1e-9).passive
    # damping keeps the edge passive and makes it exponentially stable; an inertia error or a delay is not passive
    damped = RobustPlant(0.5, PAPER_ARM, damping=1e-3)
    assert damped.passive and robust_stability_degree(damped, KI).value > 0
    assert not RobustPlant(0.5, PAPER_ARM, 1e-6).passive
    assert not RobustPlant(0.5, PAPER_ARM, delay=1e-4).passive
