"""The estimated cost of a study follows how its points are solved: in batches, or alone."""

from __future__ import annotations

import pytest

from flexarm.budget import BudgetError, check_cost
from flexarm.study.spec import (
    STUDY_SECONDS_PER_ALONE_POINT,
    STUDY_SECONDS_PER_DELAY_POINT,
    STUDY_SECONDS_PER_LAMBERT_POINT,
    STUDY_SECONDS_PER_POINT,
    STUDY_SECONDS_PER_RETARDED_POINT,
    estimate_cost,
    make_spec,
)


def test_batched_studies_fit_the_budget_and_large_gains_do_not():
    grid = make_spec(ranges={"k": "0.3:0.6:100", "ki": "1:20:100"})    # measured 1.5 s serially
    mc = make_spec(kind="montecarlo", samples=10_000, seed=1, fixed={"damping": 2e-3},
                   distributions={"inertia_error_ratio": "normal:0:0.01"})   # the README's, measured 1.7 s
    for spec in (grid, mc):
        c = check_cost(estimate_cost(spec), study=True)
        assert spec.n_points * STUDY_SECONDS_PER_POINT <= c.seconds < 60
    big = make_spec(ranges={"k": "0.3:0.45:20", "ki": "100:2000:20"})    # seconds per point at k_I = 2000
    with pytest.raises(BudgetError, match="time"):
        check_cost(estimate_cost(big), study=True)
    assert estimate_cost(mc, workers=2).seconds == pytest.approx(estimate_cost(mc).seconds / 2)


def test_points_solved_alone_cost_more_than_batched_ones():
    batched = estimate_cost(make_spec(ranges={"k": "0.3:0.45:4", "ki": "5"}))
    for fixed in ({"sample_rate": 1000.0, "damping": 1e-3}, {"contact_stiffness": 5e4}):
        alone = estimate_cost(make_spec(ranges={"k": "0.3:0.45:4", "ki": "5"}, fixed=fixed))
        assert alone.seconds >= 4 * STUDY_SECONDS_PER_ALONE_POINT > batched.seconds, fixed
    grid = {"k": "0.3:0.45:4", "ki": "7.533"}
    plain = estimate_cost(make_spec(ranges=grid, fixed={"delay": 1e-4})).seconds
    mismatch = estimate_cost(make_spec(ranges=grid, fixed={"delay": 1e-4, "inertia_error_ratio": 1e-3})).seconds
    retarded = estimate_cost(make_spec(ranges=grid, fixed={"delay": 5e-3})).seconds  # k_I tau_d/T = 0.22
    assert 4 * STUDY_SECONDS_PER_LAMBERT_POINT <= plain < 4 * STUDY_SECONDS_PER_DELAY_POINT <= mismatch
    assert mismatch < 4 * STUDY_SECONDS_PER_RETARDED_POINT <= retarded
    assert plain > batched.seconds
