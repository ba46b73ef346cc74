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

Arm files (TOML) follow :data:`ARM_FILE_SCHEMA`::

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
from ..validation import InputError, check_positive, read_toml

__all__ = ["ARM_FILE_SCHEMA", "Arm", "MAX_STRUCTURAL_DAMPING", "PAPER_ARM", "load_arm"]

#: largest structural damping ratio zeta_1 accepted (as flexarm.control.robust.MAX_DAMPING)
MAX_STRUCTURAL_DAMPING = 0.05

_FIELDS = {
    "rho": ("rho", "kg/m", "mass per unit length"),
    "length": ("length", "m", "link length l"),
    "EI": ("EI", "N m^2", "bending stiffness"),
    "hub_inertia": ("hub_inertia", "kg m^2", "hub inertia I_h"),
}
_ALIASES = {"l": "length", "ei": "EI", "I_h": "hub_inertia", "Ih": "hub_inertia", "i_h": "hub_inertia",
            "zeta_1": "damping", "zeta1": "damping", "structural_damping": "damping"}

#: The tables and keys of an arm file: ``{table: {key: (Arm field, unit, what is allowed)}}``. The
#: ``[arm]`` keys may also stand at the top level of the file; ``[sweep]`` belongs to study files
#: (:func:`flexarm.study.load_spec`) and is left alone.
ARM_FILE_SCHEMA = {
    "arm": {
        "name": ("name", "", "a label"),
        "rho": ("rho", "kg/m", "a finite number > 0"),
        "length": ("length", "m", "a finite number > 0"),
        "EI": ("EI", "N m^2", "a finite number > 0"),
        "hub_inertia": ("hub_inertia", "kg m^2", "a finite number > 0"),
        "damping": ("damping", "zeta_1", f"a number in [0, {MAX_STRUCTURAL_DAMPING:g}]"),
    },
    "tip": {
        "mass": ("tip_mass", "kg", "a finite number >= 0"),
        "rotary_inertia": ("tip_inertia", "kg m^2", "a finite number >= 0"),
    },
    "contact": {
        "stiffness": ("contact_stiffness", "N/m", "a number >= 0 or inf (rigid)"),
        "damping": ("contact_damping", "N s/m", "a finite number >= 0"),
    },
}
_OTHER_TABLES = ("sweep",)


def _check_nonnegative(name: str, value, unit: str, *, allow_inf: bool = False, maximum: float | None = None) -> float:
    """``value`` as a float >= 0 (finite unless ``allow_inf``), else a one-line :class:`InputError` naming it."""
    allowed = "a number >= 0 or inf" if allow_inf else "a finite number >= 0"
    if maximum is not None:
        allowed = f"a number in [0, {maximum:g}]"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        try:
            if isinstance(value, bool) or not isinstance(value, str):
                raise ValueError
            x = float(value)
        except ValueError:
            raise InputError(f"{name} must be {allowed} [{unit}], got {value!r}") from None
    else:
        x = float(value)
    if math.isnan(x) or (math.isinf(x) and not (allow_inf and x > 0)) or x < 0:
        raise InputError(f"{name} must be {allowed} [{unit}], got {value!r}")
    if maximum is not None and x > maximum:
        raise InputError(f"{name} must be {allowed} [{unit}], got {value!r}")
    return x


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
            object.__setattr__(self, key, check_positive(key, getattr(self, key)))
        object.__setattr__(self, "tip_mass", _check_nonnegative("tip_mass", self.tip_mass, "kg"))
        object.__setattr__(self, "tip_inertia", _check_nonnegative("tip_inertia", self.tip_inertia, "kg m^2"))
        object.__setattr__(self, "contact_stiffness", _check_nonnegative(
            "contact_stiffness", self.contact_stiffness, "N/m", allow_inf=True))
        object.__setattr__(self, "contact_damping", _check_nonnegative(
            "contact_damping", self.contact_damping, "N s/m"))
        object.__setattr__(self, "damping", _check_nonnegative(
            "damping", self.damping, "zeta_1", maximum=MAX_STRUCTURAL_DAMPING))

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


def _read_table(table: dict, name: str, path: Path, values: dict, *, top_level: bool) -> None:
    """Check the keys of one table of an arm file against :data:`ARM_FILE_SCHEMA` into ``values``."""
    schema = ARM_FILE_SCHEMA[name]
    where = f"[{name}]" if not top_level else "the arm parameters"
    for key, value in table.items():
        if isinstance(value, dict):
            if top_level:
                continue  # the other tables, checked by load_arm
            raise InputError(f"params file {str(path)!r}: [{name}.{key}] is not allowed (allowed keys of [{name}]: "
                             f"{', '.join(schema)})")
        canon = _ALIASES.get(key, key) if name == "arm" else key
        if canon not in schema:
            allowed = ", ".join(schema)
            if name == "arm":
                raise InputError(f"params file {str(path)!r}: unknown parameter {key!r} (allowed: {allowed})")
            raise InputError(f"params file {str(path)!r}: unknown key {key!r} in [{name}] (allowed: {allowed})")
        target, unit, allowed = schema[canon]
        label = canon if name == "arm" else f"{name}.{canon}"
        if target == "name":
            values["name"] = str(value)
            continue
        if target in _FIELDS:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise InputError(f"{canon} must be a number > 0 [{unit}], got {value!r} in {str(path)!r}")
            values[target] = value
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InputError(f"{label} must be {allowed} [{unit}], got {value!r} in {str(path)!r} ({where})")
        x = float(value)
        if target == "contact_stiffness":
            ok = not math.isnan(x) and x >= 0
        elif target == "damping":
            ok = math.isfinite(x) and 0 <= x <= MAX_STRUCTURAL_DAMPING
        else:
            ok = math.isfinite(x) and x >= 0
        if not ok:
            raise InputError(f"{label} must be {allowed} [{unit}], got {value!r} in {str(path)!r}")
        values[target] = x


def load_arm(path: str | Path | None) -> Arm:
    """Read an arm from a TOML file; ``None`` gives :data:`PAPER_ARM`.

    The file holds the parameters either at top level or in an ``[arm]`` table, and optionally
    the ``[tip]`` and ``[contact]`` tables (:data:`ARM_FILE_SCHEMA`)::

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

    Parameters left out take the paper's values. Unknown tables or keys, non-numeric,
    non-finite or out-of-range values raise :class:`InputError` naming the key (``inf`` is
    allowed for the contact stiffness only).
    """
    if path is None:
        return PAPER_ARM
    p = Path(path)
    data = read_toml(p, "params file")
    table = data.get("arm", data)
    if not isinstance(table, dict):
        raise InputError(f"params file {str(p)!r}: [arm] must be a table")
    for key, value in data.items():
        if isinstance(value, dict) and key not in ARM_FILE_SCHEMA and key not in _OTHER_TABLES:
            raise InputError(f"params file {str(p)!r}: unknown table [{key}] (allowed: "
                             f"{', '.join(f'[{t}]' for t in ARM_FILE_SCHEMA)}; [sweep] belongs to study files)")
    values = {}
    _read_table(table, "arm", p, values, top_level=table is data)
    for name in ("tip", "contact"):
        sub = data.get(name)
        if sub is None:
            continue
        if not isinstance(sub, dict):
            raise InputError(f"params file {str(p)!r}: {name} must be a table [{name}], got {sub!r}")
        _read_table(sub, name, p, values, top_level=False)
    values.setdefault("name", p.stem)
    base = {k: getattr(PAPER_ARM, k) for k in _FIELDS}
    base.update(values)
    return Arm(**base)
