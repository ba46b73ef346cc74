"""The regimes of the integral force loop's two parameters: the output weight k and the gain k_I.

* G_yu (Eq. 20) is minimum phase iff ``k <= 2 - sqrt 2`` (:data:`K_MINIMUM_PHASE`;
  ``docs/derivation.md`` Sec. 7): for every larger k its zeros leave the
  imaginary axis, infinitely many into Re s > 0.
* G_yu / s_hat is passive (positive real) iff ``k <= 1/2`` (:data:`K_PASSIVE`; derivation Sec. 5,
  :mod:`flexarm.analysis.passivity`): the odd residues ``A_i = (2/l)(1 - 2k)`` change sign at 1/2. Every
  ``k_I > 0`` makes the loop exponentially stable iff ``k < 1/2``; at ``k = 1/2`` the odd modes stay
  on the imaginary axis (stability degree 0).
* The integral gain ``k_I`` of Eq. (28) is dimensionless and must be > 0
  (:func:`check_ki`).

:func:`k_regime` turns k into the verdict and the warning that
:func:`flexarm.control.closed_loop_poles`, ``flexarm design-ki`` and the
command line print outside the passive set.
"""

from __future__ import annotations

import math

from ..validation import KI_RANGE, check_k

__all__ = ["K_MINIMUM_PHASE", "K_PASSIVE", "check_ki", "k_regime"]

#: G_yu is minimum phase iff k <= 2 - sqrt(2) (docs/derivation.md, Sec. 7)
K_MINIMUM_PHASE = 2.0 - math.sqrt(2.0)
#: the edge of the passive set: G_yu / s_hat is passive iff k <= 1/2 (all residues A_i > 0 iff k < 1/2;
#: the odd ones vanish at k = 1/2; derivation Sec. 5, flexarm.analysis.passivity)
K_PASSIVE = 0.5


def check_ki(ki) -> float:
    """The integral gain k_I of Eq. (28): a number in :data:`flexarm.validation.KI_RANGE` (``[1e-6, 1e6]``)."""
    return KI_RANGE.check("k_I", ki)


def k_regime(k: float) -> tuple[bool, bool, str | None]:
    """``(minimum_phase, passive, warning)`` for the output weight k.

    G_yu is minimum phase iff ``k <= 2 - sqrt 2`` (its zeros leave the
    imaginary axis for every larger k, infinitely many into Re s > 0); G_yu/s
    is passive iff ``k <= 1/2`` (odd residues ``A_i = (2/l)(1 - 2k)``, as
    :func:`flexarm.analysis.passivity.passivity`). ``k = 1/2`` is passive but gets a
    warning: the loop is not exponentially stable there.

    Examples
    --------
    >>> k_regime(0.4)
    (True, True, None)
    >>> k_regime(0.55)[:2]
    (True, False)
    >>> k_regime(0.5)[:2]
    (True, True)
    """
    k = check_k(k)
    mp = k <= K_MINIMUM_PHASE
    passive = k <= K_PASSIVE
    if not mp:
        msg = (f"k = {k:g} is outside the minimum-phase set k <= 2 - sqrt(2) = {K_MINIMUM_PHASE:.6f}: "
               "G_yu has infinitely many zeros in Re s > 0, and G_yu/s is not passive (odd residues "
               f"(2/l)(1 - 2k) < 0), so the loop is unstable for every k_I > 0")
    elif not passive:
        msg = (f"k = {k:g} is outside the passive set k <= 1/2: the odd residues (2/l)(1 - 2k) of G_yu/s are "
               "negative, so the odd high modes move into Re s > 0 (growth rate -> k_I (2k - 1)) for every k_I > 0")
    elif k == K_PASSIVE:
        msg = ("k = 1/2 is the edge of the passive set: the odd residues vanish, the odd pinned modes "
               "s_hat = j n^2 pi^2 cancel and stay on the imaginary axis (no exponential stability)")
    else:
        msg = None
    return mp, passive, msg
