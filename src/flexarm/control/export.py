r"""Truncated models as python-control objects (optional extra ``control``).

Both truncations of G_yu (Eq. 20) are finite modal models
``G_N = A0 + sum_{i<=N} A_i s^2/(s^2 + w_i^2)``
(:func:`flexarm.control.plant.truncated_plant`): ``kind="pairs"`` is the N-pair
product of Eq. (25), ``kind="modes"`` the N-term Mittag-Leffler series of
Eq. (26). With the states ``x_i = w_i q_i``, ``v_i = q_i'`` (``q_i'' = -w_i^2
q_i + u``) the realisation is

    x_i' = w_i v_i,  v_i' = -w_i x_i + u,   y = D u - sum_i A_i w_i x_i,   D = A0 + sum A_i,

in dimensionless time (``s_hat``) or, with ``time="physical"``, in seconds
(``A / T``, ``B / T``: ``s = s_hat / T``). python-control is imported only
when one of these functions is called; without it they raise
:class:`ImportError` saying how to install it.

The controller of Eq. (28) is :func:`integral_controller` (``k_I l / s_hat``,
or ``k_I l / (T s)`` in physical time), so ``control.feedback(C * G, 1)`` is
the closed loop of Eq. (29).

:func:`modal_statespace` gives the same realisation as plain numpy matrices for
any output of the arm (G_yu, or lambda, the root shear, theta, tau over u) without
python-control: an :class:`ExportedModel`, which ``flexarm export`` writes as a
MATLAB ``.mat`` file (variables ``A, B, C, D``), a numpy ``.npz`` or JSON.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.arm import PAPER_ARM, Arm
from ..ranges import EXPORT_MODES_RANGE
from ..validation import InputError
from .plant import TruncatedPlant, truncated_plant
from .regime import check_ki

__all__ = ["EXPORT_OUTPUTS", "ExportedModel", "integral_controller", "modal_statespace", "require_control",
           "statespace", "to_statespace", "to_transfer_function", "transfer_function_model"]

#: the outputs of the arm a model can be exported for (input u, the root moment of Eq. 19)
EXPORT_OUTPUTS = ("y", "lambda", "shear", "theta", "tau")
_OUTPUT_UNITS = {"y": "N per N m", "lambda": "N per N m", "shear": "N per N m", "theta": "rad per N m",
                 "tau": "N m per N m"}


def require_control():
    """Import python-control or raise a one-line :class:`ImportError` with the fix."""
    try:
        import control
    except ImportError as e:  # pragma: no cover - exercised only without the extra
        raise ImportError("python-control is needed for flexarm.control.export: pip install 'flexarm[control]' "
                          "(or pip install control)") from e
    return control


def _name(text: str) -> str:
    """python-control system names may not contain '.'."""
    return text.replace(".", "p").replace("-", "m")


def _check_time(time):
    if time not in ("dimensionless", "physical"):
        raise InputError(f"time must be 'dimensionless' or 'physical', got {time!r}")


def statespace(plant: TruncatedPlant):
    """(A, B, C, D) numpy matrices of a :class:`TruncatedPlant` in dimensionless time."""
    n = plant.size
    A = np.zeros((2 * n, 2 * n))
    idx = np.arange(n)
    A[2 * idx, 2 * idx + 1] = plant.omega
    A[2 * idx + 1, 2 * idx] = -plant.omega
    B = np.zeros((2 * n, 1))
    B[2 * idx + 1, 0] = 1.0
    C = np.zeros((1, 2 * n))
    C[0, 2 * idx] = -plant.A * plant.omega
    D = np.array([[plant.feedthrough]])
    return A, B, C, D


def to_statespace(k: float, count: int, *, kind: str = "pairs", time: str = "dimensionless",
                  arm: Arm = PAPER_ARM):
    """N-pair (Eq. 25) or N-mode (Eq. 26) truncation of G_yu as a python-control ``StateSpace``.

    Examples
    --------
    >>> sys = to_statespace(0.4, 2)                       # doctest: +SKIP
    >>> control.dcgain(sys) * 0.85                         # doctest: +SKIP
    1.0
    """
    _check_time(time)
    control = require_control()
    plant = truncated_plant(k, count, kind=kind, arm=arm)
    A, B, C, D = statespace(plant)
    if time == "physical":
        A, B = A / arm.T, B / arm.T
    sys = control.ss(A, B, C, D, name=_name(f"G_yu_k{k:g}_{count}{kind}"), inputs="u", outputs="y")
    return sys


def to_transfer_function(k: float, count: int, *, kind: str = "pairs", time: str = "dimensionless",
                         arm: Arm = PAPER_ARM):
    """The same truncation as a python-control ``TransferFunction`` (polynomial form; keep N modest).

    Built from the product of the exact zero and pole factors (``pairs``) or
    from the state-space form (``modes``).
    """
    _check_time(time)
    control = require_control()
    if kind == "pairs":
        from ..model.transfer import G_yu

        tf = G_yu(k, arm)
        z = np.real(tf.zero_z(count))
        w2 = (np.arange(1, count + 1) * np.pi) ** 4
        num = np.array([1.0])
        den = np.array([1.0])
        for zi, pi in zip(z, w2, strict=True):
            num = np.polymul(num, [1.0 / zi, 0.0, 1.0])
            den = np.polymul(den, [1.0 / pi, 0.0, 1.0])
        num = num / arm.length
        if time == "physical":  # s_hat = T s: coefficient of s^m gets T^m
            deg = len(num) - 1
            num = num * arm.T ** np.arange(deg, -1, -1)
            den = den * arm.T ** np.arange(deg, -1, -1)
        return control.tf(num, den, name=_name(f"G_yu_k{k:g}_{count}pairs"), inputs="u", outputs="y")
    return control.ss2tf(to_statespace(k, count, kind=kind, time=time, arm=arm))


def transfer_function_model(*args, **kwargs):
    """Alias of :func:`to_transfer_function`."""
    return to_transfer_function(*args, **kwargs)


def integral_controller(ki: float, *, time: str = "dimensionless", arm: Arm = PAPER_ARM):
    """Eq. (28): ``C = k_I l / s_hat`` (or ``k_I l / (T s)`` in physical time) as a ``TransferFunction``."""
    _check_time(time)
    control = require_control()
    ki = check_ki(ki)
    g = ki * arm.length
    den = [1.0, 0.0] if time == "dimensionless" else [arm.T, 0.0]
    return control.tf([g], den, name=_name(f"integral_kI{ki:g}"), inputs="e", outputs="u")


@dataclass(frozen=True)
class ExportedModel:
    """A truncated modal model ``x' = A x + B u, y = C x + D u`` of one output of the arm, as numpy matrices.

    Attributes
    ----------
    A, B, C, D : ndarray
        ``(2N, 2N)``, ``(2N, 1)``, ``(1, 2N)``, ``(1, 1)``; states ``x_i = w_i q_i``, ``v_i = q_i'``.
    output : str
        One of :data:`EXPORT_OUTPUTS` (input u, the root moment of Eq. 19, in N m).
    time : str
        ``"physical"`` (seconds: the poles are ``+-j w_i / T`` rad/s) or ``"dimensionless"`` (``s_hat = T s``).
    T : float
        The arm's time scale [s].
    omega : ndarray
        The modes' dimensionless frequencies ``w_i`` (``(i pi)^2``).
    info : dict
        k, the kind of truncation, the arm, the units.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    output: str
    time: str
    T: float
    omega: np.ndarray
    info: dict = field(default_factory=dict)

    @property
    def poles(self) -> np.ndarray:
        """The poles ``+-j w_i`` (divided by T in physical time), upper half first, as computed from A."""
        return np.linalg.eigvals(self.A)

    def matrices(self) -> dict:
        return {"A": self.A, "B": self.B, "C": self.C, "D": self.D}

    def metadata(self) -> dict:
        """Everything but the matrices: what the model is, its units and time base."""
        return {"output": self.output, "input": "u", "time": self.time,
                "time_unit": "s" if self.time == "physical" else "T (s_hat = T s)", "T": self.T,
                "states": int(self.A.shape[0]), "modes": int(self.omega.size), **self.info}

    def to_dict(self) -> dict:
        return {**self.metadata(), **{k: v.tolist() for k, v in self.matrices().items()},
                "omega": self.omega.tolist()}


