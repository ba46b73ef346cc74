"""Many points at once: the batched stability degree against the point-by-point one, and its certificate."""

from __future__ import annotations

import numpy as np
import pytest

from flexarm import PAPER_ARM
from flexarm.analysis.contour import winding_number
from flexarm.control.batch import _by_owner, yu_chi, yu_delay_chi, yu_stability_degrees
from flexarm.control.certificate import yu_cell_bounds, yu_lens_modes, yu_line_ratio, yu_tail_certificate
from flexarm.control.continuation import characteristic
from flexarm.control.plant import YuPlant
from flexarm.control.poles import closed_loop_poles, closed_loop_poles_many, high_mode_study
from flexarm.control.robust import RobustPlant, robust_stability_degree
from flexarm.control.robustbatch import robust_stability_degrees
from flexarm.control.stability import stability_degree, stability_degrees


@pytest.fixture(scope="module")
def grid():
    """A grid over the regimes (k < 0, the passive set, its edge 1/2, k > 1/2), gains 0.02 .. 60, and its
    point-by-point stability degrees."""
    ks = np.array([-3.0, -1.0, 0.3, 0.49, 0.5, 0.501, 0.55])
    kis = np.geomspace(0.02, 40.0, 5)
    K, KI = np.meshgrid(ks, kis, indexing="ij")
    ref = [stability_degree(a, b) for a, b in zip(K.ravel(), KI.ravel(), strict=True)]
    return K.ravel(), KI.ravel(), ref, stability_degrees(K.ravel(), KI.ravel())


def test_batch_equals_point_by_point(grid):
    k, ki, ref, b = grid
    v = np.array([r.value for r in ref])
    assert np.max(np.abs(b.value - v)) <= 1e-12 * np.max(np.maximum(1.0, np.abs(v)))
    assert not b.solved_alone.any()
    for i, r in enumerate(ref):
        assert b.attained[i] == r.attained, (k[i], ki[i])
        if k[i] != 0.5:
            assert (b.limited_by[i], b.modes_computed[i]) == (r.limited_by, r.modes_computed), (k[i], ki[i])
        else:  # the odd modes sit on the axis: which is "slowest", and whether the tail 0 clears it, is rounding noise
            assert abs(b.value[i]) < 1e-14 and b.limited_by[i].startswith("mode ")
    one, own = b[3].to_dict(), ref[3].to_dict()  # a StabilityDegree like the point's own
    assert one.pop("value") == pytest.approx(own.pop("value"), abs=1e-14)
    assert one.pop("per_second") == pytest.approx(own.pop("per_second"), abs=1e-13)
    assert one == own


def test_certificate_holds_where_the_value_is_attained(grid):
    k, ki, _, b = grid
    c = b.certificate
    nc = yu_lens_modes(k, ki)
    assert np.array_equal(c["lens_modes"], nc)
    passive = k <= 0.5
    assert c["certified"][passive].all()  # no pole missed or slower, proven (k <= 1/2)
    assert np.array_equal(c["lens_count"][passive], 2 * nc[passive] + 1)
    assert np.all(c["lower_bound"][passive] >= b.value[passive] - 1e-12 * np.maximum(1.0, ki[passive]))
    # k > 1/2: the value is the limit K (1 - 2k) of the odd modes, not attained: bracketed, not certified
    above = ~passive
    assert not c["certified"][above].any()
    assert np.allclose(b.value[above], ki[above] * (1.0 - 2.0 * k[above]), rtol=1e-14)
    assert np.all(c["lower_bound"][above] <= b.value[above])
    assert np.all(c["lower_bound"][above] >= b.value[above] * (1.0 + 0.05))  # within 5 % of the limit


