"""Perturbed plants in one batch (flexarm.control.robustbatch) against the one-by-one solver: undamped inertia
errors and loop delays, the batched box count against the argument principle, and the plants that go one by one."""

from __future__ import annotations

import numpy as np
import pytest

from flexarm import PAPER_ARM
from flexarm.control import robustbatch
from flexarm.control.robust import RobustPlant, _box_count, _search_box, robust_stability_degree
from flexarm.control.robustbatch import robust_stability_degrees


@pytest.fixture
def alone(monkeypatch):
    """The plants the batch hands to the one-by-one solver (their descriptions)."""
    calls = []

    def spy(plant, ki):
        calls.append(plant.describe())
        return robust_stability_degree(plant, ki)

    monkeypatch.setattr(robustbatch, "robust_stability_degree", spy)
    return calls


def _same(plants, ki, got):
    for p, k, a in zip(plants, np.broadcast_to(ki, (len(plants),)), got, strict=True):
        b = robust_stability_degree(p, float(k))
        assert a.value == pytest.approx(b.value, rel=1e-10, abs=1e-13), p.describe()
        assert (a.limited_by, a.attained, a.modes_computed) == (b.limited_by, b.attained, b.modes_computed), \
            p.describe()


def test_undamped_inertia_errors_at_once(alone):
    rng = np.random.default_rng(11)
    plants = [RobustPlant(0.4, PAPER_ARM, x) for x in rng.uniform(-1e-4, 1e-4, 24)]
    plants += [RobustPlant(0.3, PAPER_ARM, 1e-7), RobustPlant(0.4, PAPER_ARM, -3e-8),
               RobustPlant(-0.5, PAPER_ARM, 2e-3, g_lambda=1.05)]
    ki = rng.uniform(2.0, 12.0, len(plants))
    _same(plants, ki, robust_stability_degrees(plants, ki))
    assert alone == []


def test_delay_plants_at_once(alone):
    """Random undamped delay plants (output weight, sensor gains, inertia error, gain) solved together: the numbers
    of robust_stability_degree (its box count, tail and labels), none of them handed back."""
    rng = np.random.default_rng(5)
    plants = [RobustPlant(0.4, PAPER_ARM, delay=d) for d in rng.uniform(1e-4, 1e-3, 3)]
    plants += [RobustPlant(rng.uniform(-1.0, 0.6), PAPER_ARM, delay=1e-4),
               RobustPlant(0.4, PAPER_ARM, 0.0, 1.03, 0.98, delay=3e-4),
               RobustPlant(0.4, PAPER_ARM, 1e-4, delay=2e-4), RobustPlant(0.4, PAPER_ARM, -1e-4, delay=5e-4)]
    ki = np.array([7.533, 3.0, 12.0, 5.0, 7.533, 7.533, 7.533])
    got = robust_stability_degrees(plants, ki)
    assert alone == []
    _same(plants, ki, got)
    assert {s.limited_by for s in got} & {"high-mode limit"}  # the Lambert limit, not attained
    assert all(s.modes_computed > 1000 for s, p in zip(got, plants, strict=True) if p.delta_inertia == 0)


def test_plants_the_batch_cannot_finish_go_one_by_one(alone):
    """A retarded pair in the box (the count exceeds the continued roots: 3 ms, k_I tau/T = 0.13), a delay with
    damping and k_I g tau/T beyond MAX_KI_DELAY: one by one, with its answer or its error."""
    plants = [RobustPlant(0.4, PAPER_ARM, delay=3e-3), RobustPlant(0.4, PAPER_ARM, delay=1e-4, damping=1e-3),
              RobustPlant(0.4, PAPER_ARM, delay=1e-3)]
    got = robust_stability_degrees(plants, 7.533)
    assert len(alone) == 2 and "delay = 0.003 s" in alone[0] and "zeta_1" in alone[1]
    _same(plants, 7.533, got)
    from flexarm.validation import InputError

    with pytest.raises(InputError, match="MAX_KI_DELAY|exceeds"):
        robust_stability_degrees([RobustPlant(0.4, PAPER_ARM, delay=2e-2)], 7.533)


def test_batched_box_count_is_the_argument_principle_count():
    """The count of chi in each plant's search box, all contours at once, equals robust._box_count on the same box;
    where a retarded pair is in the box it exceeds the roots continued (and the plant is handed back)."""
    plants = [RobustPlant(0.4, PAPER_ARM, delay=d) for d in (1e-4, 1e-3, 3e-3, 1e-2)]
    plants.append(RobustPlant(0.2, PAPER_ARM, 5e-5, delay=2e-3))
    ki = np.array([7.533, 7.533, 7.533, 7.533, 4.0])
    fam = robustbatch._Family(plants)
    idx = np.arange(len(plants))
    X, Xr, Y, N = fam.search_box(idx, ki)
    boxes = np.stack([-X, Xr, -Y, Y], axis=1)
    count, failed = robustbatch.rectangle_windings(lambda r, z: fam.chi(r, z, ki[r])[:2], boxes, n0=1024)
    assert not failed.any()
    for i, p in enumerate(plants):
        box = _search_box(p, ki[i])
        assert np.allclose(box[:3], (X[i], Xr[i], Y[i]), rtol=1e-14) and box[3] == N[i]
        assert count[i] == _box_count(p, ki[i], (-X[i], Xr[i], -Y[i], Y[i])).count
    own, n = robustbatch._pairs(N)
    o, _, val = robustbatch._solve_modes(fam, ki, own, n, True, np.zeros(len(plants), bool))
    ok = robustbatch._box_check(fam, ki, o, val, (X, Xr, Y), idx)
    assert ok[:3].tolist() == [True, True, False]  # 3 ms: a retarded pair inside the box
