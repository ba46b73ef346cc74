"""The sampled-controller options of ``flexarm simulate``, ``closedloop``, ``design-ki``, ``preload`` and ``sweep``."""

import json

import numpy as np
import pytest


def test_simulate_sampled_csv_and_json(run_cli, tmp_path):
    csv = tmp_path / "s.csv"
    code, out, err = run_cli("simulate", "--sample-rate", "1000", "--damping", "1e-3", "--modes", "32",
                             "--no-error-estimate", "--csv", csv, "--json")
    assert code == 0, err
    d = json.loads(out)
    s = d["info"]["sampled"]
    assert s["controller"]["rate"] == 1000 and s["controller"]["sampler"] == "average"
    assert s["spectral_radius"] < 1 and d["final"]["lambda"] == pytest.approx(1.0, abs=1e-4)
    header = csv.read_text().splitlines()[0].split(",")
    assert header[-2:] == ["y_sample", "u_integrator"]
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert data.shape == (2001, len(header))


def test_simulate_undamped_sampled_warns(run_cli):
    code, out, err = run_cli("simulate", "--sample-rate", "1000", "--modes", "16", "--no-error-estimate",
                             "--t-end", "0.3")
    assert code == 0
    assert "undamped arm: every sampled loop is unstable" in err


def test_closedloop_sampled_json(run_cli):
    code, out, err = run_cli("closedloop", "--k", "0.4", "--ki", "7.533", "--sample-rate", "1000", "--damping",
                             "1e-3", "--sampler", "point", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["stable"] and d["certified"] and d["spectral_radius"] == pytest.approx(0.99470568, abs=1e-7)
    assert d["hold"]["sampler"] == "point" and d["poles"][0]["label"] == "mode 1"
    code, out, err = run_cli("closedloop", "--k", "0.4", "--ki", "7.533", "--sample-rate", "1000")
    assert code == 0 and "UNSTABLE" in out and "limited by mode 8" in out


def test_closedloop_lowest_stable_rate(run_cli):
    code, out, err = run_cli("closedloop", "--k", "0.4", "--ki", "7.533", "--lowest-stable-rate", "--damping",
                             "1e-3", "--sampler", "point", "--rate-range", "100:300", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["lowest_stable_rate"] == pytest.approx(155.3, rel=2e-3)
    assert d["certificate"]["above"]["spectral_radius"] < 1 < d["certificate"]["below"]["spectral_radius"]


def test_preload_command(run_cli):
    code, out, err = run_cli("preload", "--modes", "32", "--t-end", "0.3", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["preload"]["reference_offset"] == pytest.approx(0.0582769, abs=1e-6)


def test_preload_bounds_its_time_from_its_inputs(run_cli, monkeypatch):
    """A long manoeuvre is refused with the estimate before any work (it ran for minutes unbounded)."""
    from flexarm.simulate import preload_cost

    code, _, err = run_cli("preload", "--t-end", "100")
    assert code == 2 and "estimated cost" in err and "--t-end" in err and "Traceback" not in err
    # the estimate grows with what the preload does: output times x modes, and the sample periods
    base = preload_cost().seconds
    assert preload_cost(t_end=10.0).seconds > 3 * base
    assert preload_cost(modes=512).seconds > 1.8 * base
    assert preload_cost(rate=1000.0).seconds > 3 * base
    monkeypatch.setenv("FLEXARM_TIME_LIMIT", "1e6")
    code, _, err = run_cli("preload", "--t-end", "300", "--force")
    assert code == 2 and err.strip().splitlines()[-1].startswith("Error: --t-end = 300 s gives 6e+06 samples"), err


@pytest.mark.parametrize("args, fragment", [
    (("simulate", "--sample-rate", "0"), "--sample-rate must be > 0 (valid range"),
    (("simulate", "--sample-rate", "-10"), "--sample-rate must be > 0 (valid range"),
    (("simulate", "--sample-rate", "1e9"), "--sample-rate must be <= 1e7 (valid range"),
    (("simulate", "--sample-rate", "1000", "--delay", "-1e-3"), "--delay must be >= 0 (valid range"),
    (("simulate", "--sample-rate", "1000", "--torque-limit", "-1"), "--torque-limit must be > 0 (valid range"),
    (("simulate", "--sample-rate", "1000", "--noise-std", "-0.1"), "--noise-std must be >= 0 (valid range"),
    (("simulate", "--sample-rate", "1000", "--noise-std", "a,b"), "--noise-std must be N or LAMBDA,SHEAR"),
    (("simulate", "--sample-rate", "1000", "--damping", "0.5"), "--damping must be <= 0.05 (valid range"),
    (("simulate", "--sample-rate", "1000", "--damping", "-0.5"), "--damping must be >= 0"),
    (("simulate", "--sample-rate", "1000", "--tracking-time", "0"), "--tracking-time must be > 0 (valid range"),
    (("simulate", "--sample-rate", "1000", "--seed", "-3"), "--seed must be an integer >= 0"),
    (("simulate", "--sample-rate", "1000", "--sampler", "point"), "point sampling of the undamped arm is not defined"),
    (("simulate", "--delay", "1e-3"), "--delay need(s) --sample-rate"),
    (("preload", "--sample-rate", "0.03125"), "--sample-rate 0.03125 Hz (--delay 0 s, --damping 0): the sampled loop "
                                              "grows beyond floating point"),
    (("simulate", "--torque-limit", "1"), "--torque-limit need(s) --sample-rate"),
    (("simulate", "--noise-std", "0.1"), "--noise-std need(s) --sample-rate"),
    (("simulate", "--sample-rate", "1000", "--compare"), "--compare runs the continuous engines"),
    (("simulate", "--sample-rate", "1e6", "--t-end", "100", "--damping", "1e-3"), "periods"),
    (("closedloop", "--k", "0.4", "--ki", "7.533", "--sample-rate", "-1"), "--sample-rate must be > 0 (valid range"),
    (("closedloop", "--k", "0.4", "--ki", "7.533", "--delay", "1e-3"), "--delay need(s) --sample-rate"),
    (("closedloop", "--k", "0.4", "--ki", "7.533", "--lowest-stable-rate", "--rate-range", "5:1"), "--rate-range"),
    (("closedloop", "--k", "0.4", "--ki", "7.533", "--lowest-stable-rate", "--sample-rate", "100"),
     "drop --sample-rate"),
    (("design-ki", "--k", "0.4", "--sample-rate", "0"), "--sample-rate must be > 0 (valid range"),
    (("preload", "--sample-rate", "1000", "--torque-limit", "1"), "nonlinear"),
    (("sweep", "--k", "0.4", "--sample-rate=-5", "--out", "x"), "--sample-rate: the range contains a value -5"),
    (("sweep", "--k", "0.4", "--torque-limit", "1", "--out", "x"), "torque_limit needs sample_rate > 0"),
])
def test_bad_input_one_line(run_cli, tmp_path, args, fragment):
    code, out, err = run_cli(*[str(tmp_path / a) if a == "x" else a for a in args])
    assert code == 2
    assert fragment in err and err.count("\n") == 1, err
    assert "Traceback" not in err
