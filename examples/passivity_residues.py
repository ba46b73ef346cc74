r"""Passivity of G_yu(s_hat)/s_hat: the residues of Eq. (26) (Sec. 2.3 of Liu & Lin 2013).

G_yu/s_hat is lossless -- its poles are 0 and +-j i^2 pi^2 and G_yu is real on the imaginary axis --
with the exact Mittag-Leffler expansion

.. math:: \frac{G_{yu}}{\hat s} = \frac{A_0}{\hat s} + \sum_{i\ge1}\frac{A_i \hat s}{\hat s^2 + i^4\pi^4},
          \qquad A_0 = \frac1l,\quad A_i = \frac2l\,(1 - k + k(-1)^i),

so it is positive real (passive) iff every A_i >= 0, i.e. iff k <= 1/2. The paper's k < 0.5 is
right as a sufficient condition (it leaves out k = 1/2, where the odd residues vanish). For
1/2 < k <= 2 - sqrt 2 G_yu is minimum phase but G_yu/s_hat is not passive: the odd residues
(2/l)(1 - 2k) are negative.

Headline: A_1 at k = 0.55 (minimum phase, not passive) on the paper's arm, from the library's
closed-form residues; expected (2/l)(1 - 2k) < 0. The test also recomputes it as the limit
(s^2 + pi^4) G_yu(s)/s^2 at s -> j pi^2 in 50-digit arithmetic.
"""

from flexarm import PAPER_ARM, paper
from flexarm.analysis.passivity import passivity, residues
from flexarm.report.figures import residues_figure

K_NOT_PASSIVE = 0.55
results = [passivity(k, 10) for k in (0.3, paper.K_SIM, 0.5, K_NOT_PASSIVE, 0.7)]
A0, A = residues(K_NOT_PASSIVE, 3)

HEADLINE = {"name": f"A_1 of G_yu/s_hat at k = {K_NOT_PASSIVE}", "value": float(A[0]),
            "expected": 2.0 / PAPER_ARM.length * (1.0 - 2.0 * K_NOT_PASSIVE), "rtol": 1e-13}


def visualize():
    """l A_i against i for k = 0.3 .. 0.7, with the 6-pair Eq. (27) at k = 0.4 (a matplotlib Figure)."""
    return residues_figure(results, eq27_k=paper.K_SIM)


if __name__ == "__main__":
    for r in results:
        print(f"k = {r.k:g}: passive = {r.passive}, minimum phase = {r.minimum_phase}, "
              f"l A_1..4 = {[round(float(a) * PAPER_ARM.length, 6) for a in r.residues[:4]]}")
    visualize().savefig("passivity_residues.png", dpi=120)
    print("written: passivity_residues.png")
