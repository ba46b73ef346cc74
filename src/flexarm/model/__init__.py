"""The model layer: the arm and the exact mathematics of Eqs. (1)-(25).

What it holds
-------------
:mod:`~flexarm.model.arm`
    :class:`Arm` (validated physical parameters, TOML arm files), the paper's arm :data:`PAPER_ARM`.
:mod:`~flexarm.model.special`
    Scaled, overflow-free evaluation of the entire functions P, Q, R, S, C of beta.
:mod:`~flexarm.model.roots`
    Complete root families (output zeros, force zeros, clamped-pinned, pinned, force poles).
:mod:`~flexarm.model.transfer`
    Exact transfer functions from u (closed form, N-pair product, modal expansion).
:mod:`~flexarm.model.static`
    The closed-form static solution.
:mod:`~flexarm.model.tables`
    Table 1: the output zeros at the printed k, each entry held against the printed value.

What it may import
------------------
Only the shared modules :mod:`flexarm.validation` and :mod:`flexarm.paper` (the printed values it
compares with), and numpy/scipy. Nothing of the layers above (analysis, control, simulate, study,
report, cli); the import-linter contracts in ``pyproject.toml`` enforce it.
"""

from .arm import PAPER_ARM, Arm, load_arm
from .roots import (
    FAMILIES,
    RootSet,
    clamped_pinned_roots,
    find_roots,
    force_pole_roots,
    force_zero_roots,
    output_zero_roots,
    output_zero_roots_many,
    pinned_roots,
)
from .static import StaticSolution, static_solution
from .tables import Table1, table1
from .transfer import (
    OUTPUTS,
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
    "ModalExpansion",
    "OUTPUTS",
    "PAPER_ARM",
    "RootSet",
    "StaticSolution",
    "Table1",
    "clamped_pinned_roots",
    "deflection_tf",
    "find_roots",
    "force_pole_roots",
    "force_zero_roots",
    "load_arm",
    "output_zero_roots",
    "output_zero_roots_many",
    "pinned_roots",
    "static_solution",
    "table1",
    "transfer_function",
]
