"""Numbers as printed in Liu & Lin (2013), kept as data to compare against.

Nothing here is computed. Every value is quoted with the place it is printed;
:mod:`flexarm.table1`, the tests and the report hold the computed values
against these, and report disagreements with their size.

Reference: L. Y. Liu and H. C. Lin, "Passivity-based integral control and
stability analysis of a constrained single-link flexible arm", Transactions
of the CSME 37(3), 2013, pp. 673-684 (copy in ``../shared/paper/``).
"""

from __future__ import annotations

import math

__all__ = [
    "A0",
    "ARM",
    "BASELINE_INSTABILITY",
    "BREAKAWAYS_6PAIR",
    "CLOSED_LOOP_STABLE",
    "EQ21",
    "EQ27",
    "FIG2_PAIRS",
    "FIG5_DISCERNIBLE_N",
    "FIG6_DELTA_THETA",
    "FIG6_DISTURBANCE_RELATION",
    "FINAL_VALUES",
    "FIRST_DOUBLE_ROOT",
    "G_LAMBDA_TAU_RHP_ZEROS",
    "K_I",
    "KI_STABLE_RANGE",
    "K_SIM",
    "MINIMUM_PHASE_K_MAX",
    "PASSIVE_K_SUP",
    "ROOT_INTERVALS",
    "STABLE_FOR_ALL_KI",
    "TABLE1",
    "TABLE1_DECIMALS",
]

#: Sec. 3: rho [kg/m], l [m], EI [N m^2], I_h [kg m^2]
ARM = {"rho": 0.307, "length": 0.85, "EI": 5.425, "hub_inertia": 0.01}

#: Table 1: beta_n(k) printed as omega_alpha_n = beta^2 with beta to 3 decimals, n = 1..6
TABLE1 = {
    -math.inf: [0.0, 6.283, 7.853, 12.566, 14.137, 18.850],
    -1000.0: [0.394, 6.282, 7.854, 12.565, 14.138, 18.849],
    -100.0: [0.699, 6.273, 7.863, 12.557, 14.147, 18.840],
    -10.0: [1.222, 6.196, 7.941, 12.479, 14.224, 18.762],
    -1.0: [1.918, 5.858, 8.278, 12.142, 14.561, 18.426],
    -0.7: [2.010, 5.792, 8.344, 12.076, 14.627, 18.360],
    -0.5: [2.085, 5.735, 8.401, 12.019, 14.685, 18.302],
    -0.3: [2.176, 5.661, 8.475, 11.945, 14.759, 18.228],
    0.0: [2.365, 5.498, 8.639, 11.781, 14.923, 18.064],
    0.3: [2.686, 5.193, 8.947, 11.473, 15.230, 17.756],
    0.5: [3.142, 4.730, 9.425, 10.996, 15.708, 17.279],
    0.592: [3.927, 3.927, 10.141, 10.305, 15.935, 17.148],
}
TABLE1_DECIMALS = 3

#: Sec. 2.2 and Fig. 2 caption: "the root locus of Eq. (21) ... based on a 6 pole-zero pair approximation"
FIG2_PAIRS = 6

#: Sec. 2.2, Eq. (21) as printed (the zeros of G_yu are its roots; delta stands for s_hat)
EQ21 = "k/(1-k) * prod_n [1 + 4 s_hat^2/omega_2n^2] / prod_m [1 - s_hat^2/omega_2m^2] = -1"

#: Sec. 2.2: breakaway points of the 6-pole-zero-pair root locus of Eq. (21): (s_hat/j, k)
#: (the third k is printed "0861")
BREAKAWAYS_6PAIR = [(15.449, 0.592), (105.826, 0.631), (285.327, 0.861)]

#: Sec. 2.2: "the smallest real positive double roots beta = 3.921 (s_hat = +-15.372j) occur when k = 0.592"
FIRST_DOUBLE_ROOT = {"beta": 3.921, "s_hat": 15.372, "k": 0.592}

#: Sec. 2.2: "minimum phase iff -inf < k <= 0.592"; Sec. 4 (Conclusions): "A necessary and sufficient condition
#: for the new transfer function to be a minimum phase ... This minimum phase condition is ... independent on the
#: physical parameters of the flexible link"
MINIMUM_PHASE_K_MAX = 0.592

