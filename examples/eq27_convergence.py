r"""Eq. (27) of Liu & Lin (2013), the truncated residues, against the exact ones.

Partial fractions of the N-pair product form of G_yu/s_hat (Eq. 26) at s_hat^2 = -i^4 pi^4 give

.. math:: A_i^N = -\frac{A_0}{i^4\pi^4}\prod_{n\le N}\Big(\frac{n^2\pi^2}{\omega_{\alpha n}}\Big)^2
          \frac{\prod_{n\le N}(\omega_{\alpha n}^2 - i^4\pi^4)}{\prod_{n\le N, n\ne i}(n^4\pi^4 - i^4\pi^4)},

which is the printed Eq. (27) with the prefactor 1/(i^4 pi^4) in place of the printed
1/omega_ai^2. With the exact zeros omega_an = beta_n^2 the corrected form converges to the exact
residues A_i = (2/l)(1 - k + k(-1)^i); the printed one keeps an O(1) error (it scales A_i by
i^4 pi^4/omega_ai^2; the sign, and so the passivity argument, is unaffected). The error of the
corrected form is the tail sum_{n > N} p_i (1/z_n - 1/p_n) with z_n - p_n = O(n^3), i.e. O(N^-4).

Headline: the fitted log-log slope of the corrected error against N at k = 0.4; expected -4.
"""

from flexarm import paper
from flexarm.analysis.passivity import residue_convergence
from flexarm.report.figures import eq27_convergence_figure

convergences = [residue_convergence(k) for k in (-1.0, 0.3, paper.K_SIM)]
slope = next(c["slope"] for c in convergences if c["k"] == paper.K_SIM)

HEADLINE = {"name": f"log-log slope of the Eq. (27) error at k = {paper.K_SIM}", "value": float(slope),
            "expected": -4.0, "rtol": 0.01}


def visualize():
    """Max relative error of Eq. (27), corrected and as printed, against N (a matplotlib Figure)."""
    return eq27_convergence_figure(convergences)


if __name__ == "__main__":
    for c in convergences:
        last = c["rows"][-1]
        print(f"k = {c['k']:g}: slope {c['slope']:.3f}; N = {last['N']}: corrected {last['max_rel_error']:.2e}, "
              f"printed {last['max_rel_error_printed']:.3f}")
    visualize().savefig("eq27_convergence.png", dpi=120)
    print("written: eq27_convergence.png")
