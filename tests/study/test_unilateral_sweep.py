"""Studies over the contact law (contact_law 0 bilateral, 1 unilateral) and the contact metric."""

import numpy as np
import pytest

from flexarm import PAPER_ARM
from flexarm.simulate.unilateral import simulate_unilateral
from flexarm.study import make_spec, run_study
from flexarm.validation import InputError

OPTS = {"samples": 201, "t_end": 0.2, "elements": 8}


def test_contact_metric_counts_separations():
    spec = make_spec(ranges={"contact_law": "0,1"}, metrics=("contact", "response"), response=OPTS)
    bil, uni = run_study(spec, executor="serial", progress=False).points()
    assert bil["separations"] == 0 and bil["min_lambda"] < -0.05     # the bilateral surface pulls
    t = np.linspace(0.0, 0.2, 201)
    ref = simulate_unilateral(PAPER_ARM, 0.4, 7.533, t, 1 - np.exp(-10 * t), elements=8)
    assert uni["separations"] == ref["info"]["separations"] >= 1
    assert uni["largest_gap"] == pytest.approx(ref["info"]["largest_gap"], rel=1e-12)
    assert uni["impact_velocity"] == pytest.approx(max(ref["info"]["impact_velocities"]), rel=1e-12)
    assert uni["min_lambda"] >= 0.0 and uni["time_separated"] > 0.04
    assert np.isfinite(uni["overshoot"])


def test_contact_law_checks():
    with pytest.raises(InputError, match="add metrics response or contact"):
        make_spec(fixed={"contact_law": 1.0})
    with pytest.raises(InputError, match="contact_law must be 0"):
        make_spec(fixed={"contact_law": 0.5}, metrics=("contact",))
    with pytest.raises(InputError, match="not sample_rate"):
        make_spec(fixed={"contact_law": 1.0, "sample_rate": 1000.0, "damping": 1e-3}, metrics=("contact",))
