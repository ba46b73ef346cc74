"""FE engine: exact propagation vs scipy's stiff ODE solver on the same FE closed loop.

Case: Fig. 5 (paper's arm, k = 0.4, k_I = 7.533, y_d = 1 - exp(-10 t), 0..2 s,
output every 1 ms). Peer: ``scipy.integrate.solve_ivp(method="Radau")`` on the
identical linear system ``X' = A X + B r(t)`` (same matrices, same
piecewise-linear inputs) at rtol = 1e-8, atol = 1e-10. The reported
difference is max |lambda_flexarm - lambda_peer| [N].
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

sys.path.insert(0, str(Path(__file__).parent))
from _common import best_of, report  # noqa: E402

from flexarm import PAPER_ARM  # noqa: E402
from flexarm.simulate.fem import assemble, closed_loop_matrices, simulate_fem  # noqa: E402

K, KI = 0.4, 7.533


def peer(E, t, yd):
    arm = PAPER_ARM
    sys_ = closed_loop_matrices(assemble(E), K, KI, 0.0, arm.epsilon)
    A, B, C, D = sys_["A"], sys_["B"], sys_["C"], sys_["D"]
    ff = arm.EI / arm.length**2
    tb = t / arm.T
    r_d = yd / ff

    def rhs(s, x):
        return A @ x + B[:, 0] * np.interp(s, tb, r_d)

    sol = solve_ivp(rhs, (0.0, tb[-1]), np.zeros(A.shape[0]), method="Radau", t_eval=tb, rtol=1e-8, atol=1e-10,
                    jac=A)
    i = sys_["names"].index("lambda")
    return (C[i] @ sol.y + D[i, 0] * r_d) * ff


def main():
    t = np.linspace(0.0, 2.0, 2001)
    yd = 1 - np.exp(-10 * t)
    rows = []
    for E in (8, 16, 32):
        run = lambda E=E: simulate_fem(PAPER_ARM, K, KI, t, yd, elements=E, estimate_error=False)  # noqa: E731
        run()
        t_flex = best_of(run, repeat=5)
        lam = run()["lambda"]
        out = {}

        def run_peer(E=E, out=out):
            out["lam"] = peer(E, t, yd)

        t_peer = best_of(run_peer, repeat=1)
        rows.append({"elements": E, "flexarm_s": t_flex, "radau_s": t_peer, "ratio": t_peer / t_flex,
                     "max_diff_lambda_N": float(np.max(np.abs(lam - out["lam"])))})
    t_fine = np.linspace(0.0, 2.0, 20001)
    run = lambda: simulate_fem(PAPER_ARM, K, KI, t_fine, 1 - np.exp(-10 * t_fine), elements=64)  # noqa: E731
    rows.append({"elements": "64 (+32, 16 for the error estimate), 10 kHz output", "flexarm_s": best_of(run, 2),
                 "radau_s": float("nan"), "ratio": float("nan"), "max_diff_lambda_N": float("nan")})
    report("bench_fem", rows, notes="Same FE closed loop; the peer is scipy Radau (rtol 1e-8). Single-thread BLAS "
                                   "recommended (OPENBLAS_NUM_THREADS=1) on shared machines.")


if __name__ == "__main__":
    main()
