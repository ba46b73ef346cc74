"""The arm: a uniform Euler-Bernoulli link on a hub, pinned at its tip.

The four physical parameters of Eqs. (1)-(5) and the two derived quantities
of Eq. (6):

* ``epsilon = I_h / (rho l^3)`` (dimensionless hub inertia), and
* ``T = sqrt(rho l^4 / EI)`` (time scale, seconds), so that the dimensionless
  Laplace variable is ``s_hat = T s`` and ``beta^4 = -s_hat^2``.

The paper's arm (Sec. 3: rho = 0.307 kg/m, l = 0.85 m, EI = 5.425 N m^2,
I_h = 0.01 kg m^2) is :data:`PAPER_ARM`, the default everywhere.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..ranges import ARM_RANGES, EPSILON_RANGE, TIME_SCALE_RANGE
from ..validation import InputError, Range, read_toml

__all__ = ["ARM_TABLES", "Arm", "ArmKey", "ArmTable", "PAPER_ARM", "load_arm", "read_arm_file", "register_arm_table"]


# ---------------------------------------------------------------------------------------------------------------
# the arm file: a schema of tables and keys
# ---------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ArmKey:
    """One key of an arm-file table: its unit, its valid range (None: a text) and its aliases."""

    name: str
    unit: str
    description: str
    range: Range | None = None
    aliases: tuple = ()

    def check(self, value, where: str):
        """``value`` if it has the right type and lies in the range, else :class:`InputError` naming it."""
        if self.range is None:
            if not isinstance(value, str):
                raise InputError(f"{self.name} must be a text, got {_kind(value)} in {where}", self.name)
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InputError(f"{self.name} must be a number > 0 [{self.unit}], got {_kind(value)} {value!r} in "
                             f"{where}", self.name)
        return self.range.check(self.name, value)


@dataclass(frozen=True)
class ArmTable:
    """A table of the arm file (``[arm]``, ...): its keys. Every key is optional."""

    name: str
    keys: tuple
    description: str = ""

    def key(self, name: str) -> ArmKey | None:
        for k in self.keys:
            if name == k.name or name in k.aliases:
                return k
        return None

    def read(self, data: dict, where: str) -> dict:
        """The table's values by canonical key, checked; unknown keys and sub-tables are refused."""
        out = {}
        for key, value in data.items():
            k = self.key(key)
            if k is None:
                if isinstance(value, dict):
                    raise InputError(f"params file {where}: unknown table [{self.name}.{key}] (the [{self.name}] "
                                     f"table has keys {_names(self)})")
                raise InputError(f"params file {where}: unknown parameter {key!r} in [{self.name}] (allowed: "
                                 f"{_names(self)})")
            if k.name in out:
                raise InputError(f"params file {where}: {k.name} given twice in [{self.name}] (as {key!r} too)")
            out[k.name] = k.check(value, where)
        return out


def _kind(value) -> str:
    return {dict: "a table", list: "an array", str: "a text", bool: "a boolean"}.get(type(value),
                                                                                      type(value).__name__)


def _names(table: ArmTable) -> str:
    return ", ".join(k.name + (f" (alias {', '.join(k.aliases)})" if k.aliases else "") for k in table.keys)


#: the tables an arm file may hold, by name (:func:`register_arm_table` adds one)
ARM_TABLES: dict[str, ArmTable] = {}
#: tables of the same file that belong to other readers (a study spec's [sweep]); passed over
OTHER_TABLES = {"sweep"}


def register_arm_table(table: ArmTable) -> None:
    """Make ``[name]`` a valid table of arm files, with its keys (checked by :func:`read_arm_file`)."""
    ARM_TABLES[table.name] = table


register_arm_table(ArmTable("arm", (
    ArmKey("name", "", "a label used in reports"),
    ArmKey("rho", "kg/m", "mass per unit length", ARM_RANGES["rho"]),
    ArmKey("length", "m", "link length l", ARM_RANGES["length"], ("l",)),
    ArmKey("EI", "N m^2", "bending stiffness", ARM_RANGES["EI"], ("ei",)),
    ArmKey("hub_inertia", "kg m^2", "hub inertia I_h", ARM_RANGES["hub_inertia"], ("I_h", "Ih", "i_h")),
), "the four physical parameters of Eqs. (1)-(5)"))


def read_arm_file(path) -> dict:
    """Read and check an arm file: ``{table: {key: value}}`` for every table it holds.

    The file holds an ``[arm]`` table (or the arm's keys at top level, without tables) and any
    table of :data:`ARM_TABLES`. Refused with :class:`InputError`: an unknown table (names are
    case-sensitive: ``[Arm]`` is not ``[arm]``), an unknown or repeated key, a sub-table of a
    table, a value of the wrong type (a table or a text where a number is needed) or outside its
    range. Tables of :data:`OTHER_TABLES` (a study's ``[sweep]``) are left to their readers.
    """
    p = Path(path)
    where = repr(str(p))
    data = read_toml(p, "params file")
    top = {k: v for k, v in data.items() if not isinstance(v, dict)}
    tables = {k: v for k, v in data.items() if isinstance(v, dict)}
    out = {}
    if top and "arm" in tables:
        key = next(iter(top))
        raise InputError(f"params file {where}: {key!r} is outside the [arm] table; put the arm's keys in [arm]")
    if top:
        tables = {"arm": top, **tables}
    for name, body in tables.items():
        if name in OTHER_TABLES:
            continue
        table = ARM_TABLES.get(name)
        if table is None and not top and "arm" not in tables and ARM_TABLES["arm"].key(name) is not None:
            ARM_TABLES["arm"].key(name).check(body, where)  # a key of [arm] written as a table: a type error
        if table is None:
            hint = next((t for t in ARM_TABLES if t.lower() == name.lower()), None)
            raise InputError(f"params file {where}: unknown table [{name}]" + (f" (did you mean [{hint}]?)" if hint
                                                                               else "")
                             + f"; allowed: {', '.join(f'[{t}]' for t in ARM_TABLES)}")
        out[name] = table.read(body, where)
    return out


