"""Studies over the sample rate (flexarm.study with sample_rate): the numbers of flexarm.control.sampled."""

import pytest

from flexarm.control.sampled import sampled_poles
from flexarm.model.sampling import SampleHold
from flexarm.study import make_spec, run_study
from flexarm.validation import InputError


def test_sampled_points_equal_the_exact_sampled_loop():
    spec = make_spec(ranges={"ki": "2,7.533", "sample_rate": "200,1000"}, fixed={"damping": 1e-3, "delay": 2e-4})
    res = run_study(spec, executor="serial", progress=False)
    for p in res.points():
        ref = sampled_poles(0.4, p["ki"], SampleHold(p["sample_rate"], "average", 2e-4), damping=1e-3, certify=False)
        assert p["stability_degree"] == pytest.approx(ref.stability_degree, rel=1e-12)
        assert p["stable"] == ref.stable and p["limited_by"] == ref.limited_by
    # the continuous points of a study keep their numbers (sample_rate 0)
    cont = run_study(make_spec(ranges={"ki": "2,7.533"}), executor="serial", progress=False)
    assert list(cont.table["sample_rate"]) == [0.0, 0.0] and list(cont.table["torque_limit"]) == [0.0, 0.0]


def test_sampled_response_metric_with_a_torque_limit():
    spec = make_spec(ranges={"torque_limit": "0,0.8"}, fixed={"sample_rate": 1000.0, "damping": 1e-3},
                     metrics=("response",), response={"modes": 24, "samples": 801, "t_end": 2.0})
    pts = run_study(spec, executor="serial", progress=False).points()
    free, limited = pts
    assert free["peak_torque"] > 0.85 and free["settling_time"] < 1.0
    assert limited["settling_time"] == float("inf")     # 0.8 N m cannot hold 1 N (needs 0.85 N m)


def test_sampled_study_checks():
    with pytest.raises(InputError, match="torque_limit needs sample_rate > 0"):
        make_spec(fixed={"torque_limit": 1.0})
    with pytest.raises(InputError, match="not delta_inertia or sensor gains"):
        make_spec(fixed={"sample_rate": 1000.0, "g_lambda": 1.1})
    with pytest.raises(InputError, match="computation delay must be"):
        make_spec(fixed={"sample_rate": 1e5, "delay": 1.0})
