"""The shared input rules: numbers, ranges, the budget, safe output paths (validation, ranges, budget, fileio)."""

from __future__ import annotations

import errno
import math
import os

import numpy as np
import pytest

from flexarm import budget, ranges
from flexarm.budget import BudgetError, Cost, check_cost
from flexarm.fileio import OutputError, check_output_path, write_atomic, write_json
from flexarm.validation import (
    KI_RANGE,
    InputError,
    InputTypeError,
    Range,
    as_number,
    check_count,
    check_k,
    check_ki,
    format_number,
    parse_finite,
    read_toml,
)


@pytest.mark.parametrize("value", ["0.4", b"1", None, True, 1 + 2j, [1.0], {"x": 1}])
def test_the_api_takes_numbers_only(value):
    with pytest.raises(InputTypeError, match="k_I must be a real number") as e:
        check_ki(value)
    assert isinstance(e.value, TypeError) and isinstance(e.value, ValueError)  # both, and an InputError
    assert e.value.param == "k_I"


def test_numbers_of_every_kind_are_accepted():
    assert check_ki(7) == 7.0 and check_ki(np.float32(2.5)) == 2.5 and check_ki(np.array(3.0)) == 3.0
    assert check_count("n", np.int64(4)) == 4 and check_count("n", 3.0) == 3
    assert as_number("x", float("nan")) != as_number("x", float("nan"))  # NaN passes as_number; ranges refuse it
    with pytest.raises(InputError, match="too large"):
        as_number("x", 10**400)
    assert parse_finite("x", " 1e3 ") == 1000.0
    with pytest.raises(InputError, match="x must be finite"):
        parse_finite("x", "inf")


@pytest.mark.parametrize("value, fragment", [
    (float("nan"), "must be finite"), (float("inf"), "must be finite"), (-1.0, "must be > 0"),
    (0.0, "must be > 0"), (1e-320, "must be >= 1e-6"), (1e308, "must be <= 1e6"),
])
def test_a_range_refuses_with_the_range_and_the_reason(value, fragment):
    with pytest.raises(InputError) as e:
        KI_RANGE.check("k_I", value)
    msg = str(e.value)
    assert msg.startswith(f"k_I {fragment}") and "valid range [1e-6, 1e6]" in msg and KI_RANGE.why in msg
    assert "\n" not in msg


def test_range_ends_integers_and_special_values():
    r = Range(0.0, 1.0, lo_open=True, hi_open=True, why="w")
    assert r.text() == "(0, 1)" and 0.5 in [r.check("x", 0.5)]
    for bad in (0.0, 1.0):
        with pytest.raises(InputError):
            r.check("x", bad)
    n = Range(1, 10, integer=True)
    assert n.check("n", 3) == 3 and n.check("n", 4.0) == 4 and n.describe() == "integer in [1, 10]"
    with pytest.raises(InputError, match="n must be an integer"):
        n.check("n", 2.5)
    with pytest.raises(InputError, match="n must be an integer <= 10"):
        n.check("n", 10**30)
    assert check_k(float("-inf"), allow_minus_inf=True) == -math.inf
    with pytest.raises(InputError, match="k must be finite"):
        check_k(float("-inf"))
    with pytest.raises(InputError, match="k must be < 1"):
        check_k(1.0)
    assert [format_number(x) for x in (1e6, 1e-6, 0.5, 2000, -math.inf)] == ["1e6", "1e-6", "0.5", "2000", "-inf"]


def test_every_range_is_consistent_and_explained():
    table = ranges.all_ranges()
    assert len(table) >= 30
    for name, r in table.items():
        assert r.why, name
        assert r.lo < r.hi, name
        assert math.isfinite(r.lo) and math.isfinite(r.hi), name  # nothing unbounded: every option has ends
        mid = (r.lo + r.hi) / 2 if not r.integer else int(r.lo)
        assert r.contains(mid) or r.lo_open and r.hi_open, name


