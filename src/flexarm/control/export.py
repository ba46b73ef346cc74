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
"""

from __future__ import annotations

import numpy as np

from ..model.arm import PAPER_ARM, Arm
from ..validation import InputError
from .plant import TruncatedPlant, truncated_plant
from .regime import check_ki

__all__ = ["integral_controller", "require_control", "statespace", "to_statespace", "to_transfer_function",
           "transfer_function_model"]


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
