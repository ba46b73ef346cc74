"""Sweeps over the tip and the contact (flexarm.study: tip_mass, tip_inertia, contact_stiffness, contact_damping)."""

from __future__ import annotations

import numpy as np
import pytest

from flexarm import PAPER_ARM
from flexarm.study import make_spec, run_study
from flexarm.validation import InputError


def test_sweep_over_the_contact_stiffness():
    spec = make_spec(ranges={"contact_stiffness": "1e3,1e5"}, fixed={"k": 0.3, "ki": 5.0, "tip_mass": 0.05},
                     arm=PAPER_ARM.replace(tip_inertia=2e-5))
    r = run_study(spec, None, executor="serial", progress=False, figures=False)
    t = r.table
    assert list(t["contact_stiffness"]) == [1e3, 1e5] and np.all(t["tip_inertia"] == 2e-5)
    # the verdicts and the exact loop agree: passive <=> stable here
    assert [bool(x) for x in t["passive"]] == [bool(x > 0) for x in t["stability_degree"]]
    assert spec.hash() != make_spec(ranges={"contact_stiffness": "1e3,1e5"}, fixed={"k": 0.3, "ki": 5.0,
                                                                                     "tip_mass": 0.05}).hash()


def test_paper_studies_keep_their_identity_and_bad_points_are_refused():
    a = make_spec(ranges={"k": "0.1,0.2"})
    assert "tip_mass" not in a.to_dict()["arm"]
    with pytest.raises(InputError, match="implementation errors"):
        make_spec(ranges={"contact_stiffness": "1e3,1e4"}, fixed={"delta_inertia": 1e-4})
    with pytest.raises(InputError, match="contact_stiffness"):
        make_spec(ranges={"contact_stiffness": "0,1e4"})
    with pytest.raises(InputError, match="tip_mass"):
        make_spec(ranges={"tip_mass": "-1,1"})
