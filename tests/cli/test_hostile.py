"""Hostile input on the command line: every numeric option of every command, and the classes of bad input.

The promise (docs/user-guide.md, "What flexarm guarantees"): any input gives exit 0 with strict, finite JSON, or
exit 2 with one ``Error:`` line (naming the option, or giving the cost estimate and the limit) -- never a
traceback, never a silent wrong answer -- within a bounded time. The CLI runs in-process (``run_cli``) with a
small time budget (``FLEXARM_TIME_LIMIT``), so that what the cost estimate would let through stays cheap: the
property checks the estimate too.
"""

from __future__ import annotations

import json
import math
import time

import click
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from flexarm.cli import cli
from flexarm.cli._common import Number

#: a cheap valid invocation of each command (with --json); {tmp} is a fresh directory
BASE = {
    ("closedloop",): ["--k", "0.4", "--ki", "7.533", "--radius", "100"],
    ("design-ki",): ["--k", "0.4", "--modes", "2", "--ki-min", "1", "--ki-max", "20"],
    ("baseline",): ["--ki", "1", "--radius", "100"],
    ("rootlocus", "gain"): ["--out", "{tmp}/fig.png", "--points", "3", "--pairs", "1", "--radius", "100",
                            "--ki-min", "1", "--ki-max", "10"],
    ("rootlocus", "zeros"): ["--pairs", "2"],
    ("simulate",): ["--t-end", "0.1", "--modes", "8", "--no-error-estimate"],
    ("roots", "output-zeros"): ["--k", "0.4", "--count", "5"],
    ("roots", "force-poles"): ["--count", "5"],
    ("table1",): ["--count", "3"],
    ("minphase",): ["--count", "2", "--radii", "0"],
    ("passivity",): ["--k", "0.4", "--count", "5"],
    ("export",): ["--modes", "2", "--out", "{tmp}/m.json"],
    ("modes",): ["--count", "3"],
    ("preload",): ["--modes", "8", "--t-end", "0.05"],
    ("sweep",): ["--k", "0.4", "--ki", "5", "--serial", "--no-progress"],
}

#: options that need another valid invocation (a Monte-Carlo study for --samples and --seed)
BASE_FOR = {
    (("sweep",), "--samples"): ["--dist", "k=uniform:0.3:0.4", "--samples", "3", "--ki", "5", "--serial",
                                "--no-progress"],
    (("sweep",), "--seed"): ["--dist", "k=uniform:0.3:0.4", "--samples", "3", "--ki", "5", "--serial",
                             "--no-progress"],
    (("simulate",), "--penalty"): ["--t-end", "0.02", "--contact", "unilateral", "--method", "fem", "--elements",
                                   "4", "--no-error-estimate"],
}

#: values every numeric option is tried with
EDGES = ["nan", "inf", "-inf", "0", "-0", "-1", "1e308", "-1e308", "1e-320", "5e-324", "1e1000", "2.5", "abc", ""]


def _command(path):
    c = cli
    for name in path:
        if not isinstance(c, click.Group):
            break  # the rest are arguments (roots FAMILY)
        c = c.commands[name]
    return c


def _numeric_options():
    out = []
    for path in BASE:
        for p in _command(path).params:
            if isinstance(p, click.Option) and isinstance(p.type, Number):
                out.append((path, max(p.opts, key=len) if p.opts[0].startswith("--") else p.opts[0], p))
    return out


NUMERIC = _numeric_options()


def _args(path, option, value, tmp):
    base = [a.replace("{tmp}", str(tmp)) for a in BASE_FOR.get((path, option), BASE[path])]
    if option in base:
        i = base.index(option)
        base[i + 1] = value
    else:
        base += [option, value]
    return [*path, *base, "--json"]


def _check(code, out, err, option, seconds, limit=60.0):
    """The promise, for one run."""
    assert "Traceback" not in err and "Traceback" not in out
    assert seconds < limit, f"{seconds:.1f} s"
    if code == 0:
        d = json.loads(out, parse_constant=lambda c: pytest.fail(f"non-strict JSON constant {c}"))
        assert _finite(d), "JSON with a non-finite number"
        return "ok"
    assert code == 2, (code, err)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    errors = [ln for ln in lines if ln.startswith("Error: ")]
    assert len(errors) == 1 and errors[0] == lines[-1], err
    assert all(ln.startswith(("Error: ", "Warning: ")) for ln in lines), err
    assert option in errors[0] or "estimated cost" in errors[0], err
    return "refused"


