r"""Closed-loop poles and stability degrees of G_yu for many (k, k_I) points at once.

The algorithm of :func:`flexarm.control.stability.stability_degree` (modes by Newton from the
asymptotics, the others by continuation in k_I, modes added until the tail bound clears the
minimum), run for all points together: every array operation works on the roots of all points,
and each point keeps its own adaptive continuation step, so it takes the same steps it would take
alone. Points of one k are a *row*: sorted by k_I, each point is continued from its neighbour
(one short continuation instead of one from k_I = 0), the first one from k_I = 0.

Each point then gets the certificate of :mod:`flexarm.control.certificate`: the roots in the lens
``Re beta < x_c`` are exactly ``2 n_c + 1`` (found, distinct), every mode beyond lies in its own
cell, and the proven lower bound of the decay of all modes not computed is at least the minimum
found (modes are added until it is, up to a cap).

:func:`yu_stability_degrees` returns plain arrays (:class:`YuBatch`); :mod:`flexarm.control.stability`
turns them into :class:`~flexarm.control.stability.StabilityDegree` objects and falls back to the
point-by-point function wherever a point is flagged (a stalled continuation, a failed count).

The characteristic function is evaluated in a lean form (:func:`yu_chi`: ``chi = l [2j S + K N/beta]``
from four real exponentials and sines per point, the Taylor series of
:mod:`flexarm.model.special` for ``|beta| <= 2``); it agrees with
:func:`flexarm.control.continuation.characteristic` to rounding. :func:`yu_delay_chi` is the same form for
``g G_yu e^{-s tau}``, the plants of :mod:`flexarm.control.robustbatch` with a loop delay and no inertia error
or damping.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model.special import REDUCED_SERIES, SERIES_RADIUS, polyval_rows, series_matrix
from .certificate import yu_lens_modes, yu_tail_certificate
from .highmodes import TAIL_NMAX

__all__ = ["YuBatch", "newton_batch", "continuation_batch", "yu_chi", "yu_delay_chi", "yu_stability_degrees"]

_NEWTON_TOL = 1e-14
_GAMMA = 0.318309886  # the imaginary detour of the gain path (as flexarm.control.continuation)
_PI2 = math.pi**2
#: the certificate adds modes (Newton from the asymptotics) up to this many beyond the computed ones
CERTIFY_EXTRA = 4096
#: longest run of points continued one from the other (longer rows are cut into segments side by side)
ROW_SEGMENT = 64


# ---------------------------------------------------------------------------
# the characteristic function of G_yu, vectorised over points
# ---------------------------------------------------------------------------


def _cplx(re, im):
    z = np.empty(re.shape, complex)
    z.real, z.imag = re, im
    return z


def _closed(s, k, derivative):
    """The closed-form pieces of :func:`yu_chi` at s (scaled): ``(beta, S, P, N/beta, dN, small)``, ``dN`` None
    without ``derivative``; ``small`` marks ``|beta| <= 2``, where the closed form cancels."""
    beta = np.sqrt(-1j * s)
    x, y = beta.real, beta.imag  # x >= 0 on the principal branch
    ay = np.abs(y)
    cy, sy, cx, sx = np.cos(y), np.sin(y), np.cos(x), np.sin(x)
    e2x, e2y = np.exp(-2.0 * x), np.exp(-2.0 * ay)
    px, mx = 0.5 * (1.0 + e2x), 0.5 * (1.0 - e2x)
    py = 0.5 * (1.0 + e2y)
    my = np.where(y >= 0, -0.5, 0.5) * (1.0 - e2y)  # (f1 - f2)/2 with f1 = e^{j beta - |y|}, f2 = e^{-j beta - |y|}
    chs = _cplx(cy * px, sy * mx)  # cosh(beta) e^{-x}
    shs = _cplx(cy * mx, sy * px)  # sinh(beta) e^{-x}
    sns = _cplx(sx * py, -cx * my)  # sin(beta) e^{-|y|}
    css = _cplx(cx * py, sx * my)  # cos(beta) e^{-|y|}
    ex, ey = np.exp(-x), np.exp(-ay)
    S = sns * shs
    P = chs * sns + css * shs
    Q = sns * ex + shs * ey
    N = (1.0 - k) * P + k * Q
    small = np.abs(beta) <= SERIES_RADIUS
    with np.errstate(divide="ignore", invalid="ignore"):  # beta = 0 is in the series region
        num = N / beta
    dN = (1.0 - k) * 2.0 * (chs * css) + k * (css * ex + chs * ey) if derivative else None
    return beta, S, P, num, dN, small


def yu_chi(s, k, K, l, derivative=False):
    r"""Scaled ``chi = s den + K l num`` of G_yu with per-element ``k``, ``K`` (may be complex), ``l``.

    Returns ``chi`` or ``(chi, dchi/ds, dchi/dK)``; the scale factor is that of
    :meth:`flexarm.model.transfer.ExactTF.num_den`, ``exp(-(|Re beta| + |Im beta|))``.
    """
    s = np.asarray(s, dtype=complex)
    beta, S, P, num, dN, small = _closed(s, k, derivative)
    any_small = bool(np.any(small))
    with np.errstate(divide="ignore", invalid="ignore"):  # beta = 0 is in the series region
        chi = l * (2j * S + K * num)
        if not derivative:
            if any_small:
                kb, Kb, lb = (np.broadcast_to(np.asarray(v), s.shape)[small] for v in (k, K, l))
                chi[small] = _chi_series(s[small], kb, Kb, lb)[0]
            return chi
        dchi = l * (2j * P + K * ((dN - num) / beta)) * (-0.5j / beta)
        dk = l * num
    if any_small:
        kb, Kb, lb = (np.broadcast_to(np.asarray(v), s.shape)[small] for v in (k, K, l))
        c0, c1, c2 = _chi_series(s[small], kb, Kb, lb, derivative=True)
        chi[small], dchi[small], dk[small] = c0, c1, c2
    return chi, dchi, dk


def yu_delay_chi(s, k, K, l, g, tau):
    r"""``(chi, dchi/ds, dchi/dK)`` of the loop with the plant ``g G_yu(k) e^{-s tau}`` (per element):
    ``chi = s den + K l g num e^{-s tau}``, both terms times ``exp(min(0, Re s) tau)`` (``<= 1``) on top of the
    scale of :func:`yu_chi`; the characteristic function of ``RobustPlant`` without an inertia error or damping.
    """
    s = np.asarray(s, dtype=complex)
    beta, S, P, num, dN, small = _closed(s, k, True)
    lo = np.minimum(0.0, s.real) * tau
    extra = np.exp(lo)
    Eg = g * np.exp(-s * tau + lo)
    with np.errstate(divide="ignore", invalid="ignore"):  # beta = 0 is in the series region
        B = num * Eg
        chi = l * (2j * S * extra + K * B)
        dchi = l * ((2j * P * extra + K * Eg * ((dN - num) / beta)) * (-0.5j / beta) - K * tau * B)
        dk = l * B
    if np.any(small):
        kb, Kb, lb, Eb, xb, tb = (np.broadcast_to(np.asarray(v), s.shape)[small] for v in (k, K, l, Eg, extra, tau))
        sb = s[small]
        num_s, den_s, dnum_s, dden_s = _series_parts(sb, kb, lb, True)
        Bs = num_s * Eb
        chi[small] = sb * den_s * xb + Kb * lb * Bs
        dchi[small] = (den_s + sb * dden_s) * xb + Kb * lb * (dnum_s * Eb - tb * Bs)
        dk[small] = lb * Bs
    return chi, dchi, dk


# the Taylor series in z = beta^4 (highest power first, for Horner) of S/beta^2, P/beta - 2, Q/beta - 2 and
# of their z-derivatives (elementwise, so every point's value is independent of the batch it is in)
_SER = series_matrix([REDUCED_SERIES["Sr"], REDUCED_SERIES["Pr"][:-1],  # Pr2, Qr2: the constant 2 dropped,
                      REDUCED_SERIES["Qr"][:-1]])  # times z below
_DSER = series_matrix([np.polyder(REDUCED_SERIES["Sr"]), np.polyder(REDUCED_SERIES["Pr"]),
                       np.polyder(REDUCED_SERIES["Qr"])])


def _series_parts(s, k, l, derivative):
    """``(num, den, dnum/ds, dden/ds)`` of G_yu (scaled as :func:`yu_chi`) from the Taylor series of
    :mod:`flexarm.model.special` (``|beta| <= 2``); the derivatives None without ``derivative``."""
    beta = np.sqrt(-1j * s)
    scale = np.exp(-(np.abs(beta.real) + np.abs(beta.imag)))
    z = -s * s
    hs = polyval_rows(_SER, z)
    Sr = hs[0] * scale
    Pr2 = hs[1] * z * scale
    Qr2 = hs[2] * z * scale
    num = 2.0 * scale + (1.0 - k) * Pr2 + k * Qr2
    den = 2.0 * l * Sr
    if not derivative:
        return num, den, None, None
    dz = -2.0 * s * scale
    dS, dP, dQ = polyval_rows(_DSER, z)
    dnum = ((1.0 - k) * dP + k * dQ) * dz
    dden = 2.0 * l * dS * dz
    return num, den, dnum, dden


def _chi_series(s, k, K, l, derivative=False):
    """chi from the Taylor series of :mod:`flexarm.model.special` (``|beta| <= 2``, where the closed form
    cancels); the same series as ``YuPlant.num_den`` there."""
    num, den, dnum, dden = _series_parts(s, k, l, derivative)
    chi = s * den + K * l * num
    if not derivative:
        return (chi,)
    return chi, den + s * dden + K * l * dnum, l * num


# ---------------------------------------------------------------------------
# Newton and continuation for many roots of many points
# ---------------------------------------------------------------------------


def newton_batch(chi, s, K, *, maxstep=None, maxiter=40, real=None, tol=_NEWTON_TOL):
    """Vectorised Newton on ``chi(idx, s, K) -> (chi, dchi, ...)`` (``idx``: the elements); the iteration of
    :func:`flexarm.control.continuation.newton` element by element. Returns ``(s, converged)``."""
    s = np.array(s, dtype=complex, copy=True)
    K = np.broadcast_to(np.asarray(K), s.shape)
    conv = np.zeros(s.shape, bool)
    active = np.arange(s.size)
    for _ in range(maxiter):
        if active.size == 0:
            break
        sa = s[active]
        c, dc = chi(active, sa, K[active])[:2]
        with np.errstate(divide="ignore", invalid="ignore"):
            step = c / dc
        bad = ~np.isfinite(step)
        step[bad] = 0.0
        if maxstep is not None:
            ms = maxstep[active]
            big = np.abs(step) > ms
            step[big] *= ms[big] / np.abs(step[big])
        sn = sa - step
        if real is not None:
            ra = real[active]
            sn[ra] = sn[ra].real
        s[active] = sn
        done = (np.abs(step) <= tol * np.maximum(1.0, np.abs(sn))) & ~bad
        conv[active[done]] = True
        active = active[~(done | bad)]
    return s, conv


def continuation_batch(chi, K0, K1, Z, mask, scale):
    """Continue the roots ``Z[r, mask[r]]`` of each row r from ``K0[r]`` to ``K1[r]``; rows independent.

    The predictor-corrector of :func:`flexarm.control.continuation.continuation` (complex gain
    path, adaptive step, the same refusals), with one step size per row: every row takes the
    steps it would take alone. ``chi(rows, s, K, derivative)`` evaluates the row's function.
    Returns ``(Z, ok)``; a row that stalls (or needs more than 20000 steps) has ``ok`` False.
    """
    R, m = Z.shape
    Z = np.array(Z, dtype=complex, copy=True)
    span = K1 - K0
    t = np.zeros(R)
    h = np.full(R, 0.25)
    steps = np.zeros(R, int)
    ok = np.ones(R, bool)
    active = mask.any(axis=1)
    rr, cc = np.nonzero(mask)

    def kof(r, tt):
        return K0[r] + span[r] * (tt + 1j * _GAMMA * tt * (1.0 - tt))

    while np.any(active):
        sel = active[rr]
        er, ec = rr[sel], cc[sel]  # elements of the active rows
        a = np.flatnonzero(active)
        h[a] = np.minimum(h[a], 1.0 - t[a])
        p = Z[er, ec]
        kt = kof(er, t[er])
        _, dchi, dk = chi(er, p, kt)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            tangent = -dk * span[er] * (1.0 + 1j * _GAMMA * (1.0 - 2.0 * t[er])) / dchi
        lim = 0.3 * np.maximum(scale[er, ec], 0.1 * np.abs(p))
        atan = np.abs(tangent)
        with np.errstate(invalid="ignore"):
            over = (atan * h[er]) > lim
        if np.any(over):
            rows_over = np.unique(er[over])
            with np.errstate(divide="ignore"):
                ratio = lim / np.maximum(atan, 1e-300)
            hmin = np.full(R, np.inf)
            np.minimum.at(hmin, er, ratio)
            h[rows_over] = np.minimum(h[rows_over], hmin[rows_over])
        pred = p + h[er] * tangent
        tn = t + h
        tnew = np.where(tn < 1.0 - 1e-15, tn, 1.0)
        kn = np.where(tnew[er] < 1.0, kof(er, tnew[er]), K1[er])
        q, conv = newton_batch(lambda i, s, k, er=er: chi(er[i], s, k), pred, kn, maxiter=6,
                               maxstep=0.5 * lim, tol=1e-9)
        good = conv & (np.abs(q - pred) <= 0.5 * lim)
        row_ok = np.ones(R, bool)
        np.logical_and.at(row_ok, er, good)
        row_ok &= active
        # two roots of a row must not coincide
        Q = np.full((R, m), np.nan + 0j)
        Q[er, ec] = q
        multi = np.flatnonzero(row_ok & (mask.sum(axis=1) > 1))
        if multi.size:
            qm = Q[multi]
            with np.errstate(invalid="ignore"):
                d = np.abs(qm[:, :, None] - qm[:, None, :])
                d[:, np.arange(m), np.arange(m)] = np.inf
                d = np.where(np.isnan(d), np.inf, d)
                mn = np.nanmin(np.where(np.isnan(qm), np.inf, np.abs(qm)), axis=1)
            row_ok[multi] &= d.min(axis=(1, 2)) > 1e-8 * (1.0 + mn)
        acc = np.flatnonzero(row_ok)
        rej = np.flatnonzero(active & ~row_ok)
        if acc.size:
            am = row_ok[er]
            Z[er[am], ec[am]] = q[am]
            t[acc] = tnew[acc]
            h[acc] *= 2.0
        if rej.size:
            h[rej] *= 0.3
            stall = rej[h[rej] < 1e-13]
            ok[stall] = False
            active[stall] = False
        steps[a] += 1
        over_steps = a[steps[a] > 20000]
        ok[over_steps] = False
        active[over_steps] = False
        active &= t < 1.0
    # tight Newton at the target gain, then the near-real roots polished on the real axis
    er, ec = rr, cc
    p = Z[er, ec]
    p, _ = newton_batch(lambda i, s, k: chi(er[i], s, k), p, K1[er], maxiter=10)
    near = np.abs(p.imag) <= 1e-9 * np.maximum(1.0, np.abs(p))
    if np.any(near):
        ni = np.flatnonzero(near)
        pr, _ = newton_batch(lambda i, s, k: chi(er[ni[i]], s, k), p[ni].real + 0j, K1[er[ni]],
                             maxiter=10, real=np.ones(ni.size, bool))
        p[ni] = pr.real
    Z[er, ec] = p
    return Z, ok


# ---------------------------------------------------------------------------
# G_yu modes: open-loop data and guesses (the formulas of YuPlant, per element)
# ---------------------------------------------------------------------------


def _family(k, l):
    """``chi(idx, s, K) -> (chi, dchi/ds, dchi/dK)`` of G_yu for the points ``idx`` of ``(k, l)``."""
    def chi(idx, s, K):
        return yu_chi(s, k[idx], K, l[idx], True)
    return chi


def _poles(n):
    return 1j * (np.asarray(n, dtype=float) * np.pi) ** 2


def _classify(k, K, l, n):
    """Open-loop poles, gaps and the easy mask of :func:`flexarm.control.continuation.solve_modes`."""
    nf = np.asarray(n, dtype=float)
    p_open = _poles(nf)
    below = np.where(n == 1, 0.0, _poles(np.maximum(n - 1, 1)))
    above = _poles(nf + 1.0)
    gap = np.minimum(np.abs(p_open - below), np.abs(above - p_open))
    A = (2.0 / l) * (1.0 - k + k * (-1.0) ** nf)
    res = A * 1j * (nf * np.pi) ** 2 / 2.0
    shift = np.abs(K * l * res / p_open)
    return p_open, gap, shift < 0.08 * gap


def _guess(n, k, K):
    """:func:`flexarm.control.highmodes.yu_asymptotic_pole` with per-element k and K."""
    n = np.asarray(n, dtype=float)
    B = n * np.pi
    sig = (-1.0) ** n
    c = 1.0 - k + k * sig
    q = 5.0 * k * k + (k * k - k) * sig - 8.0 * k + 4.0
    return 1j * B * B - K * c - 1j * K * K * (1.0 - k) * c / (2.0 * B) + (K**3 * c * q / 24.0
                                                                            + 1j * K * K * c * c / 4.0) / (B * B)


def _n_base(K):
    """``max(YuPlant.mode_count(max(200, 4 K^2)), 2)`` per point."""
    r = np.maximum(200.0, 4.0 * K * K)
    return np.maximum(np.floor(np.sqrt(np.maximum(r, 0.0)) / np.pi + 1e-12).astype(np.int64), 2)


def _by_owner(owner, label):
    """The permutation of ``np.lexsort((label, owner))`` (by owner, then label; stable) for non-negative integer
    owners and labels, by one sort of the key ``owner * (max label + 1) + label``."""
    owner = np.asarray(owner, dtype=np.int64)
    label = np.asarray(label, dtype=np.int64)
    if owner.size == 0:
        return np.zeros(0, np.int64)
    stride = int(label.max()) + 1
    if owner.min() < 0 or label.min() < 0 or int(owner.max()) >= (1 << 62) // stride:
        return np.lexsort((label, owner))
    key = owner * stride + label
    order = np.argsort(key)
    k = key[order]
    if np.any(k[1:] == k[:-1]):  # equal pairs keep their order
        order = np.argsort(key, kind="stable")
    return order


def _pairs(counts, start=None):
    """Flattened ``(owner, n)`` for n = start+1 .. start+counts[i] of each owner i."""
    counts = np.asarray(counts, dtype=np.int64)
    owner = np.repeat(np.arange(counts.size), counts)
    offs = np.cumsum(counts) - counts
    n = np.arange(owner.size) - np.repeat(offs, counts) + 1
    if start is not None:
        n = n + np.repeat(np.asarray(start, dtype=np.int64), counts)
    return owner, n


def _tail_vec(k, K, n_from):
    """:func:`flexarm.control.highmodes.yu_tail` per point: ``(infimum, attained)``."""
    out = np.full(k.shape, np.inf)
    att = np.ones(k.shape, bool)
    for odd in (True, False):
        n0 = np.where((n_from % 2 == 1) == odd, n_from, n_from + 1).astype(float)
        sig = (-1.0) ** n0
        c = 1.0 - k + k * sig
        q = 5.0 * k * k + (k * k - k) * sig - 8.0 * k + 4.0
        B = n0 * math.pi
        with np.errstate(invalid="ignore"):
            corr = K**3 * np.abs(c) * q / (24.0 * B * B)
        corr = np.where(B < 3.0 * K, np.inf, corr)
        with np.errstate(invalid="ignore"):
            val = np.where(c > 0, K * c - 2.0 * corr, np.where(c < 0, K * c, 0.0))
        better = val < out
        out = np.where(better, val, out)
        att = np.where(better, c >= 0, att)
    return out, att


def _modes_needed_vec(k, K, best):
    """:func:`flexarm.control.highmodes.yu_tail_modes_needed` per point."""
    n = 3.0 * K / math.pi
    for sig in (-1.0, 1.0):
        c = 1.0 - k + k * sig
        q = 5.0 * k**2 + (k**2 - k) * sig - 8.0 * k + 4.0
        with np.errstate(divide="ignore", invalid="ignore"):
            need = np.sqrt(K**3 * c * q / (12.0 * (K * c - best))) / math.pi
        n = np.where((c > 0) & (K * c > best), np.maximum(n, need), np.where(c > 0, np.inf, n))
    return np.minimum(np.ceil(n) + 2, TAIL_NMAX).astype(np.int64)


# ---------------------------------------------------------------------------
# the points
# ---------------------------------------------------------------------------


@dataclass
class YuBatch:
    """Stability degrees of G_yu at many points (arrays, one entry per point) and their certificates.

    Attributes
    ----------
    k, ki, length : ndarray
    value : ndarray
        The stability degree ``-sup Re p`` (1/T), as :func:`flexarm.control.stability.stability_degree`.
    attained : ndarray of bool
    label : ndarray of int
        The mode that limits it (0: the integrator), -1 the high-mode limit, -2 the tail bound.
    modes_computed : ndarray of int
        ``n_max``: modes 1..n_max solved exactly (before the certificate's additions).
    tail_infimum, tail_attained : ndarray
        The asymptotic tail bound of :func:`flexarm.control.highmodes.yu_tail` at ``n_max + 1``.
    failed : ndarray of bool
        Points the batch could not finish (continuation stalled, lost symmetry): to be solved alone.
    lens_modes : ndarray of int
        ``n_c`` of :func:`flexarm.control.certificate.yu_lens_modes`.
    lens_count : ndarray of int
        The roots found in the lens (conjugates counted; must be ``2 n_c + 1``).
    tail_from : ndarray of int
        First mode not computed: the proven bound covers all modes from here on.
    tail_bound : ndarray
        Proven lower bound of the decay of all modes ``>= tail_from``.
    lower_bound : ndarray
        Proven lower bound of the stability degree: the minimum over the roots found and ``tail_bound``.
    certified : ndarray of bool
        The count agrees, every computed mode is in its cell and ``lower_bound >= value - 1e-12 max(1, k_I)``.
    """

    k: np.ndarray
    ki: np.ndarray
    length: np.ndarray
    value: np.ndarray
    attained: np.ndarray
    label: np.ndarray
    modes_computed: np.ndarray
    tail_infimum: np.ndarray
    tail_attained: np.ndarray
    failed: np.ndarray
    lens_modes: np.ndarray
    lens_count: np.ndarray
    tail_from: np.ndarray
    tail_bound: np.ndarray
    lower_bound: np.ndarray
    certified: np.ndarray
    roots: tuple | None = None

    def limited_by(self, i: int) -> str:
        """The ``limited_by`` text of :class:`~flexarm.control.stability.StabilityDegree` for point i."""
        lab = int(self.label[i])
        if lab == 0:
            return "integrator"
        if lab > 0:
            return f"mode {lab}"
        if lab == -1:
            return "high-mode limit"
        return f"tail bound beyond mode {int(self.modes_computed[i])} (lower bound)"


_FIELDS = ("value", "attained", "label", "modes_computed", "tail_infimum", "tail_attained", "failed", "lens_modes",
           "lens_count", "tail_from", "tail_bound", "lower_bound", "certified")


class _Roots:
    """The upper-half roots found for each point (flattened): point index, label, value."""

    def __init__(self):
        self.pt, self.lab, self.val = [], [], []

    def add(self, pt, lab, val):
        self.pt.append(np.asarray(pt, dtype=np.int64))
        self.lab.append(np.asarray(lab, dtype=np.int64))
        self.val.append(np.asarray(val, dtype=complex))

    def arrays(self):
        if not self.pt:
            return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, complex)
        return np.concatenate(self.pt), np.concatenate(self.lab), np.concatenate(self.val)


def _solve_modes_batch(k, K, l, owner, n, roots=None, failed=None):
    """Closed-loop poles of modes ``n`` of the points ``owner`` (no integrator): easy by Newton, hard by
    continuation from k_I = 0 (per point, as :func:`flexarm.control.continuation.solve_modes`).
    Returns the upper-half poles (one per mode; hard modes: the tracked root with Im >= 0)."""
    kk, KK, ll = k[owner], K[owner], l[owner]
    p_open, gap, easy = _classify(kk, KK, ll, n)
    out = np.zeros(n.size, complex)
    e = np.flatnonzero(easy)
    if e.size:
        g = _guess(n[e], kk[e], KK[e])
        pe, conv = newton_batch(_family(kk[e], ll[e]), g, KK[e], maxstep=0.1 * gap[e])
        moved = ~conv | (np.abs(pe - g) > 0.2 * gap[e])
        out[e] = pe
        easy[e[moved]] = False
    hard = np.flatnonzero(~easy)
    if hard.size:
        # per point: its hard modes and their conjugates, continued together from k_I = 0
        pts, inv = np.unique(owner[hard], return_inverse=True)
        cnt = np.bincount(inv, minlength=pts.size)
        m = 2 * int(cnt.max())
        Z = np.zeros((pts.size, m), complex)
        sc = np.ones((pts.size, m))
        msk = np.zeros((pts.size, m), bool)
        slot = np.zeros(hard.size, np.int64)
        order = np.argsort(inv, kind="stable")
        starts = np.cumsum(cnt) - cnt
        slot[order] = np.arange(hard.size) - np.repeat(starts, cnt)
        Z[inv, slot] = p_open[hard]
        Z[inv, slot + cnt[inv]] = np.conj(p_open[hard])
        sc[inv, slot] = gap[hard]
        sc[inv, slot + cnt[inv]] = gap[hard]
        msk[inv, slot] = True
        msk[inv, slot + cnt[inv]] = True
        kp, Kp, lp = k[pts], K[pts], l[pts]
        Zc, ok = continuation_batch(_family(kp, lp), np.zeros(pts.size), Kp, Z, msk, sc)
        a, b = Zc[inv, slot], Zc[inv, slot + cnt[inv]]
        out[hard] = np.where(a.imag >= b.imag, a, b)
        if failed is not None:
            failed[pts[~ok]] = True
        # both roots of a hard mode real (a break-in) or a lost symmetry: the point is solved alone
        both_real = (a.imag == 0) & (b.imag == 0)
        lost = np.abs(a - np.conj(b)) > 1e-8 * np.maximum(1.0, np.abs(a))
        if failed is not None:
            failed[owner[hard[both_real | lost]]] = True
    return out


def yu_stability_degrees(k, ki, length, *, certify: bool = True, base_ki=None, group=None, n_first=None,
                         keep_roots: bool = False) -> YuBatch:
    """Exact stability degrees of G_yu (Eq. 20) at the points ``(k[i], ki[i])`` (arm length ``length[i]``).

    The numbers of :func:`flexarm.control.stability.stability_degree` point by point (to rounding),
    computed together; see the module docstring. ``certify`` adds the certificate of
    :mod:`flexarm.control.certificate` (else its fields are empty). ``base_ki`` (per point) replaces
    ``ki`` in the number of modes solved first (``max(200, 4 k_I^2)`` in |s_hat|): the loop of
    ``g G_yu(k')`` at gain k_I is that of G_yu(k') at ``k_I g``, with the modes of k_I.
    """
    k = np.ascontiguousarray(np.atleast_1d(np.asarray(k, dtype=float)))
    K = np.ascontiguousarray(np.atleast_1d(np.asarray(ki, dtype=float)))
    Kb = K if base_ki is None else np.broadcast_to(np.asarray(base_ki, dtype=float), K.shape)
    l = np.ascontiguousarray(np.broadcast_to(np.asarray(length, dtype=float), k.shape)).copy()
    g = np.zeros(k.shape) if group is None else np.broadcast_to(np.asarray(group, dtype=float), k.shape)
    key = np.stack([k, K, l, Kb, g])
    uniq, first_of, inv = np.unique(key, axis=1, return_index=True, return_inverse=True)
    if uniq.shape[1] < k.size and not keep_roots:  # the same point more than once: solve it once
        u = first_of
        b = yu_stability_degrees(k[u], K[u], l[u], certify=certify, base_ki=Kb[u], group=g[u],
                                 n_first=None if n_first is None else np.broadcast_to(n_first, k.shape)[u])
        inv = inv.ravel()
        return YuBatch(**{f: (getattr(b, f)[inv] if f not in ("k", "ki", "length") else v)
                          for f, v in (("k", k), ("ki", K), ("length", l), *((f, None) for f in _FIELDS))})
    P = k.size
    failed = np.zeros(P, bool)
    best = np.full(P, np.inf)
    label = np.zeros(P, np.int64)
    nmax = np.zeros(P, np.int64)
    roots = _Roots()
    if P == 0:
        z = np.zeros(0)
        return YuBatch(k, K, l, z, z.astype(bool), z.astype(int), z.astype(int), z, z.astype(bool), z.astype(bool),
                       z.astype(int), z.astype(int), z.astype(int), z, z, z.astype(bool))

    # rows: equal (k, l, group), sorted by k_I, cut into segments of at most ROW_SEGMENT points (the
    # segments run side by side); column j holds the j-th point of every row
    _, row = np.unique(np.stack([k, l, g]), axis=1, return_inverse=True)
    row = row.ravel()
    order = np.lexsort((K, row))
    cnt0 = np.bincount(row)
    pos = np.empty(P, np.int64)
    pos[order] = np.arange(P) - np.repeat(np.cumsum(cnt0) - cnt0, cnt0)
    seg = np.cumsum(-(-cnt0 // ROW_SEGMENT)) - (-(-cnt0 // ROW_SEGMENT))  # first segment id of each row
    row = seg[row] + pos // ROW_SEGMENT
    order = np.lexsort((K, row))
    R = int(row.max()) + 1
    cnt = np.bincount(row, minlength=R)
    first = np.cumsum(cnt) - cnt
    col_of = np.empty(P, np.int64)
    col_of[order] = np.arange(P) - np.repeat(first, cnt)
    grid = np.full((R, int(cnt.max())), -1, np.int64)
    grid[row[order], col_of[order]] = order
    rk, rl = np.zeros(R), np.zeros(R)
    rk[row], rl[row] = k, l

    # per row: the tracked roots (both halves) and labels, the previous gain and upper roots by label
    track = np.zeros((R, 0), complex)
    tlab = np.zeros((R, 0), np.int64)
    tmask = np.zeros((R, 0), bool)
    prev_K = np.zeros(R)
    prev_up = np.full((R, 0), np.nan + 0j)  # prev_up[r, n-1]: upper root of mode n at prev_K

    for j in range(grid.shape[1]):
        pts = grid[:, j]
        act = np.flatnonzero(pts >= 0)
        pa = pts[act]
        Kc = K[pa]
        kc, lc = rk[act], rl[act]
        fresh = prev_K[act] == 0.0
        nb = _n_base(Kb[pa]) if n_first is None else np.broadcast_to(np.asarray(n_first, np.int64), k.shape)[pa]
        own, n = _pairs(nb)
        p_open, gap, easy = _classify(kc[own], Kc[own], lc[own], n)
        e = np.flatnonzero(easy)
        pe = np.zeros(0, complex)
        if e.size:
            g = _guess(n[e], kc[own[e]], Kc[own[e]])
            pe, conv = newton_batch(_family(kc[own[e]], lc[own[e]]), g, Kc[own[e]], maxstep=0.1 * gap[e])
            bad = ~conv | (np.abs(pe - g) > 0.2 * gap[e])
            easy[e[bad]] = False
            e, pe = e[~bad], pe[~bad]
        hard = np.flatnonzero(~easy)
        # the set to continue: what the row tracks, plus the newly hard modes (and their conjugates)
        ta = track[act]
        la = tlab[act]
        ma = tmask[act]
        reset = fresh
        ta = np.where(reset[:, None], 0j, ta)
        ma = np.where(reset[:, None], False, ma)
        tracked_set = np.zeros((act.size, int(nb.max()) + 2), bool)
        rr_, cc_ = np.nonzero(ma)
        tracked_set[rr_, np.minimum(la[rr_, cc_], tracked_set.shape[1] - 1)] = True
        hr, hn = own[hard], n[hard]
        new = ~tracked_set[hr, hn]
        nr, nn = hr[new], hn[new]
        # start values of new modes: open-loop poles (fresh rows) or their root at the previous gain
        start = _poles(nn)
        old = ~fresh[nr]
        if np.any(old):
            pu = prev_up[act]
            have = np.zeros(nr.size, bool)
            idx = np.flatnonzero(old)
            inside = nn[idx] <= pu.shape[1]
            vals = np.full(idx.size, np.nan + 0j)
            vals[inside] = pu[nr[idx[inside]], nn[idx[inside]] - 1]
            have[idx] = np.isfinite(vals)
            start[idx] = vals
            # a newly hard mode without a root at the previous gain: solve it there (as the row would)
            miss = idx[~np.isfinite(vals)]
            if miss.size:
                start[miss] = _solve_modes_batch(kc, prev_K[act], lc, nr[miss], nn[miss])
        # assemble the padded set per active row: [integrator (fresh rows)] + tracked + new + conj(new)
        n_new = np.bincount(nr, minlength=act.size)
        n_old = ma.sum(axis=1)
        width = int((n_old + 2 * n_new + fresh).max()) if act.size else 0
        Z = np.zeros((act.size, width), complex)
        L = np.zeros((act.size, width), np.int64)
        M = np.zeros((act.size, width), bool)
        pos = np.zeros(act.size, np.int64)
        fr = np.flatnonzero(fresh)
        Z[fr, 0], L[fr, 0], M[fr, 0] = 0j, 0, True
        pos[fr] = 1
        if ma.size:
            rr_, cc_ = np.nonzero(ma)
            slot = pos[rr_] + (np.cumsum(np.ones_like(rr_)) - 1 - np.repeat(np.cumsum(n_old) - n_old, n_old))
            Z[rr_, slot], L[rr_, slot], M[rr_, slot] = ta[rr_, cc_], la[rr_, cc_], True
        pos += n_old
        if nr.size:
            o = np.argsort(nr, kind="stable")
            nr_s, nn_s, st_s = nr[o], nn[o], start[o]
            within = np.arange(nr_s.size) - np.repeat(np.cumsum(n_new) - n_new, n_new)
            s1 = pos[nr_s] + within
            s2 = s1 + n_new[nr_s]
            Z[nr_s, s1], L[nr_s, s1], M[nr_s, s1] = st_s, nn_s, True
            Z[nr_s, s2], L[nr_s, s2], M[nr_s, s2] = np.conj(st_s), nn_s, True
        # real open-loop start values are their own conjugates: never the case for G_yu (poles j (n pi)^2)
        scale = np.where(L == 0, _PI2, gap_of(np.maximum(L, 1)))
        K0 = np.where(fresh, 0.0, prev_K[act])
        Zc, ok = continuation_batch(_family(kc, lc), K0, Kc, Z, M, scale)
        # symmetry of the tracked set (as solve_modes checks it)
        sym_ok = _conjugate_closed(Zc, M)
        bad_rows = ~ok | ~sym_ok
        failed[pa[bad_rows]] = True
        # the poles of each point: tracked (Im >= 0) and easy; best and its label (by label order)
        up = M & (Zc.imag >= 0) & ~bad_rows[:, None]
        ur, uc = np.nonzero(up)
        own_all = np.concatenate([ur, own[e]])
        lab_all = np.concatenate([L[ur, uc], n[e]])
        val_all = np.concatenate([Zc[ur, uc], pe])
        o = _by_owner(own_all, lab_all)
        own_all, lab_all, val_all = own_all[o], lab_all[o], val_all[o]
        who, dmin = _first_minimum(own_all, -val_all.real, act.size)
        seen = who >= 0
        best[pa[seen]] = dmin[seen]
        label[pa[seen]] = lab_all[who[seen]]
        nmax[pa] = nb
        roots.add(pa[own_all], lab_all, val_all)
        # state for the next column of each row
        prev_K[act] = np.where(bad_rows, 0.0, Kc)
        nbm = int(nb.max())
        pu = np.full((act.size, nbm), np.nan + 0j)
        upper_lab = lab_all > 0
        pu[own_all[upper_lab], lab_all[upper_lab] - 1] = val_all[upper_lab]
        if prev_up.shape[1] < nbm:
            prev_up = np.concatenate([prev_up, np.full((R, nbm - prev_up.shape[1]), np.nan + 0j)], axis=1)
        prev_up[act] = np.nan
        prev_up[act, :nbm] = pu
        w = Zc.shape[1]
        if track.shape[1] < w:
            pad = w - track.shape[1]
            track = np.concatenate([track, np.zeros((R, pad), complex)], axis=1)
            tlab = np.concatenate([tlab, np.zeros((R, pad), np.int64)], axis=1)
            tmask = np.concatenate([tmask, np.zeros((R, pad), bool)], axis=1)
        track[act], tlab[act], tmask[act] = 0j, 0, False
        track[act, :w], tlab[act, :w], tmask[act, :w] = Zc, L, M & ~bad_rows[:, None]

    # the tail: modes beyond n_max until the asymptotic bound clears the minimum (as stability_degree)
    tail_inf, tail_att = _tail_vec(k, K, nmax + 1)
    loop = ~failed & ~((tail_inf >= best) | ~tail_att | (nmax >= TAIL_NMAX))
    while np.any(loop):
        i = np.flatnonzero(loop)
        need = _modes_needed_vec(k[i], K[i], best[i])
        top = np.minimum(np.maximum(need, 2 * nmax[i]), TAIL_NMAX)
        lo = nmax[i] + 1
        while True:  # chunks of at most ~2e5 roots
            cnts = np.maximum(top - lo + 1, 0)
            if not np.any(cnts):
                break
            cum = np.cumsum(cnts)
            take = cnts.copy()
            if cum[-1] > 200_000:
                take = np.minimum(cnts, max(1, 200_000 // max(1, int(np.count_nonzero(cnts)))))
            o, nn = _pairs(take, lo - 1)
            pts = i[o]
            p = _solve_modes_batch(k, K, l, pts, nn, roots, failed)
            roots.add(pts, nn, p)
            # the first minimum per point (modes in increasing order) replaces best if strictly below it
            who, dmin = _first_minimum(pts, -p.real, P)
            better = (who >= 0) & (dmin < best)
            best[better] = dmin[better]
            label[better] = nn[who[better]]
            lo = lo + take
        nmax[i] = top
        tail_inf[i], tail_att[i] = _tail_vec(k[i], K[i], nmax[i] + 1)
        loop[i] = ~failed[i] & ~((tail_inf[i] >= best[i]) | ~tail_att[i] | (nmax[i] >= TAIL_NMAX))
    value = best.copy()
    attained = np.ones(P, bool)
    use_tail = tail_inf < best
    value[use_tail] = tail_inf[use_tail]
    attained[use_tail] = tail_att[use_tail]
    label[use_tail] = np.where(tail_att[use_tail], -2, -1)

    cert = dict(lens_modes=np.zeros(P, np.int64), lens_count=np.zeros(P, np.int64), tail_from=nmax + 1,
                tail_bound=np.full(P, -np.inf), lower_bound=np.full(P, -np.inf), certified=np.zeros(P, bool))
    if certify:
        cert = _certify(k, K, l, nmax, value, label, roots, failed)
    out = YuBatch(k, K, l, value, attained, label, nmax, tail_inf, tail_att, failed, **cert)
    if keep_roots:
        out.roots = roots.arrays()
    return out


def gap_of(n):
    """Spacing of the open-loop poles around mode n (``min`` of both sides), as in ``_classify``."""
    nf = np.asarray(n, dtype=float)
    p = _poles(nf)
    below = np.where(nf == 1, 0.0, _poles(np.maximum(nf - 1, 1)))
    return np.minimum(np.abs(p - below), np.abs(_poles(nf + 1) - p))


def _conjugate_closed(Z, M):
    """Per row: the masked roots are closed under conjugation (the check of ``solve_modes``)."""
    nan = np.nan + 0j
    up = np.sort(np.where(M & (Z.imag > 0), Z, nan), axis=1)  # complex: by real, then imaginary part
    lo = np.sort(np.where(M & (Z.imag < 0), np.conj(Z), nan), axis=1)
    n_up = (M & (Z.imag > 0)).sum(axis=1)
    n_lo = (M & (Z.imag < 0)).sum(axis=1)
    with np.errstate(invalid="ignore"):
        d = np.abs(up - lo) / np.maximum(1.0, np.abs(up))
    d = np.where(np.isnan(d), 0.0, d)
    return (n_up == n_lo) & ~(d > 1e-8).any(axis=1)


def _first_minimum(owner, values, size):
    """Per owner: the index of the first entry (in array order) attaining the minimum, and the minimum
    (``-1``, ``inf`` for owners without entries)."""
    dmin = np.full(size, np.inf)
    np.minimum.at(dmin, owner, values)
    hit = np.flatnonzero(values == dmin[owner])
    who = np.full(size, -1, np.int64)
    own, fi = np.unique(owner[hit], return_index=True)
    who[own] = hit[fi]
    return who, dmin


def _certify(k, K, l, nmax, value, label, roots, failed):
    """The certificate of :mod:`flexarm.control.certificate` for every point (see :class:`YuBatch`)."""
    P = k.size
    nc = yu_lens_modes(k, K)
    ok = ~failed
    # every mode up to max(n_max, n_c) is needed for the count: add the missing ones
    top = np.maximum(nmax, nc)
    i = np.flatnonzero((top > nmax) & ok)
    if i.size:
        o, nn = _pairs(top[i] - nmax[i], nmax[i])
        roots.add(i[o], nn, _solve_modes_batch(k, K, l, i[o], nn, failed=failed))
    # the proven bound from the first mode not computed; more modes while it is below an attained value
    tail_from = top + 1
    bound, valid = yu_tail_certificate(k, K, tail_from)
    tol = 1e-12 * np.maximum(1.0, K)
    exact = label >= 0  # the value is the decay of a root found (not a limit or an asymptotic bound)
    cap = top + CERTIFY_EXTRA
    while True:
        want = ok & ~failed & exact & (~valid | (bound < value - tol)) & (tail_from - 1 < cap)
        i = np.flatnonzero(want)
        if i.size == 0:
            break
        cur = tail_from[i] - 1
        new_to = np.minimum(np.maximum(2 * cur, cur + 8), np.minimum(cap[i], TAIL_NMAX))
        o, nn = _pairs(new_to - cur, cur)
        roots.add(i[o], nn, _solve_modes_batch(k, K, l, i[o], nn, failed=failed))
        tail_from[i] = new_to + 1
        bound[i], valid[i] = yu_tail_certificate(k[i], K[i], tail_from[i])
    pt, lab, val = roots.arrays()
    # the count: upper-half roots (reals once, the others with their conjugates) with Re beta < x_c
    xc = (nc + 0.5) * np.pi
    beta_re = np.sqrt(-1j * val).real
    inside = beta_re < xc[pt]
    w = np.where(val.imag > 0, 2, 1)
    count = np.bincount(pt[inside], weights=w[inside], minlength=P).astype(np.int64)
    # every computed mode beyond n_c lies in its own cell, and the roots in the lens are distinct
    cell = lab > nc[pt]
    cell_ok = np.ones(P, bool)
    np.logical_and.at(cell_ok, pt[cell], np.abs(beta_re[cell] - lab[cell] * np.pi) < 0.5 * np.pi)
    distinct = _distinct(pt[inside], val[inside], P)
    dmin = np.full(P, np.inf)
    np.minimum.at(dmin, pt, -val.real)
    lower = np.minimum(dmin, np.where(valid, bound, -np.inf))
    certified = ok & ~failed & exact & (count == 2 * nc + 1) & cell_ok & distinct & valid & (lower >= value - tol)
    return dict(lens_modes=nc, lens_count=count, tail_from=tail_from, tail_bound=np.where(valid, bound, -np.inf),
                lower_bound=lower, certified=certified)


def _distinct(pt, val, P):
    """Per point: the roots given are pairwise distinct (relative 1e-9; neighbours in both orderings)."""
    out = np.ones(P, bool)
    for key in ((val.imag, val.real, pt), (val.real, val.imag, pt)):
        o = np.lexsort(key)
        p_, v_ = pt[o], val[o]
        dup = (p_[1:] == p_[:-1]) & (np.abs(v_[1:] - v_[:-1]) <= 1e-9 * (1.0 + np.abs(v_[1:])))
        out[p_[1:][dup]] = False
    return out
