"""Parameter studies on Dask: specs, chunks, resume, errors, CLI."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import flexarm.study as sw
import flexarm.study.runner as runner
from flexarm import PAPER_ARM, InputError
from flexarm.control.poles import closed_loop_poles
from flexarm.study.metrics import step_metrics
from flexarm.study.params import parse_range
from flexarm.study.result import wilson_interval
from flexarm.study.runner import SweepError, run_study
from flexarm.study.spec import load_spec, make_spec
from flexarm.study.store import load_result


@pytest.fixture(scope="module")
def client():
    """One in-process local cluster (threads, no network) for the module."""
    from distributed import Client

    c = Client(processes=False, n_workers=1, threads_per_worker=2, dashboard_address=":0", set_as_default=False)
    yield c
    c.close()


def _same_tables(a, b, skip=("chunk",)):
    assert set(a) == set(b)
    for k in a:
        if k in skip:
            continue
        assert np.array_equal(np.asarray(a[k]), np.asarray(b[k])), k


# -- spec and input checks -----------------------------------------------------


def test_parse_range_forms():
    assert parse_range("k", "0.3:0.6:4").values == pytest.approx((0.3, 0.4, 0.5, 0.6))
    assert parse_range("ki", "1:100:3:log").values == pytest.approx((1.0, 10.0, 100.0))
    assert parse_range("l", "0.8,0.85").name == "length"
    assert parse_range("I_h", 0.02).values == (0.02,)
    assert parse_range("k", {"start": 0.1, "stop": 0.2, "count": 2}).values == pytest.approx((0.1, 0.2))
    assert parse_range("delta_inertia", "-1e-3:-1e-6:4:log").values[0] == pytest.approx(-1e-3)


@pytest.mark.parametrize("name, text, msg", [
    ("k", "0.3:0.6:0", "count must be >= 1"),
    ("k", "", "empty range"),
    ("k", "0.3:0.6", "start:stop:count"),
    ("k", "0.3:0.6:2.5", "integer"),
    ("ki", "-1:5:3", "non-positive value -1"),
    ("EI", "0:5:3", "non-positive value 0"),
    ("k", "0.5:1.2:3", "outside the allowed"),
    ("damping", "0:0.1:3", "outside the allowed"),
    ("kk", "1", "unknown parameter 'kk'"),
    ("k", "0.4:0.4:3", "repeats one point"),
])
def test_bad_ranges(name, text, msg):
    with pytest.raises(InputError, match=msg):
        parse_range(name, text)


def test_bad_specs():
    with pytest.raises(InputError, match="possible under normal"):
        make_spec(kind="montecarlo", samples=10, distributions={"rho": "normal:0.3:0.01"})
    with pytest.raises(InputError, match="possible under normal"):
        make_spec(kind="montecarlo", samples=10, distributions={"delay": "normal:1e-3:1e-4"})
    with pytest.raises(InputError, match=r"k = 1\.\d+ at sample \d+ .* outside the allowed"):
        make_spec(kind="montecarlo", samples=50, distributions={"k": "normal:0.9:0.2"})
    make_spec(kind="montecarlo", samples=50, distributions={"k": "normal:0.4:0.01"})
    make_spec(kind="montecarlo", samples=10, distributions={"k": "normal:0.4:0.01:0:0.45",
                                                             "rho": "lognormal:0.3:0.05"})
    with pytest.raises(InputError, match="not both"):
        make_spec(ranges={"delta_inertia": "1e-4,1e-3", "inertia_error_ratio": 0.1})
    with pytest.raises(InputError, match="exceeds I_h"):
        make_spec(ranges={"delta_inertia": "0.001:0.02:3"})
    with pytest.raises(InputError, match="needs samples"):
        make_spec(kind="montecarlo", distributions={"k": "uniform:0:0.4"})
    with pytest.raises(InputError, match="Monte-Carlo"):
        make_spec(distributions={"k": "uniform:0:0.4"})
    with pytest.raises(InputError, match="effective sensor gain"):
        make_spec(ranges={"k": "-2,-1", "g_lambda": "1,3"})
    with pytest.raises(InputError, match="unknown metric"):
        make_spec(metrics=("nope",))
    with pytest.raises(InputError, match="given more than once"):
        make_spec(ranges={"k": "0.1,0.2"}, fixed={"k": 0.3})


def test_toml_spec_and_overrides(tmp_path):
    f = tmp_path / "study.toml"
    f.write_text('[arm]\nEI = 6.0\n[sweep]\nkind = "grid"\nchunk_size = 2\n[sweep.fixed]\nki = 5.0\n'
                 '[sweep.grid]\nk = "0.1:0.3:3"\nrho = [0.3, 0.31]\n')
    s = load_spec(f)
    assert s.n_points == 6 and s.chunk_size == 2 and s.arm.EI == 6.0 and s.fixed == {"ki": 5.0}
    s2 = load_spec(f, overrides={"ranges": {"k": "0.2,0.4"}})
    assert s2.n_points == 4 and s2.hash() != s.hash()
    f.write_text('[sweep]\n[sweep.grid]\nfoo = "1:2:2"\n')
    with pytest.raises(InputError, match="unknown parameter 'foo'"):
        load_spec(f)
    f.write_text('[sweep]\nsamples = 5\nseed = 3\n[sweep.distributions]\n'
                 'inertia_error_ratio = {dist = "normal", mean = 0.0, std = 0.01}\n')
    m = load_spec(f)
    assert m.kind == "montecarlo" and m.n_points == 5
    assert np.array_equal(m.points()["delta_inertia"], load_spec(f).points()["delta_inertia"])  # seeded


# -- execution -------------------------------------------------------------------


def test_local_cluster_equals_serial(client):
    spec = make_spec(ranges={"k": "0.1:0.45:3", "ki": "2:12:3", "delta_inertia": "0,1e-4"}, chunk_size=4)
    serial = run_study(spec, executor="serial")
    dask = run_study(spec, executor="dask", client=client)
    assert len(serial) == spec.n_points == 18 and dask.complete
    _same_tables(serial.table, dask.table, skip=())
    # the nominal points are unstable-free, the mismatched ones all unstable
    nominal = serial.table["delta_inertia"] == 0
    assert np.all(serial.table["stable"][nominal]) and not np.any(serial.table["stable"][~nominal])


def test_points_agree_with_closedloop(run_cli):
    code, out, err = run_cli("sweep", "--k", "0.2,0.4", "--ki", "3,7.533", "--serial", "--no-figures", "--json")
    assert code == 0, err
    pts = json.loads(out)["points"]
    assert len(pts) == 4
    for p in pts:
        cl = closed_loop_poles(p["k"], p["ki"], radius=2000.0)
        assert p["stability_degree"] == pytest.approx(cl.stability_degree.value, abs=1e-12)
        code, out2, _ = run_cli("closedloop", "--k", p["k"], "--ki", p["ki"], "--json")
        d = json.loads(out2)
        assert p["stability_degree"] == pytest.approx(d["stability_degree"], abs=1e-12)
        assert p["minimum_phase"] and p["passive"] and p["stable"]


def test_resume_after_interruption(tmp_path, monkeypatch, client):
    spec = make_spec(ranges={"k": "0.1:0.4:4", "ki": "3,8"}, chunk_size=2)  # 8 points, 4 chunks
    clean = run_study(spec, executor="serial")
    calls = []
    real = sw.evaluate_point
    real_batch = sw.evaluate_points
    real_chunks = runner.run_chunks

    def flaky_chunks(chunks, *args, **kwargs):  # a lost worker: the whole task fails
        if any(c[0] == 1 for c in chunks):
            raise RuntimeError("simulated worker crash")
        return real_chunks(chunks, *args, **kwargs)

    monkeypatch.setattr(runner, "run_chunks", flaky_chunks)
    out = tmp_path / "study"
    with pytest.raises(SweepError) as e:
        run_study(spec, out, executor="dask", client=client, task_points=2)  # one chunk per task
    msg = str(e.value)
    assert "simulated worker crash" in msg and "chunk 1" in msg
    assert "--resume" in msg
    chunks = sorted(p.name for p in (out / "chunks").glob("*.parquet"))
    assert chunks == ["chunk-000000.parquet", "chunk-000002.parquet", "chunk-000003.parquet"]
    assert not (out / "results.parquet").exists()
    summ = json.loads((out / "summary.json").read_text())
    assert summ["complete"] is False and summ["n_done"] == 6 and "chunk 1" in summ["failures"][0]
    monkeypatch.setattr(runner, "run_chunks", real_chunks)
    part = load_result(out)
    assert len(part) == 6 and not part.complete
    # resume (the crash is gone): only the failed chunk is computed
    monkeypatch.setattr(runner, "evaluate_point", real)
    monkeypatch.setattr(runner, "evaluate_points", real_batch)
    with pytest.raises(InputError, match="--resume"):
        run_study(spec, out, executor="serial")
    calls.clear()
    monkeypatch.setattr(runner, "evaluate_point", lambda *a, **k: (calls.append(a[0]["k"]), real(*a, **k))[1])
    monkeypatch.setattr(runner, "evaluate_points", lambda c, *a, **k: (calls.extend(c["k"]), real_batch(c, *a, **k))[1])
    res = run_study(spec, out, executor="dask", client=client, resume=True)
    assert len(calls) == 2 and res.info["chunks_resumed"] == 3
    assert res.complete and len(np.unique(res.table["point"])) == len(res) == 8
    _same_tables(res.table, clean.table)
    final = load_result(out)
    _same_tables(final.table, clean.table)
    assert final.spec.hash() == spec.hash() and final.complete
    assert (out / "results.parquet").exists() and (out / "figures" / "overview.png").exists()
    # resuming a different study is refused
    other = make_spec(ranges={"k": "0.1:0.4:4", "ki": "3,9"}, chunk_size=2)
    with pytest.raises(InputError, match="different study"):
        run_study(other, out, executor="serial", resume=True)


def test_failed_point_is_recorded_with_its_reason(monkeypatch, tmp_path):
    spec = make_spec(ranges={"k": "0.1,0.3", "delta_inertia": "0,1e-3"}, chunk_size=2)

    def boom(point, metrics=(), options=None):
        if point["delta_inertia"] > 0 and point["k"] == 0.3:
            raise ValueError("bad point")
        return {c: 0.5 for c in sw.BASE_METRICS} | {"limited_by": "x", "stable": True}

    def boom_batch(cols, metrics=(), options=None, **kw):  # the batch of a chunk fails where one of its points does
        return [boom({name: float(cols[name][i]) for name in cols}) for i in range(len(cols["k"]))]

    monkeypatch.setattr(runner, "evaluate_point", boom)
    monkeypatch.setattr(runner, "evaluate_points", boom_batch)
    res = run_study(spec, tmp_path / "s", executor="serial")
    assert res.complete and len(res) == 4  # the chunk with the failed point is complete
    fp = res.failed_points
    assert len(fp) == 1 and fp[0]["point"] == 3
    assert "point 3 {k=0.3, delta_inertia=0.001}: ValueError: bad point" in fp[0]["error"]
    assert math.isnan(res.table["stability_degree"][3]) and not res.table["stable"][3]
    s = res.summary()
    assert s["n_failed_points"] == 1 and s["metrics"]["evaluated"] == 3 and s["metrics"]["stable_fraction"] == 1.0
    assert "1 of 4 points failed" in str(res)
    back = load_result(tmp_path / "s")  # the reason survives the Parquet round trip
    assert back.failed_points == fp


def test_monte_carlo_failure_probability():
    spec = make_spec(kind="montecarlo", samples=24, seed=7, fixed={"damping": 2e-3},
                     distributions={"inertia_error_ratio": "uniform:-0.01:0.01", "g_lambda": "lognormal:1:0.02"})
    r = run_study(spec, executor="serial")
    ratio = r.table["inertia_error_ratio"]
    # a negative residual inertia is always unstable (real pole), a small positive one is cured by the damping
    assert not np.any(r.table["stable"][ratio < 0])
    f = r.failure_probability()
    assert f["failures"] == int(np.sum(~r.table["stable"])) and f["ci_low"] <= f["probability"] <= f["ci_high"]
    s = r.summary()
    assert s["failure_probability"]["n"] == 24 and len(s["points"]) == 24
    p, lo, hi = wilson_interval(0, 100)
    assert p == 0 and lo == 0 and hi == pytest.approx(3.8415 / 103.8415, rel=1e-4)
    p, lo, hi = wilson_interval(50, 100)
    assert (lo, hi) == pytest.approx((0.4038, 0.5962), abs=1e-4)


# -- metrics and figures ------------------------------------------------------------


def test_step_metrics():
    t = np.linspace(0, 10, 10001)
    lam = 1 - np.exp(-t) * np.cos(3 * t)
    tau = 0.85 * lam + 0.5 * np.exp(-t)
    m = step_metrics(t, lam, tau)
    ov = np.max(lam) - 1
    assert m["overshoot"] == pytest.approx(ov, rel=1e-6)
    assert abs(np.exp(-m["settling_time"]) - 0.02) < 0.02  # envelope e^-t reaches the 2 % band
    assert m["peak_torque"] == pytest.approx(np.max(np.abs(tau)))
    assert step_metrics(t, 2 * lam, tau)["settling_time"] == math.inf
    with pytest.raises(InputError):
        step_metrics(t[:1], lam[:1], tau[:1])


def test_response_metric_with_the_fe_engine():
    spec = make_spec(ranges={"ki": "3,7.533"}, metrics=("response",),
                     response={"engine": "fe", "elements": 8, "samples": 1001, "t_end": 1.5})
    r = run_study(spec, executor="serial")
    # Eq. (31) reference: ~1 % overshoot, settled in ~0.6 s, peak torque ~ the static 0.85 N m (lambda l)
    assert np.all((r.table["overshoot"] > 0.005) & (r.table["overshoot"] < 0.02))
    assert np.all((r.table["settling_time"] > 0.4) & (r.table["settling_time"] < 0.8))
    assert np.allclose(r.table["peak_torque"], 0.8525, atol=2e-3)
    with pytest.raises(InputError, match="fe response engine"):
        make_spec(ranges={"ki": "3,7.533"}, fixed={"delay": 1e-3}, metrics=("response",),
                  response={"engine": "fe"})


def test_figures(tmp_path):
    import matplotlib.pyplot as plt

    spec = make_spec(ranges={"k": "0.2,0.4", "ki": "3,8", "inertia_error_ratio": "0,0.01"}, fixed={"damping": 0.01})
    r = run_study(spec, executor="serial")
    fig = sw.heatmap_figure(r, "ki", "k")
    assert fig.axes and "worst case over inertia_error_ratio" in fig.axes[0].get_title()
    fig2 = sw.stable_region_figure(r, "ki", "k", "inertia_error_ratio")
    assert len(fig2.axes[0].get_legend().get_texts()) == 2
    paths = r.save_figures(tmp_path)
    assert {p.name for p in paths} == {"overview.png", "stable_region.png"}
    with pytest.raises(InputError, match="heat map axes"):
        sw.heatmap_figure(r, "ki", "rho")
    plt.close("all")


# -- CLI ------------------------------------------------------------------------------


@pytest.mark.parametrize("args, msg", [
    (("--k", "0.3:0.6:0"), "count must be >= 1"),
    (("--ki", "-1:5:3"), "non-positive"),
    (("--dist", "rho=normal:0.3:0.01", "--samples", "10"), "possible under normal"),
    (("--dist", "foo=uniform:0:1", "--samples", "10"), "unknown parameter 'foo'"),
    (("--samples", "0", "--dist", "k=uniform:0:0.4"), "samples must be an integer >= 1"),
    (("--EI", "-5"), "non-positive"),
    (("--resume",), "--resume needs --out"),
])
def test_cli_bad_input_before_any_work(run_cli, tmp_path, args, msg):
    out = tmp_path / "never"
    code, stdout, err = run_cli("sweep", *args, "--out", out) if "--resume" not in args else \
        run_cli("sweep", *args)
    assert code == 2
    assert err.startswith("Error: ") and msg in err and err.count("\n") == 1 and "Traceback" not in err
    assert not out.exists()


def test_cli_unknown_option(run_cli):
    code, _, err = run_cli("sweep", "--kk", "1")
    assert code == 2 and "No such option" in err


def test_cli_out_resume_and_summary(run_cli, tmp_path):
    out = tmp_path / "s"
    code, stdout, err = run_cli("sweep", "--k", "0.3,0.4", "--ki", "5", "--delta-inertia", "0,1e-5",
                                "--serial", "--out", out, "--no-progress")
    assert code == 0, err
    assert "points" in stdout and (out / "results.parquet").exists() and (out / "figures").is_dir()
    code, _, err = run_cli("sweep", "--k", "0.3,0.4", "--ki", "5", "--delta-inertia", "0,1e-5", "--serial",
                           "--out", out)
    assert code == 2 and "--resume" in err
    code, stdout, _ = run_cli("sweep", "--k", "0.3,0.4", "--ki", "5", "--delta-inertia", "0,1e-5", "--serial",
                              "--out", out, "--resume", "--json", "--no-progress")
    d = json.loads(stdout)
    assert code == 0 and d["complete"] and d["info"]["chunks_resumed"] == d["n_chunks"]
    assert d["metrics"]["stable_fraction"] == 0.5


def test_default_robustness_study_is_small():
    r = sw.robustness_study(samples=20)
    d = r.to_dict()
    assert d["montecarlo"]["n_done"] == 20 and d["nominal"]["metrics"]["stable_fraction"] == 1.0
    assert all(row["zeta_1"] is None for row in d["thresholds"]["inertia"] if row["delta_inertia"] < 0)
    assert "Robustness of the integral force loop" in str(r)
    import matplotlib.pyplot as plt

    figs = r.figures()
    assert set(figs) == {"nominal_heatmap", "inertia_growth", "inertia_damping", "montecarlo"}
    plt.close("all")


def test_arm_parameters_change_physical_units_only_for_the_nominal_loop():
    spec = make_spec(ranges={"EI": "4,6", "rho": "0.3,0.4"}, fixed={"k": 0.4, "ki": 7.533})
    r = run_study(spec, executor="serial")
    sd = r.table["stability_degree"]
    assert np.allclose(sd, sd[0], rtol=0, atol=1e-12)  # G_yu(s_hat) does not depend on rho, EI (Eq. 20)
    T = np.sqrt(r.table["rho"] * PAPER_ARM.length**4 / r.table["EI"])
    assert np.allclose(r.table["stability_degree_per_s"], sd / T)


def test_existing_scheduler_used_unchanged(client):
    spec = make_spec(ranges={"k": "0.2,0.4", "ki": "4,8"}, chunk_size=1)
    before = set(client.scheduler_info()["workers"])
    r = run_study(spec, executor="dask", scheduler=client.scheduler.address)
    assert r.complete and r.info["scheduler"] == client.scheduler.address and r.info["workers"] == len(before)
    assert set(client.scheduler_info()["workers"]) == before  # the cluster is left as it was
    _same_tables(r.table, run_study(spec, executor="serial").table)


def test_too_large_delay_rejected_before_work():
    with pytest.raises(InputError, match="beyond the delays the exact solver verifies"):
        make_spec(ranges={"delay": "0,0.02"})


def test_response_metric_with_the_modal_engine():
    import flexarm.simulate as sim

    if not callable(getattr(sim, "simulate", None)):
        pytest.skip("the modal engine (flexarm.simulate.simulate) is not available")
    spec = make_spec(ranges={"ki": "3,7.533", "g_lambda": "1,1.1"}, metrics=("response",),
                     response={"engine": "modal", "modes": 64, "samples": 3001, "t_end": 3.0})
    r = run_study(spec, executor="serial")
    ok = r.table["g_lambda"] == 1
    assert np.all(r.table["settling_time"] < 3.0)
    # against the FE engine on the nominal points (measured agreement ~5e-6 in overshoot, 1e-5 N m in torque)
    fe = run_study(make_spec(ranges={"ki": "3,7.533"}, metrics=("response",),
                             response={"engine": "fe", "elements": 32, "samples": 3001, "t_end": 3.0}),
                   executor="serial")
    assert np.allclose(r.table["overshoot"][ok], fe.table["overshoot"], atol=1e-4)
    assert np.allclose(r.table["peak_torque"][ok], fe.table["peak_torque"], rtol=1e-3)
    assert np.array_equal(r.table["settling_time"][ok], fe.table["settling_time"])
    with pytest.raises(InputError, match="modal response engine"):
        make_spec(fixed={"delay": 1e-3}, metrics=("response",), response={"engine": "modal"})


def test_study_package_reexports_its_modules_names():
    """flexarm.study re-exports the public names of its small modules (the same objects)."""
    import importlib

    homes = {"params": ["Axis", "COLUMNS", "Distribution", "PARAMETERS", "Param", "canonical_name",
                             "parse_distribution", "parse_range"],
             "metrics": ["BASE_METRICS", "METRICS", "Metric", "evaluate_point", "evaluate_points", "metric_columns",
                              "register_metric", "step_metrics"],
             "spec": ["StudySpec", "load_spec", "make_spec"],
             "figures": ["curve_figure", "heatmap_figure", "histogram_figure", "stable_region_figure"],
             "result": ["SweepResult", "wilson_interval"],
             "store": ["load_result"],
             "runner": ["DEFAULT_PROCESSES", "SweepError", "SweepPointError", "plan_tasks", "run_chunk", "run_chunks",
                        "run_study"],
             "robustness": ["RobustnessStudy", "robustness_study"]}
    listed = []
    for mod, names in homes.items():
        home = importlib.import_module(f"flexarm.study.{mod}")
        for name in names:
            assert getattr(sw, name) is getattr(home, name), name
            assert name in home.__all__, name
        listed += names
    assert sorted(sw.__all__) == sorted(listed)


def test_sweep_modules_import_downwards_only():
    """The modules of flexarm.study import one another in one direction (the order of flexarm.study's table)."""
    import ast
    import importlib

    order = ["params", "metrics", "spec", "figures", "result", "store", "runner", "robustness"]
    for i, mod in enumerate(order):
        path = importlib.import_module(f"flexarm.study.{mod}").__file__
        tree = ast.parse(open(path, encoding="utf-8").read())
        deps = {(n.module or "").split(".")[0] for n in ast.walk(tree)
                if isinstance(n, ast.ImportFrom) and n.level == 1}
        upward = deps & set(order[i:])
        assert not upward, f"flexarm.study.{mod} imports {sorted(upward)}"


def test_passive_edge_agrees_with_passivity_and_closedloop(run_cli):
    """k' = 1/2 (nominal k = 1/2, or k = 0.4 with g_lambda = 1.5): passive, stability degree 0, not 'stable'."""
    from flexarm.analysis.passivity import passivity
    from flexarm.control.regime import k_regime

    code, out, err = run_cli("sweep", "--k", "0.45,0.5,0.55", "--ki", "7.533", "--serial", "--no-figures", "--json")
    assert code == 0, err
    pts = json.loads(out)["points"]
    code, out, err = run_cli("sweep", "--k", "0.4", "--ki", "7.533", "--g-lambda", "1.5", "--serial",
                             "--no-figures", "--json")
    assert code == 0, err
    pts += json.loads(out)["points"]
    for p in pts:
        ke = p["k"] if p.get("g_lambda", 1.0) == 1.0 else 0.5
        code, out2, _ = run_cli("closedloop", "--k", ke, "--ki", 7.533 * (1.2 if ke != p["k"] else 1.0), "--json")
        d = json.loads(out2)
        assert p["stability_degree"] == pytest.approx(d["stability_degree"], abs=1e-12)
        assert p["passive"] == passivity(ke).passive == k_regime(ke)[1] == (ke <= 0.5)
        assert p["stable"] == (p["stability_degree"] > 0) == (ke < 0.5)
    assert [p["passive"] for p in pts] == [True, True, False, True]
    assert abs(pts[1]["stability_degree"]) < 1e-12 and abs(pts[3]["stability_degree"]) < 1e-12
