"""output_zero_roots for many k at once (the same bits) and the roots remembered within a block."""

from __future__ import annotations

import numpy as np
import pytest

from flexarm.analysis.minphase import locus_k_grid
from flexarm.model.roots import output_zero_roots, output_zero_roots_many, remembered_roots


def test_many_k_give_the_rootsets_of_one_k_each_to_the_bit():
    # the locus grid crosses every regime: real roots, pairs merged at c_j, pairs past their break-in (k > 0.9206)
    ks = np.concatenate([locus_k_grid(60), [0.9206, 0.95, 0.99999, -np.inf]])
    many = output_zero_roots_many(12, ks)
    for k, r in zip(ks, many, strict=True):
        one = output_zero_roots(12, k)
        for name in ("beta", "omega", "complex_beta", "residual"):
            assert np.array_equal(getattr(one, name), getattr(r, name), equal_nan=True), (k, name)
        assert list(one.status) == list(r.status) and one.parameter == r.parameter
    assert any("complex" in list(r.status) for r in many)


def test_remembered_roots_are_computed_once_and_read_only():
    with remembered_roots():
        a = output_zero_roots(8, 0.59)
        assert output_zero_roots(8, 0.59) is a and output_zero_roots_many(8, [0.3, 0.59])[1] is a
        with pytest.raises(ValueError, match="read-only"):
            a.beta[0] = 1.0
        assert output_zero_roots(9, 0.59) is not a  # another count: its own roots
    b = output_zero_roots(8, 0.59)  # outside the block nothing is kept
    assert b is not a and b.beta.flags.writeable and np.array_equal(a.beta, b.beta, equal_nan=True)
