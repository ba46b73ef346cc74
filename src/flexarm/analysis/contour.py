"""Argument-principle zero counting on closed contours.

The number of zeros (minus poles) of an analytic ``f`` inside a closed contour
is its winding number ``(1/2 pi) Delta arg f``. Functions in ``flexarm`` are
evaluated in scaled form (multiplied by a positive factor), which leaves the
argument unchanged, so scaled values can be passed as they are.

:func:`winding_number` samples the contour adaptively: every segment whose
argument increment exceeds ``max_step`` (default pi/8) is bisected until all
increments are small, so the unwrapped argument cannot skip a turn unless
``f`` varies on a scale finer than the sampling -- the minimum ``|f|`` (relative
to its typical size) is returned so that callers can tell when the contour
passes too close to a zero. :func:`rectangle_windings` does the same for many functions on many
rectangles at once (the refinement of every contour in one array).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ContourError", "Winding", "circle", "rectangle", "rectangle_windings", "winding_number"]


class ContourError(RuntimeError):
    """The contour passes through (or too close to) a zero or a singularity."""


@dataclass(frozen=True)
class Winding:
    """Result of :func:`winding_number`."""

    count: int  #: the winding number (zeros minus poles inside)
    raw: float  #: the unrounded total argument change / 2 pi
    points: int  #: samples used
    min_rel_abs: float  #: min |f| / median |f| on the contour
    max_step: float  #: largest argument increment between samples (rad)


def circle(center: complex, radius: float):
    """Parametrisation t in [0, 1] -> center + radius e^{2 pi i t} (counter-clockwise)."""
    return lambda t: center + radius * np.exp(2j * np.pi * np.asarray(t, dtype=float))


def rectangle(x0: float, x1: float, y0: float, y1: float):
    """Parametrisation t in [0, 1] -> the boundary of ``[x0, x1] x [y0, y1]`` (counter-clockwise from ``x0 + j y0``).

    Each side takes a quarter of t, at uniform speed.
    """
    corners = np.array([x0 + 1j * y0, x1 + 1j * y0, x1 + 1j * y1, x0 + 1j * y1, x0 + 1j * y0])

    def path(t):
        t = np.asarray(t, dtype=float) * 4.0
        i = np.minimum(np.floor(t).astype(int), 3)
        f = t - i
        return corners[i] + f * (corners[i + 1] - corners[i])

    return path


def winding_number(f, path, *, t0: float = 0.0, t1: float = 1.0, n0: int = 512, max_step: float = np.pi / 8,
                   max_points: int = 4_000_000, offset: float = 0.0, with_derivative: bool = False) -> Winding:
    """Winding number of ``f(path(t))`` for t from t0 to t1 (a closed contour).

    Parameters
    ----------
    f : callable
        Vectorised; returns complex values with the argument of the analytic
        function (scaled forms are fine). Must not be zero or non-finite.
        With ``with_derivative=True`` it returns ``(f, f')`` (same scaling) and
        a segment is also bisected while it is longer than a quarter of the
        local distance-to-zero estimate ``|f/f'|`` at either end: then two
        zeros closer together than the sampling next to the contour (a
        near-double root) cannot hide their joint turn inside one segment.
    path : callable
        Vectorised t -> z with ``path(t0) == path(t1)`` (or an open arc whose
        argument change is to be measured; then ``raw`` is the change / 2 pi).
    offset : float
        Subtracted from the total argument change before dividing by 2 pi
        (e.g. the argument change of a known factor such as beta on an arc).

    Raises
    ------
    ContourError
        If f vanishes or is not finite on the contour, or the refinement does
        not settle within ``max_points`` samples (move the contour).
    """
    def evaluate(tt):
        z = path(tt)
        if with_derivative:
            val, der = f(z)
            with np.errstate(divide="ignore", invalid="ignore"):
                dist = np.abs(np.asarray(val, dtype=complex)) / np.abs(np.asarray(der, dtype=complex))
            return z, np.asarray(val, dtype=complex), dist
        return z, np.asarray(f(z), dtype=complex), None

    t = np.linspace(t0, t1, n0 + 1)
    z, v, dist = evaluate(t)
    for _ in range(80):
        if not np.all(np.isfinite(v)) or np.any(v == 0):
            raise ContourError("f is zero or not finite on the contour; move the contour off the zero/pole")
        d = np.angle(v[1:] / v[:-1])
        refine = np.abs(d) > max_step
        if dist is not None:
            refine |= np.abs(z[1:] - z[:-1]) > 0.25 * np.minimum(dist[1:], dist[:-1])
        big = np.flatnonzero(refine)
        if big.size == 0:
            break
        if t.size + big.size > max_points:
            raise ContourError(f"argument refinement exceeded {max_points} points; the contour passes very close "
                               "to a zero or pole -- try a slightly different contour")
        tm = 0.5 * (t[big] + t[big + 1])
        zm, vm, dm = evaluate(tm)
        t = np.insert(t, big + 1, tm)
        z = np.insert(z, big + 1, zm)
        v = np.insert(v, big + 1, vm)
        if dist is not None:
            dist = np.insert(dist, big + 1, dm)
    else:  # pragma: no cover
        raise ContourError("argument refinement did not converge")
    d = np.angle(v[1:] / v[:-1])
    raw = (np.sum(d) - offset) / (2 * np.pi)
    a = np.abs(v)
    return Winding(int(np.rint(raw)), float(raw), int(t.size), float(a.min() / np.median(a)), float(np.max(np.abs(d))))


def rectangle_windings(f, boxes, *, n0: int = 512, max_step: float = np.pi / 8,
                       max_points: int = 4_000_000) -> tuple[np.ndarray, np.ndarray]:
    """Winding numbers of ``f_r`` on the boundary of ``boxes[r] = (x0, x1, y0, y1)``, all rectangles at once.

    Each contour is sampled and refined as :func:`winding_number` (with ``with_derivative=True``) refines
    :func:`rectangle` of its box: ``n0 + 1`` uniform samples, then every segment whose argument increment
    exceeds ``max_step`` or which is longer than a quarter of the distance-to-zero estimate ``|f/f'|`` at
    either end is bisected, until none is; only the evaluations are shared.

    Parameters
    ----------
    f : callable
        ``f(r, z) -> (f, f')``: the values at the points ``z`` of the contours ``r`` (arrays of the same shape).
    boxes : array_like, shape (R, 4)

    Returns
    -------
    count : ndarray of int
        The winding number of each contour (-1 where ``failed``).
    failed : ndarray of bool
        Where :func:`winding_number` raises :class:`ContourError` (f zero or not finite on the contour, or the
        refinement beyond ``max_points`` samples).
    """
    boxes = np.asarray(boxes, dtype=float).reshape(-1, 4)
    R = boxes.shape[0]
    x0, x1, y0, y1 = boxes.T
    corners = np.stack([x0 + 1j * y0, x1 + 1j * y0, x1 + 1j * y1, x0 + 1j * y1, x0 + 1j * y0], axis=1)

    def evaluate(own, tt):
        u = tt * 4.0
        i = np.minimum(np.floor(u).astype(int), 3)
        z = corners[own, i] + (u - i) * (corners[own, i + 1] - corners[own, i])
        val, der = f(own, z)
        val = np.asarray(val, dtype=complex)
        with np.errstate(divide="ignore", invalid="ignore"):
            dist = np.abs(val) / np.abs(np.asarray(der, dtype=complex))
        return z, val, dist

    failed = np.zeros(R, bool)
    own = np.repeat(np.arange(R), n0 + 1)
    t = np.tile(np.linspace(0.0, 1.0, n0 + 1), R)
    z, v, dist = evaluate(own, t)
    size = np.full(R, n0 + 1, np.int64)
    for _ in range(80):
        failed[own[~np.isfinite(v) | (v == 0)]] = True
        seg = (own[1:] == own[:-1]) & ~failed[own[:-1]]
        with np.errstate(divide="ignore", invalid="ignore"):
            d = np.angle(v[1:] / v[:-1])
        refine = seg & ((np.abs(d) > max_step) | (np.abs(z[1:] - z[:-1]) > 0.25 * np.minimum(dist[1:], dist[:-1])))
        big = np.flatnonzero(refine)
        if big.size == 0:
            break
        over = size + np.bincount(own[big], minlength=R) > max_points
        if np.any(over):
            failed |= over
            big = big[~over[own[big]]]
            if big.size == 0:
                break
        ob = own[big]
        tm = 0.5 * (t[big] + t[big + 1])
        zm, vm, dm = evaluate(ob, tm)
        size += np.bincount(ob, minlength=R)
        t = np.insert(t, big + 1, tm)
        own = np.insert(own, big + 1, ob)
        z = np.insert(z, big + 1, zm)
        v = np.insert(v, big + 1, vm)
        dist = np.insert(dist, big + 1, dm)
    else:  # pragma: no cover
        failed[own[big]] = True
    seg = own[1:] == own[:-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.where(seg, np.angle(v[1:] / v[:-1]), 0.0)
    raw = np.bincount(own[:-1], weights=d, minlength=R) / (2 * np.pi)
    count = np.where(failed, -1, np.rint(np.where(failed, 0.0, raw))).astype(np.int64)
    return count, failed
