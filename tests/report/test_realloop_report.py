"""The report's steps beyond the paper for the sampled loop (reproduce --quick --robustness)."""

import pytest


def test_realloop_steps(quick_robustness_report):
    code, out, res = quick_robustness_report
    assert code == 0
    st = {n: res["steps"][n] for n in ("realloop_sampled", "realloop_rate", "realloop_saturation", "realloop_preload")}
    for n, s in st.items():
        assert s["status"] == "ok", (n, s.get("error"))
        assert s["section"] == "beyond the paper"
    sampled = st["realloop_sampled"]["numbers"]
    assert sampled["undamped"]["spectral_radius"] == pytest.approx(1.0094994, abs=2e-7)
    assert not sampled["undamped"]["stable"]
    assert all(d["stable"] and d["certified"] for d in sampled["damped"].values())
    assert max(sampled["point_undamped_truncations"].values()) > 1.1   # no limit in N
    low = st["realloop_rate"]["numbers"]["lowest_stable_rate"]
    assert low["point"] == pytest.approx(155.3, rel=5e-3)
    sat = st["realloop_saturation"]["numbers"]
    assert sat["integrator_at_0.9s"]["none"] > 10 > sat["integrator_at_0.9s"]["conditional"]
    pre = st["realloop_preload"]["numbers"]
    assert pre["preload"]["reference_offset"] == pytest.approx(0.0582769, abs=2e-7)
    assert pre["error_bound"] < 1e-8
    fids = {f["id"] for f in res["findings"]}
    assert {"realloop.undamped_unstable", "realloop.lowest_rate", "realloop.preload"} <= fids


def test_realloop_unilateral_step(quick_robustness_report):
    code, out, res = quick_robustness_report
    s = res["steps"]["realloop_unilateral"]
    assert s["status"] == "ok", s.get("error")
    eng = s["numbers"]["engines"]
    assert s["numbers"]["bilateral_min_lambda"] < -0.05
    for e in eng.values():
        assert e["separations"] >= 1 and abs(e["final_lambda"] - 1.0) < 1e-4
        assert abs(e["energy_relative_residual"]) < 1e-7
        sep, land, v = e["long_flight"]
        assert 0.011 < sep < 0.013 and 0.063 < land < 0.065 and 0.04 < v < 0.06
    a, b = eng.values()
    assert abs(a["long_flight"][1] - b["long_flight"][1]) < 2e-5
    assert "realloop.unilateral" in {f["id"] for f in res["findings"]}
