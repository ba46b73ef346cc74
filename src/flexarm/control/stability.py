"""The stability degree ``-sup Re p`` over all (infinitely many) closed-loop poles, exactly.

The integrator and the low modes are solved exactly (:mod:`flexarm.control.continuation`),
then the high modes by Newton from the asymptotic guess up to a mode ``n_max``
beyond which the plant's asymptotic :class:`flexarm.control.highmodes.TailBound` is
larger than the minimum found (so the infimum is attained below ``n_max``), or,
when the decay rates approach their limit from above (k > 1/2), the limit
itself (docs/closedloop.md Sec. 4). :func:`stability_degrees` gives the same numbers for many
points at once, with their certificate (:mod:`flexarm.control.batch`, :mod:`flexarm.control.certificate`),
and :func:`stability_degree_grid` on a (k, k_I) grid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..display import TableDisplay
from ..model.arm import PAPER_ARM, Arm
from ..validation import check_k
from .continuation import mode_poles, solve_modes
from .highmodes import TAIL_NMAX, TailBound, yu_tail
from .plant import TruncatedPlant, YuPlant, as_plant
from .regime import check_ki

__all__ = ["StabilityDegree", "StabilityDegrees", "stability_degree", "stability_degree_grid", "stability_degrees"]


@dataclass(frozen=True)
class StabilityDegree(TableDisplay):
    """``-sup Re`` over all (infinitely many) closed-loop poles.

    Attributes
    ----------
    value : float
        In units of 1/T (``s_hat``); positive for an exponentially stable loop.
    per_second : float
        ``value / T`` [1/s].
    attained : bool
        Whether some pole has exactly this decay rate (False when it is the
        limit of the high modes approached from above).
    limited_by : str
        ``"integrator"``, ``"mode n"`` or ``"high-mode limit"``.
    modes_computed : int
        Modes solved exactly (the rest bounded by the asymptotic tail).
    tail : TailBound or None
    """

    value: float
    per_second: float
    attained: bool
    limited_by: str
    modes_computed: int
    tail: TailBound | None = None

    def _display_table(self):
        return ("Stability degree -sup Re p over all closed-loop poles", ["1/T", "1/s", "limited by", "attained"],
                [[self.value, self.per_second, self.limited_by, self.attained]])

    def to_dict(self) -> dict:
        d = {"value": self.value, "per_second": self.per_second, "attained": self.attained,
             "limited_by": self.limited_by, "modes_computed": self.modes_computed}
        if self.tail is not None:
            d["tail"] = {"infimum": self.tail.infimum, "attained": self.tail.attained, "limits": self.tail.limits,
                         "note": self.tail.note}
        return d


def stability_degree(plant_or_k, ki: float, *, arm: Arm = PAPER_ARM, poles=None) -> StabilityDegree:
    """Stability degree ``-sup Re p`` over ALL closed-loop poles (exact, infinitely many).

    The integrator and low modes are solved exactly (continuation), then the
    high modes by Newton from the asymptotic guess up to a mode ``n_max``
    beyond which the plant's asymptotic :class:`TailBound` is larger than the
    minimum found (so the infimum is attained below ``n_max``), or, when the
    decay rates approach their limit from above (k > 1/2), the limit itself.

    Parameters
    ----------
    plant_or_k : float or plant
        The output weight k (plant G_yu) or an object of the plant protocol
        (:mod:`flexarm.control.plant`).
    ki : float
        Integral gain (> 0), Eq. (28).
    arm : Arm
        Used when ``plant_or_k`` is k.
    poles : (ndarray, ndarray), optional
        ``(poles, labels)`` already computed (Im >= 0; label 0 the integrator,
        n mode n, as :func:`flexarm.control.continuation.mode_poles` returns them): the minimum
        over these, then the modes beyond ``max(labels)`` and the tail as usual.

    Examples
    --------
    >>> sd = stability_degree(0.4, 7.533)
    >>> round(sd.value, 6), sd.limited_by
    (0.934363, 'mode 1')
    """
    plant = as_plant(plant_or_k, arm)
    ki = check_ki(ki)
    T = getattr(getattr(plant, "arm", arm), "T", arm.T)
    n_base = plant.mode_count(max(200.0, 4.0 * ki * ki))
    n_base = max(n_base, 2)
    if isinstance(plant, TruncatedPlant):
        ev = plant.closed_loop_poles(ki)
        i = int(np.argmax(ev.real))
        return StabilityDegree(float(-ev.real[i]), float(-ev.real[i] / T), True,
                               "truncated model pole", plant.size, None)
    if poles is None:
        p_known, labels, _ = mode_poles(plant, ki, n_base)
    else:
        p_known, labels = poles
        n_base = int(max(np.max(labels), 1))
    decay = -p_known.real
    i = int(np.argmin(decay))
    best, who = float(decay[i]), ("integrator" if labels[i] == 0 else f"mode {int(labels[i])}")
    nmax = int(np.max(labels)) if labels.size else 0
    tail = None
    attained = True
    if hasattr(plant, "tail"):
        while True:
            tail = plant.tail(ki, nmax + 1)
            if tail.infimum >= best or not tail.attained or nmax >= TAIL_NMAX:
                break
            need = plant.tail_modes_needed(ki, best) if hasattr(plant, "tail_modes_needed") else 4 * nmax
            top = int(min(max(need, 2 * nmax), TAIL_NMAX, getattr(plant, "max_modes", TAIL_NMAX)))
            for lo in range(nmax + 1, top + 1, 50_000):  # chunks keep the memory small
                new = np.arange(lo, min(lo + 50_000, top + 1))
                p, _, _ = solve_modes(plant, ki, new)
                d = -p.real
                j = int(np.argmin(d))
                if d[j] < best:
                    best, who = float(d[j]), f"mode {int(new[j])}"
            nmax = top
        if tail.infimum < best:
            best, who, attained = tail.infimum, "high-mode limit", tail.attained
            if tail.attained:
                who = f"tail bound beyond mode {nmax} (lower bound)"
    return StabilityDegree(best, best / T, attained, who, nmax, tail)


@dataclass(frozen=True)
class StabilityDegrees:
    """Exact stability degrees of G_yu at many points, with their certificates (:func:`stability_degrees`).

    Attributes
    ----------
    k, ki : ndarray
        The points.
    value, per_second : ndarray
        ``-sup Re p`` over all closed-loop poles (1/T and 1/s): the numbers of :func:`stability_degree`.
    attained : ndarray of bool
    limited_by : list of str
    modes_computed : ndarray of int
    certificate : dict of ndarray
        Per point (:mod:`flexarm.control.certificate`): ``lens_modes`` n_c and ``lens_count`` (the roots
        found in the lens, ``2 n_c + 1`` when complete), ``tail_from`` and ``tail_bound`` (a proven lower
        bound of the decay of every mode from ``tail_from`` on), ``lower_bound`` (proven lower bound of
        the stability degree from the roots found and the tail bound) and ``certified`` (the count holds
        and ``lower_bound >= value - 1e-12 max(1, k_I)``: no pole is missed or slower). False where the
        value is a limit that is not attained (k > 1/2: then ``lower_bound <= value`` brackets it) and for
        points solved one by one.
    solved_alone : ndarray of bool
        Points the batch could not finish, solved by :func:`stability_degree` (no certificate).
    T : ndarray
        The time scale of each point's arm [s].
    """

    k: np.ndarray
    ki: np.ndarray
    value: np.ndarray
    per_second: np.ndarray
    attained: np.ndarray
    limited_by: list
    modes_computed: np.ndarray
    certificate: dict
    solved_alone: np.ndarray
    T: np.ndarray

    def __len__(self) -> int:
        return int(self.value.size)

    def __getitem__(self, i: int) -> StabilityDegree:
        """The :class:`StabilityDegree` of point i (with the tail bound of :func:`stability_degree`)."""
        n = int(self.modes_computed[i])
        tail = yu_tail(float(self.k[i]), float(self.ki[i]), n + 1)
        return StabilityDegree(float(self.value[i]), float(self.per_second[i]), bool(self.attained[i]),
                               self.limited_by[i], n, tail)

    def to_dict(self) -> dict:
        return {"k": self.k, "ki": self.ki, "value": self.value, "per_second": self.per_second,
                "attained": self.attained, "limited_by": list(self.limited_by),
                "modes_computed": self.modes_computed, "certificate": dict(self.certificate),
                "solved_alone": self.solved_alone}


def stability_degrees(k, ki, *, arm: Arm = PAPER_ARM, length=None, T=None, certify: bool = True,
                      group=None) -> StabilityDegrees:
    """Exact stability degrees of G_yu (Eq. 20) at the points ``(k[i], ki[i])``, all at once.

    The numbers of :func:`stability_degree` point by point (to rounding, 1e-15 in the tests), about
    as fast per point as the eigenvalues of a 20-mode truncated model (benchmarks/bench_sweep.py):
    points of one k are continued in k_I from their neighbour, every array operation works on all
    points (:mod:`flexarm.control.batch`). Each point carries its certificate (:class:`StabilityDegrees`).

    Parameters
    ----------
    k, ki : array_like
        Output weights (< 1) and integral gains (> 0), broadcast together.
    arm : Arm
        The arm (the poles in s_hat do not depend on it; ``per_second`` does).
    length, T : array_like, optional
        Per-point arm length [m] and time scale [s] instead of the arm's (studies over arms).
    certify : bool
        Compute the certificates (a little extra time; otherwise ``certified`` is False).
    group : array_like, optional
        Per point: continue only between points of one group (their numbers then do not depend on
        the other groups, to the bit).
    """
    from .batch import yu_stability_degrees

    kk, kis = np.broadcast_arrays(np.atleast_1d(np.asarray(k, dtype=float)), np.atleast_1d(np.asarray(ki,
                                                                                                        dtype=float)))
    kk, kis = _check_k_array(kk.ravel()), _check_ki_array(kis.ravel())
    ln = np.broadcast_to(np.asarray(arm.length if length is None else length, dtype=float), kk.shape)
    Ts = np.broadcast_to(np.asarray(arm.T if T is None else T, dtype=float), kk.shape)
    b = yu_stability_degrees(kk, kis, ln, certify=certify, group=group)
    value, attained = b.value.copy(), b.attained.copy()
    limited = [b.limited_by(i) for i in range(kk.size)]
    nmax = b.modes_computed.copy()
    alone = b.failed.copy()
    for i in np.flatnonzero(alone):  # the batch could not finish these: solve them one by one
        a = arm if length is None else Arm(arm.rho, float(ln[i]), arm.EI, arm.hub_inertia, name=arm.name)
        sd = stability_degree(YuPlant(float(kk[i]), a), float(kis[i]), arm=a)
        value[i], attained[i], limited[i], nmax[i] = sd.value, sd.attained, sd.limited_by, sd.modes_computed
    cert = {name: getattr(b, name).copy() for name in ("lens_modes", "lens_count", "tail_from", "tail_bound",
                                                        "lower_bound", "certified")}
    cert["certified"] &= ~alone
    return StabilityDegrees(kk, kis, value, value / Ts, attained, limited, nmax, cert, alone, np.array(Ts))


def _check_k_array(k):
    """``check_k`` on every element (its error for the first bad one)."""
    bad = ~(np.isfinite(k) & (k < 1.0))
    if np.any(bad):
        check_k(float(k[np.argmax(bad)]))
    return np.array(k, dtype=float)


def _check_ki_array(ki):
    """``check_ki`` on every element (its error for the first bad one)."""
    bad = ~(np.isfinite(ki) & (ki > 0.0))
    if np.any(bad):
        check_ki(float(ki[np.argmax(bad)]))
    return np.array(ki, dtype=float)


def stability_degree_grid(k_values, ki_values, *, arm: Arm = PAPER_ARM) -> np.ndarray:
    """Exact stability degrees on a (k, k_I) grid, shape ``(len(k_values), len(ki_values))``.

    The same numbers as :func:`stability_degree` point by point, computed together by
    :func:`stability_degrees` (each row of fixed k continued in k_I from its neighbour).
    """
    ks = np.array([check_k(v) for v in np.atleast_1d(k_values)], dtype=float)
    kis = np.array([check_ki(v) for v in np.atleast_1d(ki_values)], dtype=float)
    K, KI = np.meshgrid(ks, kis, indexing="ij")
    return stability_degrees(K.ravel(), KI.ravel(), arm=arm, certify=False).value.reshape(K.shape)
