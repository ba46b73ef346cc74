r"""The baseline: integral control of the measured contact force through the joint torque (Eq. 16).

``tau = (k_I l / s_hat)(lambda_d - lambda)`` on ``G_lambda_tau = (beta/l) Q / (2S - eps beta^3 R)``. The
plant has the real zeros ``s_hat = +-2 a_n^2`` (tan a + tanh a = 0), one in the right half-plane for
every n (Sec. 2.1: "infinitely many zeros in Re s > 0"), and residues ``A_n`` of alternating sign
(A_1 < 0). Since ``G_lambda_tau(j w)`` is real no pole crosses the imaginary axis at a finite frequency;
the modes with ``A_n < 0`` leave it to the right at once, ``Re p_n = -k_I l A_n / 2`` to first order:
the loop is unstable for every k_I > 0, and for large gains poles end on the right-half-plane zeros.

Headline: the growth rate ``Re p_1 / k_I`` of mode 1 at k_I = 1e-4 from the exact closed-loop poles,
against the first-order value ``-l A_1 / 2`` from the closed-form residue. The test also solves
``s D + k_I beta Q = 0`` for that pole with mpmath (40 digits).
"""

import numpy as np

from flexarm import PAPER_ARM
from flexarm.control.baseline import baseline_poles, baseline_study
from flexarm.model.roots import force_zero_roots
from flexarm.report.figures import baseline_figure

STUDY = baseline_study(np.geomspace(0.01, 100.0, 17))
ZEROS = force_zero_roots(5).omega  # 2 a_n^2
KI_SMALL = 1e-4
small = baseline_poles(KI_SMALL, radius=50.0)
mode1 = small.s_hat[small.mode == 1][0]
HEADLINE = {"name": f"Re p_1 / k_I at k_I = {KI_SMALL:g}", "value": float(mode1.real / KI_SMALL),
            "expected": float(-PAPER_ARM.length * STUDY.residues[0] / 2.0), "rtol": 1e-3}


def visualize():
    """Closed-loop poles of the direct force loop for 17 gains, with the zero 2 a_1^2 (a matplotlib Figure)."""
    return baseline_figure(STUDY, ZEROS)


if __name__ == "__main__":
    print(STUDY)
    visualize().savefig("baseline_force_feedback.png", dpi=120, bbox_inches="tight")
    print("written: baseline_force_feedback.png")