@pytest.mark.parametrize("k, ki", [(0.4, 7.533), (-1.0, 30.0), (0.0, 100.0), (0.49, 0.5)])
def test_lens_count_against_the_argument_principle(k, ki):
    """The closed-form count 2 n_c + 1 of the lens equals the numerical winding number on its boundary."""
    nc = int(yu_lens_modes(k, ki))
    xc = (nc + 0.5) * np.pi
    assert yu_line_ratio(k, ki, xc) < 1.0 <= (yu_line_ratio(k, ki, xc - np.pi) if nc else 2.0)
    plant = YuPlant(k)

    def path(t):  # t in [0, 1]: the parabola s = j (xc + j y)^2, y from -xc to xc, then its mirror image back
        t = np.asarray(t, dtype=float)
        y = np.where(t < 0.5, -xc + 4.0 * xc * t, xc - 4.0 * xc * (t - 0.5))
        s = 1j * (xc + 1j * y) ** 2
        return np.where(t < 0.5, s, np.conj(s))

    w = winding_number(lambda z: characteristic(plant, z, ki, derivative=True)[:2], path, n0=2048,
                       with_derivative=True)
    assert w.count == 2 * nc + 1


@pytest.mark.parametrize("k, ki", [(0.4, 7.533), (0.55, 7.533), (-1.0, 30.0), (0.49, 10.9), (0.4, 0.5)])
def test_cell_bounds_bracket_the_exact_high_modes(k, ki):
    hs = high_mode_study(k, ki, 300)
    nc = int(yu_lens_modes(k, ki))
    for M in (nc + 1, nc + 4, 60):
        for parity, r in (("odd", 1), ("even", 0)):
            m0 = M if M % 2 == r else M + 1
            lo, up, ok = yu_cell_bounds(k, ki, m0, parity)
            if not ok:
                continue
            d = hs.decay[(hs.n >= m0) & (hs.n % 2 == r)]
            assert lo <= d.min() and d.max() <= up, (k, ki, M, parity)
    lo, ok = yu_tail_certificate(k, ki, 60)
    assert ok and lo <= hs.decay[hs.n >= 60].min()
    assert not yu_tail_certificate(k, ki, nc)[1]  # inside the lens no cell bound applies


def test_chi_agrees_with_the_plant():
    rng = np.random.default_rng(0)
    s = np.concatenate([rng.uniform(-40, 5, 400) + 1j * rng.uniform(-3000, 3000, 400),
                        rng.uniform(-3, 3, 40) + 1j * rng.uniform(-3, 3, 40)])  # the series region too
    for k in (-1.0, 0.4, 0.55):
        p = YuPlant(k)
        c0, d0, k0, _ = characteristic(p, s, 7.5, derivative=True)
        c1, d1, k1 = yu_chi(s, k, 7.5, p.length, True)
        assert np.max(np.abs(c1 - c0) / np.abs(c0)) < 1e-13
        assert np.max(np.abs(d1 - d0) / np.abs(d0)) < 1e-13 and np.max(np.abs(k1 - k0) / np.abs(k0)) < 1e-12


def test_delay_chi_agrees_with_the_plant():
    """The lean chi of ``g G_yu(k') e^{-s tau}`` against RobustPlant's own num/den with the delay (both scaled by
    exp(min(0, Re s) tau)), relative to the natural size |s den| + k_I l |num|; without a delay it is yu_chi."""
    rng = np.random.default_rng(5)
    s = np.concatenate([rng.uniform(-400, 5, 400) + 1j * rng.uniform(-3e6, 3e6, 400),
                        rng.uniform(-3, 3, 40) + 1j * rng.uniform(-3, 3, 40)])  # the series region too
    for k, delay, gl in ((0.4, 1e-4, 1.0), (-0.8, 1e-3, 1.1), (0.75, 3e-5, 0.93)):
        p = RobustPlant(k, PAPER_ARM, delay=delay, g_lambda=gl)
        c0, d0, k0, size = characteristic(p, s, 7.5, derivative=True)
        c1, d1, k1 = yu_delay_chi(s, p.k_eff, 7.5, p.length, p.gain, p.tau_hat)
        assert np.max(np.abs(c1 - c0) / size) < 1e-13
        assert np.max(np.abs(d1 - d0) / np.abs(d0)) < 1e-12 and np.max(np.abs(k1 - k0) / np.abs(k0)) < 1e-12
    c2, d2, k2 = yu_chi(s, 0.4, 7.5 * 1.1, 2.0, True)
    c3, d3, k3 = yu_delay_chi(s, 0.4, 7.5, 2.0, 1.1, 0.0)
    assert np.allclose(c3, c2, rtol=1e-14, atol=0) and np.allclose(d3, d2, rtol=1e-14, atol=0)
    assert np.allclose(k3, 1.1 * k2, rtol=1e-14, atol=0)