#: Sec. 2.2, after Eq. (24): "there must exist one and only one s_hat = +-j omega_alpha_n(k) (i) with
#: -inf < k < 0.5 in every interval 0 < beta < pi for n = 1, and (n - 1/2) pi < beta < n pi for n >= 2, (ii) with
#: 0.5 < k <= 0.592 in every interval n pi < beta <= (n + 1/4) pi for n odd, and (n - 3/4) pi <= beta < (n - 1/2) pi
#: for n even". Each bracket is (lower, upper) as an offset from n, in units of pi, with which ends are closed.
ROOT_INTERVALS = {
    "i": {"k": (-math.inf, 0.5), "k_closed": (False, False),
          "n=1": {"bracket": (-1.0, 0.0), "closed": (False, False)},
          "n>=2": {"bracket": (-0.5, 0.0), "closed": (False, False)}},
    "ii": {"k": (0.5, 0.592), "k_closed": (False, True),
           "odd": {"bracket": (0.0, 0.25), "closed": (False, True)},
           "even": {"bracket": (-0.75, -0.5), "closed": (True, False)}},
}

#: Sec. 2.3, Eq. (26): "It is easy to show that A_0 = 1/l"
A0 = "1/l"

#: Sec. 2.3, Eq. (27) as printed: the residues of G_yu/s_hat in the N-pair product form
EQ27 = ("A_i = -(A_0/omega_ai^2) prod_n (n^2 pi^2/omega_an)^2 prod_n (omega_an^2 - i^4 pi^4) "
        "/ prod_{n != i} (n^4 pi^4 - i^4 pi^4)")

#: Sec. 2.3: "G_yu/s_hat is a passive transfer function for -inf < k < 0.5"
PASSIVE_K_SUP = 0.5

#: Sec. 2.1, after Eq. (17): "it is found that G_lambda_tau(s_hat) has infinitely many zeros in Re(s_hat) > 0.
#: Thus, G_lambda_tau(s_hat) is a non-minimum phase"
G_LAMBDA_TAU_RHP_ZEROS = "G_lambda_tau has infinitely many zeros in Re(s_hat) > 0 (non-minimum phase)"

#: Abstract: "The sequential challenge is the problem such a non-minimum phase that is the cause of system
#: instability"; Sec. 2.1, after Eq. (17): "the existence of non-minimum phase zeros imposes fundamental
#: limitations in the achievable performance of the closed-loop system" (the reason for the output redefinition)
BASELINE_INSTABILITY = "the non-minimum phase of G_lambda_tau is the cause of closed-loop instability"

#: Sec. 2.4, after Eq. (30): "It can be easily verified (see Fig. 4) using a simple root locus plot that the
#: I-control suffices to stabilize the closed-loop system for all 0 < k_I < inf" (Fig. 4 caption: "Effects of
#: passive integral control: 0 <= k_I < inf")
STABLE_FOR_ALL_KI = "the I-control stabilizes the closed loop for all 0 < k_I < inf"
KI_STABLE_RANGE = (0.0, math.inf)

#: Sec. 1 (Introduction): "the globally stable infinite-dimensional closed loop system can be achieved";
#: Sec. 4 (Conclusions): "the passive integral controller can stabilize the infinite-dimensional closed loop system"
CLOSED_LOOP_STABLE = "the passive integral controller makes the infinite-dimensional closed loop (globally) stable"

#: Sec. 3: output weight and integral gain of the simulations
K_SIM = 0.4
K_I = 7.533

#: Sec. 3, after Eq. (31): limits for y_d = 1 - exp(-10 t)
FINAL_VALUES = {"lambda": 1.0, "vxx0": 0.157, "theta": 4.439e-2, "tau": 0.85}

#: Sec. 3: "The simulation results, shown in Fig. 5, is found hardly discernible since N >= 4" (N pole-zero pairs
#: of the truncated products, Eq. 25)
FIG5_DISCERNIBLE_N = 4

#: Sec. 3: Fig. 6 disturbance, theta(0) - 4.439e-2 = -0.2 rad
FIG6_DELTA_THETA = -0.2

#: Sec. 3: "the Laplace transform of Eqs. (5) and (19) yield I_h [s^2 Delta theta(s) - s Delta theta(0) -
#: Delta theta_dot(0)] = u(s)", why "the initial joint angular displacement ... can be regarded as a disturbance
#: entering the plant as shown in Fig. 3"
FIG6_DISTURBANCE_RELATION = "I_h [s^2 Delta theta(s) - s Delta theta(0) - Delta theta_dot(0)] = u(s)"
