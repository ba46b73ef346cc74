"""The analysis layer: properties of the exact open-loop transfer functions.

What it holds
-------------
:mod:`~flexarm.analysis.contour`
    Adaptive argument-principle winding numbers on circles and rectangles (zero counting).
:mod:`~flexarm.analysis.minphase`
    Zeros of G_yu in the complex plane: breakaways, the exact minimum-phase set of k, Fig. 2.
:mod:`~flexarm.analysis.passivity`
    Positive realness of G_yu/s_hat: residues, interlacing, Eq. (27).
:mod:`~flexarm.analysis.certify`
    Rigorous ball-arithmetic (arb) enclosures of roots, breakaways and the minimum-phase bound.
:mod:`~flexarm.analysis.realarms`
    Minimum phase and passivity of a real arm (tip mass, rotary inertia, compliant contact): the exact
    sets of k, certified by the argument principle and the residues at the certified poles.

What it may import
------------------
:mod:`flexarm.model` and the shared modules (:mod:`flexarm.validation`, :mod:`flexarm.paper`). Never the
closed loop, the simulations, the studies, the report or the command line (``pyproject.toml``'s
import-linter contracts).
"""

from .contour import ContourError, Winding, circle, rectangle, winding_number
from .minphase import is_minimum_phase, minimum_phase_analysis, zeros_root_locus
from .passivity import PassivityResult, passivity
from .realarms import MinimumPhaseSet, PassivityInterval, minimum_phase_set, minimum_phase_verdict, passivity_interval

__all__ = [
    "ContourError",
    "MinimumPhaseSet",
    "PassivityInterval",
    "PassivityResult",
    "Winding",
    "circle",
    "is_minimum_phase",
    "minimum_phase_analysis",
    "minimum_phase_set",
    "minimum_phase_verdict",
    "passivity",
    "passivity_interval",
    "rectangle",
    "winding_number",
    "zeros_root_locus",
]
