r"""A closed-form count of the closed-loop poles right of ``Re s_hat = -X`` for an undamped loop with a delay.

The plant ``G = g G_yu(k')`` with ``num`` times ``exp(-s_hat tau)`` (no inertia error, no damping) has, with
``K = k_I g``, ``s_hat = j beta^2`` and the open loop ``S = sin(beta) sinh(beta)``,

.. math:: \chi = l\,[\,2jS + K N e^{-\hat s\tau}/\beta\,],\qquad
          \Bigl|\frac{K N e^{-\hat s\tau}}{2\beta S}\Bigr| = \frac{K e^{-\mathrm{Re}\,\hat s\,\tau}}{2|\beta|}
          \bigl|(1-k')(\coth\beta + \cot\beta) + k'(\operatorname{csch}\beta + \csc\beta)\bigr|.

Where that ratio is below 1 on the boundary of a region, chi has there as many zeros as ``S`` (Rouché). With
``x_c = (n_c + 1/2) pi >= sqrt(X/2)`` and ``H = {Re s_hat >= -X}`` (where ``|e^{-s tau}| <= e^{X tau}``):

* ``D = {Re beta < x_c} ∩ H`` and its mirror image hold **exactly 2 n_c + 1 zeros** (those of S: 0 and
  ``+-j m^2 pi^2``, m <= n_c); its boundary is the line ``Re beta = x_c`` and the segment of ``Re s_hat = -X``
  inside it;
* every cell ``C_m ∩ H``, ``C_m = {(m - 1/2) pi <= Re beta <= (m + 1/2) pi}``, m > n_c, holds **exactly one**;
  its boundary is two such lines, the ray ``arg beta = -pi/4`` (s_hat > 0, no growth of the delay factor) and
  the curve ``Re s_hat = -X``.

So every closed-loop pole with a decay below X is one of the 2 n_c + 1 of D or the single pole of a cell: no
retarded root of the delay is there. Derivation: ``docs/robustness.md`` §3, "Delay: the count in closed form".
"""

from __future__ import annotations

import math

import numpy as np

from .certificate import _coth, _csch

__all__ = ["region_modes"]

_MARGIN = 1e-9  # relative margin on every floating-point bound
_TRUNC_PIECES = 32  # pieces of the segment of Re s_hat = -X inside D
_TOP_PIECES = 96  # geometric pieces of the curve Re s_hat = -X over the cells, x_c .. 64 x_c
_TOP_SPAN = 64.0
_MAX_NC = 64  # the largest n_c tried
_SQRT2 = math.sqrt(2.0)


def _cc(x, y):
    """Bound of ``|coth(beta) + cot(beta)|``, ``beta = x + j y``, ``x > 0``, ``y != 0``: ``coth beta = 1 + d1``,
    ``cot beta = -+j + d2`` with ``|d1| <= coth x - 1``, ``|d2| <= coth|y| - 1``, and ``|1 -+ j| = sqrt 2``."""
    return _SQRT2 + (_coth(x) - 1.0) + (_coth(np.abs(y)) - 1.0)


def _piece(K, A, Bk, E, X, xa, xb):
    """The bound of the ratio on the curve ``Re beta Im beta = X/2``, ``xa <= Re beta <= xb``
    (``coth``, ``csch`` at their smallest arguments, ``|beta|^2 >= xa^2 + (X/(2 xb))^2``)."""
    ya = X / (2.0 * xb)
    return K * E * (A * _cc(xa, ya) + Bk * (_csch(xa) + _csch(ya))) / (2.0 * np.sqrt(xa * xa + ya * ya))


