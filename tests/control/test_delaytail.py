"""The proven enclosures of the high-mode poles with a delay (flexarm.control.delaytail) against exact poles:
every pole in its disc, no proven mode below the limit, and the batch that skips them against solving them all."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import lambertw

from flexarm import PAPER_ARM
from flexarm.control.delaytail import enclosure_radius, unproven_modes
from flexarm.control.robust import RobustPlant, robust_stability_degree
from flexarm.control.robustbatch import _Family, _solve_modes, robust_stability_degrees

N = 3000  # modes solved exactly per plant


def _exact(plant, ki):
    """Modes 1..N by Newton on chi (the batch's own solver, every mode): ``(n, poles)``."""
    fam = _Family([plant])
    n = np.arange(1, N + 1)
    _, lab, val = _solve_modes(fam, np.array([ki]), np.zeros(N, np.int64), n, False, np.zeros(1, bool))
    up = val.imag > 0
    u, first = np.unique(lab[up], return_index=True)
    assert np.array_equal(u, n)
    return fam, n, val[up][first]


def _plants():
    rng = np.random.default_rng(3)
    out = [(RobustPlant(0.4, PAPER_ARM, delay=1e-4), 7.533), (RobustPlant(0.4, PAPER_ARM, delay=1e-3), 7.533),
           (RobustPlant(0.75, PAPER_ARM, delay=5e-4), 4.0)]  # k' > 1/2: c_odd < 0, arg(-c) = 0
    while len(out) < 7:
        p = RobustPlant(rng.uniform(-1.0, 0.6), PAPER_ARM, delay=10 ** rng.uniform(-5, -2.5),
                        g_lambda=rng.lognormal(0, 0.05), g_shear=rng.lognormal(0, 0.05))
        ki = rng.uniform(1.0, 30.0)
        if ki * p.gain * p.tau_hat <= 0.3:
            out.append((p, ki))
    return out


@pytest.mark.parametrize("case", range(7))
def test_every_exact_pole_lies_in_its_disc_and_no_proven_mode_is_below_the_limit(case):
    plant, ki = _plants()[case]
    fam, n, pole = _exact(plant, ki)
    K, ke, tau = ki * fam.g[0], fam.keff[0], fam.tau[0]
    B = n * math.pi
    c = np.where(n % 2 == 1, 1.0 - 2.0 * ke, 1.0)
    w_F = lambertw(-K * c * tau * np.exp(-1j * B * B * tau)) / tau
    seg = np.frexp(n.astype(float))[1] - 1
    rho, r0 = enclosure_radius(K, ke, tau, c, math.pi * np.ldexp(1.0, seg))
    eta = np.sqrt(-1j * pole) - B  # beta - B (principal root: Re beta > 0 in the upper half-plane)
    w = pole - 1j * B * B - 1j * eta * eta
    has = np.isfinite(rho)
    assert has[64:].all()  # every segment from n = 64 on has its enclosure
    dist = np.abs(w - w_F)[has] / rho[has]
    assert dist.max() < 1.0
    assert np.all(np.abs(eta[has]) <= r0[has])
    # the bound is close: 0.8 of the radius is not an enclosure for every mode
    assert dist.max() > 0.8
    lim = -lambertw(K * tau * max(1.0, abs(1.0 - 2.0 * ke))).real / tau
    o, nn = unproven_modes(np.array([K]), np.array([ke]), np.array([tau]), np.array([0]), np.array([N]))
    solved = np.zeros(N, bool)
    solved[nn - 1] = True
    assert np.all(o == 0) and np.all(np.diff(nn) > 0)
    assert np.all(solved[-pole.real < lim])  # every mode below the limit is solved
    assert (~solved).sum() > 0.9 * N  # and nearly all the others are proven


def test_a_mode_below_the_limit_is_solved():
    """tau_d = 0.1 ms, k_I = 7.533: mode 554 is just below the limit -7.500199 (docs/robustness.md §3)."""
    plant = RobustPlant(0.4, PAPER_ARM, delay=1e-4)
    fam = _Family([plant])
    K, ke, tau = 7.533 * fam.g[0], fam.keff[0], fam.tau[0]
    _, nn = unproven_modes(np.array([K]), np.array([ke]), np.array([tau]), np.array([500]), np.array([600]))
    assert 554 in nn and nn.size < 10
    got = robust_stability_degrees([plant], 7.533)[0]
    assert got.limited_by == "mode 554" and got.value == pytest.approx(-7.500216, abs=1e-6)


def test_ranges_and_plants_without_an_enclosure():
    """Ranges start after n_from; a plant with K|c| tau above 0.9/e gets no enclosure: all its modes are solved."""
    K = np.array([7.533, 7.533, 900.0])
    tau = np.array([5.8e-4, 5.8e-4, 5.8e-4])
    o, n = unproven_modes(K, np.array([0.4, 0.4, 0.4]), tau, np.array([10, 0, 100]), np.array([20, 0, 180]))
    assert np.array_equal(n[o == 2], np.arange(101, 181))
    assert not np.any(o == 1)
    assert np.all((n[o == 0] > 10) & (n[o == 0] <= 20))
    assert np.all(np.isnan(enclosure_radius(900.0, 0.4, 5.8e-4, 1.0, math.pi * 2.0 ** np.arange(12))[0]))


def test_the_batch_skipping_proven_modes_equals_solving_every_mode():
    """Random undamped delay plants without an inertia error: the batch's numbers equal the one-by-one solver's,
    which solves every mode."""
    rng = np.random.default_rng(8)
    plants, ki = [], []
    while len(plants) < 10:
        p = RobustPlant(rng.uniform(-1.0, 0.6), PAPER_ARM, delay=10 ** rng.uniform(-5, -3),
                        g_lambda=rng.lognormal(0, 0.05), g_shear=rng.lognormal(0, 0.05))
        k = rng.uniform(1.0, 30.0)
        if k * p.gain * p.tau_hat <= 0.1:
            plants.append(p)
            ki.append(k)
    got = robust_stability_degrees(plants, np.array(ki))
    for p, k, a in zip(plants, ki, got, strict=True):
        b = robust_stability_degree(p, k)
        assert a.value == pytest.approx(b.value, rel=1e-10, abs=1e-13), p.describe()
        assert (a.limited_by, a.attained, a.modes_computed) == (b.limited_by, b.attained, b.modes_computed)


def test_closed_form_residues_equal_the_evaluated_ones():
    """Without an inertia error or damping the batch's residues are j g c_n (n pi)^2 e^{-j (n pi)^2 tau}/l; the
    plant's num/den' evaluated at the poles gives the same."""
    rng = np.random.default_rng(4)
    plants = [RobustPlant(rng.uniform(-1.0, 0.9), PAPER_ARM, delay=10 ** rng.uniform(-5, -2.5),
                          g_lambda=rng.lognormal(0, 0.1), g_shear=rng.lognormal(0, 0.1)) for _ in range(6)]
    fam = _Family(plants)
    n = np.tile(np.array([1, 2, 3, 7, 40, 41, 999]), len(plants))
    idx = np.repeat(np.arange(len(plants)), 7)
    closed = fam.residues(idx, n)
    evaluated = fam._residue(idx, fam.poles(idx, n))[0]
    assert np.allclose(closed, evaluated, rtol=1e-11, atol=0)


def test_many_plants_at_once_equal_each_alone():
    """Plants with different ranges (starting and ending inside segments, of either parity) in one call give each
    plant's own answer: the modes scanned per segment are those some plant asks about."""
    rng = np.random.default_rng(12)
    P = 40
    K = rng.uniform(1.0, 30.0, P)
    ke = rng.uniform(-1.0, 0.9, P)
    tau = 10 ** rng.uniform(-5, -2.7, P)
    lo = rng.integers(0, 3000, P)
    hi = lo + rng.integers(0, 5000, P)
    hi[:3] = lo[:3]  # empty ranges
    K[3], ke[3], tau[3] = 900.0, 0.4, 5.8e-4  # even modes: K c tau = 0.52 > 0.9/e, no enclosure
    o, n = unproven_modes(K, ke, tau, lo, hi)
    assert np.all(np.diff(o * (hi.max() + 1) + n) > 0)  # by plant, then n; each pair once
    for i in range(P):
        oi, ni = unproven_modes(K[i:i + 1], ke[i:i + 1], tau[i:i + 1], lo[i:i + 1], hi[i:i + 1])
        assert np.array_equal(n[o == i], ni) and np.all(oi == 0)
    even = np.arange(lo[3] + 1, hi[3] + 1)
    assert np.all(np.isin(even[even % 2 == 0], n[o == 3]))
    assert not np.any(np.isin(o, [0, 1, 2]))