def _finite(obj) -> bool:
    if isinstance(obj, float):
        return math.isfinite(obj)
    if isinstance(obj, dict):
        return all(_finite(v) for v in obj.values())
    if isinstance(obj, list):
        return all(_finite(v) for v in obj)
    return True


@pytest.fixture
def small_budget(monkeypatch):
    monkeypatch.setenv("FLEXARM_TIME_LIMIT", "3")


def test_every_numeric_option_is_typed_with_its_range():
    assert len(NUMERIC) >= 30
    for path, option, p in NUMERIC:
        assert "Range:" in (p.help or ""), (path, option)
    # and no numeric option is left untyped: FLOAT/INT options without a range would slip through
    for path in BASE:
        for p in _command(path).params:
            assert not isinstance(p.type, (click.types.FloatParamType, click.types.IntParamType)), (path, p.name)


@pytest.mark.parametrize("path, option", [(p, o) for p, o, _ in NUMERIC], ids=lambda x: " ".join(x) if
                         isinstance(x, tuple) else x)
def test_edge_values_of_every_numeric_option(run_cli, tmp_path, small_budget, path, option):
    for value in EDGES:
        t0 = time.perf_counter()
        code, out, err = run_cli(*_args(path, option, value, tmp_path))
        _check(code, out, err, option, time.perf_counter() - t0)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(case=st.sampled_from([(p, o) for p, o, _ in NUMERIC]),
       x=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**12, 10**12),
                   st.floats(-1e7, 1e7)))
def test_any_number_for_any_numeric_option(run_cli, tmp_path, small_budget, case, x):
    """Any float for any numeric option: exit 0 with finite strict JSON, or exit 2 with one Error: line naming the
    option (or the budget), within a bounded time."""
    path, option = case
    t0 = time.perf_counter()
    code, out, err = run_cli(*_args(path, option, repr(x) if isinstance(x, float) else str(x), tmp_path))
    _check(code, out, err, option, time.perf_counter() - t0)


# -- the classes of the hostile-input report ------------------------------------------------------------------

