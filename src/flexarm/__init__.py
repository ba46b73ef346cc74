"""flexarm: exact analysis, design and simulation of force control for a
constrained single-link flexible arm (Liu & Lin, Trans. CSME 37(3), 2013).

The package is a stack of layers (``docs/architecture.md``), each a subpackage that imports
only from the layers below it: :mod:`flexarm.model` -> :mod:`flexarm.analysis` ->
:mod:`flexarm.control` and :mod:`flexarm.simulate` -> :mod:`flexarm.study` ->
:mod:`flexarm.report` -> :mod:`flexarm.cli`. This top package re-exports the model and the
analyses::

    from flexarm import PAPER_ARM, Arm, load_arm
    from flexarm import G_yu, transfer_function, output_zero_roots, table1
    from flexarm import minimum_phase_analysis, passivity

and the layers export their own (``from flexarm.control import closed_loop_poles, design_ki``,
``from flexarm.simulate import simulate``, ``from flexarm.study import run_study``).
"""

from ._version import __version__
from .analysis import is_minimum_phase, minimum_phase_analysis, passivity, zeros_root_locus
from .model import (
    FAMILIES,
    PAPER_ARM,
    Arm,
    ExactTF,
    G_lambda_tau,
    G_lambda_u,
    G_shear_u,
    G_tau_u,
    G_theta_u,
    G_yu,
    ModalExpansion,
    RootSet,
    StaticSolution,
    Table1,
    clamped_pinned_roots,
    deflection_tf,
    find_roots,
    force_pole_roots,
    force_zero_roots,
    load_arm,
    output_zero_roots,
    pinned_roots,
    static_solution,
    table1,
    transfer_function,
)
from .validation import InputError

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
