r"""Proven enclosures of the high-mode poles of an undamped loop with a delay and no inertia error.

For the plant ``G = g G_yu(k')`` with ``num`` times ``exp(-s_hat tau)`` (:class:`~flexarm.control.robust.RobustPlant`
with ``delta_inertia = 0``, no damping, ``tau = tau_hat > 0``) the pole of mode n (``B = n pi``) is, by Rouché's
theorem, the only zero of chi in a disc of its cell, and lies within ``rho + r^2`` of ``j B^2 + w_F``, ``w_F`` the
principal Lambert root

.. math:: w_F\,e^{w_F \tau} = -K c_n\,e^{-j B^2 \tau}, \qquad K = k_I g,\quad c_n = 1 - k' + k'(-1)^n,

with a radius ``rho`` that holds for every mode of the parity with ``B >= B_0`` (segments ``2^j <= n < 2^(j+1)``).
A mode whose disc lies right of the high-mode limit ``-W_0(K max|c_n| tau)/tau`` cannot lower a stability degree
bounded by that limit, and need not be solved. The bound on ``Re W_0`` uses only the mode's phase
``arg(-c_n) - B^2 tau`` (no Lambert W per mode). Derivation: ``docs/robustness.md`` §3, "Delay: the modes that cannot
reach the limit".
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["enclosure_radius", "unproven_modes"]

_ITERATIONS = 4  # fixed-point steps for rho (the map contracts by about K|1-k'|/(2B); the result is checked)
_WIDEN = 1.03  # rho is taken 3 % above the last step, where the Rouché inequality is strict
_REL = 1e-9  # relative margin for the rounding of the bound formulas
_CELLS = 1 << 15  # (plant, mode) pairs per block of the phase test: its three buffers (0.6 MB) stay in cache
_X_MAX = 0.9 / math.e  # |K c tau| below 1/e: the Lambert series converges, |W_0| <= -W_0(-|z|) < 1


def _w_max(x):
    """``-W_0(-x)`` for ``0 <= x < 1/e``: the bound ``|W_0(z)| <= -W_0(-|z|)`` of the series of W_0."""
    from scipy.special import lambertw  # here: scipy.special takes 0.1-0.3 s to import

    return -np.real(lambertw(-x, 0))


def enclosure_radius(K, keff, tau, c, B0):
    """The disc radius ``rho`` (in ``w = s_hat - j B^2 - j eta^2``) and the bound ``r0`` of ``|eta|`` for every mode
    of the parity with coefficient ``c`` and ``B >= B0``; NaN where the Rouché inequality does not close.

    All arguments broadcast. ``K = k_I g``, ``keff = k'``, ``tau = tau_hat > 0``, ``c = 1 - k' +- k'``.
    """
    K, keff, tau, c, B0 = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (K, keff, tau, c, B0)))
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        return _radius(np.abs(K), keff, tau, c, B0)


def _radius(K, keff, tau, c, B0):
    a, kk, ac = np.abs(1.0 - keff), np.abs(keff), np.abs(c)
    x = K * ac * tau
    ok = (x < _X_MAX) & (tau > 0) & (B0 >= 4.0)
    Wm = np.where(ok, _w_max(np.where(ok, x, 0.0)), 1.0)
    wf = np.where(ok, Wm / np.where(tau > 0, tau, 1.0), np.inf)  # |w_F| <= W_m/tau

    def bound(rho):
        """``B0 max |f - F|`` on the circle of radius rho (every term grows with rho and falls with B)."""
        r = (wf + rho) / (2.0 * B0)
        ch = np.cosh(r)
        q = np.exp(-(B0 - r))
        den = -np.expm1(-2.0 * (B0 - r))
        X = np.sinh(r) * (2.0 * a * q * q + 2.0 * kk * q) / den  # |X| with |coth - 1|, 1/|sinh| at Re b >= B0 - r
        grow = np.exp(Wm + (rho + r * r) * tau)  # |exp(-s_hat tau)| on the circle
        t1 = (r**3 / 3.0) * ch  # 2 |sin eta - eta|
        t2 = K / (B0 - r) * grow * (a * (r + (r**3 / 6.0 + 0.5 * r * r) * ch) + X)
        t3 = K * ac / B0 * np.exp(Wm + rho * tau) * (B0 * r * r * tau * np.exp(r * r * tau) + r) / (B0 - r)
        out = B0 * (t1 + t2 + t3)
        return np.where(r < 0.5, out, np.inf), r

    def lower(rho):
        """Lower bound of ``|h|`` on the circle: ``rho |1 + w_F tau| - |w_F| (rho tau)^2 e^(rho tau)/2``."""
        return rho * (1.0 - Wm) - Wm * rho * rho * tau * np.exp(rho * tau) * 0.5

    rho = np.zeros(K.shape)
    for _ in range(_ITERATIONS):
        b, _ = bound(rho)
        slope = (1.0 - Wm) - Wm * rho * tau * np.exp(rho * tau) * 0.5
        new = np.where(slope > 0, b / np.where(slope > 0, slope, 1.0), np.inf)
        rho = np.where(np.isfinite(new), new, np.inf)
    rho = rho * _WIDEN
    b, r = bound(rho)
    proven = ok & np.isfinite(rho) & (b * (1.0 + _REL) < lower(rho))
    return np.where(proven, rho, np.nan), np.where(proven, r, np.nan)


def _window(K, keff, tau, B0):
    """``psi_c`` per element and parity ``(even, odd)``: a mode with ``B >= B0`` whose phase ``psi`` has
    ``|psi| >= psi_c`` is proven to have decay >= the limit (``inf``: none is proven; 0: every one)."""
    from scipy.special import lambertw  # here, as in _w_max

    K = np.abs(K)
    cs = (1.0, 1.0 - 2.0 * np.asarray(keff, dtype=float))  # c_n for even, odd n
    xs = [np.abs(K * c) * tau for c in cs]
    ustar = np.real(lambertw(np.maximum(xs[0], xs[1]), 0))  # tau times minus the limit
    out = []
    for c, x in zip(cs, xs, strict=True):
        rho, r0 = enclosure_radius(K, keff, tau, c, B0)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            ut = (ustar - (rho + r0 * r0) * tau) * (1.0 - _REL)  # Re W_0 must stay below this
            q = x / (ut * np.exp(ut))
            psi2 = (1.0 + ut) ** 2 * (q * q - 1.0)
            psi = np.where(psi2 > 0, np.sqrt(np.maximum(psi2, 0.0)) * (1.0 + _REL), 0.0)
        out.append(np.where(np.isfinite(rho) & (ut > 0), psi, np.inf))
    return out


def unproven_modes(K, keff, tau, n_from, n_to):
    """The modes ``n_from < n <= n_to`` of each plant that are not proven to have a decay at least the limit.

    Parameters
    ----------
    K, keff, tau : ndarray
        Per plant: ``k_I g``, ``k'`` and ``tau_hat > 0`` (plants without inertia error or damping).
    n_from, n_to : ndarray of int
        Per plant: the range of mode labels asked about (``B = n pi``, label = n).

    Returns
    -------
    owner, n : ndarray of int
        Plant index and label of every mode of the ranges whose pole is not proven (Rouché, module docstring)
        to have ``-Re s_hat >= -W_0(K max|c| tau)/tau``, in increasing n per plant: the modes to be solved. The
        others can neither be slower than the limit nor lower a stability degree at most the limit.
    """
    K, keff, tau = (np.asarray(v, dtype=float) for v in (K, keff, tau))
    lo = np.asarray(n_from, dtype=np.int64) + 1
    hi = np.asarray(n_to, dtype=np.int64)
    P = K.size
    if P == 0 or not np.any(hi >= lo):
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    asked = hi >= lo
    j0 = int(np.frexp(float(lo[asked].min()))[1]) - 1  # segments j0..J-1 cover the ranges
    J = int(np.frexp(float(hi[asked].max()))[1])
    B0 = math.pi * np.ldexp(1.0, np.arange(j0, J))[None, :]
    even, odd = _window(K[:, None], keff[:, None], tau[:, None], B0)  # (plants, segments j0..J-1)
    alpha = 0.5 * math.pi * tau  # phi/(2 pi) = alpha n^2
    parts_o, parts_n = [], []
    cells = max(_CELLS, (1 << max(J - 2, 0)) + 1)  # at least one row of the longest segment
    buf, flo, near = np.empty(cells), np.empty(cells), np.empty(cells, bool)
    for par, psi_c in ((0, even), (1, odd)):
        off = np.zeros(P) if par == 0 else np.where(1.0 - 2.0 * keff > 0, 0.0, 0.5)  # 1/2 - arg(-c)/(2 pi)
        for j in range(j0, J):
            first, last = (1 << j) + ((1 << j) - par) % 2, (1 << (j + 1)) - 1  # the parity's n in [2^j, 2^(j+1))
            if first > last:
                continue
            rows = np.flatnonzero((lo <= last) & (hi >= first) & (psi_c[:, j - j0] != 0.0))
            if rows.size == 0:
                continue
            slack = 1e-15 * float(last + 1) ** 2  # the rounding of t = alpha n^2 (< alpha 4^(j+1)), per alpha
            start = max(first, int(lo[rows].min()))  # the segment's n that some row asks about
            n = np.arange(start + (start - first) % 2, min(last, int(hi[rows].max())) + 1, 2, dtype=np.int64)
            if n.size == 0:
                continue
            pc = psi_c[rows, j - j0]
            whole = rows[~np.isfinite(pc)]  # no enclosure: every mode of the range is solved
            if whole.size:
                parts_o.append(np.repeat(whole, n.size))
                parts_n.append(np.tile(n, whole.size))
            ph = np.flatnonzero(np.isfinite(pc))
            sq = n.astype(float) ** 2
            step = max(1, cells // n.size)
            for b in range(0, ph.size, step):  # the phase test |psi| >= psi_c, psi = arg(-c) - (n pi)^2 tau
                sel = ph[b:b + step]
                r = rows[sel]
                shape = (sel.size, n.size)
                t, f, hit = (a[:sel.size * n.size].reshape(shape) for a in (buf, flo, near))
                # in turns t = alpha n^2 + off: near the worst phase iff frac(t - 1/2 + w) < 2 w
                w = np.minimum(pc[sel] / (2.0 * math.pi) + slack * alpha[r] + 1e-15, 0.5)
                np.multiply(alpha[r, None], sq[None, :], out=t)
                t += (off[r] - 0.5 + w)[:, None]
                np.floor(t, out=f)
                t -= f
                np.less(t, 2.0 * w[:, None], out=hit)
                hit = np.flatnonzero(hit)
                rr, cc = np.divmod(hit, n.size)
                parts_o.append(r[rr])
                parts_n.append(n[cc])
    if not parts_o:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    o = np.concatenate(parts_o)
    n = np.concatenate(parts_n)
    keep = (n >= lo[o]) & (n <= hi[o])  # clipped to each plant's range
    stride = int(hi.max()) + 1
    key = np.sort(o[keep] * stride + n[keep])  # in increasing (plant, n): one sort, each pair occurs once
    o = key // stride
    return o, key - o * stride