@pytest.mark.parametrize("args, fragment", [
    (["closedloop", "--k", "0.4", "--ki", "1e308"], "--ki must be <= 1e6"),
    (["closedloop", "--k", "0.4", "--ki", "1e-320"], "--ki must be >= 1e-6"),
    (["closedloop", "--k", "-1e308", "--ki", "1"], "--k must be >= -1e6"),
    (["closedloop", "--k", "0.4", "--ki", "7.533", "--radius", "1e308"], "--radius must be <= 1e8"),
    (["closedloop", "--k", "0.4", "--ki", "1e6"], "estimated cost: memory"),
    (["closedloop", "--k", "-100", "--ki", "1000"], "estimated cost: memory"),
    (["simulate", "--dt", "1e-320"], "--dt must be >= 1e-9"),
    (["simulate", "--t-end", "1e308"], "--t-end must be <= 1e6"),
    (["simulate", "--ki", "1e308"], "--ki must be <= 1e6"),
    (["simulate", "--dt", "1e-7", "--t-end", "1"], "--dt"),
    (["simulate", "--method", "fem", "--elements", "1024", "--no-error-estimate"], "estimated cost: time"),
    (["simulate", "--modes", "10000"], "estimated cost: time"),
    (["simulate", "--reference", "exp(1000*t)", "--no-error-estimate"], "--reference is"),
    (["simulate", "--steady-lambda", "1e308"], "--steady-lambda must be <= 1e9"),
    (["simulate", "--disturbance", "1e308*1e308"], "--disturbance is nan"),
    (["design-ki", "--k", "0.4", "--ki-max", "1e308"], "--ki-max must be <= 1e6"),
    (["design-ki", "--k", "0.4", "--ki-min", "1e-320"], "--ki-min must be >= 1e-6"),
    (["design-ki", "--k", "0.4", "--ki-min", "1e-9", "--ki-max", "1e6"], "--ki-min must be >= 1e-6"),
    (["design-ki", "--k", "0.4", "--modes", "2000"], "estimated cost: time"),
    (["design-ki", "--k", "0.4", "--ki-min", "5", "--ki-max", "5"], "--ki-min must be < --ki-max"),
    (["baseline", "--ki", "1e308"], "--ki must be <= 1e6"),
    (["baseline", "--radius", "1e-320"], "--radius must be >= 1e-6"),
    (["baseline", "--radius", "1e308"], "--radius must be <= 1e8"),
    (["rootlocus", "gain", "--ki-max", "1e308", "--out", "{tmp}/a.png"], "--ki-max must be <= 1e6"),
    (["rootlocus", "gain", "--radius", "1e308", "--out", "{tmp}/a.png"], "--radius must be <= 1e8"),
    (["rootlocus", "gain", "--k", "-100", "--out", "{tmp}/a.png"], "estimated cost: memory"),
    (["roots", "output-zeros", "--k", "0.4", "--count", "10000000", "--json"], "estimated cost: time"),
    (["sweep", "--ki", "1e308", "--serial", "--no-progress"], "--ki: the range contains a value 1e+308"),
    (["sweep", "--delay", "1e308", "--serial"], "--delay: the range contains"),
    (["sweep", "--k", "0.3:0.6:10000000", "--serial"], "more than the limit 1000000"),
    (["sweep", "--k", "0.3:0.6:300", "--ki", "1:2000:300", "--serial"], "estimated cost: time"),
    (["passivity", "--k", "-1e308"], "--k must be >= -1e6"),
    (["export", "--modes", "3000", "--out", "{tmp}/m.mat"], "--modes must be an integer <= 2000"),
    (["closedloop", "--k", "0.4", "--ki", "7.533", "--out", ""], "--out needs a file name"),
    (["closedloop", "--k", "0.4", "--ki", "7.533", "--out", "/proc/no/such/x.json"], "cannot write into '/proc'"),
    (["simulate", "--csv", "", "--no-error-estimate"], "--csv needs a file name"),
    (["simulate", "--plot", "{tmp}", "--no-error-estimate"], "--plot"),
    (["table1", "--csv", "/proc/no/x.csv"], "--csv '/proc/no/x.csv'"),
    (["sweep", "--k", "0.4", "--out", "/proc/x", "--serial"], "--out '/proc/x'"),
    (["reproduce", "--quick", "--out", "/proc/no/report"], "--out '/proc/no/report': cannot write into '/proc'"),
    (["reproduce", "--quick", "--out", ""], "is the current directory"),
    (["closedloop", "--k", "0.4", "--ki", "7.533", "--params", "/proc/self/mem"], "cannot be read"),
    (["arm", "--params", "/dev/zero"], "not a file"),
    (["rootlocus", "gain", "--k", "0.4"], "see 'flexarm rootlocus gain --help'"),
    (["simulate", "--t-end", "5000"], "--t-end = 5000 s gives 5e+06 samples at the default step"),
    (["simulate", "--t-end", "5000", "--dt", "1e-4"], "--dt = 0.0001 s gives t_end/dt = 5e+07 samples"),
    (["preload", "--t-end", "2e-5"], "--t-end = 2e-05 s is shorter than the 5e-05 s grid"),
])
def test_reported_hostile_cases(run_cli, tmp_path, args, fragment):
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    t0 = time.perf_counter()
    code, out, err = run_cli(*args)
    assert code == 2, (code, err[-500:])
    assert err.startswith("Error: ") and err.count("\n") == 1 and "Traceback" not in err, err
    assert fragment in err, err
    assert time.perf_counter() - t0 < 30
    assert sorted(p.name for p in tmp_path.iterdir()) == [], "a refused command wrote a file"


@pytest.mark.parametrize("body, fragment", [
    ("rho = 1e-320\n", "rho must be >= 1e-12"),
    ("EI = 1e-320\n", "EI must be >= 1e-12"),
    ("hub_inertia = 1e308\n", "hub_inertia must be <= 1e12"),
    ("length = 1e308\n", "length must be <= 1e12"),
    ("length = 1e-320\n", "length must be >= 1e-12"),
    ("EI = {value = 5.0}\n", "EI must be a number > 0 [N m^2], got a table"),
    ("[Arm]\nrho = 0.3\n", "unknown table [Arm] (did you mean [arm]?)"),
    ("[arm]\nrho = 0.3\n[arm.extra]\nx = 1\n", "unknown table [arm.extra]"),
    ("[arm]\nrho = 1e-12\nhub_inertia = 1e6\n", "the arm's epsilon = I_h/(rho l^3)"),
    ("[arm]\nrho = 1e12\nEI = 1e-12\n", "the arm's T = sqrt(rho l^4/EI)"),
    ("rho = 0.3\n[arm]\nEI = 5\n", "outside the [arm] table"),
    ("[arm]\nl = 0.8\nlength = 0.9\n", "length given twice"),
    ("a = " + "[" * 100_000 + "\n", "deeper than"),
])
def test_arm_files_with_unusable_values(run_cli, tmp_path, body, fragment):
    p = tmp_path / "arm.toml"
    p.write_text(body)
    code, _, err = run_cli("closedloop", "--k", "0.4", "--ki", "7.533", "--params", p)
    assert code == 2 and err.startswith("Error: ") and err.count("\n") == 1, err
    assert fragment in err, err


