"""flexarm: exact analysis, design and simulation of force control for a
constrained single-link flexible arm (Liu & Lin, Trans. CSME 37(3), 2013).

The public API::

    from flexarm import PAPER_ARM, Arm, load_arm
    from flexarm import G_yu, transfer_function, output_zero_roots, table1
"""

from .arm import PAPER_ARM, Arm, load_arm
from .minphase import is_minimum_phase, minimum_phase_analysis, zeros_root_locus
from .passivity import passivity
from .roots import (
    FAMILIES,
    RootSet,
    clamped_pinned_roots,
    find_roots,
    force_pole_roots,
    force_zero_roots,
    output_zero_roots,
    pinned_roots,
)
from .static import StaticSolution, static_solution
from .tables import Table1, table1
from .transfer import (
    ExactTF,
    G_lambda_tau,
    G_lambda_u,
    G_shear_u,
    G_tau_u,
    G_theta_u,
    G_yu,
    ModalExpansion,
    deflection_tf,
    transfer_function,
)
from .validation import InputError

__version__ = "0.1.0"

__all__ = [
    "Arm",
    "ExactTF",
    "FAMILIES",
    "G_lambda_tau",
    "G_lambda_u",
    "G_shear_u",
    "G_tau_u",
    "G_theta_u",
    "G_yu",
    "InputError",
    "ModalExpansion",
    "PAPER_ARM",
    "RootSet",
    "StaticSolution",
    "Table1",
    "__version__",
    "clamped_pinned_roots",
    "deflection_tf",
    "force_pole_roots",
    "force_zero_roots",
    "is_minimum_phase",
    "minimum_phase_analysis",
    "passivity",
    "zeros_root_locus",
    "load_arm",
    "output_zero_roots",
    "pinned_roots",
    "find_roots",
    "static_solution",
    "table1",
    "transfer_function",
]
