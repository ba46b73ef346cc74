"""The paper's k_I = 7.533 (Sec. 3) as a gain design: the stability-degree optimum.

The stability degree ``-sup Re p`` of the exact closed loop (Eq. 29) grows like ``k_I (1 - 2k)`` for
small gains and falls to 0 for large ones, so it has an interior maximum (``flexarm.control.design.design_ki``).
At k = 0.4 the exact optimum is k_I* = 7.559176; the 2-pole-zero-pair truncation (Eq. 25) peaks at
7.532764, which is the paper's 7.533 to its printed digits. The exact loop loses only about 1e-5 of its
best stability degree at 7.533: the printed gain is practically optimal.

Headline: the exact stability degree at the paper's k_I relative to the exact optimum (expected 1 to
1e-4: "practically optimal").
"""

import numpy as np

from flexarm import paper
from flexarm.control.design import design_ki, sd_curve
from flexarm.control.stability import stability_degree
from flexarm.report.figures import design_figure

K = paper.K_SIM
DESIGN = design_ki(K, pairs=(1, 2, 4, 6))
SD_PAPER = stability_degree(K, paper.K_I).value
ZOOM_KI = DESIGN.exact["ki"] * np.linspace(0.97, 1.03, 31)
ZOOM = {"exact": sd_curve(K, ZOOM_KI), "2-pair": sd_curve(K, ZOOM_KI, pairs=2)}
HEADLINE = {"name": "stability degree at k_I = 7.533 / at the exact optimum",
            "value": SD_PAPER / DESIGN.exact["stability_degree"], "expected": 1.0, "rtol": 1e-4}


def visualize():
    """The stability degree near its optimum, exact and 2-pair, with the optima and the paper's k_I."""
    return design_figure(DESIGN, ZOOM_KI, ZOOM)


if __name__ == "__main__":
    print(DESIGN)
    visualize().savefig("design_ki_optimum.png", dpi=120, bbox_inches="tight")
    print("written: design_ki_optimum.png")