def test_toml_reader_refuses_hostile_files(tmp_path):
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 100_000)
    with pytest.raises(InputError, match="deeper than"):
        read_toml(deep, "params file")
    big = tmp_path / "big.toml"
    big.write_text("# " + "x" * 2_000_000)
    with pytest.raises(InputError, match="larger than"):
        read_toml(big, "params file")
    with pytest.raises(InputError, match="not a file"):
        read_toml(tmp_path, "params file")
    binary = tmp_path / "bin.toml"
    binary.write_bytes(b"\xff\xfe\x00rho = 1")
    with pytest.raises(InputError, match="not UTF-8"):
        read_toml(binary, "params file")
    if os.path.exists("/proc/self/mem"):
        with pytest.raises(InputError, match="/proc/self/mem"):
            read_toml("/proc/self/mem", "params file")


# -- the budget ----------------------------------------------------------------------------------------------------

def test_budget_refuses_with_the_estimate_and_the_limit(monkeypatch):
    assert check_cost(Cost(1.0, 1e6, "small")).seconds == 1.0
    with pytest.raises(BudgetError) as e:
        check_cost(Cost(3600.0, 1e6, "one hour of work"))
    msg = str(e.value)
    assert "time ~60 min exceeds the limit of 60 s" in msg and "one hour of work" in msg and "--force" in msg
    assert check_cost(Cost(3600.0, 1e6, "x"), force=True).seconds == 3600.0  # --force lifts the time limit
    with pytest.raises(BudgetError, match="memory ~20 GB exceeds the limit of 8 GB") as e:
        check_cost(Cost(1.0, 2e10, "x"), force=True)  # ... never the memory limit
    assert "--force" not in str(e.value)
    monkeypatch.setenv("FLEXARM_TIME_LIMIT", "0.5")
    with pytest.raises(BudgetError, match="limit of 0.5 s"):
        check_cost(Cost(1.0, 0.0, "x"))
    monkeypatch.setenv("FLEXARM_TIME_LIMIT", "nan")
    with pytest.raises(InputError, match="FLEXARM_TIME_LIMIT"):
        budget.limits()


def test_cost_arithmetic():
    a, b = Cost(1.0, 10.0, "a"), Cost(3.0, 5.0, "b")
    c = a + b
    assert (c.seconds, c.bytes, c.what) == (4.0, 10.0, "b")
    assert a.times(10).seconds == 10.0 and a.times(10).bytes == 10.0
    assert "~" in str(c) and c.to_dict()["what"] == "b"


# -- output paths ----------------------------------------------------------------------------------------------------

def test_output_paths_are_checked_before_any_work(tmp_path):
    with pytest.raises(OutputError, match="needs a file name"):
        check_output_path("", "--out")
    with pytest.raises(OutputError, match="is a directory"):
        check_output_path(tmp_path, "--out")
    with pytest.raises(OutputError, match="must end in"):
        check_output_path(tmp_path / "x.jpg", "--plot", suffixes=(".png", ".svg", ".pdf"))
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(OutputError, match="is not a directory"):
        check_output_path(f / "sub" / "x.json", "--out")
    assert check_output_path(tmp_path / "new" / "deeper" / "x.json", "--out").name == "x.json"
    assert not (tmp_path / "new").exists()  # nothing created by the check
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]  # the write probe left nothing
    if os.path.isdir("/proc"):
        with pytest.raises(OutputError, match="/proc"):
            check_output_path("/proc/no/such/x.json", "--out")


def test_write_atomic_turns_every_oserror_into_one_line(tmp_path, monkeypatch):
    target = tmp_path / "out.json"
    target.write_text("previous")

    def full(*a, **k):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "replace", full)  # the disk fills up at the end of the write
    with pytest.raises(OutputError) as e:
        write_json(target, {"a": 1})
    assert str(e.value) == f"cannot write {str(target)!r}: no space left on the device"
    assert target.read_text() == "previous"  # the earlier result is intact
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]  # and the temporary file is gone
    monkeypatch.undo()
    with pytest.raises(OutputError, match="cannot write"):
        write_atomic(tmp_path, "x")  # a directory
    with pytest.raises(OutputError, match="empty"):
        write_atomic("", "x")
    if os.path.isdir("/proc"):
        with pytest.raises(OutputError, match="cannot create '/proc/no'"):
            write_atomic("/proc/no/x.json", "x")
