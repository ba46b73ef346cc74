r"""High modes of the exact closed loop (Eqs. 28-30): exponential stability of the infinite-dimensional loop.

The closed-loop poles of ``u = (k_I l / s_hat)(y_d - y)`` on G_yu are the zeros of the entire
``chi = s_hat den + k_I l num``. With ``s_hat = j beta^2``, ``beta = n pi + eta``, the pole of mode n is
(docs/closedloop.md Sec. 4)

.. math:: \hat s_n = jB^2 - K c_n - \frac{jK^2(1-k)c_n}{2B} + \frac{K^3 c_n q_n/24 + jK^2c_n^2/4}{B^2} + O(B^{-3}),

``B = n pi``, ``K = k_I``, ``c_n = 1 - k + k(-1)^n``, ``q_n > 0``. So the decay rates tend to
``k_I (1 - 2k)`` (odd n) and ``k_I`` (even n) from below when k < 1/2: the infimum over all modes is
attained and the loop is exponentially stable (the paper's "globally stable infinite-dimensional closed
loop"). At k = 1/2 the odd modes stay on the imaginary axis; for k > 1/2 they grow.

Headline: the exact decay rate of mode 999 at the paper's k = 0.4, k_I = 7.533, against its limit
k_I (1 - 2k) (they differ by about 7e-7). The test also solves the unscaled characteristic equation for
that pole with mpmath (40 digits).
"""

from flexarm import paper
from flexarm.control.poles import closed_loop_poles, high_mode_study
from flexarm.report.figures import closed_loop_figure

K, KI = paper.K_SIM, paper.K_I
POLES = closed_loop_poles(K, KI)  # |s_hat| <= 2000, with the argument-principle count
STUDIES = [high_mode_study(K, KI, 2000), high_mode_study(0.5, KI, 500), high_mode_study(0.55, KI, 500)]
MODE = 999
HEADLINE = {"name": f"decay rate of mode {MODE} (k = {K}, k_I = {KI})", "value": float(STUDIES[0].decay[MODE - 1]),
            "expected": KI * (1.0 - 2.0 * K), "rtol": 1e-6}


def visualize():
    """Decay rates of the high modes and the asymptotic formula (a matplotlib Figure)."""
    return closed_loop_figure(STUDIES)


if __name__ == "__main__":
    print(POLES)
    print(STUDIES[0])
    visualize().savefig("closed_loop_high_modes.png", dpi=120, bbox_inches="tight")
    print("written: closed_loop_high_modes.png")
