"""The arm: a uniform Euler-Bernoulli link on a hub, its tip on a contact surface.

The four physical parameters of Eqs. (1)-(5) and the two derived quantities
of Eq. (6):

* ``epsilon = I_h / (rho l^3)`` (dimensionless hub inertia), and
* ``T = sqrt(rho l^4 / EI)`` (time scale, seconds), so that the dimensionless
  Laplace variable is ``s_hat = T s`` and ``beta^4 = -s_hat^2``.

A real arm also has a tip body (a force sensor and an end effector: mass M and rotary inertia J
at x = l), a compliant, dissipative contact surface (stiffness K, damping c; the contact force is
``lambda = K w(l) + c w_t(l)``) and a damped link (Kelvin-Voigt, given as the damping ratio
``zeta_1`` of the first pinned-pinned mode, as in :mod:`flexarm.control.robust`). All of them are
optional; their defaults (M = J = 0, K = inf, c = 0, zeta_1 = 0) are the paper's arm, for which
the paper's closed forms are exact (``docs/real-arms.md``; on a rigid surface the tip mass never
moves and has no effect at all).

The paper's arm (Sec. 3: rho = 0.307 kg/m, l = 0.85 m, EI = 5.425 N m^2,
I_h = 0.01 kg m^2) is :data:`PAPER_ARM`, the default everywhere.

Arm files (TOML) follow the tables of :data:`ARM_TABLES`::

    [arm]
    rho = 0.307             # kg/m
    length = 0.85           # m
    EI = 5.425              # N m^2
    hub_inertia = 0.01      # kg m^2
    damping = 0.0           # structural (Kelvin-Voigt) damping, zeta_1, 0 <= zeta_1 <= 0.05
    [tip]
    mass = 0.05             # kg, >= 0
    rotary_inertia = 2e-5   # kg m^2, >= 0
    [contact]
    stiffness = 5e4         # N/m, >= 0; inf = rigid surface (default), 0 = free tip
    damping = 2.0           # N s/m, >= 0
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..display import TableDisplay
from ..ranges import ARM_GROUP_RANGE, ARM_RANGES, EPSILON_RANGE, REAL_ARM_RANGES, TIME_SCALE_RANGE
from ..validation import InputError, Range, read_toml

__all__ = ["ARM_TABLES", "Arm", "ArmKey", "ArmTable", "MAX_STRUCTURAL_DAMPING", "PAPER_ARM", "load_arm",
           "read_arm_file", "register_arm_table"]

#: largest structural damping ratio zeta_1 accepted (as flexarm.control.robust.MAX_DAMPING)
MAX_STRUCTURAL_DAMPING = REAL_ARM_RANGES["damping"].hi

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
    field: str = ""

    @property
    def attribute(self) -> str:
        """The :class:`Arm` field the key sets (default: its name)."""
        return self.field or self.name

    def check(self, value, where: str, label: str | None = None):
        """``value`` if it has the right type and lies in the range, else :class:`InputError` naming it."""
        label = label or self.name
        if self.range is None:
            if not isinstance(value, str):
                raise InputError(f"{label} must be a text, got {_kind(value)} in {where}", label)
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            what = f"a number in {self.range.text()}" if self.range.lo <= 0 else "a number > 0"
            raise InputError(f"{label} must be {what} [{self.unit}], got {_kind(value)} {value!r} in {where}", label)
        return self.range.check(label, value)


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
            out[k.name] = k.check(value, where, k.name if self.name == "arm" else f"{self.name}.{k.name}")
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
    ArmKey("damping", "zeta_1", "structural (Kelvin-Voigt) damping ratio of the first pinned-pinned mode",
           REAL_ARM_RANGES["damping"], ("zeta_1", "zeta1", "structural_damping")),
), "the four physical parameters of Eqs. (1)-(5) and the link's damping"))
register_arm_table(ArmTable("tip", (
    ArmKey("mass", "kg", "mass M of the tip body at x = l", REAL_ARM_RANGES["tip_mass"], field="tip_mass"),
    ArmKey("rotary_inertia", "kg m^2", "rotary inertia J of the tip body", REAL_ARM_RANGES["tip_inertia"],
           field="tip_inertia"),
), "the tip body: a force sensor and an end effector"))
register_arm_table(ArmTable("contact", (
    ArmKey("stiffness", "N/m", "stiffness K of the surface (inf: rigid, the paper's)",
           REAL_ARM_RANGES["contact_stiffness"], field="contact_stiffness"),
    ArmKey("damping", "N s/m", "damping c of the surface", REAL_ARM_RANGES["contact_damping"],
           field="contact_damping"),
), "the contact surface: lambda = K w(l) + c w_t(l)"))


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
class Arm(TableDisplay):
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
    tip_mass : float
        Mass M of the tip body (force sensor, end effector) at x = l [kg], >= 0.
    tip_inertia : float
        Rotary inertia J of the tip body about the tip [kg m^2], >= 0.
    contact_stiffness : float
        Stiffness K of the contact surface [N/m], >= 0; ``inf`` (default) is the paper's rigid
        surface (w(l) = 0), 0 a free tip.
    contact_damping : float
        Damping c of the contact surface [N s/m], >= 0 (no effect on a rigid surface).
    damping : float
        Structural (Kelvin-Voigt) damping of the link as the damping ratio zeta_1 of the first
        pinned-pinned mode, ``0 <= zeta_1 <= 0.05`` (``EI -> EI(1 + c_kv d/dt)``,
        ``c_kv = 2 zeta_1 T / pi^2``; :mod:`flexarm.control.robust`).

    Examples
    --------
    >>> from flexarm import PAPER_ARM
    >>> round(PAPER_ARM.epsilon, 6), round(PAPER_ARM.T, 6)
    (0.05304, 0.171873)
    >>> a = PAPER_ARM.replace(tip_mass=0.05, contact_stiffness=5e4)
    >>> round(a.tip_mass_ratio, 6), round(a.contact_stiffness_ratio, 3), a.uses_paper_model
    (0.191608, 5660.138, False)
    """

    rho: float = 0.307
    length: float = 0.85
    EI: float = 5.425
    hub_inertia: float = 0.01
    name: str = field(default="paper arm (Liu & Lin 2013, Sec. 3)", compare=False)
    tip_mass: float = 0.0
    tip_inertia: float = 0.0
    contact_stiffness: float = math.inf
    contact_damping: float = 0.0
    damping: float = 0.0

    def _display_table(self):
        rows = [["rho", self.rho, "kg/m"], ["length l", self.length, "m"], ["EI", self.EI, "N m^2"],
                ["hub inertia I_h", self.hub_inertia, "kg m^2"], ["epsilon = I_h/(rho l^3)", self.epsilon, ""],
                ["T = sqrt(rho l^4/EI)", self.T, "s"]]
        return f"Arm: {self.name}", ["parameter", "value", "unit"], rows

    def __post_init__(self):
        for key in ("rho", "length", "EI", "hub_inertia"):
            object.__setattr__(self, key, ARM_RANGES[key].check(key, getattr(self, key)))
        for key, rng in REAL_ARM_RANGES.items():
            object.__setattr__(self, key, rng.check(key, getattr(self, key)))
        # the derived quantities, from logarithms (no overflow on the way)
        lr, ll, le, li = (math.log(getattr(self, k)) for k in ("rho", "length", "EI", "hub_inertia"))
        for name, formula, log_value, rng in (("T", "sqrt(rho l^4/EI)", 0.5 * (lr + 4 * ll - le), TIME_SCALE_RANGE),
                                              ("epsilon", "I_h/(rho l^3)", li - lr - 3 * ll, EPSILON_RANGE)):
            value = math.exp(log_value) if log_value < 700 else math.inf
            if not rng.contains(value):
                raise InputError(f"the arm's {name} = {formula} = {value:.4g}{' ' + rng.unit if rng.unit else ''} is "
                                 f"outside {rng.text()}{' ' + rng.unit if rng.unit else ''} ({rng.why}); change rho, "
                                 "length, EI or hub_inertia", name)
        # the dimensionless groups of the tip and the contact (docs/real-arms.md), from logarithms too
        for name, formula, value, logs in (
                ("tip_mass_ratio", "M/(rho l)", self.tip_mass, lr + ll),
                ("tip_inertia_ratio", "J/(rho l^3)", self.tip_inertia, lr + 3 * ll),
                ("contact_stiffness_ratio", "K l^3/EI", self.contact_stiffness, le - 3 * ll),
                ("contact_damping_ratio", "c T/(rho l)", self.contact_damping, lr + ll - 0.5 * (lr + 4 * ll - le))):
            if value == 0 or math.isinf(value):
                continue
            log_group = math.log(value) - logs
            group = math.exp(log_group) if log_group < 700 else math.inf
            if not ARM_GROUP_RANGE.contains(group):
                raise InputError(f"the arm's {name} = {formula} = {group:.4g} is outside {ARM_GROUP_RANGE.text()} "
                                 f"({ARM_GROUP_RANGE.why})", name)

    @property
    def epsilon(self) -> float:
        """Dimensionless hub inertia ``I_h / (rho l^3)`` (Eq. 6)."""
        return self.hub_inertia / (self.rho * self.length**3)

    @property
    def T(self) -> float:
        """Time scale ``sqrt(rho l^4 / EI)`` in seconds; ``s_hat = T s``."""
        return math.sqrt(self.rho * self.length**4 / self.EI)

    # -- the tip, the contact, the damping (dimensionless) ----------------------------------------
    @property
    def tip_mass_ratio(self) -> float:
        """``M / (rho l)``: tip mass over beam mass."""
        return self.tip_mass / (self.rho * self.length)

    @property
    def tip_inertia_ratio(self) -> float:
        """``J / (rho l^3)``: tip rotary inertia over the beam's ``rho l^3``."""
        return self.tip_inertia / (self.rho * self.length**3)

    @property
    def contact_stiffness_ratio(self) -> float:
        """``K l^3 / EI`` (inf: rigid surface)."""
        return self.contact_stiffness * self.length**3 / self.EI

    @property
    def contact_damping_ratio(self) -> float:
        """``c l^3 / (EI T) = c T / (rho l)``: the contact damping in units of the time scale."""
        return self.contact_damping * self.T / (self.rho * self.length)

    @property
    def c_hat(self) -> float:
        """Kelvin-Voigt coefficient in units of T, ``2 zeta_1 / pi^2`` (``zeta_n = c_hat w_n / 2``)."""
        return 2.0 * self.damping / math.pi**2

    @property
    def rigid_contact(self) -> bool:
        """True on the paper's rigid surface (``contact_stiffness = inf``: w(l) = 0)."""
        return math.isinf(self.contact_stiffness)

    @property
    def free_tip(self) -> bool:
        """True without any contact (``contact_stiffness = 0`` and ``contact_damping = 0``)."""
        return self.contact_stiffness == 0 and self.contact_damping == 0

    @property
    def uses_paper_model(self) -> bool:
        """True when the paper's closed forms are exact: rigid contact, no tip rotary inertia, no damping.

        A tip mass and a contact damping have no effect then (w(l) = 0; ``docs/real-arms.md``).
        """
        return self.rigid_contact and self.tip_inertia == 0 and self.damping == 0

    @property
    def is_paper_arm(self) -> bool:
        """True when every parameter equals the paper's (Sec. 3)."""
        return self == PAPER_ARM

    def paper_model(self) -> Arm:
        """The paper's model of this arm: its rho, l, EI, I_h with a massless tip on a rigid surface, undamped."""
        return Arm(self.rho, self.length, self.EI, self.hub_inertia,
                   name=self.name if self.uses_paper_model and not self.tip_mass and not self.contact_damping
                   else f"{self.name} (the paper's model: no tip body, rigid surface, no damping)")

    def replace(self, **changes) -> Arm:
        """Return a copy with some parameters changed (validated)."""
        data = {k: getattr(self, k) for k in ("rho", "length", "EI", "hub_inertia", "name", "tip_mass", "tip_inertia",
                                               "contact_stiffness", "contact_damping", "damping")}
        data.update(changes)
        return Arm(**data)

    def to_dict(self) -> dict:
        """Parameters plus the derived epsilon and T (and the tip, contact and damping ratios), JSON-ready."""
        d = asdict(self)
        d.update(epsilon=self.epsilon, T=self.T)
        d.update(tip_mass_ratio=self.tip_mass_ratio, tip_inertia_ratio=self.tip_inertia_ratio,
                 contact_stiffness_ratio=self.contact_stiffness_ratio,
                 contact_damping_ratio=self.contact_damping_ratio, uses_paper_model=self.uses_paper_model)
        return d

    def describe_tip(self) -> str:
        """The tip, contact and damping in words (empty for the paper's boundary)."""
        parts = []
        if self.tip_mass or self.tip_inertia:
            parts.append(f"tip M={self.tip_mass:g} kg (M/(rho l)={self.tip_mass_ratio:.4g}), J={self.tip_inertia:g} "
                         f"kg m^2 (J/(rho l^3)={self.tip_inertia_ratio:.4g})")
        if not self.rigid_contact:
            parts.append(f"contact K={self.contact_stiffness:g} N/m (K l^3/EI={self.contact_stiffness_ratio:.4g}), "
                         f"c={self.contact_damping:g} N s/m")
        elif self.contact_damping:
            parts.append(f"rigid contact (c={self.contact_damping:g} N s/m has no effect)")
        if self.damping:
            parts.append(f"structural damping zeta_1={self.damping:g}")
        return "; ".join(parts)

    def __str__(self) -> str:
        base = (f"Arm({self.name}): rho={self.rho:g} kg/m, l={self.length:g} m, EI={self.EI:g} N m^2, "
                f"I_h={self.hub_inertia:g} kg m^2; epsilon={self.epsilon:.6g}, T={self.T:.6g} s")
        extra = self.describe_tip()
        return base + (f"; {extra}" if extra else "")