def region_bounds(K, keff, tau, X, n_c, *, pieces=True):
    """The largest ratio on each boundary piece for ``x_c = (n_c + 1/2) pi``: ``(line, ray, segment, curve)``
    (all broadcast; NaN/inf where undefined; without ``pieces`` only ``(line, ray)``). Every one below 1 proves
    the counts of the module docstring."""
    K, keff, tau, X, n_c = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (K, keff, tau, X, n_c)))
    K = np.abs(K)
    A, Bk = np.abs(1.0 - keff), np.abs(keff)
    xc = (n_c + 0.5) * math.pi
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        E = np.exp(X * tau)
        # Re beta = x = (n + 1/2) pi: cot = -j tanh y (|1 - j tanh y| <= sqrt 2), |csc| <= 1; the bound falls
        # with x (every cell's sides)
        line = K * (A * (_SQRT2 + _coth(xc) - 1.0) + Bk * (1.0 + _csch(xc))) / (2.0 * xc) * E
        # beta = x (1 - j), s_hat = 2 x^2 > 0 (|e^{-s tau}| <= 1): |csc| <= csch x, |beta| = sqrt2 x
        ray = K * (A * _cc(xc, xc) + Bk * 2.0 * _csch(xc)) / (2.0 * _SQRT2 * xc)
        if not pieces:
            return line * (1.0 + _MARGIN), ray * (1.0 + _MARGIN)
        x0 = np.sqrt(0.5 * X)  # Re s_hat = -X meets the real axis at beta = x0 (1 + j)
        u = np.linspace(0.0, 1.0, _TRUNC_PIECES + 1)
        xs = x0[..., None] + (xc - x0)[..., None] * u
        seg = np.max(_piece(K[..., None], A[..., None], Bk[..., None], E[..., None], X[..., None],
                            xs[..., :-1], xs[..., 1:]), axis=-1)
        g = xc[..., None] * _TOP_SPAN ** (np.arange(_TOP_PIECES + 1) / _TOP_PIECES)
        curve = np.max(_piece(K[..., None], A[..., None], Bk[..., None], E[..., None], X[..., None],
                              g[..., :-1], g[..., 1:]), axis=-1)
        xe = xc * _TOP_SPAN  # beyond: coth y <= 1/y + y/3, csch y <= 1/y, |beta| >= x
        far = 0.5 * K * E * (A * ((_SQRT2 + _coth(xe) - 2.0) / xe + 2.0 / X + X / (6.0 * xe * xe))
                             + Bk * (_csch(xe) / xe + 2.0 / X))
        curve = np.maximum(curve, far)
        ok = xc >= x0
    m = 1.0 + _MARGIN
    return (line * m, ray * m, np.where(ok, seg * m, np.inf), np.where(ok, curve * m, np.inf))


def region_modes(K, keff, tau, X):
    """Per plant the smallest ``n_c`` for which the counts of the module docstring are proven, and the X used.

    Parameters
    ----------
    K, keff, tau, X : ndarray
        Per plant: ``k_I g``, ``k'``, ``tau_hat >= 0`` and the half-plane ``Re s_hat >= -X`` to try first
        (``X > 0``); where it gives no count, ``max(X, 2 (K (1 - k'))^2 + 10)`` is tried (the integrator's root
        runs to ``-(K (1 - k'))^2/2``: left of a smaller X, the segment of ``Re s_hat = -X`` passes near it).

    Returns
    -------
    n_c : ndarray of int
        chi has exactly ``2 n_c + 1`` zeros in ``{Re beta < (n_c + 1/2) pi, Re s_hat >= -X_c}`` (with the mirror
        image) and exactly one in each cell ``m > n_c`` right of ``-X_c``; -1 where no ``n_c <= 64`` is.
    X_c : ndarray
        The X of the count.
    """
    K, keff, tau, X = (np.asarray(v, dtype=float) for v in (K, keff, tau, X))
    out = np.full(K.shape, -1, np.int64)
    Xc = X.copy()
    for Xt in (X, np.maximum(X, 2.0 * (K * (1.0 - keff)) ** 2 + 10.0)):
        t = np.flatnonzero(out < 0)
        if t.size == 0:
            break
        out[t] = _smallest(K[t], keff[t], tau[t], Xt[t])
        Xc[t] = Xt[t]
    return out, Xc


def _smallest(K, keff, tau, X):
    out = np.full(K.shape, -1, np.int64)
    first = np.maximum(np.ceil(np.sqrt(0.5 * np.maximum(X, 0.0)) / math.pi - 0.5), 0.0)
    alive = np.flatnonzero((X > 0) & (tau >= 0) & np.isfinite(X))
    for step in range(_MAX_NC + 1):
        if alive.size == 0:
            break
        nc = first[alive] + step
        line, ray = region_bounds(K[alive], keff[alive], tau[alive], X[alive], nc, pieces=False)
        good = (line < 1.0) & (ray < 1.0) & (nc <= _MAX_NC)
        g = np.flatnonzero(good)  # the pieces only where the lines pass
        if g.size:
            a = alive[g]
            b = region_bounds(K[a], keff[a], tau[a], X[a], nc[g])
            good[g] = (b[2] < 1.0) & (b[3] < 1.0)
        out[alive[good]] = nc[good].astype(np.int64)
        alive = alive[~good & (nc < _MAX_NC)]
    return out
