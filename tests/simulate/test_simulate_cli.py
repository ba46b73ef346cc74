"""``flexarm simulate``: outputs, JSON, compare, bad input without partial files."""

import json

import numpy as np
import pytest


def test_default_run_csv_json(run_cli, tmp_path):
    csv = tmp_path / "fig5.csv"
    code, out, err = run_cli("simulate", "--modes", "32", "--csv", csv, "--json")
    assert code == 0, err
    d = json.loads(out)
    for key in ("final", "metrics", "contact", "error_estimate", "static", "warnings"):
        assert key in d
    assert d["contact"]["lost"] is True and "lose contact" in err  # the warning on stderr
    for key in ("rise_time", "settling_time", "overshoot_percent", "peak_torque", "steady_state_error"):
        assert key in d["metrics"]
    assert d["error_estimate"]["lambda"]["max_abs_change"] < 1e-4
    header = csv.read_text().splitlines()[0].split(",")
    assert header[:7] == ["t", "lambda", "y", "y_d", "u", "tau", "theta"]
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert data.shape == (2001, len(header))
    assert data[-1, 1] == pytest.approx(d["final"]["lambda"])


def test_text_output_and_plot(run_cli, tmp_path):
    fig = tmp_path / "f.png"
    code, out, err = run_cli("simulate", "--modes", "16", "--no-error-estimate", "--plot", fig, "--t-end", "0.5")
    assert code == 0, err
    assert "lambda" in out and "contact" in out
    assert fig.stat().st_size > 1000


def test_fig6_warnings(run_cli):
    code, out, err = run_cli("simulate", "--disturbance-theta", "-0.2", "--modes", "32", "--json")
    assert code == 0
    d = json.loads(out)
    assert d["info"]["fig6_reading"] == "input-step"
    assert not d["error_estimate"]["lambda"]["converging"]
    assert "Warning:" in err and "boundary condition" in err and "lose contact" in err
    code, out, err = run_cli("simulate", "--disturbance-theta", "-0.2", "--perturbation", "smooth", "--modes", "32",
                             "--json")
    d = json.loads(out)
    assert all(e["converging"] for e in d["error_estimate"].values())


def test_reference_file_and_product(run_cli, tmp_path):
    ref = tmp_path / "ref.csv"
    t = np.linspace(0, 1, 101)
    ref.write_text("t,y_d\n" + "\n".join(f"{a},{b}" for a, b in zip(t, 1 - np.exp(-10 * t), strict=True)))
    code, out, err = run_cli("simulate", "--reference", ref, "--method", "product", "--modes", "4", "--t-end", "1",
                             "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["method"] == "product" and "linear between samples" in d["info"]["reference_hold"]


def test_compare(run_cli):
    code, out, err = run_cli("simulate", "--compare", "--modes", "16", "--no-error-estimate", "--json",
                             "--t-end", "0.5")
    assert code == 0, err
    d = json.loads(out)["compare"]
    assert d["differences"]["modal-product"]["lambda"] < 1e-3
    assert d["differences"]["modal-fem"]["lambda"] < 1e-2


def test_compare_with_fem(run_cli):
    code, out, err = run_cli("simulate", "--compare", "--modes", "64", "--elements", "32", "--no-error-estimate",
                             "--json")
    assert code == 0, err
    diffs = json.loads(out)["compare"]["differences"]
    assert diffs["modal-fem"]["lambda"] < 1e-3 and diffs["product-fem"]["lambda"] < 1e-2


@pytest.mark.parametrize("args, fragment", [
    (["--t-end", "0"], "--t-end must be > 0"),
    (["--t-end", "-2"], "--t-end must be > 0"),
    (["--modes", "0"], "modes must be an integer >= 1"),
    (["--dt", "-1"], "dt must be > 0"),
    (["--ki", "-3"], "--ki must be 0 or >= 1e-6"),
    (["--reference", "exp(-x)"], "unknown name 'x'"),
    (["--plot", "fig.jpg"], "must end in .png, .svg or .pdf"),
])
def test_bad_input_one_line_no_file(run_cli, tmp_path, args, fragment):
    out_csv = tmp_path / "out.csv"
    code, out, err = run_cli("simulate", *args, "--csv", out_csv)
    assert code == 2
    assert err.startswith("Error: ") and fragment in err and err.count("\n") == 1
    assert "Traceback" not in err
    assert not out_csv.exists()


@pytest.mark.parametrize("text, fragment", [
    ("t,y_d\n0,0\n0.5,\n1,1\n", "missing y_d in row 3"),
    ("t,y_d\n0,0\n0.5,nan\n1,1\n", "NaN y_d in row 3"),
    ("t,y_d\n0,0\n0.6,1\n0.5,1\n", "not strictly increasing"),
])
def test_bad_reference_file_keeps_existing_output(run_cli, tmp_path, text, fragment):
    ref = tmp_path / "ref.csv"
    ref.write_text(text)
    out_csv = tmp_path / "out.csv"
    out_csv.write_text("previous result\n")
    code, out, err = run_cli("simulate", "--reference", ref, "--csv", out_csv)
    assert code == 2 and fragment in err and err.count("\n") == 1
    assert out_csv.read_text() == "previous result\n"
    assert not list(tmp_path.glob(".out.csv.*"))  # no temporary left behind


def test_params_file_and_disturbance(run_cli, tmp_path):
    from flexarm import load_arm, static_solution

    toml = tmp_path / "arm.toml"
    toml.write_text("[arm]\nrho = 0.5\nlength = 1.2\nEI = 9.0\nhub_inertia = 0.02\n")
    code, out, err = run_cli("simulate", "--params", toml, "--modes", "16", "--t-end", "6", "--dt", "0.01",
                             "--disturbance", "0.2*step(t - 1)", "--no-error-estimate", "--json")
    assert code == 0, err
    d = json.loads(out)
    s = static_solution(1.0, load_arm(toml))
    assert d["final"]["theta"] == pytest.approx(s.theta, rel=1e-5)  # integral action rejects the step disturbance
    assert d["final"]["u"] == pytest.approx(s.u, rel=1e-5)
