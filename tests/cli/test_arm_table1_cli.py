"""Arm parameters, TOML loading, Table 1 against the printed digits, and the CLI."""

import json
import math

import numpy as np
import pytest

from flexarm import PAPER_ARM, Arm, load_arm, paper, table1
from flexarm.validation import InputError


def test_paper_arm_derived():
    assert PAPER_ARM.epsilon == pytest.approx(0.01 / (0.307 * 0.85**3))
    assert PAPER_ARM.T == pytest.approx(math.sqrt(0.307 * 0.85**4 / 5.425))
    assert PAPER_ARM.is_paper_arm


@pytest.mark.parametrize("field,value,msg", [
    ("rho", -1.0, "rho must be > 0"), ("length", 0.0, "length must be > 0"), ("EI", float("nan"), "EI must be finite"),
    ("hub_inertia", float("inf"), "hub_inertia must be finite"), ("rho", "abc", "rho must be a real number"),
])
def test_arm_rejects_bad_values(field, value, msg):
    kw = dict(rho=0.3, length=1.0, EI=2.0, hub_inertia=0.1)
    kw[field] = value
    with pytest.raises(InputError, match=msg):
        Arm(**kw)


def test_load_arm_toml(tmp_path):
    p = tmp_path / "a.toml"
    p.write_text('[arm]\nname = "mine"\nrho = 1.5\nl = 2.0\nEI = 30\nI_h = 0.2\n')
    a = load_arm(p)
    assert (a.rho, a.length, a.EI, a.hub_inertia, a.name) == (1.5, 2.0, 30.0, 0.2, "mine")
    p.write_text("rho = 1.5\n")
    assert load_arm(p).length == PAPER_ARM.length  # missing keys take the paper's values
    for bad, msg in [("rho = -2\n", "rho must be > 0"), ("rho = 'x'\n", "rho must be a number"),
                     ("rhoo = 1\n", "unknown parameter 'rhoo'"), ("rho = [\n", "not valid TOML"),
                     ("rho = nan\n", "rho must be finite"), ("rho = true\n", "rho must be a number")]:
        p.write_text(bad)
        with pytest.raises(InputError, match=msg):
            load_arm(p)
    with pytest.raises(InputError, match="does not exist"):
        load_arm(tmp_path / "nope.toml")


def test_table1_printed_digits():
    t = table1()
    by = {(c["k"], c["n"]): c for c in t.comparisons}
    assert len(t.comparisons) == 72
    # every row k <= 0.5 agrees with the printed three decimals
    for k in paper.TABLE1:
        if k <= 0.5:
            for n in range(1, 7):
                kk = "-inf" if k == -math.inf else k
                c = by[(kk, n)]
                assert c["verdict"] == "agrees", c
                assert abs(c["difference"]) <= 0.0005 + 1e-12
    # row k = 0.592: the exact equation disagrees -- asserted as disagreements
    row = [by[(0.592, n)] for n in range(1, 7)]
    assert [c["verdict"] for c in row] == ["disagrees", "disagrees"] + ["no real root"] * 4
    assert row[0]["computed_beta"] == pytest.approx(3.8515, abs=1e-4)
    assert row[1]["computed_beta"] == pytest.approx(4.0019, abs=1e-4)
    assert abs(row[0]["difference"]) > 0.07


def test_table1_exact_special_entries():
    t = table1(extra_k=[0.4])
    rows = {r.parameter["k"]: r for r in t.rows}
    np.testing.assert_allclose(rows[0.5].beta[[0, 2, 4]], np.pi * np.array([1, 3, 5]), rtol=1e-14)
    assert rows[-math.inf].beta[0] == 0.0
    assert 0.4 in rows


def test_cli_table1_json_and_csv(run_cli, tmp_path):
    csv = tmp_path / "t.csv"
    code, out, err = run_cli("table1", "--k", "0.4", "--k", "-inf", "--count", "3", "--json", "--csv", csv)
    assert code == 0, err
    d = json.loads(out)
    ks = [r["k"] for r in d["rows"]]
    assert ks[0] == "-inf" and 0.4 in ks
    assert all(len(r["beta"]) == 3 for r in d["rows"])
    assert d["rows"][0]["omega"][1] == pytest.approx((2 * math.pi) ** 2, rel=1e-12)
    lines = csv.read_text().splitlines()
    assert lines[0].startswith("k,n,beta,omega")
    assert len(lines) == 1 + 13 * 3


def test_cli_table1_text(run_cli):
    code, out, _ = run_cli("table1")
    assert code == 0
    assert "0.592" in out and "disagree" in out and "complex" in out


def test_cli_roots(run_cli):
    code, out, _ = run_cli("roots", "clamped-pinned", "--count", "3", "--json")
    d = json.loads(out)
    assert code == 0 and d["family"] == "clamped-pinned"
    assert d["beta"][0] == pytest.approx(3.92660231, abs=1e-8)
    code, out, _ = run_cli("roots", "output-zeros", "--count", "4", "--k", "0.7", "--json")
    d = json.loads(out)
    assert d["all_real"] is False and len(d["not_real"]) == 4 and d["beta"] == [None] * 4
    code, out, _ = run_cli("roots", "force-poles", "--count", "2", "--json")
    assert json.loads(out)["epsilon"] == pytest.approx(PAPER_ARM.epsilon)


@pytest.mark.parametrize("args,needle", [
    (["roots", "output-zeros", "--count", "3"], "needs --k"),
    (["roots", "output-zeros", "--count", "3", "--k", "1"], "k must be < 1"),
    (["roots", "pinned", "--count", "0"], "--count"),
    (["table1", "--k", "nan"], "k must be"),
    (["roots", "bogus"], "is not one of"),
])
def test_cli_bad_input_exit_2_one_line(run_cli, args, needle):
    code, out, err = run_cli(*args)
    assert code == 2
    assert needle in err
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


def test_cli_bad_params_file(run_cli, tmp_path):
    p = tmp_path / "arm.toml"
    p.write_text("EI = -3\n")
    code, _, err = run_cli("arm", "--params", p)
    assert code == 2 and err.startswith("Error: EI must be > 0 (valid range [1e-12, 1e12] N m^2")
    assert err.count("\n") == 1
    p.write_text("EI = 3\n")
    code, out, _ = run_cli("arm", "--params", p, "--json")
    assert code == 0 and json.loads(out)["EI"] == 3.0


def test_cli_subprocess_entry_point(tmp_path):
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "flexarm", "roots", "pinned", "--count", "0"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "Traceback" not in r.stderr
