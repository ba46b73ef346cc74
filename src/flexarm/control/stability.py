"""The stability degree ``-sup Re p`` over all (infinitely many) closed-loop poles, exactly.

The integrator and the low modes are solved exactly (:mod:`flexarm.control.continuation`),
then the high modes by Newton from the asymptotic guess up to a mode ``n_max``
beyond which the plant's asymptotic :class:`flexarm.control.highmodes.TailBound` is
larger than the minimum found (so the infimum is attained below ``n_max``), or,
when the decay rates approach their limit from above (k > 1/2), the limit
itself (docs/closedloop.md Sec. 4). :func:`stability_degree_grid` gives the
same numbers on a (k, k_I) grid, faster.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..display import TableDisplay
from ..model.arm import PAPER_ARM, Arm
from ..validation import check_k
from .continuation import classify_modes, continuation, mode_guesses, mode_poles, newton, solve_modes
from .highmodes import TAIL_NMAX, TailBound
from .plant import TruncatedPlant, YuPlant, as_plant
from .regime import check_ki

__all__ = ["StabilityDegree", "stability_degree", "stability_degree_grid"]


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


def stability_degree_grid(k_values, ki_values, *, arm: Arm = PAPER_ARM) -> np.ndarray:
    """Exact stability degrees on a (k, k_I) grid, shape ``(len(k_values), len(ki_values))``.

    The same numbers as :func:`stability_degree` point by point, computed
    faster: along each row (fixed k, increasing k_I) the low modes that need
    continuation are continued from the previous gain, not from k_I = 0; the
    high modes are solved by Newton from the asymptotic guess as usual.
    """
    ks = [check_k(v) for v in np.atleast_1d(k_values)]
    kis = np.array([check_ki(v) for v in np.atleast_1d(ki_values)], dtype=float)
    out = np.empty((len(ks), kis.size))
    order = np.argsort(kis)
    for i, k in enumerate(ks):
        plant = YuPlant(k, arm)
        prev_k, track, track_lab, upper = 0.0, np.array([0j]), np.array([0]), {}
        for j in order:
            ki = float(kis[j])
            n_base = max(plant.mode_count(max(200.0, 4.0 * ki * ki)), 2)
            n = np.arange(1, n_base + 1)
            p_open, gap, easy = classify_modes(plant, ki, n)
            e = np.flatnonzero(easy)
            pe = np.zeros(0, complex)
            if e.size:
                g = mode_guesses(plant, n[e], ki)
                pe, conv = newton(plant, ki, g, maxstep=0.1 * gap[e])
                bad = ~conv | (np.abs(pe - g) > 0.2 * gap[e])
                easy[e[bad]] = False
                e, pe = e[~bad], pe[~bad]
            hard_lab = n[~easy]
            new = np.array([m for m in hard_lab if m not in set(track_lab.tolist())], dtype=int)
            starts, labs = [track], [track_lab]
            if new.size:  # newly hard modes: their root at the previous gain (Newton from the guess there)
                if prev_k == 0.0:
                    q = plant.poles(new)
                else:
                    q = np.array([upper[m] if m in upper else np.nan for m in new], dtype=complex)
                    miss = ~np.isfinite(q)
                    if np.any(miss):
                        q[miss], _, _ = solve_modes(plant, prev_k, new[miss])
                starts += [q, np.conj(q)]
                labs += [new, new]
            starts = np.concatenate(starts)
            labs = np.concatenate(labs)
            scale = np.where(labs == 0, abs(p_open[0]), gap[np.maximum(labs, 1) - 1])
            track, _ = continuation(plant, ki, starts, scale, k0=prev_k)
            track_lab = labs
            up = track.imag >= 0
            poles = np.concatenate([track[up], pe])
            labels = np.concatenate([labs[up], n[e]])
            upper = {int(m): p for m, p in zip(labels, poles, strict=True) if m > 0}
            out[i, j] = stability_degree(plant, ki, arm=arm, poles=(poles, labels)).value
            prev_k = ki
    return out
