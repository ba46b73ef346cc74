r"""Fig. 5 of Liu & Lin (2013): contact-force regulation with the passive integral controller.

Problem
-------
The constrained arm (Eqs. 1-5) with the new input ``u = EI v_xx(0,t)`` (Eq. 19,
``tau = I_h theta_ddot + u``) and output ``y = (k-1)[EI v_xxx(0,t) + lambda] + lambda``
(Eq. 18) is closed by the integral controller of Eq. (28),

.. math:: u(\hat s) = \frac{k_I l}{\hat s}\,(y_d - y), \qquad
          u(t) = \frac{k_I l}{T}\int_0^t (y_d - y)\,dt,

with k = 0.4, k_I = 7.533 and the reference of Eq. (31), ``y_d = 1 - exp(-10 t)`` N,
starting from rest on the paper's arm. The exact response is the sum over the
closed-loop modes p_j (roots of ``1 + k_I l G_yu(s)/s = 0``) of
``G_o(p_j) c_j(t)`` with each mode convolved exactly with y_d (docs/simulation.md).
The static limits are ``lambda = 1 N``, ``tau = u = lambda l``, ``v_xx(0) = lambda l/EI``,
``theta = lambda l^2/(3 EI)``.

What this example computes
--------------------------
* the modal (exact) response with N = 128 modes and its error estimate (N vs 2N);
* the paper's own model, the N-pair truncated products, for N = 1..8, and its largest
  difference to the exact response ("hardly discernible for N >= 4", Sec. 3);
* the final values against the printed ones (``flexarm.paper.FINAL_VALUES``);
* the minimum contact force: lambda(t) dips below zero near t = 29 ms.

Run ``python examples/fig5_force_regulation.py`` to see the figure.
"""

import numpy as np

from flexarm import paper, static_solution
from flexarm.report import figures
from flexarm.simulate import simulate
from flexarm.simulate.scenarios import fig5

result = simulate(**fig5(), modes=128)
settled = simulate(**fig5(t_end=8.0), modes=32, estimate_error=False)

static = static_solution(1.0)
final_values = {"lambda": float(settled.lam[-1]), "vxx0": float(settled.vxx0[-1]),
                "theta": float(settled.theta[-1]), "tau": float(settled.tau[-1])}
paper_final_values = dict(paper.FINAL_VALUES)
min_contact_force = float(result.lam.min())
min_contact_time = float(result.t[np.argmin(result.lam)])

products = {n: simulate(**fig5(), method="product", modes=n, estimate_error=False) for n in range(1, 9)}
product_vs_modal = {n: {key: float(np.max(np.abs(p[key] - result[key]))) for key in ("lambda", "tau", "theta")}
                    for n, p in products.items()}

#: the simulated joint angle settles on the closed-form static value (printed: 4.439e-2 rad)
HEADLINE = {"name": "theta(8 s) [rad]", "value": final_values["theta"], "expected": static.theta, "rtol": 1e-9}


def visualize():
    """The three panels of Fig. 5 (exact modal response) with the paper's N = 1 and N = 4 products.

    The same figure function as the report's step ``fig5`` (:func:`flexarm.report.figures.fig5_figure`).
    """
    return figures.fig5_figure(result, {1: products[1], 4: products[4]}, label="exact (modal, N = 128)")


def visualize_products():
    """How far the paper's N-pair products are from the exact response, N = 1..8 (relative to full scale)."""
    keys = ("lambda", "tau", "theta")
    scale = {k: float(np.max(np.abs(result[k]))) for k in keys}
    rel = {k: {n: d[k] / scale[k] for n, d in product_vs_modal.items()} for k in keys}
    step = {k: {n: float(np.max(np.abs(products[n][k] - products[n + 1][k]))) / scale[k] for n in range(1, 8)}
            for k in keys}
    return figures.fig5_convergence_figure(rel, step, threshold=0.01, claimed_n=paper.FIG5_DISCERNIBLE_N)


if __name__ == "__main__":
    print(result)
    print("\nfinal values (t = 8 s) vs printed:")
    for key, printed in paper_final_values.items():
        print(f"  {key:<7} {final_values[key]:.6g}   paper {printed:g}")
    print(f"\nminimum contact force {min_contact_force:.4f} N at t = {min_contact_time * 1e3:.1f} ms")
    print("\nproduct (paper's model) vs exact, largest difference:")
    for n, d in product_vs_modal.items():
        print(f"  N = {n}: " + ", ".join(f"{k} {v:.2e}" for k, v in d.items()))
    from flexarm.fileio import save_figure

    save_figure(visualize(), "fig5_force_regulation.png")
    save_figure(visualize_products(), "fig5_products.png")
