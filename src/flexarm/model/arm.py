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

from ..display import TableDisplay
from ..validation import InputError, check_positive, read_toml

__all__ = ["Arm", "PAPER_ARM", "load_arm"]

_FIELDS = {
    "rho": ("rho", "kg/m", "mass per unit length"),
    "length": ("length", "m", "link length l"),
    "EI": ("EI", "N m^2", "bending stiffness"),
    "hub_inertia": ("hub_inertia", "kg m^2", "hub inertia I_h"),
}
_ALIASES = {"l": "length", "ei": "EI", "I_h": "hub_inertia", "Ih": "hub_inertia", "i_h": "hub_inertia"}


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

    def _display_table(self):
        rows = [["rho", self.rho, "kg/m"], ["length l", self.length, "m"], ["EI", self.EI, "N m^2"],
                ["hub inertia I_h", self.hub_inertia, "kg m^2"], ["epsilon = I_h/(rho l^3)", self.epsilon, ""],
                ["T = sqrt(rho l^4/EI)", self.T, "s"]]
        return f"Arm: {self.name}", ["parameter", "value", "unit"], rows

    def __post_init__(self):
        for key in ("rho", "length", "EI", "hub_inertia"):
            object.__setattr__(self, key, check_positive(key, getattr(self, key)))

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

    The file holds the parameters either at top level or in an ``[arm]`` table::

        [arm]
        name = "my arm"
        rho = 0.307        # kg/m
        length = 0.85      # m   (alias: l)
        EI = 5.425         # N m^2
        hub_inertia = 0.01 # kg m^2 (alias: I_h)

    Parameters left out take the paper's values. Unknown keys, non-numeric,
    non-finite or non-positive values raise :class:`InputError`.
    """
    if path is None:
        return PAPER_ARM
    p = Path(path)
    data = read_toml(p, "params file")
    table = data.get("arm", data)
    if not isinstance(table, dict):
        raise InputError(f"params file {str(p)!r}: [arm] must be a table")
    values = {}
    for key, value in table.items():
        if isinstance(value, dict):
            continue  # other tables (e.g. [sweep]) belong to other commands
        canon = _ALIASES.get(key, key)
        if canon == "name":
            values["name"] = str(value)
            continue
        if canon not in _FIELDS:
            allowed = ", ".join(list(_FIELDS) + ["name"])
            raise InputError(f"params file {str(p)!r}: unknown parameter {key!r} (allowed: {allowed})")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            unit = _FIELDS[canon][1]
            raise InputError(f"{canon} must be a number > 0 [{unit}], got {value!r} in {str(p)!r}")
        values[canon] = value
    values.setdefault("name", p.stem)
    base = {k: getattr(PAPER_ARM, k) for k in _FIELDS}
    base.update(values)
    return Arm(**base)
