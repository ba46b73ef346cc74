"""Report step ``arm`` (Sec. 3, Eq. 6): the arm of the study, its epsilon and T, against the paper's."""

from __future__ import annotations

from ... import paper
from ..step import StepResult, Table

__all__ = ["arm_step"]


def arm_step(ctx):
    """The arm of the study, its derived quantities, and how it compares with the paper's."""
    a = ctx.arm
    rows = []
    units = {"rho": "kg/m", "length": "m", "EI": "N m^2", "hub_inertia": "kg m^2"}
    for key, unit in units.items():
        rows.append([key, unit, getattr(a, key), paper.ARM[key]])
    rows.append(["epsilon = I_h/(rho l^3)", "-", a.epsilon, None])
    rows.append(["T = sqrt(rho l^4/EI)", "s", a.T, None])
    same = ctx.is_paper_arm
    summary = (f"{a}. " + ("These are the parameters of the paper's simulation (Sec. 3): every printed value "
                           "applies." if same else
                           "This is not the paper's arm: printed values that depend on the arm are marked "
                           "'not applicable' and not compared; dimensionless results (Table 1, the breakaways) "
                           "do not depend on the arm and are still compared."))
    return StepResult(
        summary=summary,
        numbers={**a.to_dict(), "is_paper_arm": same},
        tables={"parameters": Table(["parameter", "unit", "this study", "paper (Sec. 3)"], rows,
                                    "Arm parameters and the derived dimensionless hub inertia and time scale")},
    )
