r"""The exact minimum-phase set of k, checked by the argument principle (Sec. 2.2 of Liu & Lin 2013).

G_yu has no zeros in Re s_hat > 0 iff k <= 2 - sqrt 2 = 0.5857864376...: the double roots of
Eq. (22) sit at the clamped-pinned roots c_j with

.. math:: k_j^* = \frac{2}{2 + \sqrt{1 + \tanh^2 c_j} - \operatorname{sech} c_j} \downarrow 2 - \sqrt 2,

and for k > 2 - sqrt 2 every pair with k_j* < k has left the imaginary axis (two zeros in the
right half-plane each). The paper's "minimum phase iff k <= 0.592" therefore misclassifies
(2 - sqrt 2, 0.592]. This script counts the zeros of the exact, scaled N/beta in the discs
|s_hat| < c_2m^2 (and on the right-half-plane sector) by the argument principle, independently
of that reasoning, on the regime grid of k plus the printed bound, and draws the counts
and the zeros in the right half-plane (the same figure as the report's ``minphase`` step).

Headline: the zeros in Re s_hat > 0 with |s_hat| < c_6^2 at the printed bound k = 0.592 -- the
paper says none; the two pairs j = 3, 5 (k_3*, k_5* < 0.592) give four.
"""

import math

import numpy as np

from flexarm import paper
from flexarm.analysis.minphase import K_LIMIT, count_rhp_zeros, rhp_zeros
from flexarm.model.roots import clamped_pinned_roots
from flexarm.report.figures import zero_count_figure

KP = paper.MINIMUM_PHASE_K_MAX
GRID = {"-1": -1.0, "0.3": 0.3, "2 - sqrt 2 - 1e-6": K_LIMIT - 1e-6, "2 - sqrt 2 + 1e-6": K_LIMIT + 1e-6,
        f"{KP} (printed bound)": KP, "0.7": 0.7}
M = 4
counts = {label: [count_rhp_zeros(k, m) for m in range(1, M + 1)] for label, k in GRID.items()}
located = {f"{KP}": rhp_zeros(KP, 2 * M + 2), "0.7": rhp_zeros(0.7, 2 * M + 2)}

rhp_at_printed_bound = counts[f"{KP} (printed bound)"][2].rhp_sector  # m = 3: |s_hat| < c_6^2
# expected from the closed form: two zeros per pair j = 3, 5 whose k_j* lies below 0.592
c = clamped_pinned_roots(6).beta
k_star = {j: 2.0 / (2.0 + math.sqrt(1.0 + math.tanh(c[j - 1]) ** 2) - 1.0 / math.cosh(c[j - 1])) for j in (3, 5)}
expected = 2 * sum(k < KP for k in k_star.values())

HEADLINE = {"name": f"RHP zeros of G_yu with |s_hat| < c_6^2 at k = {KP}", "value": float(rhp_at_printed_bound),
            "expected": float(expected), "rtol": 0.0}


def visualize():
    """Argument-principle counts and the right-half-plane zeros (a matplotlib Figure)."""
    return zero_count_figure(counts, located)


if __name__ == "__main__":
    for label, zc in counts.items():
        print(f"k = {label:>22}: RHP zeros in |s_hat| < c_2m^2, m = 1..{M}: {[z.rhp_sector for z in zc]}")
    s = located[f"{KP}"]
    print(f"k = {KP}: " + ", ".join(f"{v.real:.4f} {v.imag:+.4f}j" for v in s[np.argsort(-s.imag)][:4]) + " ...")
    visualize().savefig("minimum_phase_zero_counts.png", dpi=120)
    print("written: minimum_phase_zero_counts.png")
