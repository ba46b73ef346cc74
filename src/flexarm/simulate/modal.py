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

A real arm (``not arm.uses_paper_model``; undamped) has its own frequencies ``omega_m`` (the certified
eigenvalues of :mod:`flexarm.model.modes`) and residues ``A^o_m = 2 num_o(p_m)/(p_m den'(p_m))``
(:mod:`flexarm.model.bvp`); the tail sums ``sum_{m>N} A_m/omega_m^2 = dG/d(s^2)(0) - sum_{m<=N}``
come from the exact derivative at 0 (a Cauchy integral on a small circle). Damping is the FE
engine's (the modes of a damped arm are not the undamped ones).
"""

from __future__ import annotations

import numpy as np
from scipy.special import zeta

from ..model.arm import Arm
from ..model.bvp import arm_coefficients, boundary_functions, output_factor, output_num_den
from ..model.transfer import deflection_tf, transfer_function
from ..validation import InputError
from .openloop import OUTPUT_KEYS, OpenLoopModel

__all__ = ["modal_plant"]


def _tail_alt(s: int, N: int) -> float:
    """sum_{m>N} (-1)^m / m^s."""
    z = zeta(s, N + 1)
    even = 2.0**-s * zeta(s, N // 2 + 1)
    return float(2 * even - z)


def modal_plant(arm: Arm, k: float, N: int, x=None) -> OpenLoopModel:
    """The N-mode modal open loop (exact residues) for output weight k, optionally w(x) at positions x."""
    if not arm.uses_paper_model:
        return general_modal_plant(arm, k, N, x)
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


def _slope_at_zero(arm: Arm, key: str, k: float, radius: float) -> float:
    """``dG/d(s_hat^2)`` at 0 of output ``key``: a Cauchy integral on ``|s_hat^2| = radius`` (64 points)."""
    th = 2.0 * np.pi * (np.arange(64) + 0.5) / 64
    w2 = radius * np.exp(1j * th)
    s = np.sqrt(w2)
    bf = boundary_functions(arm_coefficients(arm), s)
    num, den = output_num_den(bf, key, "u", k if key == "y" else None, output_factor(key, arm))
    G = num / den
    return float(np.mean(G * np.exp(-1j * th)).real / radius)


def general_modal_plant(arm: Arm, k: float, N: int, x=None) -> OpenLoopModel:
    """The N-mode modal open loop of a real (undamped) arm: certified poles, exact residues, exact tails."""
    if arm.damping or (arm.contact_damping and not arm.rigid_contact):
        raise InputError("the modal engine uses the undamped arm's modes; for contact or structural damping use "
                         "method 'fem'")
    if arm.contact_stiffness == 0:
        raise InputError("contact_stiffness must be > 0 for the force loop (the tip is free without a contact spring)")
    if x is not None:
        raise InputError("v(x, t) of a real arm (a tip body or a compliant contact): use method 'fem'")
    from ..model.modes import eigenvalues

    beta = eigenvalues(arm, 2 * N, "u").beta
    w = beta**2
    p = 1j * w
    bf = boundary_functions(arm_coefficients(arm), p, derivative=True)
    dc, res, tail, feed, full = {}, {}, {}, {}, {}
    radius = 0.25 * float(w[0]) ** 2
    for key in OUTPUT_KEYS:
        kk = k if key == "y" else None
        num, _, _, dden = output_num_den(bf, key, "u", kk, output_factor(key, arm), derivative=True)
        A = (2.0 * num / (p * dden)).real
        full[key] = A
        res[key] = A[:N]
        dc[key] = float(transfer_function(key, k=kk, arm=arm).dcgain())
        tail[key] = _slope_at_zero(arm, key, k, radius) - float(np.sum(A[:N] / w[:N] ** 2))
        feed[key] = dc[key] + float(np.sum(A[:N]))
    tail_modes = (w[N:2 * N], arm.length * full["y"][N:2 * N])
    return OpenLoopModel(arm=arm, k=float(k), mode=np.arange(1, N + 1), dc=dc, residues=res, feedthrough=feed,
                         tail=tail, engine="modal", omega_values=w[:N], tail_modes=tail_modes,
                         notes=["real arm: certified undamped modes (Wittrick-Williams), exact residues"])