def test_by_owner_is_lexsort():
    rng = np.random.default_rng(2)
    for n, owners, labels in ((0, 1, 1), (1, 1, 1), (500, 7, 40), (5000, 300, 3), (20000, 2000, 12000)):
        o, lab = rng.integers(0, owners, n), rng.integers(0, labels, n)  # with repeated pairs
        assert np.array_equal(_by_owner(o, lab), np.lexsort((lab, o)))
        u = np.unique(o * labels + lab)  # distinct pairs, shuffled
        u = u[rng.permutation(u.size)]
        assert np.array_equal(_by_owner(u // labels, u % labels), np.lexsort((u % labels, u // labels)))
    o, lab = np.array([3, -1, 3, 0]), np.array([2, 5, -4, 1])  # negatives: lexsort itself
    assert np.array_equal(_by_owner(o, lab), np.lexsort((lab, o)))


def test_groups_make_a_groups_numbers_independent_of_the_batch():
    k = np.repeat([0.2, 0.4], 6)
    ki = np.tile(np.linspace(1.0, 15.0, 6), 2)
    g = np.repeat([0, 1], 6)
    both = yu_stability_degrees(k, ki, PAPER_ARM.length, group=g)
    alone = yu_stability_degrees(k[g == 1], ki[g == 1], PAPER_ARM.length, group=g[g == 1])
    assert np.array_equal(both.value[g == 1], alone.value)  # the same bits
    dup = yu_stability_degrees(np.full(5, 0.4), np.full(5, 7.533), PAPER_ARM.length)
    assert np.all(dup.value == dup.value[0]) and np.all(dup.certified)


def test_closed_loop_poles_at_many_gains():
    ki = np.geomspace(0.05, 300.0, 9)
    many = closed_loop_poles_many(0.4, ki, radius=400.0)
    for a, x in zip(many, ki, strict=True):
        b = closed_loop_poles(0.4, x, radius=400.0)
        assert np.array_equal(a.mode, b.mode) and a.count_check == b.count_check
        assert np.max(np.abs(a.s_hat - b.s_hat) / np.maximum(1.0, np.abs(b.s_hat))) < 1e-14
        assert a.stability_degree.value == pytest.approx(b.stability_degree.value, abs=1e-13)
        assert a.stability_degree.limited_by == b.stability_degree.limited_by
        assert a.to_dict().keys() == b.to_dict().keys()


def test_perturbed_plants_at_once():
    rng = np.random.default_rng(3)
    plants = [RobustPlant(0.4, PAPER_ARM, x * PAPER_ARM.hub_inertia, damping=2e-3) for x in rng.normal(0, 0.01, 6)]
    plants += [RobustPlant(0.4, PAPER_ARM, 1e-4), RobustPlant(0.4, PAPER_ARM, -1e-3),
               RobustPlant(0.4, PAPER_ARM, 1e-4, damping=1e-3), RobustPlant(0.4, PAPER_ARM, g_lambda=1.1),
               RobustPlant(0.4, PAPER_ARM, 0.0, damping=0.01), RobustPlant(0.4, PAPER_ARM, delay=1e-3),
               RobustPlant(0.4, PAPER_ARM, -1e-4, damping=0.05)]
    got = robust_stability_degrees(plants, 7.533)
    for p, a in zip(plants, got, strict=True):
        b = robust_stability_degree(p, 7.533)
        assert a.value == pytest.approx(b.value, rel=1e-12, abs=1e-13), p.describe()
        assert (a.limited_by, a.attained, a.modes_computed) == (b.limited_by, b.attained, b.modes_computed)
