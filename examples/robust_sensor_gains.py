"""Beyond the paper: force and shear sensor gain errors only move the design (``reproduce --robustness``).

With gains g_lambda (contact force) and g_shear (root shear) on the two measurements of the output of
Eq. (18), ``y = (k-1)[g_shear EI v_xxx(0) + g_lambda lambda] + g_lambda lambda``, the plant is
``g G_yu(k')`` with ``k' = k g_lambda/g`` and ``g = (1-k) g_shear + k g_lambda``
(``flexarm.control.robust.effective_weight``; docs/robustness.md Sec. 2). The loop stays passive, and so stable
for every k_I, while ``k' < 1/2``, i.e. ``g_lambda/g_shear < (1 - k)/k`` (1.5 at the paper's k = 0.4).

Headline: the gain ratio where the exact stability degree over all modes changes sign, found by bisection
on ``robust_stability_degree`` (expected (1 - k)/k).
"""

import numpy as np
from scipy.optimize import brentq

from flexarm import paper
from flexarm.control.robust import RobustPlant, robust_stability_degree
from flexarm.report.figures import sensor_gain_figure

K, KI = paper.K_SIM, paper.K_I


def sd(g_lambda, g_shear=1.0):
    """Exact stability degree (1/T) at the paper's design with these sensor gains."""
    return robust_stability_degree(RobustPlant(K, g_lambda=g_lambda, g_shear=g_shear), KI).value


G_LAMBDA = np.linspace(0.5, 2.5, 21)
G_SHEAR = np.linspace(0.5, 2.0, 16)
CURVES = {"g_shear = 1, g_lambda varied": (G_LAMBDA, np.array([sd(g) for g in G_LAMBDA])),
          "g_lambda = 1, g_shear varied": (1.0 / G_SHEAR, np.array([sd(1.0, g) for g in G_SHEAR]))}
CROSSING = brentq(sd, 1.2, 1.8, xtol=1e-12)
HEADLINE = {"name": "g_lambda/g_shear where the stability degree changes sign", "value": CROSSING,
            "expected": (1.0 - K) / K, "rtol": 1e-8}


def visualize():
    """The stability degree against g_lambda/g_shear, with the bounds k' = 1/2 and k' = 2 - sqrt 2."""
    return sensor_gain_figure(CURVES, K)


if __name__ == "__main__":
    print(f"the stability degree changes sign at g_lambda/g_shear = {CROSSING:.10f} ((1 - k)/k = {(1 - K) / K:g})")
    visualize().savefig("robust_sensor_gains.png", dpi=120, bbox_inches="tight")
    print("written: robust_sensor_gains.png")
