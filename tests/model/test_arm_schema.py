"""The arm file's schema: known tables and keys only, values in range, derived T and epsilon in range."""

from __future__ import annotations

import pytest

from flexarm import PAPER_ARM, Arm, load_arm
from flexarm.model import arm as armmod
from flexarm.model.arm import ARM_TABLES, ArmKey, ArmTable, read_arm_file, register_arm_table
from flexarm.validation import InputError, InputTypeError, Range


@pytest.mark.parametrize("kw, fragment", [
    ({"rho": 1e-320}, "rho must be >= 1e-12"),
    ({"EI": 1e-320}, "EI must be >= 1e-12"),
    ({"hub_inertia": 1e308}, "hub_inertia must be <= 1e12"),
    ({"length": 1e308}, "length must be <= 1e12"),
    ({"rho": 1e-12, "hub_inertia": 1e6}, "epsilon = I_h/(rho l^3) = 1.6"),
    ({"rho": 1e12, "EI": 1e-12}, "T = sqrt(rho l^4/EI) = 7.2"),
])
def test_arm_values_and_derived_quantities_in_range(kw, fragment):
    with pytest.raises(InputError, match=fragment.replace("(", r"\(").replace(")", r"\)").replace("^", r"\^")):
        Arm(**{**dict(rho=0.307, length=0.85, EI=5.425, hub_inertia=0.01), **kw})


def test_arm_takes_numbers_not_text():
    with pytest.raises(InputTypeError, match="rho must be a real number, got the string '0.3'"):
        Arm(rho="0.3")


def test_schema_refuses_unknown_and_mistyped_tables(tmp_path):
    p = tmp_path / "a.toml"
    for body, fragment in [
        ('[Arm]\nrho = 0.3\n', "unknown table [Arm] (did you mean [arm]?)"),
        ('[arm]\nrho = 0.3\n[arm.extra]\nx = 1\n', "unknown table [arm.extra]"),
        ('EI = {value = 5.0}\n', "EI must be a number > 0 [N m^2], got a table"),
        ('[arm]\nname = 3\n', "name must be a text"),
        ('[arm]\nrho = [0.3]\n', "rho must be a number > 0 [kg/m], got an array"),
        ('[geometry]\nx = 1\n', "unknown table [geometry]"),
    ]:
        p.write_text(body)
        with pytest.raises(InputError) as e:
            load_arm(p)
        assert fragment in str(e.value) and "\n" not in str(e.value)
    p.write_text('[arm]\nEI = 6.0\n[sweep]\nkind = "grid"\n')  # a study spec's table belongs to its reader
    assert load_arm(p).EI == 6.0 and load_arm(p).rho == PAPER_ARM.rho


def test_a_new_table_slots_into_the_schema(tmp_path, monkeypatch):
    monkeypatch.setattr(armmod, "ARM_TABLES", dict(ARM_TABLES))
    register_arm_table(ArmTable("payload", (ArmKey("mass", "kg", "payload mass", Range(0.0, 1e6, unit="kg", why="w"),
                                                   field="tip_mass"),)))
    p = tmp_path / "a.toml"
    p.write_text("[arm]\nrho = 0.3\n[payload]\nmass = 0.05\n")
    assert read_arm_file(p) == {"arm": {"rho": 0.3}, "payload": {"mass": 0.05}}
    assert load_arm(p).rho == 0.3 and load_arm(p).tip_mass == 0.05
    p.write_text("[arm]\nrho = 0.3\n[payload]\nmass = -1\nmas = 2\n")
    with pytest.raises(InputError, match="payload.mass must be >= 0"):
        read_arm_file(p)
    p.write_text("[payload]\nmas = 2\n")
    with pytest.raises(InputError, match=r"unknown parameter 'mas' in \[payload\] \(allowed: mass\)"):
        read_arm_file(p)
