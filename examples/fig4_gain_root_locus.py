r"""Fig. 4: root locus of the passivity-based integral force loop in k_I.

The loop of Eq. (28), ``u = (k_I l / s_hat)(y_d - y)``, closes around
G_yu(s_hat, k) (Eq. 20). Its poles are the zeros of the entire function

.. math:: \chi(\hat s) = 2 l \hat s\, S/\beta^2 + k_I l\, N(\beta, k)/\beta, \qquad \beta^4 = -\hat s^2,

(the integrator pole starts at 0, mode n at ``j n^2 pi^2``). For k < 1/2,
``G_yu / s_hat = A_0/s + sum A_i s/(s^2 + w_i^2)`` with ``A_i > 0`` is passive:
to first order mode n moves to ``j w_n - k_I l A_n / 2``, and the exact high
modes tend to the decay rates ``k_I (1 - 2k)`` (odd) and ``k_I`` (even) from
below. The branches end on the zeros ``j w_an(k)`` and the integrator pole
runs to ``-k_I^2 (1-k)^2 / 2``. So every pole is in Re s < 0 for all
k_I > 0 (the paper's claim), and the stability degree has a maximum: at
k = 0.4 the exact optimum is k_I = 7.559, the 2-pair model's is 7.533 (the
paper's value).

Run: ``python examples/fig4_gain_root_locus.py`` (writes fig4_gain_root_locus.png).
"""

import numpy as np

from flexarm import paper
from flexarm.control.design import design_ki
from flexarm.control.locus import gain_root_locus
from flexarm.control.stability import stability_degree

K = 0.4
KI_PAPER = 7.533
LOCUS = gain_root_locus(K, np.geomspace(0.05, 500.0, 41), pairs=(1, 2, 6), radius=400.0)
SD_PAPER = stability_degree(K, KI_PAPER).value  # exact, over all poles
TWO_PAIR = design_ki(K, pairs=(2,)).truncated[0]
#: the paper's unexplained k_I = 7.533 is reproduced as the 2-pair model's optimum (to the printed digits)
HEADLINE = {"name": "2-pair optimal k_I", "value": float(TWO_PAIR["ki"]), "expected": paper.K_I,
            "rtol": 0.0005 / paper.K_I}
print(LOCUS.verdict())
print(f"stability degree at the paper's k_I = {KI_PAPER}: {SD_PAPER:.6f} (1/T)")


def visualize():
    """Fig. 4 (root locus and stability degree) as a matplotlib Figure."""
    return LOCUS.figure()


if __name__ == "__main__":
    visualize().savefig("fig4_gain_root_locus.png", dpi=120, bbox_inches="tight")