PAPER_ARM = Arm()


def load_arm(path: str | Path | None) -> Arm:
    """Read an arm from a TOML file; ``None`` gives :data:`PAPER_ARM`.

    The file holds the parameters in an ``[arm]`` table (or at top level, without tables), and
    optionally the ``[tip]`` and ``[contact]`` tables (:data:`ARM_TABLES`)::

        [arm]
        name = "my arm"
        rho = 0.307        # kg/m
        length = 0.85      # m   (alias: l)
        EI = 5.425         # N m^2
        hub_inertia = 0.01 # kg m^2 (alias: I_h)
        damping = 0.0      # structural damping zeta_1 (alias: zeta_1)
        [tip]
        mass = 0.05            # kg
        rotary_inertia = 2e-5  # kg m^2
        [contact]
        stiffness = 5e4        # N/m (inf: rigid, the default)
        damping = 2.0          # N s/m

    Parameters left out take the paper's values. Unknown or mistyped tables and keys,
    non-numeric values, values outside their range (:data:`flexarm.ranges.ARM_RANGES`,
    :data:`flexarm.ranges.REAL_ARM_RANGES`; ``inf`` is allowed for the contact stiffness only) and
    arms whose T, epsilon or tip and contact ratios leave their ranges raise :class:`InputError`
    naming the key (:func:`read_arm_file`).
    """
    if path is None:
        return PAPER_ARM
    p = Path(path)
    tables = read_arm_file(p)
    values = {}
    for name, table_values in tables.items():
        table = ARM_TABLES[name]
        for key, value in table_values.items():
            values[table.key(key).attribute] = value
    values.setdefault("name", p.stem)
    base = {k: getattr(PAPER_ARM, k) for k in ("rho", "length", "EI", "hub_inertia")}
    base.update(values)
    return Arm(**base)
