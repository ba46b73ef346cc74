"""Gain design: k_I maximising the stability degree."""

from __future__ import annotations

import json

import pytest

from flexarm import InputError
from flexarm.control.design import design_ki, sd_curve
from flexarm.control.plant import truncated_plant
from flexarm.control.stability import stability_degree


@pytest.fixture(scope="module")
def design():
    return design_ki(0.4, pairs=(1, 2, 6))


def test_exact_optimum_is_a_local_max(design):
    e = design.exact
    assert e["local_check"]["is_local_max"]
    sd = e["stability_degree"]
    assert stability_degree(0.4, e["ki"] * 0.99).value < sd
    assert stability_degree(0.4, e["ki"] * 1.01).value < sd
    assert e["stability_degree"] == pytest.approx(stability_degree(0.4, e["ki"]).value)


def test_truncated_optima_are_local_maxima_and_converge(design):
    prev = None
    for t in design.truncated:
        tp = truncated_plant(0.4, t["pairs"])
        v = t["stability_degree"]
        assert stability_degree(tp, t["ki"] * 0.99).value < v > stability_degree(tp, t["ki"] * 1.01).value
        err = abs(t["ki"] - design.exact["ki"])
        if prev is not None:
            assert err < prev
        prev = err


def test_paper_gain_identified(design):
    p = design.paper
    assert p["ki"] == 7.533
    # which truncation (if any) reproduces 7.533 to its printed digits is computed, not assumed
    two = next(t for t in design.truncated if t["pairs"] == 2)
    assert (2 in p["matches"]) == (round(two["ki"], 3) == 7.533)
    assert p["stability_degree_exact"] < design.exact["stability_degree"]
    assert "7.533" in str(design) or "paper" in str(design)


def test_design_other_k_and_modes():
    d = design_ki(0.0, pairs=(2,), kind="modes", ki_range=(0.5, 100))
    assert d.exact["local_check"]["is_local_max"]
    assert d.truncated[0]["kind"] == "modes"
    assert d.paper == {}
    v = sd_curve(0.0, [1.0, 2.0])
    assert v[0] < v[1]


def test_design_bad_input():
    with pytest.raises(InputError, match="1/2"):
        design_ki(0.5)
    with pytest.raises(InputError):
        design_ki(0.4, ki_range=(5, 1))
    with pytest.raises(InputError):
        design_ki(0.4, pairs=(0,))


def test_cli_design(run_cli):
    code, out, err = run_cli("design-ki", "--k", "0.4", "--modes", "1,2", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert {"ki", "stability_degree"} <= set(d["exact"])
    assert [t["pairs"] for t in d["truncated"]] == [1, 2]
    assert "verdict" in d["paper"]
    code, out, err = run_cli("design-ki", "--k", "0.55")
    assert code == 2 and "passive" in err and "Traceback" not in err
