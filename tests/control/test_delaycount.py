"""The closed-form count of the poles right of -X with a delay (flexarm.control.delaycount): its bounds against
the plant's own ratio |K l num e^{-s tau}| / |s den| on every boundary piece, its agreement with the
argument-principle count of the search box, and no count where a retarded root is in the box."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexarm import PAPER_ARM
from flexarm.control import robustbatch
from flexarm.control.delaycount import region_bounds, region_modes
from flexarm.control.robust import RobustPlant
from flexarm.control.robustbatch import robust_stability_degrees

CASES = [(0.4, 1e-4, 7.533), (0.4, 1e-3, 7.533), (-0.5, 3e-4, 3.0), (0.55, 5e-4, 12.0), (0.1, 1e-5, 25.0)]


def _setup(k, delay, ki):
    plant = RobustPlant(k, PAPER_ARM, delay=delay)
    fam = robustbatch._Family([plant])
    X = fam.search_box(np.array([0]), np.array([ki]))[0]
    K = ki * fam.g[0]
    return fam, float(X[0]), K


def _ratio(fam, ki, s):
    """The plant's |K l num e^{-s tau}| / |s den| (num and den carry the same scale factor)."""
    num, den = fam._num_den(np.zeros(s.size, np.int64), s, False)
    return np.abs(ki * fam.l[0] * num) / np.abs(s * den)


@pytest.mark.parametrize(("k", "delay", "ki"), CASES)
def test_the_bounds_hold_on_every_boundary_piece(k, delay, ki):
    fam, X, K = _setup(k, delay, ki)
    nc, Xc = region_modes(np.array([K]), fam.keff[:1], fam.tau[:1], np.array([X]))
    nc, X = int(nc[0]), float(Xc[0])
    assert nc >= 0
    line, ray, seg, curve = (float(b) for b in region_bounds(K, fam.keff[0], fam.tau[0], X, nc))
    xc = (nc + 0.5) * math.pi
    sj = lambda beta: 1j * beta * beta  # noqa: E731
    # the line Re beta = x (n + 1/2) pi, -x <= Im beta <= X/(2x), for x_c and the next cells
    for x in xc + math.pi * np.arange(6):
        y = np.linspace(-x, X / (2 * x), 4001)
        assert _ratio(fam, ki, sj(x + 1j * y)).max() <= line
    # the ray beta = x (1 - j) beyond x_c, the segment of Re s = -X inside D, the curve Re s = -X beyond x_c
    x = np.linspace(xc, xc + 60.0, 6001)
    assert _ratio(fam, ki, sj(x * (1 - 1j))).max() <= ray
    x = np.linspace(math.sqrt(X / 2), xc, 4001)
    on_seg = sj(x + 1j * X / (2 * x))
    assert np.allclose(on_seg.real, -X)
    assert _ratio(fam, ki, on_seg).max() <= seg
    x = xc * np.geomspace(1.0, 300.0, 20001)
    assert _ratio(fam, ki, sj(x + 1j * X / (2 * x))).max() <= curve
    assert max(line, ray, seg, curve) < 1.0
    # the bounds are not loose: the sampled ratio reaches a good part of the largest
    samples = [_ratio(fam, ki, sj(xc + 1j * np.linspace(-xc, X / (2 * xc), 4001))).max(), _ratio(fam, ki, on_seg).max()]
    assert max(samples) > 0.5 * max(line, seg)


def test_the_count_agrees_with_the_argument_principle_and_refuses_a_retarded_root():
    """Where the closed form counts, the box count of the same plant agrees; at 3 ms a retarded pair is in the
    search box (the box count exceeds the roots continued) and the closed form gives no count."""
    plants = [RobustPlant(k, PAPER_ARM, delay=d) for k, d, _ in CASES] + [RobustPlant(0.4, PAPER_ARM, delay=3e-3)]
    ki = np.array([c[2] for c in CASES] + [7.533])
    fam = robustbatch._Family(plants)
    idx = np.arange(len(plants))
    X, Xr, Y, N = fam.search_box(idx, ki)
    nc, Xc = region_modes(ki * fam.g, fam.keff, fam.tau, X)
    assert np.all(nc[:-1] >= 0) and nc[-1] == -1
    own, n = robustbatch._pairs(N)
    o, lab, val = robustbatch._solve_modes(fam, ki, own, n, True, np.zeros(len(plants), bool))
    region = robustbatch._region_check(o, lab, val, Xc, nc, len(plants))
    box = robustbatch._box_check(fam, ki, o, val, (X, Xr, Y), idx)
    assert region[:-1].all() and box[:-1].all() and not box[-1]
    # a root missing from D, or a mode's root in the next cell, is caught
    keep = ~((o == 0) & (lab == 1))
    assert not robustbatch._region_check(o[keep], lab[keep], val[keep], Xc, nc, len(plants))[0]
    m = nc[0] + 1
    assert N[0] > m
    bad = val.copy()
    bad[(o == 0) & (lab == m)] = 1j * ((m + 1) * np.pi) ** 2
    assert not robustbatch._region_check(o, lab, bad, Xc, nc, len(plants))[0]


def test_plants_counted_in_closed_form_give_the_one_by_one_numbers(monkeypatch):
    """The batch with the closed-form count (no box count for these plants) against the one-by-one solver."""
    calls = []
    orig = robustbatch._box_check
    monkeypatch.setattr(robustbatch, "_box_check", lambda *a: calls.append(a[-1]) or orig(*a))
    plants = [RobustPlant(k, PAPER_ARM, delay=d) for k, d, _ in CASES]
    ki = np.array([c[2] for c in CASES])
    got = robust_stability_degrees(plants, ki)
    assert all(c.size == 0 for c in calls)
    from flexarm.control.robust import robust_stability_degree

    for p, k, a in zip(plants, ki, got, strict=True):
        b = robust_stability_degree(p, float(k))
        assert a.value == pytest.approx(b.value, rel=1e-10, abs=1e-13)
        assert (a.limited_by, a.attained, a.modes_computed) == (b.limited_by, b.attained, b.modes_computed)
