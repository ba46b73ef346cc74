"""The closed-form static solution of the constrained arm (Eqs. 1-5 at rest).

At rest the link is a beam with w(0) = w(l) = 0, w_xx(l) = 0 and a root
moment u = EI v_xx(0) = -EI w_xx(0); the shear is constant, so for a contact
force lambda (``docs/derivation.md``):

* ``u = tau = lambda l`` (theta_ddot = 0), ``v_xx(0) = lambda l / EI``,
* ``EI v_xxx(0) = -lambda`` (so y = lambda for every k),
* ``theta = lambda l^2 / (3 EI)``,
* ``v(x) = (lambda l^3/EI)(xb^2/2 - xb^3/6)``,
  ``w(x) = (lambda l^3/EI)(xb/3 - xb^2/2 + xb^3/6)``, xb = x/l.

For the paper's arm and lambda = 1 N this gives the printed final values of
Sec. 3: 0.85 N m, 0.157 1/m, 4.439e-2 rad.

On a compliant surface (stiffness K) the moment and shear are the same and the tip sinks by
``w(l) = lambda/K``, so ``theta = lambda l^2/(3 EI) + lambda/(K l)``; a tip mass and rotary
inertia do not act at rest (``docs/real-arms.md``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..display import TableDisplay
from ..validation import check_finite
from .arm import PAPER_ARM, Arm

__all__ = ["StaticSolution", "static_solution"]


@dataclass(frozen=True)
class StaticSolution(TableDisplay):
    """Steady state for a contact force ``lam`` [N] on ``arm``."""

    arm: Arm
    lam: float

    def _display_table(self):
        rows = [["contact force lambda", self.lam, "N"], ["joint angle theta", self.theta, "rad"],
                ["root curvature v_xx(0)", self.vxx0, "1/m"], ["joint torque tau = EI v_xx(0)", self.tau, "N m"],
                ["root shear EI v_xxx(0)", self.shear, "N"]]
        return f"Static solution at lambda = {self.lam:g} N ({self.arm.name})", ["quantity", "value", "unit"], rows

    @property
    def u(self) -> float:
        """Root bending moment EI v_xx(0) [N m] (= tau at rest)."""
        return self.lam * self.arm.length

    @property
    def tau(self) -> float:
        """Joint torque [N m]."""
        return self.u

    @property
    def vxx0(self) -> float:
        """Root curvature v_xx(0) [1/m]."""
        return self.u / self.arm.EI

    @property
    def shear(self) -> float:
        """Root shear force EI v_xxx(0) [N]."""
        return -self.lam

    @property
    def theta(self) -> float:
        """Joint angle [rad] (plus ``lambda/(K l)`` on a compliant surface)."""
        th = self.lam * self.arm.length**2 / (3.0 * self.arm.EI)
        if not self.arm.rigid_contact:
            th = th + self.lam / (self.arm.contact_stiffness * self.arm.length)
        return th

    @property
    def tip_deflection(self) -> float:
        """w(l) [m]: 0 on a rigid surface, ``lambda/K`` on a compliant one."""
        return 0.0 if self.arm.rigid_contact else self.lam / self.arm.contact_stiffness

    def y(self, k: float) -> float:
        """The output of Eq. (18): equals lambda at rest for every k."""
        return (k - 1.0) * (self.shear + self.lam) + self.lam

    def v(self, x):
        """Deflection v(x) [m] relative to the hub frame."""
        xb = np.asarray(x, dtype=float) / self.arm.length
        return self.lam * self.arm.length**3 / self.arm.EI * (xb**2 / 2 - xb**3 / 6)

    def w(self, x):
        """Neutral-axis position w(x) = x theta - v(x) [m] (Eq. 1)."""
        x = np.asarray(x, dtype=float)
        return x * self.theta - self.v(x)

    def to_dict(self) -> dict:
        return {"lambda": self.lam, "u": self.u, "tau": self.tau, "vxx0": self.vxx0, "shear": self.shear,
                "theta": self.theta}


def static_solution(lam: float = 1.0, arm: Arm = PAPER_ARM) -> StaticSolution:
    """Static solution for contact force ``lam`` [N] (default 1 N, the paper's Fig. 5 limit)."""
    return StaticSolution(arm, check_finite("lambda", lam))
