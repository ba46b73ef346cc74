"""The paper's simulation set-ups (Sec. 3) as keyword arguments of :func:`flexarm.simulate.simulate`.

The numbers come from :mod:`flexarm.paper` (k = 0.4, k_I = 7.533, Eq. 31, Delta_theta = -0.2 rad);
nothing is tuned here.

>>> from flexarm.simulate.scenarios import fig5
>>> sorted(fig5())
['k', 'ki', 'reference', 't_end']
"""

from __future__ import annotations

from .. import paper
from .reference import constant, exponential

__all__ = ["FIG6_READING", "fig5", "fig6"]

#: the Fig. 6 reading used by the example and the report (all three are available; docs/simulation.md §6)
FIG6_READING = "smooth"


def fig5(t_end: float = 2.0) -> dict:
    """Fig. 5, contact-force regulation: ``y_d = 1 - exp(-10 t)`` (Eq. 31) from rest."""
    return {"k": paper.K_SIM, "ki": paper.K_I, "t_end": t_end, "reference": exponential(1.0, 10.0)}


def fig6(reading: str = "input-step", t_end: float = 2.0) -> dict:
    """Fig. 6, disturbance rejection: the 1 N steady state with ``theta(0) - theta_ss = -0.2 rad``.

    ``reading`` selects how the offset is realised (``"input-step"``, ``"bumpless"``, ``"smooth"``;
    :mod:`flexarm.simulate.initial`).
    """
    lam = paper.FINAL_VALUES["lambda"]
    return {"k": paper.K_SIM, "ki": paper.K_I, "t_end": t_end, "reference": constant(lam), "steady_lambda": lam,
            "delta_theta": paper.FIG6_DELTA_THETA, "perturbation": reading}