@dataclass(frozen=True)
class Arm:
    """Physical parameters of the constrained single-link flexible arm (SI units).

    Parameters
    ----------
    rho : float
        Mass per unit length [kg/m], > 0.
    length : float
        Link length l [m], > 0.
    EI : float
        Bending stiffness [N m^2], > 0.
    hub_inertia : float
        Hub mass moment of inertia I_h [kg m^2], > 0.
    name : str
        A label used in reports.

    Examples
    --------
    >>> from flexarm import PAPER_ARM
    >>> round(PAPER_ARM.epsilon, 6), round(PAPER_ARM.T, 6)
    (0.05304, 0.171873)
    """

    rho: float = 0.307
    length: float = 0.85
    EI: float = 5.425
    hub_inertia: float = 0.01
    name: str = field(default="paper arm (Liu & Lin 2013, Sec. 3)", compare=False)

    def __post_init__(self):
        for key in ("rho", "length", "EI", "hub_inertia"):
            object.__setattr__(self, key, ARM_RANGES[key].check(key, getattr(self, key)))
        # the derived quantities, from logarithms (no overflow on the way)
        lr, ll, le, li = (math.log(getattr(self, k)) for k in ("rho", "length", "EI", "hub_inertia"))
        for name, formula, log_value, rng in (("T", "sqrt(rho l^4/EI)", 0.5 * (lr + 4 * ll - le), TIME_SCALE_RANGE),
                                              ("epsilon", "I_h/(rho l^3)", li - lr - 3 * ll, EPSILON_RANGE)):
            value = math.exp(log_value) if log_value < 700 else math.inf
            if not rng.contains(value):
                raise InputError(f"the arm's {name} = {formula} = {value:.4g}{' ' + rng.unit if rng.unit else ''} is "
                                 f"outside {rng.text()}{' ' + rng.unit if rng.unit else ''} ({rng.why}); change rho, "
                                 "length, EI or hub_inertia", name)

    @property
    def epsilon(self) -> float:
        """Dimensionless hub inertia ``I_h / (rho l^3)`` (Eq. 6)."""
        return self.hub_inertia / (self.rho * self.length**3)

    @property
    def T(self) -> float:
        """Time scale ``sqrt(rho l^4 / EI)`` in seconds; ``s_hat = T s``."""
        return math.sqrt(self.rho * self.length**4 / self.EI)

    @property
    def is_paper_arm(self) -> bool:
        """True when the four parameters equal the paper's (Sec. 3)."""
        return self == PAPER_ARM

    def replace(self, **changes) -> Arm:
        """Return a copy with some parameters changed (validated)."""
        data = {k: getattr(self, k) for k in ("rho", "length", "EI", "hub_inertia", "name")}
        data.update(changes)
        return Arm(**data)

    def to_dict(self) -> dict:
        """Parameters plus the derived epsilon and T, JSON-ready."""
        d = asdict(self)
        d.update(epsilon=self.epsilon, T=self.T)
        return d

    def __str__(self) -> str:
        return (
            f"Arm({self.name}): rho={self.rho:g} kg/m, l={self.length:g} m, EI={self.EI:g} N m^2, "
            f"I_h={self.hub_inertia:g} kg m^2; epsilon={self.epsilon:.6g}, T={self.T:.6g} s"
        )


PAPER_ARM = Arm()


def load_arm(path: str | Path | None) -> Arm:
    """Read an arm from a TOML file; ``None`` gives :data:`PAPER_ARM`.

    The file holds the parameters in an ``[arm]`` table (or at top level, without tables)::

        [arm]
        name = "my arm"
        rho = 0.307        # kg/m
        length = 0.85      # m   (alias: l)
        EI = 5.425         # N m^2
        hub_inertia = 0.01 # kg m^2 (alias: I_h)

    Parameters left out take the paper's values. Unknown or mistyped tables and keys,
    non-numeric values, values outside their range (:data:`flexarm.ranges.ARM_RANGES`) and
    arms whose T or epsilon leave their ranges raise :class:`InputError`
    (:func:`read_arm_file`).
    """
    if path is None:
        return PAPER_ARM
    p = Path(path)
    values = dict(read_arm_file(p).get("arm", {}))
    values.setdefault("name", p.stem)
    base = {k: getattr(PAPER_ARM, k) for k in ("rho", "length", "EI", "hub_inertia")}
    base.update(values)
    return Arm(**base)
