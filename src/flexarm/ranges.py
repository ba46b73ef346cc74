"""The valid range of every numeric parameter, and why its ends are where they are.

One table for the whole package: each :class:`~flexarm.validation.Range` below is
checked by the API function that takes the parameter (``RADIUS_RANGE.check("radius",
radius)``) and types the command-line option that sets it
(:func:`flexarm.cli._common.number_option`), so the help text, the command line and
the API refuse the same values with the same message. The ends come from what the
methods can verify (the pole finder's tail bound, the root families' limits, the FE
model's floating-point resolution, the output grid) or, for quantities the model is
linear in, from where a result could overflow; ``docs/user-guide.md`` lists them.

This module is data only (cheap to import): the cost estimates that bound time and
memory are in :mod:`flexarm.control.cost` and :mod:`flexarm.simulate.cost`.
"""

from __future__ import annotations

import math

from .validation import K_RANGE, K_RANGE_LIMIT, KI_RANGE, Range

__all__ = [
    "TRACKING_TIME_RANGE",
    "TORQUE_LIMIT_RANGE",
    "SAMPLE_RATE_RANGE",
    "NOISE_RANGE",
    "COMPUTATION_DELAY_RANGE",
    "ANGLE_RANGE",
    "ARM_GROUP_RANGE",
    "ARM_RANGES",
    "BREAKAWAY_COUNT_RANGE",
    "CHUNK_SIZE_RANGE",
    "DELAY_RANGE",
    "DT_RANGE",
    "ELEMENTS_RANGE",
    "EPSILON_RANGE",
    "EXPORT_MODES_RANGE",
    "FORCE_RANGE",
    "GAIN_RANGE",
    "INERTIA_RATIO_RANGE",
    "KI_RANGE",
    "MODES_COUNT_RANGE",
    "K_RANGE",
    "K_RANGE_LIMIT",
    "MAX_SAMPLES",
    "MODES_RANGE",
    "MOMENT_RANGE",
    "PAIRS_RANGE",
    "POINTS_RANGE",
    "PENALTY_RANGE",
    "RADIUS_RANGE",
    "RADII_RANGE",
    "RESIDUE_COUNT_RANGE",
    "ROOT_COUNT_RANGE",
    "SAMPLES_RANGE",
    "SEED_RANGE",
    "TASK_POINTS_RANGE",
    "SIM_KI_RANGE",
    "TABLE1_COUNT_RANGE",
    "REAL_ARM_RANGES",
    "TIME_SCALE_RANGE",
    "T_END_RANGE",
    "WORKERS_RANGE",
    "ZERO_PAIRS_RANGE",
    "all_ranges",
]

# -- the arm (flexarm.model.arm) ----------------------------------------------------------------------------------

_PHYSICAL = "a physical arm in SI units; the derived time scale T and hub-inertia ratio epsilon must be in range too"
#: the four physical parameters of an arm (SI units)
ARM_RANGES = {
    "rho": Range(1e-12, 1e12, unit="kg/m", why=_PHYSICAL),
    "length": Range(1e-12, 1e12, unit="m", why=_PHYSICAL),
    "EI": Range(1e-12, 1e12, unit="N m^2", why=_PHYSICAL),
    "hub_inertia": Range(1e-12, 1e12, unit="kg m^2", why=_PHYSICAL),
}
#: the tip body, the contact surface and the link's damping of a real arm (docs/real-arms.md; SI units, the
#: damping ratio zeta_1 dimensionless); each is 0 for the paper's arm, the contact stiffness inf (rigid surface)
_PHYSICAL_TIP = "a physical tip body or surface in SI units; its ratios to the beam must be in range too"
REAL_ARM_RANGES = {
    "tip_mass": Range(0.0, 1e12, unit="kg", why=_PHYSICAL_TIP),
    "tip_inertia": Range(0.0, 1e12, unit="kg m^2", why=_PHYSICAL_TIP),
    "contact_stiffness": Range(0.0, 1e15, unit="N/m", special=(math.inf,),
                               why="inf is the paper's rigid surface; finite values are a compliant one"),
    "contact_damping": Range(0.0, 1e12, unit="N s/m", why=_PHYSICAL_TIP),
    "damping": Range(0.0, 0.05, why="the Kelvin-Voigt model of the robustness study, verified for zeta_1 <= 0.05"),
}
#: the dimensionless groups of a real arm: M/(rho l), J/(rho l^3), K l^3/EI, c T/(rho l)
ARM_GROUP_RANGE = Range(0.0, 1e15, why="beyond it the beam's own terms are below the rounding of the tip's or "
                                       "the contact's in every boundary condition")
