"""Real arms: the general engine against the paper's closed-form path, side by side in one run.

Targets (ratios, general / paper):

* evaluating G_yu: the general engine (model.bvp, on the paper's arm and on a real arm) within 3x of
  the paper's closed form (model.transfer) on the paper's arm; the 4 x 4 linear solve (model.bvpmatrix,
  the independent check) is listed for information;
* roots: 2000 poles of G_yu of a real arm (Wittrick-Williams-certified, model.modes) within 3x of the
  paper's bracketed pinned/force-pole families;
* closed loop: all closed-loop poles in |s_hat| <= 2000 (flexarm.control.closed_loop_poles) of a real
  arm within 3x of the paper's arm.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import best_of, report  # noqa: E402

from flexarm import PAPER_ARM, transfer_function  # noqa: E402
from flexarm.control import closed_loop_poles  # noqa: E402
from flexarm.model.bvp import arm_coefficients, boundary_functions, output_factor, output_num_den  # noqa: E402
from flexarm.model.bvpmatrix import solve_outputs  # noqa: E402
from flexarm.model.modes import eigenvalues  # noqa: E402
from flexarm.model.roots import force_pole_roots, pinned_roots  # noqa: E402

SENSOR = PAPER_ARM.replace(tip_mass=0.05, tip_inertia=2e-5, name="50 g sensor")
COMPLIANT = SENSOR.replace(contact_stiffness=5e4, name="50 g sensor, K = 5e4")


def main():
    s = 1j * np.linspace(0.5, 3000.0, 20_000) + 0.2
    G = transfer_function("y", k=0.4)
    coef = arm_coefficients(PAPER_ARM)
    Gs = transfer_function("y", k=0.4, arm=COMPLIANT)

    def general_paper():
        n, d = output_num_den(boundary_functions(coef, s), "y", "u", 0.4, output_factor("y", PAPER_ARM))
        return n / d

    np.testing.assert_allclose(general_paper(), G(s), rtol=1e-12)
    t_paper = best_of(lambda: G(s), repeat=7)
    t_gen = best_of(general_paper, repeat=7)
    t_real = best_of(lambda: Gs(s), repeat=7)
    t_mat = best_of(lambda: solve_outputs(COMPLIANT, s[:4000], k=0.4), repeat=3) * 5
    rows = [{"case": "G_yu at 20000 points: paper closed form (paper's arm)", "seconds": t_paper, "ratio": 1.0},
            {"case": "general engine, paper's arm", "seconds": t_gen, "ratio": t_gen / t_paper},
            {"case": "general engine, 50 g sensor on K = 5e4", "seconds": t_real, "ratio": t_real / t_paper},
            {"case": "4 x 4 linear solve (the check), 50 g sensor on K = 5e4", "seconds": t_mat,
             "ratio": t_mat / t_paper}]
    n = 2000
    t_pin = best_of(lambda: pinned_roots(n), repeat=7)
    t_fp = best_of(lambda: force_pole_roots(n, PAPER_ARM.epsilon), repeat=5)
    t_u = best_of(lambda: eigenvalues(COMPLIANT, n, "u"), repeat=5)
    t_h = best_of(lambda: eigenvalues(COMPLIANT, n, "hub"), repeat=5)
    rows += [{"case": f"{n} natural frequencies (tau = 0): paper's force poles", "seconds": t_fp, "ratio": 1.0},
             {"case": f"{n} natural frequencies, 50 g sensor on K = 5e4 (certified)", "seconds": t_h,
              "ratio": t_h / t_fp},
             {"case": f"{n} poles of G_yu: paper's pinned n pi", "seconds": t_pin, "ratio": 1.0},
             {"case": f"{n} poles of G_yu, 50 g sensor on K = 5e4 (certified; against the force poles)",
              "seconds": t_u, "ratio": t_u / t_fp}]
    closed_loop_poles(0.4, 7.533, radius=2000)
    t_cl = best_of(lambda: closed_loop_poles(0.4, 7.533, radius=2000), repeat=5)
    t_cl2 = best_of(lambda: closed_loop_poles(0.2, 7.533, radius=2000, arm=COMPLIANT), repeat=3)
    t_cl3 = best_of(lambda: closed_loop_poles(0.4, 7.533, radius=2000, arm=SENSOR), repeat=3)
    rows += [{"case": "closed-loop poles |s_hat| <= 2000, k_I = 7.533: paper's arm, k = 0.4", "seconds": t_cl,
              "ratio": 1.0},
             {"case": "50 g sensor on K = 5e4, k = 0.2 (stable)", "seconds": t_cl2, "ratio": t_cl2 / t_cl},
             {"case": "50 g sensor, rigid surface, k = 0.4 (tail to mode ~130)", "seconds": t_cl3,
              "ratio": t_cl3 / t_cl}]
    report("bench_realarms", rows, "targets: general engine within 3x of the paper's closed form; certified roots "
           "and closed-loop poles of a real arm within 3x of the paper-arm path")


if __name__ == "__main__":
    main()
