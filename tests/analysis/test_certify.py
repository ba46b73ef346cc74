"""Certified enclosures (python-flint arb) agree with the floating-point results within their errors."""

import math

import numpy as np
import pytest

from flexarm.analysis.certify import certified_breakaways, certified_table1, enclose_root
from flexarm.analysis.minphase import K_LIMIT, breakaway_points
from flexarm.model.roots import clamped_pinned_roots

EPS = np.finfo(float).eps


@pytest.fixture(scope="module")
def cert():
    return certified_breakaways(3)


def test_k1_to_at_least_12_digits_and_float_inside(cert):
    b = breakaway_points(3)
    k1 = cert["breakaways"][0]["k"]
    assert k1["digits"] >= 12 and k1["unique"]
    for e, f in zip(cert["breakaways"], b, strict=True):
        assert abs(e["k"]["mid"] - f.k) <= e["k"]["rad"] + 4 * EPS
        assert abs(e["c"]["mid"] - f.beta) <= e["c"]["rad"] + 4 * EPS * f.beta
    assert str(k1["enclosure"]).startswith("[0.592722780067133")
    c = clamped_pinned_roots(1).beta[0]
    assert abs(cert["breakaways"][0]["c"]["mid"] - c) <= 4 * EPS * c


def test_certified_ordering_and_limit(cert):
    assert cert["decreasing_to_limit"]  # k_1* > k_3* > k_5* > 2 - sqrt 2, rigorously
    assert cert["k1_above_0.592"] and cert["k_limit_below_0.592"] and cert["k3_below_0.592"]
    assert abs(cert["k_limit"]["mid"] - K_LIMIT) <= EPS


def test_every_table1_root_certified():
    rows = certified_table1()
    assert len(rows) == 72
    real = [r for r in rows if r["status"] in ("simple", "double")]
    assert len(real) == 72 - 1 - 4  # k = -inf n = 1 is the origin, k = 0.592 n = 3..6 are not real
    for r in real:
        e = r["enclosure"]
        assert e["unique"] and e["digits"] >= 40
        assert r["float_inside"], r  # |float - mid| <= rad + the float's stated error
    absent = [r for r in rows if r["status"] == "complex"]
    assert [(r["k"], r["n"]) for r in absent] == [(0.592, n) for n in (3, 4, 5, 6)]
    assert all(r["certified_absent"] for r in absent)


def test_enclose_root_refuses_without_a_certificate():
    import flint

    with pytest.raises(ArithmeticError, match="sign change"):
        enclose_root(lambda x: x * x - 2, lambda x: 2 * x, 1.5, 2.0)
    with pytest.raises(ArithmeticError, match="uniqueness"):
        enclose_root(lambda x: x * x * x - x, lambda x: 3 * x * x - 1, -2.0, 1.5)
    x, e = enclose_root(lambda x: x * x - 2, lambda x: 2 * x, 1.0, 2.0)
    assert x.overlaps(flint.arb(2).sqrt()) and x.rad() < 1e-60 and abs(e.mid - math.sqrt(2)) <= EPS


def test_cli_certified(run_cli):
    import json

    code, out, err = run_cli("minphase", "--count", "3", "--certified", "--radii", "0", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["certified"]["k1"]["digits"] >= 12
    assert abs(d["certified"]["k1"]["mid"] - d["breakaways"][0]["k"]) <= d["certified"]["k1"]["rad"] + 4 * EPS