#: T = sqrt(rho l^4 / EI), the time scale of s_hat = T s
TIME_SCALE_RANGE = Range(1e-9, 1e9, unit="s", why="t/T and s T must stay representable for every time and "
                                                   "frequency the commands accept")
#: epsilon = I_h / (rho l^3), the dimensionless hub inertia (Eq. 6)
EPSILON_RANGE = Range(1e-15, 1e15, why="outside it the poles of G_lambda_tau (Eq. A4) are their epsilon -> 0 "
                                       "(pinned) or epsilon -> inf (clamped-pinned) limits to rounding, but the "
                                       "first")

# -- the closed loop (flexarm.control) ----------------------------------------------------------------------------

#: the disc |s_hat| <= radius of the listed closed-loop poles
RADIUS_RANGE = Range(1e-6, 1e8, why="the argument-principle count samples the circle |s_hat| = R: R = 1e8 holds "
                                    "~3200 modes, and below 1e-6 the circle is lost in rounding")
#: truncation orders N of the N-pair (Eq. 25) and N-mode (Eq. 26) models
PAIRS_RANGE = Range(1, 2000, integer=True, why="an N-pair model is a dense (2N+1)-state eigenproblem per gain")
#: gains of a root locus in k_I
POINTS_RANGE = Range(2, 2000, integer=True, why="one exact closed-loop solve per gain")

# -- the root families, Table 1, minimum phase, passivity (flexarm.model, flexarm.analysis) ---------------------

#: roots of one family (flexarm roots)
ROOT_COUNT_RANGE = Range(1, 10_000_000, integer=True, why="each root is bracketed in its own piece; 10^7 roots "
                                                          "reach beta ~ 3e7")
#: natural frequencies of one arm (flexarm modes): each certified by a Wittrick-Williams count, about 2 s
MODES_COUNT_RANGE = Range(1, 100_000, integer=True, why="each frequency is certified by its own Wittrick-Williams "
                                                       "count; 10^5 take about 2 s")
#: columns of Table 1
TABLE1_COUNT_RANGE = Range(1, 100_000, integer=True, why="one root family per row")
#: breakaways of the zeros of G_yu (flexarm minphase)
BREAKAWAY_COUNT_RANGE = Range(1, 100_000, integer=True, why="one double root per clamped-pinned value c_j")
#: argument-principle radii of flexarm minphase (0: none)
RADII_RANGE = Range(0, 50, integer=True, why="the contour |beta| = c_2m needs ~m^2 samples; 50 takes ~30 s")
#: residues checked by flexarm passivity
RESIDUE_COUNT_RANGE = Range(1, 10_000, integer=True, why="residues and interlacing of the first poles and zeros")
#: pole-zero pairs of the truncated Eq. (21) (flexarm rootlocus zeros)
ZERO_PAIRS_RANGE = Range(1, 60, integer=True, why="the truncated Eq. (21) is solved as a polynomial of degree N "
                                                  "(companion matrix), whose coefficients span more than floating "
                                                  "point resolves beyond ~60 pairs")

#: modes of an exported state-space model (flexarm export)
EXPORT_MODES_RANGE = Range(1, 2000, integer=True, why="a dense 2N-state matrix A; 2000 modes are 128 MB of doubles")

# -- simulations (flexarm.simulate) -------------------------------------------------------------------------------

#: the most output times of one simulation
MAX_SAMPLES = 5_000_000
#: final time [s]
T_END_RANGE = Range(1e-6, 1e6, unit="s", why=f"1 us to 11.6 days; the output grid holds at most {MAX_SAMPLES} "
                                              "samples (t_end/dt)")
#: output step [s]
DT_RANGE = Range(1e-9, 1e6, unit="s", why=f"at most {MAX_SAMPLES} samples (t_end/dt), and dt <= t_end")
#: modes (modal) or pole-zero pairs (product)
MODES_RANGE = Range(1, 10_000, integer=True, why="the closed-loop modes are found one by one; 10^4 modes "
                                                 "resolve |s_hat| up to 1e9")
#: finite elements
ELEMENTS_RANGE = Range(1, 1024, integer=True, why="a dense (4E+1)-state eigen-decomposition; beyond ~600 elements "
                                                  "the element modes above E/2 are not resolved in floating point")
