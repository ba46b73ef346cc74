r"""The modal engine (default): exact Mittag-Leffler residues, N modes, exact propagation.

Each u-to-output transfer function of the exact model is expanded as (``docs/derivation.md`` §5)

.. math:: G_o(\hat s) = G_o(0) + \sum_{m \ge 1} A^o_m \frac{\hat s^2}{\hat s^2 + m^4\pi^4}

with the closed-form residues of :meth:`flexarm.ExactTF.modal` (y: ``(2/l)(1 - k + k(-1)^m)``,
lambda: ``(2/l)(-1)^m``, root shear: ``-2/l``, theta: ``-2l/(EI m^2 pi^2)``, tau:
``2 eps m^2 pi^2``, w(x): ``-2 l^2 sin(m pi x/l)/(EI m^3 pi^3)``). The first N terms
define the N-mode model; it is exact at DC for every N (``G_o(0)`` is kept), and the
static tail correction (:mod:`~flexarm.simulate.engine`) restores the low-frequency
part of the terms m > N. The tail sums ``sum_{m>N} A_m/omega_m^2`` and the
feedthroughs ``G_o(0) + sum_{m<=N} A_m`` are taken in closed form (Hurwitz zeta)
where they would otherwise cancel.
"""

from __future__ import annotations

import numpy as np
from scipy.special import zeta

from ..model.arm import Arm
from ..model.transfer import deflection_tf, transfer_function
from .openloop import OUTPUT_KEYS, OpenLoopModel

__all__ = ["modal_plant"]


def _tail_alt(s: int, N: int) -> float:
    """sum_{m>N} (-1)^m / m^s."""
    z = zeta(s, N + 1)
    even = 2.0**-s * zeta(s, N // 2 + 1)
    return float(2 * even - z)


def modal_plant(arm: Arm, k: float, N: int, x=None) -> OpenLoopModel:
    """The N-mode modal open loop (exact residues) for output weight k, optionally w(x) at positions x."""
    l, EI, eps = arm.length, arm.EI, arm.epsilon
    mode = np.arange(1, N + 1)
    dc, res = {}, {}
    for key in OUTPUT_KEYS:
        tf = transfer_function(key, k=k if key == "y" else None, arm=arm)
        me = tf.modal(N)
        dc[key], res[key] = float(me.A0), np.asarray(me.A, dtype=float)
    pi2, pi4, pi6 = np.pi**2, np.pi**4, np.pi**6
    z4, z2 = float(zeta(4, N + 1)), float(zeta(2, N + 1))
    alt4 = _tail_alt(4, N)
    tail = {
        "y": (2 / l) * ((1 - k) * z4 + k * alt4) / pi4,
        "lambda": (2 / l) * alt4 / pi4,
        "shear": -(2 / l) * z4 / pi4,
        "theta": -(2 * l / EI) * float(zeta(6, N + 1)) / pi6,
        "tau": 2 * eps * z2 / pi2,
    }
    feed = {key: dc[key] + float(np.sum(res[key])) for key in ("y", "lambda", "shear")}
    feed["theta"] = (2 * l / (EI * pi2)) * z2  # G(0) + sum_{m<=N} A = -sum_{m>N} A
    feed["tau"] = 1.0 + 2 * eps * pi2 * N * (N + 1) * (2 * N + 1) / 6
    dc_w = res_w = xs = None
    if x is not None:
        dtf = deflection_tf(x, arm)
        dc_w, res_w = dtf.modal_w(N)
        xs = dtf.x
    return OpenLoopModel(arm=arm, k=float(k), mode=mode, dc=dc, residues=res, feedthrough=feed, tail=tail,
                         x=xs, dc_w=dc_w, residues_w=res_w, engine="modal")
