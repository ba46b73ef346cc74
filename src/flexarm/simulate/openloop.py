r"""The N-mode open loop from the root moment u to every output, in partial fractions.

Both the modal engine (exact residues) and the product engine (residues of the
paper's truncated products) describe each output o as

.. math:: G_o(\hat s) = G_o(0) + \sum_{m=1}^{N} A^o_m \frac{\hat s^2}{\hat s^2 + \omega_m^2},
          \qquad \omega_m = m^2 \pi^2 \ \text{(a real arm: its own } \omega_m),

with the same poles and different residues; this container holds them. The sums are
always evaluated term by term: ``G_o(0) + sum A^o_m`` diverges as N grows for y,
lambda and the root shear, so it is used only as the (N-dependent) feedthrough of
an input disturbance, never as a state-space D matrix of the loop.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.arm import Arm

__all__ = ["OUTPUT_KEYS", "OpenLoopModel"]

#: outputs with a transfer function from u (dimensionless s_hat); "w" is the deflection on a grid
OUTPUT_KEYS = ("y", "lambda", "shear", "theta", "tau")


@dataclass(frozen=True, eq=False)
class OpenLoopModel:
    """Partial-fraction data of the u-to-output transfer functions for N modes.

    Attributes
    ----------
    arm : Arm
    k : float
        Output weight of Eq. (18).
    mode : int ndarray (N,)
        Mode numbers 1..N (poles ``s_hat = +-j m^2 pi^2``).
    dc : dict
        ``G_o(0)`` per output key (:data:`OUTPUT_KEYS`).
    residues : dict
        ``A^o_m`` (N,) per output key.
    feedthrough : dict
        ``G_o(0) + sum_{m<=N} A^o_m`` (the N-mode model's value at infinity).
    tail : dict
        ``sum_{m>N} A^o_m / omega_m^2`` per output (the static tail correction
        ``o += tail * d^2u/dt_hat^2``); zeros when no correction applies.
    x : ndarray or None
        Positions [m] of the deflection outputs.
    dc_w, residues_w : ndarray or None
        ``w(x)/u`` at DC (nx,) and its residues (nx, N).
    engine : str
        "modal" or "product".
    omega_values : ndarray or None
        The open-loop frequencies of a real arm (None: ``m^2 pi^2``, the paper's).
    tail_modes : tuple or None
        ``(omega, b)`` of the modes N+1..2N of a real arm (``b = l A^y``), for the start-up of the tail
        correction (None: the paper's closed forms).
    """

    arm: Arm
    k: float
    mode: np.ndarray
    dc: dict
    residues: dict
    feedthrough: dict
    tail: dict
    x: np.ndarray | None = None
    dc_w: np.ndarray | None = None
    residues_w: np.ndarray | None = None
    engine: str = "modal"
    notes: list = field(default_factory=list)
    omega_values: np.ndarray | None = None
    tail_modes: tuple | None = None

    @property
    def N(self) -> int:
        return int(self.mode.size)

    @property
    def omega(self) -> np.ndarray:
        if self.omega_values is not None:
            return self.omega_values
        return self.mode.astype(float) ** 2 * np.pi**2

    def kb(self, ki: float) -> np.ndarray:
        """``k_I b_m`` with ``b_m = l A^y_m`` (the gains of the secular equation)."""
        return ki * self.arm.length * self.residues["y"]

    def __call__(self, key: str, shat):
        """The N-mode transfer function of one output at complex ``s_hat`` (term by term)."""
        s2 = np.asarray(shat, dtype=complex)[..., None] ** 2
        return self.dc[key] + np.sum(self.residues[key] * s2 / (s2 + self.omega**2), axis=-1)
