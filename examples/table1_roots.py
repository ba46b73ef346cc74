"""Table 1 of Liu & Lin (2013): the zeros of G_yu as the output weight k varies.

The zeros of the redefined transfer function G_yu (Eq. 20) are s_hat = +-j beta_n^2,
with beta_n(k) the positive roots of Eq. (22),

    N(beta, k) = (1 - k)(cosh b sin b + sinh b cos b) + k (sin b + sinh b) = 0.

Solving Eq. (22) for k gives the exact locus k(beta) = -g/(1 - g), g = P/Q, which
draws every branch of Table 1 at once, including the double roots at the
clamped-pinned roots c_j (tan c = tanh c). The printed entries are overlaid; 66 of
the 72 agree to the printed three decimals, the row k = 0.592 does not.

Headline: at k = 1/2, N(beta, 1/2) = (P + Q)/2 vanishes at beta = pi exactly
(sin pi = 0, cos pi = -1), so the first root must be pi to rounding.

Run ``python examples/table1_roots.py`` to print the table and write table1_roots.png.
"""

import math

from flexarm import output_zero_roots, table1
from flexarm.report.figures import table1_figure

t = table1()
beta_half = output_zero_roots(1, 0.5).beta[0]

HEADLINE = {"name": "beta_1(k = 1/2)", "value": float(beta_half), "expected": math.pi, "rtol": 1e-13}


def visualize():
    """Table 1 figure: exact roots beta_n(k) with the printed entries (same figure as the report)."""
    return table1_figure(t)


if __name__ == "__main__":
    print(t)
    print(f"\n{HEADLINE['name']} = {HEADLINE['value']!r} (pi = {math.pi!r})")
    visualize().savefig("table1_roots.png", dpi=120)
    print("written: table1_roots.png")
