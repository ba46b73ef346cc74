r"""High modes of the integral force loop on G_yu: asymptotic closed-loop poles and tail bounds.

With ``s_hat = j beta^2``, ``beta = n pi + eta``, dividing the characteristic
function chi (:func:`flexarm.control.poles.characteristic`) by sinh(beta) leaves, up to
``O(e^{-2 n pi})``,
``2j sin eta + (k_I/beta) [(1-k)(sin eta + cos eta) + k (-1)^n] = 0``, whose
series in ``1/B``, ``B = n pi``, gives (docs/closedloop.md Sec. 4)

.. math::

    \hat s_n = jB^2 - K c_n - \frac{jK^2(1-k)c_n}{2B}
    + \frac{K^3 c_n q_n/24 + jK^2c_n^2/4}{B^2} + O(B^{-3}),

``K = k_I``, ``c_n = 1 - k + k(-1)^n``, ``q_n = 5k^2 + (k^2 - k)(-1)^n - 8k + 4 > 0``.
The decay rates tend to ``k_I (1 - 2k)`` (odd n) and ``k_I`` (even n) **from
below** (for k < 1/2), so the infimum over all modes is attained at a finite
mode; for ``k > 1/2`` the odd modes tend to the growth rate ``k_I (2k - 1)``
from below (infimum not attained).

This module holds the formulas and the :class:`TailBound` they give for all
modes ``n >= n_from``; :class:`flexarm.control.plant.YuPlant` offers them as
``mode_guess`` and ``tail`` (the optional methods of the plant protocol), and
:func:`flexarm.control.poles.high_mode_study` compares them with the exact poles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "TAIL_NMAX",
    "TailBound",
    "yu_asymptotic_decay",
    "yu_asymptotic_pole",
    "yu_mode_constants",
    "yu_tail",
    "yu_tail_modes_needed",
]

#: the largest mode index solved exactly before the tail bound takes over
TAIL_NMAX = 1_000_000


@dataclass(frozen=True)
class TailBound:
    """Infimum of the decay rates of all modes ``n >= n_from`` (from asymptotics).

    Attributes
    ----------
    infimum : float
        A lower bound (``attained``) or the exact infimum (a limit, not attained).
    attained : bool
        False when the infimum is a limit approached from above by infinitely
        many poles (then no pole has exactly this decay rate).
    limits : dict
        The limits of the decay rate per mode family.
    note : str
    """

    infimum: float
    attained: bool
    limits: dict
    note: str = ""


def yu_mode_constants(n, k):
    """``(c_n, q_n)``: ``c_n = 1 - k + k(-1)^n`` and ``q_n = 5k^2 + (k^2 - k)(-1)^n - 8k + 4``."""
    sig = (-1.0) ** np.asarray(n, dtype=float)
    c = 1.0 - k + k * sig
    q = 5.0 * k * k + (k * k - k) * sig - 8.0 * k + 4.0
    return c, q


def yu_asymptotic_pole(n, k: float, ki: float):
    r"""Two-term asymptotic closed-loop pole of mode n of G_yu (high modes).

    ``s_n = jB^2 - K c - jK^2(1-k)c/(2B) + (K^3 c q / 24 + jK^2 c^2/4)/B^2``,
    ``B = n pi``; error ``O(K^3 B^{-3})`` (docs/closedloop.md).
    """
    n = np.asarray(n, dtype=float)
    B = n * np.pi
    c, q = yu_mode_constants(n, k)
    K = float(ki)
    return 1j * B * B - K * c - 1j * K * K * (1.0 - k) * c / (2.0 * B) + (K**3 * c * q / 24.0
                                                                            + 1j * K * K * c * c / 4.0) / (B * B)


def yu_asymptotic_decay(n, k: float, ki: float):
    """Asymptotic decay rate ``K c - K^3 c q/(24 B^2) + K^3 (1-k) c^2/(2 B^3)`` of mode n."""
    n = np.asarray(n, dtype=float)
    B = n * np.pi
    c, q = yu_mode_constants(n, k)
    K = float(ki)
    return K * c - K**3 * c * q / (24.0 * B * B) + K**3 * (1.0 - k) * c * c / (2.0 * B**3)


def yu_tail(k: float, ki: float, n_from: int) -> TailBound:
    """:class:`TailBound` of G_yu for modes ``n >= n_from`` (asymptotic formula, margin 2x on the correction)."""
    K = float(ki)
    out_inf, attained, limits, notes = math.inf, True, {}, []
    for parity, n0 in (("odd", n_from if n_from % 2 else n_from + 1), ("even", n_from if n_from % 2 == 0
                                                                     else n_from + 1)):
        c, q = yu_mode_constants(n0, k)
        c, q = float(c), float(q)
        limits[parity] = K * c
        B = n0 * math.pi
        corr = K**3 * abs(c) * q / (24.0 * B * B)
        if B < 3.0 * K:  # the expansion in K/B is not yet valid: no bound
            corr = math.inf
        if c > 0:  # from below, increasing: the tail's values are >= the first one's lower bound
            val = K * c - 2.0 * corr
            notes.append(f"{parity} modes: decay -> {K * c:.6g} from below")
        elif c < 0:  # from above: infimum is the limit, not attained
            val = K * c
            notes.append(f"{parity} modes: decay -> {K * c:.6g} (< 0) from above, not attained")
            if val < out_inf:
                attained = False
        else:
            val = 0.0
            notes.append(f"{parity} modes: cancelled (k = 1/2), on the imaginary axis")
        if val < out_inf:
            out_inf = val
            if c < 0:
                attained = False
            else:
                attained = True
    return TailBound(out_inf, attained, limits, "; ".join(notes))


def yu_tail_modes_needed(k: float, ki: float, best: float) -> int:
    """Smallest n_max beyond which the asymptotic tail bound of G_yu exceeds ``best`` (at most :data:`TAIL_NMAX`)."""
    K = float(ki)
    n = 3.0 * K / math.pi
    for sig in (-1.0, 1.0):
        c = 1.0 - k + k * sig
        q = 5.0 * k**2 + (k**2 - k) * sig - 8.0 * k + 4.0
        if c > 0 and K * c > best:
            n = max(n, math.sqrt(K**3 * c * q / (12.0 * (K * c - best))) / math.pi)
        elif c > 0:
            n = math.inf
    return int(min(math.ceil(n) + 2, TAIL_NMAX))
