r"""Fig. 2 of Liu & Lin (2013): the zeros of G_yu as the output weight k runs over (-inf, 1).

The zeros of :math:`G_{yu}(\hat s, k)` (Eq. 20) are the roots of

.. math:: N(\beta, k) = (1-k)(\cosh\beta\sin\beta + \cos\beta\sinh\beta) + k(\sin\beta + \sinh\beta) = 0,
          \qquad \beta^4 = -\hat s^2 .

The paper draws the locus from the 6-pole-zero-pair truncation of Eq. (21). With the products of
A1 (:math:`Q = 2\beta\prod(1 - \hat s^2/\omega_{2n}^2)`) and A5 (:math:`P = 2\beta\prod(1 + 4\hat s^2/\omega_{2n}^2)`)
the correct truncated equation is (the printed Eq. 21 has the two products swapped)

.. math:: \frac{k}{1-k}\,
          \frac{\prod_{n\le 6}(1 - \hat s^2/\omega_{2n}^2)}{\prod_{n\le 6}(1 + 4\hat s^2/\omega_{2n}^2)} = -1,
          \qquad \omega_{2n} = 2a_n^2,\ \tan a_n + \tanh a_n = 0 .

Its breakaways (double roots on the imaginary axis) are the critical points of the truncated
``P/Q``; the exact ones are at the clamped-pinned roots :math:`c_j` (tan c = tanh c) with

.. math:: k_j^* = \frac{2}{2 + \sqrt{1 + \tanh^2 c_j} - \operatorname{sech} c_j} \downarrow 2 - \sqrt 2 ,

so the exact pairs leave the axis at *decreasing* k (0.59272, 0.58580, 0.585786, ...), while the
truncation's leave at increasing k (0.5937, 0.6318, 0.8618). Pairs that left the axis come back to
the real axis at :math:`\beta = m\pi(1+i)` (:math:`\hat s = \pm 2m^2\pi^2`, m odd) when
:math:`k = \cosh m\pi/(1 + \cosh m\pi)` and tend to :math:`\pm 2a_n^2` (the zeros of the contact
force) as k -> 1.

Run ``python examples/fig2_zeros_root_locus.py`` to write ``fig2_zeros_root_locus.png``.
"""

from flexarm import paper
from flexarm.analysis.minphase import fig2_figure, minimum_phase_analysis, zeros_root_locus

locus = zeros_root_locus(pairs=6, exact=True)
analysis = minimum_phase_analysis(count=5)

#: headline numbers: the truncation's first breakaway (the paper prints 15.449j) and the exact one
six_pair_first_breakaway = locus.six_pair[0]["shat"]
exact_first_breakaway = analysis.breakaways[0].shat
exact_k1 = analysis.breakaways[0].k
minimum_phase_k_max = analysis.minimum_phase_k_max

#: the reproduced 6-pair breakaway must round to the printed 15.449j (half a unit of the last digit)
HEADLINE = {"name": "6-pair first breakaway s_hat/j", "value": float(six_pair_first_breakaway),
            "expected": paper.BREAKAWAYS_6PAIR[0][0], "rtol": 0.0005 / paper.BREAKAWAYS_6PAIR[0][0]}


def visualize():
    """The figure (a matplotlib Figure)."""
    return fig2_figure(locus)


if __name__ == "__main__":
    from flexarm.fileio import save_figure

    print(f"6-pair first breakaway: s_hat = {six_pair_first_breakaway:.3f}j; exact: {exact_first_breakaway:.6f}j "
          f"at k_1* = {exact_k1:.7f}; minimum phase iff k <= {minimum_phase_k_max:.10f}")
    save_figure(visualize(), "fig2_zeros_root_locus.png")