def modal_statespace(output: str = "y", count: int = 6, *, k: float | None = None, kind: str = "modes",
                     time: str = "physical", arm: Arm = PAPER_ARM) -> ExportedModel:
    """The N-mode (Eq. 26) state-space model of an output of the arm over u; for y also the N-pair one (Eq. 25).

    ``G_N = A0 + sum_{i<=N} A_i s^2/(s^2 + w_i^2)`` with the exact residues ``A_i`` of
    :meth:`flexarm.model.transfer.ExactTF.modal`, realised as in :func:`statespace`; in physical time
    (default) ``A`` and ``B`` are divided by T, so the poles are ``+-j (i pi)^2 / T`` rad/s.

    Examples
    --------
    >>> m = modal_statespace("y", 2, k=0.4)
    >>> m.A.shape, round(float(m.D[0, 0] - m.C[0] @ np.linalg.solve(m.A, m.B)[:, 0]), 6)   # DC gain 1/l
    ((4, 4), 1.176471)
    """
    if output not in EXPORT_OUTPUTS:
        raise InputError(f"output must be one of {', '.join(EXPORT_OUTPUTS)}, got {output!r}", "output")
    _check_time(time)
    count = EXPORT_MODES_RANGE.check("count", count)
    if kind not in ("modes", "pairs"):
        raise InputError(f"kind must be 'modes' or 'pairs', got {kind!r}", "kind")
    if output == "y":
        if k is None:
            raise InputError("the output y needs the output weight k (Eq. 18)", "k")
        plant = truncated_plant(k, count, kind=kind, arm=arm)
    else:
        if kind != "modes":
            raise InputError(f"the N-pair product (Eq. 25) is G_yu's; export {output} with kind 'modes'", "kind")
        from ..model.transfer import transfer_function

        m = transfer_function(output, arm=arm).modal(count)
        plant = TruncatedPlant(float(m.A0), np.asarray(m.A, float), np.asarray(m.omega, float), arm.length,
                               "modes", f"{count}-mode truncation of {output}/u")
    A, B, C, D = statespace(plant)
    if time == "physical":
        A, B = A / arm.T, B / arm.T
    info = {"k": k if output == "y" else None, "kind": kind, "units": _OUTPUT_UNITS[output],
            "arm": {"rho": arm.rho, "length": arm.length, "EI": arm.EI, "hub_inertia": arm.hub_inertia,
                    "name": arm.name},
            "model": plant.describe(), "realisation": "x_i = w_i q_i, v_i = q_i', q_i'' = -w_i^2 q_i + u, "
                                                      "y = D u - sum A_i w_i x_i (A, B divided by T in seconds)"}
    return ExportedModel(A, B, C, D, output, time, arm.T, np.asarray(plant.omega, float), info)