#: k_I of a simulation (0: the open loop, modal and product engines)
SIM_KI_RANGE = Range(KI_RANGE.lo, KI_RANGE.hi, special=(0.0,), why="0 is the open loop (modal and product engines); "
                                                                   "otherwise as for k_I: " + KI_RANGE.why)
#: a contact force [N]: a steady start, every sample of y_d(t)
FORCE_RANGE = Range(-1e9, 1e9, unit="N", why="the loop is linear in the force; beyond 1e9 N products of the "
                                            "computation could overflow")
#: an input disturbance [N m]: every sample of d(t)
MOMENT_RANGE = Range(-1e9, 1e9, unit="N m", why="the loop is linear in the disturbance; beyond 1e9 N m products "
                                               "of the computation could overflow")
#: penalty stiffness of a rigid surface under a unilateral contact [N/m] (fem engine)
PENALTY_RANGE = Range(1.0, 1e10, unit="N/m", why="a regularised rigid surface: softer than 1 N/m is no surface; "
                                                 "stiffer than 1e10 N/m the contact mode's period falls below the "
                                                 "rounding of the guard's time steps")
#: the Fig. 6 joint-angle offset [rad]
ANGLE_RANGE = Range(-math.pi / 2, math.pi / 2, unit="rad", why="an offset of the linear beam model (the paper's "
                                                               "is -0.2 rad)")

# -- implementation errors and studies (flexarm.control.robust, flexarm.study) -----------------------------------

#: a sensor gain (g_lambda, g_shear)
GAIN_RANGE = Range(1e-3, 1e3, why="a sensor gain error; the loop gain k_I g must stay in the range of k_I")
#: (I_h - I_h_hat)/I_h
INERTIA_RATIO_RANGE = Range(-100.0, 1.0, why="the estimate I_h_hat = I_h (1 - ratio) between 0 and 101 I_h")
#: the loop delay [s]
DELAY_RANGE = Range(0.0, 10.0, unit="s", why="the exact solver verifies k_I g delay / T <= 0.5 (checked at every "
                                              "point)")
#: Monte-Carlo samples and grid points of one study
SAMPLES_RANGE = Range(1, 1_000_000, integer=True, why="the manifest and the table of points are held in memory "
                                                      "(~400 bytes a point)")
#: points per chunk
CHUNK_SIZE_RANGE = Range(1, 100_000, integer=True, why="one chunk is one task and one Parquet file")
#: workers of the local Dask cluster
WORKERS_RANGE = Range(1, 4096, integer=True, why="one process (or thread) each")
#: points per Dask task of a study (whole chunks)
TASK_POINTS_RANGE = Range(1, 10_000_000, integer=True, why="a task holds whole chunks of the study")
#: the seed of a Monte-Carlo study
SEED_RANGE = Range(0, 2**63 - 1, integer=True, why="numpy's default_rng takes a non-negative integer")

# -- a digital controller (flexarm.control.sampled, flexarm.simulate.sampled) ----------------------------------

#: the sample rate of a digital controller [Hz] (flexarm.model.sampling.MAX_SAMPLE_RATE)
SAMPLE_RATE_RANGE = Range(1e-6, 1.0e7, unit="Hz",
                          why="a period of at most 1e6 s (the longest simulated time) and at least 0.1 us (below it "
                              "a period is under the resolution of the modal engines' time step)")
#: its computation delay [s]: at most 1000 sample periods (checked with the rate)
COMPUTATION_DELAY_RANGE = Range(0.0, 1000.0, unit="s", why="the controller holds at most 1000 periods of delay, "
                                                           "checked against the sample rate")
#: the limit |u| of its command [N m]
TORQUE_LIMIT_RANGE = Range(0.0, 1e9, lo_open=True, unit="N m", why="a limit > 0 within the forces of the linear "
                                                                    "model")
#: the back-calculation tracking time [s]
TRACKING_TIME_RANGE = Range(0.0, 1e6, lo_open=True, unit="s", why="a time constant > 0 of the anti-windup loop")
#: the standard deviation of the sensor noise [N]
NOISE_RANGE = Range(0.0, 1e9, unit="N", why="Gaussian noise per sample within the forces of the linear model")


def all_ranges() -> dict:
    """Every range of this module by name (for the documentation and the tests)."""
    g = globals()
    out = {name: g[name] for name in __all__ if name.endswith("_RANGE")}
    out.update({f"ARM_RANGES[{k!r}]": v for k, v in ARM_RANGES.items()})
    return out
