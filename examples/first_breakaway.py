"""The first breakaway point of the zeros of G_yu (Sec. 2.2 of Liu & Lin 2013).

With g(beta) = P/Q the zeros of G_yu solve g(beta) = -k/(1 - k), and

    g'(beta) = (cos beta - cosh beta) R(beta) / Q^2,   R = cosh b sin b - cos b sinh b,

so two real zeros can only merge (a double root of Eq. 22, a breakaway point of the
root locus in k) where R = 0: at the clamped-pinned roots c_j, tan c = tanh c. The
first is c_1 = 3.926602..., s_hat = +-j c_1^2 = +-15.418206j, at k_1* = 0.5927228 --
not the printed beta = 3.921, s_hat = +-15.372j. The later double roots (odd j) occur
at smaller k, decreasing to 2 - sqrt 2, contrary to the paper's "a larger value of
real positive double roots occur at a larger value of k".

Headline: c_1 from the library's bracketed root finder.
"""

from flexarm.model.roots import breakaway_values
from flexarm.report.figures import breakaway_figure

c, g = breakaway_values(15)
k_star = -g[1:] / (1 - g[1:])  # k_j* for j = 1, 2, ... (index j - 1)

# expected: the first clamped-pinned beam eigenvalue as tabulated by Blevins, "Formulas for natural
# frequency and mode shape" (1979), Table 8-1: 3.9266023120479
HEADLINE = {"name": "c_1 (first double root of Eq. 22)", "value": float(c[1]), "expected": 3.9266023120479,
            "rtol": 1e-12}


def visualize():
    """The exact locus k(beta) near c_1 and the sequence k_j* (same figure as the report)."""
    return breakaway_figure(15)


if __name__ == "__main__":
    for j in range(1, 10, 2):
        print(f"j = {j}: c_j = {c[j]:.12f}, s_hat = +-{c[j] ** 2:.9f}j, k_j* = {k_star[j - 1]:.12f}")
    visualize().savefig("first_breakaway.png", dpi=120)
    print("written: first_breakaway.png")
