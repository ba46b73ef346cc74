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
