r"""The integral force loop (Eqs. 28-30): exact closed-loop poles and stability degree -- the control layer.

The controller of Eq. (28) is ``u(s_hat) = (k_I l / s_hat)(y_d - y)`` in the
dimensionless Laplace variable ``s_hat = T s`` (``T = sqrt(rho l^4 / EI)``), i.e.

    u(t) = (k_I l / T) * integral of (y_d - y) dt        (physical time t)

-- the one unit convention used everywhere in flexarm: ``k_I`` is
dimensionless, poles are given as ``s_hat`` (decay rates and frequencies in
units of 1/T) and in physical units (``s = s_hat / T``, rad/s and 1/s).

The closed-loop poles ``1 + (k_I l / s_hat) G = 0`` (Eq. 29) are the zeros of
the entire characteristic function ``chi = s_hat den + k_I l num`` of a plant
``G = num/den``; they are found completely (continuation in k_I, Newton from
the high-mode asymptotics, an argument-principle count and a rectangle search),
and the stability degree is taken over all of them, infinitely many
(docs/closedloop.md).

The control layer: the closed loop of the integral force controller, its gain design, the
direct-force baseline, the implementation-error (robustness) plants and the export of truncated
models to python-control.

What it holds (each a small module of one idea)
-----------------------------------------------
==================================  ==================================================================
:mod:`~flexarm.control.regime`      ``K_PASSIVE``, ``K_MINIMUM_PHASE``, :func:`k_regime`, :func:`check_ki`
:mod:`~flexarm.control.plant`       the plant protocol, :class:`YuPlant` (G_yu, Eq. 20),
                                    :class:`TruncatedPlant`, :func:`truncated_plant` (Eqs. 25-26)
:mod:`~flexarm.control.continuation` :func:`characteristic` chi, Newton, continuation in k_I, the poles
                                    mode by mode; :class:`PoleCountError`
:mod:`~flexarm.control.poles`       :func:`closed_loop_poles` (all poles in a disc, with the count and
                                    the rectangle search), :func:`high_mode_study`
:mod:`~flexarm.control.highmodes`   the asymptotic poles of the high modes (:func:`yu_asymptotic_pole`)
                                    and the tail bound (:class:`TailBound`, :func:`yu_tail`)
:mod:`~flexarm.control.stability`   :func:`stability_degree`, :func:`stability_degrees` (many points at once,
                                    with certificates), :func:`stability_degree_grid`
:mod:`~flexarm.control.certificate` the closed-form certificate of G_yu: the argument-principle count
                                    of a lens and the proven bounds of the high modes (Rouche)
:mod:`~flexarm.control.batch`       the batched solver under :func:`stability_degrees` (rows continued
                                    in k_I, one adaptive step per point)
:mod:`~flexarm.control.locus`       :func:`gain_root_locus` (Fig. 4)
:mod:`~flexarm.control.design`      :func:`design_ki`: the stability-degree optimum of k_I
:mod:`~flexarm.control.margins`     :func:`loop_margins`: the loop gain's crossovers, phase, gain, modulus and
                                    delay margins (exact, or N-pair)
:mod:`~flexarm.control.scalar`      Brent's root finder and minimiser of one variable (the steps of
                                    scipy.optimize's ``brentq`` and bounded ``minimize_scalar``)
:mod:`~flexarm.control.baseline`    integral control of the contact force itself (G_lambda_tau, Eq. 16)
:mod:`~flexarm.control.robust`      the loop under implementation errors: hub-inertia mismatch, sensor
                                    gains, delay, structural damping (:class:`RobustPlant`)
:mod:`~flexarm.control.robustbatch` :func:`robust_stability_degrees`: many perturbed plants at once
:mod:`~flexarm.control.export`      N-mode / N-pair models as python-control objects
:mod:`~flexarm.control.armplant`    G_yu of a general arm (tip body, compliant contact, damping):
                                    :class:`ArmPlant`, :func:`arm_plant`
==================================  ==================================================================

What it may import
------------------
:mod:`flexarm.analysis` (argument-principle counting), :mod:`flexarm.model` and the shared modules.
Never :mod:`flexarm.simulate` (an independent sibling), the studies, the report or the command line
(``pyproject.toml``'s import-linter contracts).

Examples
--------
>>> from flexarm.control import closed_loop_poles
>>> cl = closed_loop_poles(0.4, 7.533, radius=100)
>>> round(cl.stability_degree.value, 6), cl.stability_degree.limited_by
(0.934363, 'mode 1')
"""

from __future__ import annotations

from .armplant import ArmPlant, arm_plant  # noqa: E402  (registers the general-arm plant with as_plant)
from .baseline import BaselineStudy, LambdaTauPlant, baseline_poles, baseline_study
from .continuation import PoleCountError, characteristic
from .design import GainDesign, design_ki
from .highmodes import TailBound, yu_asymptotic_decay, yu_asymptotic_pole, yu_tail
from .locus import GainRootLocus, gain_root_locus, output_zero_omega
from .margins import LoopMargins, loop_gain, loop_margins
from .plant import TruncatedPlant, YuPlant, truncated_plant
from .poles import ClosedLoopPoles, HighModeStudy, closed_loop_poles, high_mode_study
from .regime import K_MINIMUM_PHASE, K_PASSIVE, check_ki, k_regime
from .robust import RobustPlant, perturbed_plant, robust_poles, robust_stability_degree
from .robustbatch import robust_stability_degrees
from .stability import StabilityDegree, StabilityDegrees, stability_degree, stability_degree_grid, stability_degrees

__all__ = [
    "ArmPlant",
    "BaselineStudy",
    "ClosedLoopPoles",
    "GainDesign",
    "LambdaTauPlant",
    "RobustPlant",
    "GainRootLocus",
    "HighModeStudy",
    "K_MINIMUM_PHASE",
    "K_PASSIVE",
    "LoopMargins",
    "PoleCountError",
    "StabilityDegree",
    "TailBound",
    "TruncatedPlant",
    "YuPlant",
    "arm_plant",
    "baseline_poles",
    "baseline_study",
    "characteristic",
    "design_ki",
    "check_ki",
    "closed_loop_poles",
    "gain_root_locus",
    "high_mode_study",
    "k_regime",
    "loop_gain",
    "loop_margins",
    "output_zero_omega",
    "perturbed_plant",
    "robust_poles",
    "robust_stability_degree",
    "stability_degree",
    "stability_degree_grid",
    "stability_degrees",
    "StabilityDegrees",
    "robust_stability_degrees",
    "truncated_plant",
    "yu_asymptotic_decay",
    "yu_asymptotic_pole",
    "yu_tail",
]
