"""The cost estimate of the closed-loop computations follows what the pole finder does."""

from __future__ import annotations

import pytest

from flexarm.budget import BudgetError, check_cost
from flexarm.control.cost import closed_loop_cost, design_cost, locus_cost, modes_solved, stability_degree_cost
from flexarm.control.plant import YuPlant
from flexarm.control.stability import stability_degree


@pytest.mark.parametrize("k, ki", [(0.4, 7.533), (0.4, 100.0), (0.4, 1000.0), (-10.0, 10.0), (0.55, 100.0),
                                   (0.49, 300.0)])
def test_modes_solved_is_what_the_stability_degree_solves(k, ki):
    plant = YuPlant(k)
    n_base = max(plant.mode_count(max(200.0, 4.0 * ki * ki)), 2)
    sd = stability_degree(k, ki)
    assert modes_solved(k, ki, n_base) == sd.modes_computed


def test_costs_grow_with_the_loop_gain_and_refuse_the_reported_hangs():
    small, big = closed_loop_cost(0.4, 7.533), closed_loop_cost(0.4, 3000.0)
    assert small.seconds < 1 and big.seconds > 10 * small.seconds and big.bytes > small.bytes
    assert closed_loop_cost(-100.0, 10.0).seconds > closed_loop_cost(0.4, 10.0).seconds  # gain k_I (1 - 2k)
    for k, ki in ((0.4, 1e6), (-100.0, 1000.0)):  # > 100 s and a 149 GiB MemoryError before
        with pytest.raises(BudgetError, match="memory"):
            check_cost(closed_loop_cost(k, ki), force=True)
    with pytest.raises(BudgetError, match="time"):
        check_cost(design_cost(0.4, [2000], (0.1, 200.0)))  # > 580 s before
    assert check_cost(design_cost(0.4, [1, 2, 4, 6], (0.1, 200.0))).seconds < 60  # the default design fits
    assert check_cost(locus_cost(0.4, [0.01, 1.0, 1000.0], [1, 2, 6], 400.0)).seconds < 60
    with pytest.raises(BudgetError):
        check_cost(locus_cost(-100.0, [0.01, 1.0, 1000.0], [1, 2, 6], 400.0), force=True)
    assert "modes solved exactly" in stability_degree_cost(0.4, 7.533).what


def test_sampled_costs_follow_the_modes_the_sampled_loop_uses():
    import math

    from flexarm.control.cost import lowest_rate_cost, sampled_design_cost, sampled_poles_cost
    from flexarm.control.sampled import DiscretePlant
    from flexarm.model.sampling import SampleHold

    hold = SampleHold(1.0e5)
    plant = DiscretePlant(0.4, hold, 1e-3)
    msum = plant.modes_needed(max(0.5, math.sqrt(plant.accumulation)), 1e-8)
    c = sampled_poles_cost(0.4, hold, damping=1e-3)
    assert f"{plant.modes_that_matter()}-mode one-period map, {msum} modes summed" in c.what
    assert f"a {plant.modes_needed(1.0, 1e-5)}-mode count" in c.what
    assert sampled_poles_cost(0.4, hold, damping=1e-3, certify=False).seconds < c.seconds
    assert sampled_poles_cost(0.4, SampleHold(1e3), damping=1e-3).seconds < c.seconds / 10   # fewer modes
    # 76 evaluations of a 400-mode undamped loop at 177 kHz (a 94 s run before): refused without --force
    with pytest.raises(BudgetError, match="time"):
        check_cost(sampled_design_cost(0.4, SampleHold(177379.0), damping=0.0))
    assert check_cost(sampled_design_cost(0.4, SampleHold(1000.0), damping=1e-3)).seconds < 60
    assert check_cost(lowest_rate_cost(0.4, damping=1e-3)).seconds < 60    # the default scan fits
    with pytest.raises(BudgetError, match="time"):
        check_cost(lowest_rate_cost(0.4, damping=1e-4, rate_range=(10.0, 1e7)))