def test_results_are_finite_or_refused(run_cli):
    # passivity at a large negative k: the residues are finite and the verdict exact
    code, out, err = run_cli("passivity", "--k", "-1e6", "--json")
    d = json.loads(out)
    assert code == 0 and d["passive"] is True and _finite(d)
    # an input that grows faster than floating point can follow: refused up front, saying where
    code, _, err = run_cli("simulate", "--reference", "exp(300*t)", "--no-error-estimate")
    assert code == 2 and "--reference is" in err and "outside [-1e9, 1e9] N" in err
    # an unstable loop over a long time: the response overflows -> an error naming the signal, never data
    code, _, err = run_cli("simulate", "--k", "0.9", "--ki", "1000", "--t-end", "1000", "--dt", "1",
                           "--modes", "8", "--no-error-estimate", "--json")
    assert code == 2 and "is not finite from t =" in err and "unstable" in err and err.count("\n") == 1, err


def test_help_summaries_are_complete(run_cli):
    code, out, _ = run_cli("--help")
    assert code == 0
    rows = out.split("Commands:")[1].strip().splitlines()
    names = {"arm", "baseline", "closedloop", "design-ki", "export", "minphase", "modes", "passivity", "preload",
             "reproduce",
             "rootlocus", "roots", "simulate", "sweep", "table1"}
    assert {r.split()[0] for r in rows} == names  # one line each: nothing wrapped, nothing cut
    for r in rows:
        assert not r.rstrip().endswith(("...", "Fig.", "(Eq.")), r
    code, out, _ = run_cli("rootlocus", "--help")
    rows = out.split("Commands:")[1].strip().splitlines()
    assert [r.split()[0] for r in rows] == ["gain", "zeros"]
    for r in rows:
        assert not r.rstrip().endswith(("...", "Fig.")), r


def test_numeric_options_show_their_type_and_range(run_cli):
    code, out, _ = run_cli("closedloop", "--help")
    out = " ".join(out.split())
    assert "--ki FLOAT" in out and "Range: [1e-6, 1e6]" in out and "TEXT" not in out
    code, out, _ = run_cli("simulate", "--help")
    assert "--modes INT" in out and "--t-end FLOAT" in out


def test_every_writing_command_says_what_it_wrote(run_cli, tmp_path):
    cases = [
        (["closedloop", "--k", "0.4", "--ki", "7.533", "--radius", "50", "--out", tmp_path / "cl.json"], "cl.json"),
        (["simulate", "--t-end", "0.05", "--modes", "8", "--no-error-estimate", "--csv", tmp_path / "s.csv"],
         "s.csv"),
        (["table1", "--count", "2", "--csv", tmp_path / "t.csv"], "t.csv"),
        (["export", "--modes", "2", "--out", tmp_path / "m.npz"], "m.npz"),
    ]
    for args, name in cases:
        code, out, err = run_cli(*args)
        assert code == 0, err
        assert sum(ln.startswith("wrote ") and name in ln for ln in out.splitlines()) == 1, out
        code, out, err = run_cli(*args, "--json")  # with --json the line goes to stderr, stdout stays JSON
        json.loads(out)
        assert f"wrote {tmp_path / name}" in err


def test_python_api_errors_name_the_parameter():
    import numpy as np

    from flexarm import G_yu
    from flexarm.control import closed_loop_poles
    from flexarm.validation import InputError, InputTypeError

    with pytest.raises(InputError, match="k_I must be <= 1e6"):
        closed_loop_poles(0.4, 1e308)
    with pytest.raises(InputTypeError, match="k_I must be a real number, got the string '7.5'"):
        closed_loop_poles(0.4, "7.5")
    with pytest.raises(InputTypeError, match="k must be a number"):
        closed_loop_poles("0.4", 7.5)
    G = G_yu(0.4)
    with pytest.raises(TypeError, match="s_hat must be a number"):
        G(None)
    with pytest.raises(ValueError, match="s_hat must be finite"):
        G(float("nan"))
    with pytest.raises(ValueError, match="omega must be finite"):
        G.frequency_response([1.0, np.inf])
    assert np.isfinite(G(2j))
