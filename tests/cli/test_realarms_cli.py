"""The command line with real arms: ``flexarm modes``, bad arm files, the commands on a real arm."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "arms"


def test_modes_json_and_textbook(run_cli, tmp_path):
    p = tmp_path / "cantilever.toml"
    p.write_text("[arm]\nhub_inertia = 1e12\n[contact]\nstiffness = 0\n")
    code, out, _ = run_cli("modes", "--params", p, "--count", "2", "--json")
    d = json.loads(out)
    assert code == 0 and d["rigid_body_modes"] == 1
    assert abs(d["beta"][0] - 1.87510407) < 1e-8 and abs(d["beta"][1] - 4.69409113) < 1e-8
    T = math.sqrt(0.307 * 0.85**4 / 5.425)
    assert abs(d["omega_rad_s"][0] - d["beta"][0] ** 2 / T) < 1e-9 * d["omega_rad_s"][0]
    code, out, _ = run_cli("modes", "--count", "3")  # the paper's arm: the force poles
    assert code == 0 and "2.5107538" in out


@pytest.mark.parametrize("text, needle", [
    ("[tip]\nmass = -0.05\n", "tip.mass must be >= 0"),
    ("[tip]\nrotary_inertia = inf\n", "tip.rotary_inertia must be"),
    ("[contact]\nstiffness = -5\n", "contact.stiffness must be >= 0 (valid range [0, 1e15] or inf"),
    ("[contact]\ndamping = nan\n", "contact.damping must be"),
    ("[contact]\nspring = 5\n", "unknown parameter 'spring' in [contact]"),
    ("[tip]\nmass = 0.05\n[tipp]\n", "unknown table [tipp]"),
])
def test_bad_arm_files_exit_2(run_cli, tmp_path, text, needle):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    for cmd in (["modes"], ["closedloop", "--k", "0.4", "--ki", "7.533"]):
        code, _, err = run_cli(*cmd, "--params", p)
        assert code == 2 and needle in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_commands_on_a_real_arm(run_cli):
    arm = EXAMPLES / "sensor_compliant.toml"
    code, out, err = run_cli("closedloop", "--k", "0.4", "--ki", "7.533", "--radius", "200", "--params", arm, "--json")
    d = json.loads(out)
    assert code == 0 and d["stability_degree"] < 0 and "outside this arm's passive set" in err
    assert d["count_check"]["agree"] and "general arm" in d["plant"]
    code, out, _ = run_cli("passivity", "--k", "0.4", "--params", arm, "--json")
    d = json.loads(out)
    assert code == 0 and d["passive"] is False and d["negative_residue_modes"][0] == 5
    for cmd in (["table1"], ["roots", "pinned"], ["baseline"], ["rootlocus", "zeros"]):
        code, _, err = run_cli(*cmd, "--params", arm)
        assert code == 2 and "the paper's (rigid contact" in err, cmd


def test_minphase_and_simulate_on_the_sensor(run_cli, tmp_path):
    arm = EXAMPLES / "sensor.toml"
    code, out, _ = run_cli("minphase", "--params", arm, "--json")
    d = json.loads(out)
    assert code == 0 and d["minimum_phase"]["k_max"] == 0.5 and d["minimum_phase"]["certified"]
    assert abs(d["passivity"]["k_max"] - (math.sqrt(2) - 1)) < 1e-9
    code, out, err = run_cli("simulate", "--t-end", "0.2", "--modes", "16", "--no-error-estimate", "--params", arm,
                             "--json")
    _, ref, _ = run_cli("simulate", "--t-end", "0.2", "--modes", "16", "--no-error-estimate", "--json")
    lam, lam0 = json.loads(out)["final"]["lambda"], json.loads(ref)["final"]["lambda"]
    assert code == 0 and abs(lam - lam0) < 1e-2 * lam0  # the sensor barely changes the Fig. 5 response
    code, _, err = run_cli("simulate", "--method", "product", "--t-end", "0.1", "--params", arm)
    assert code == 2 and "paper's boundary" in err
