"""Run the engines on one case and report their largest differences (``flexarm simulate --compare``)."""

from __future__ import annotations

import itertools

import numpy as np

__all__ = ["COMPARED", "compare_engines"]

#: signals compared between engines
COMPARED = ("lambda", "y", "u", "tau", "theta", "shear", "theta_dot")


def compare_engines(methods=("modal", "product", "fem"), **case) -> dict:
    """Simulate ``case`` (keyword arguments of :func:`flexarm.simulate.simulate`) with each engine.

    Returns ``{"results": {method: SimulationResult},
    "differences": {"a-b": {signal: max |a - b|}}}``.
    """
    from . import simulate

    results = {}
    for m in methods:
        opts = dict(case)
        if m == "product":
            opts.pop("x", None)
        results[m] = simulate(method=m, **opts)
    diffs = {}
    for a, b in itertools.combinations(results, 2):
        ra, rb = results[a], results[b]
        diffs[f"{a}-{b}"] = {key: float(np.max(np.abs(ra[key] - rb[key]))) for key in COMPARED}
    return {"results": results, "differences": diffs}
