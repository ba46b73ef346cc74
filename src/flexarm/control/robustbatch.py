r"""Stability degrees of many perturbed plants (:class:`flexarm.control.robust.RobustPlant`) at once.

:func:`robust_stability_degrees` gives the numbers of
:func:`flexarm.control.robust.robust_stability_degree` for a list of plants and gains, computed
together: the algorithm of :func:`flexarm.control.stability.stability_degree` (the integrator and
the low modes continued in k_I from 0 with one adaptive step per plant, the others by Newton from
the first-order guess, modes added until the plant's tail bound clears the minimum) with every
array operation over all plants (:mod:`flexarm.control.batch` for Newton and the continuation).
Each plant's open-loop data are the plant's own formulas evaluated for all plants at once (the
perturbed frequencies by one bracketed Newton, each plant's as far as it needs them; the tail
profile on each plant's grid, as far as a bound shows the rest of the grid cannot change it).

Which path a plant takes:

* only sensor gain errors: ``G = g G_yu(k')``, the batch of G_yu (:mod:`flexarm.control.batch`) at
  ``(k', k_I g)``, with its certificate;
* a hub-inertia error and/or damping, no delay: the batch of this module (the certificate of the
  plant's asymptotic tail, as :meth:`RobustPlant.tail` states it);
* a delay, undamped, ``k_I g tau_d/T <= MAX_KI_DELAY``: the path of ``robust._boxed_stability_degree`` in
  the batch -- each plant's search box, the integrator and the modes in it continued, their number
  checked against the argument-principle count of chi in the box (every plant's contour at once,
  :func:`flexarm.analysis.contour.rectangle_windings`, with the refinement of the one-by-one count), then
  the modes and the Lambert tail of the delay. Without an inertia error chi is the lean form of G_yu with the
  delay (:func:`flexarm.control.batch.yu_delay_chi`), the count right of -X has a closed
  form (:mod:`flexarm.control.delaycount`: the roots found must fill it, each mode in its own cell), and of
  the ~11,600 tail modes only those are solved whose proven enclosure may reach the Lambert limit
  (:mod:`flexarm.control.delaytail`); the others cannot change the value, label or mode count;
* a plant the batch cannot finish (a stalled continuation, lost symmetry, a box count that exceeds the
  roots continued: a retarded root in the box, which the one-by-one region search finds), a delay with
  damping, or a gain the exact solver refuses: one by one with
  :func:`~flexarm.control.robust.robust_stability_degree`.
"""

from __future__ import annotations

import math

import numpy as np

from ..analysis.contour import rectangle_windings
from ..model.roots import clamped_pinned_values, newton_bracketed
from ..model.special import SERIES_RADIUS, beta_from_shat, terms, terms_real
from ..model.transfer import reduced_derivatives
from .batch import (
    _by_owner,
    _conjugate_closed,
    _first_minimum,
    _pairs,
    continuation_batch,
    newton_batch,
    yu_delay_chi,
    yu_stability_degrees,
)
from .delaycount import region_modes
from .delaytail import unproven_modes
from .highmodes import TAIL_NMAX
from .robust import MAX_KI_DELAY, RobustPlant, _lambertw_real, robust_stability_degree
from .stability import StabilityDegree

__all__ = ["robust_stability_degrees"]

_SQRT2 = math.sqrt(2.0)
_GRID = np.geomspace(1.0, 1e7, 3000)  # the grid of RobustPlant._grid, relative to its first beta
_CHUNK = 1 << 17  # modes solved together in the tail loop
_BLOCK = 4096  # elements of chi evaluated together (the temporaries stay in cache)
_CUT_NOTE = "estimate above omega_cut (a lower bound; the modes computed exactly are all above it)"


class _Family:
    """The formulas of :class:`RobustPlant` for many plants: arrays indexed by plant."""

    def __init__(self, plants):
        self.plants = plants
        self.P = len(plants)
        f = np.array
        self.keff = f([p.k_eff for p in plants], dtype=float)
        self.g = f([p.gain for p in plants], dtype=float)
        self.deps = f([p.delta_eps for p in plants], dtype=float)
        self.c = f([p.c_hat for p in plants], dtype=float)
        self.l = f([p.length for p in plants], dtype=float)
        self.n_real = f([p.n_real for p in plants], dtype=np.int64)
        self.cut = f([p.omega_cut for p in plants], dtype=float)
        self.tau = f([p.tau_hat for p in plants], dtype=float)
        self.damped = np.isfinite(self.cut)
        self.plain = (self.deps == 0) & (self.c == 0)  # G = g G_yu(k') e^{-s tau}
        self._w = np.zeros((self.P, 0))
        self._have = np.zeros(self.P, np.int64)  # per plant: the frequencies 1..have are in _w
        self.max_modes = np.where(self.damped, 0, TAIL_NMAX + 10).astype(np.int64)
        d = np.flatnonzero(self.damped)
        if d.size:
            self.max_modes[d] = self.n_real[d] + self.count_omega(d, self.cut[d])
        self.p1, self.p2 = _real_poles(self.deps, self.c, self.n_real > 0)

    # -- open-loop frequencies -------------------------------------------------------
    def omega(self, idx, m):
        """``w_m`` of the oscillatory modes m (1-based) of plants idx (broadcast): ``(m pi)^2`` without an inertia
        error; else each plant's frequencies computed as far as it needs them (at least doubling), all plants' new
        ones together (a mode's value does not depend on which others are computed with it)."""
        m = np.asarray(m, dtype=np.int64)
        idx = np.broadcast_to(idx, m.shape)
        out = (m * np.pi) ** 2
        pert = self.deps[idx] != 0
        if np.any(pert):
            ip, mp = idx[pert], m[pert]
            need = np.zeros(self.P, np.int64)
            np.maximum.at(need, ip, mp)
            short = np.flatnonzero(need > self._have)
            if short.size:
                self._extend(short, np.maximum(need[short], 2 * self._have[short]))
            out[pert] = self._w[ip, mp - 1]
        return out

    def _extend(self, rows, upto):
        have = self._have[rows]
        width = int(upto.max())
        if width > self._w.shape[1]:
            w = np.full((self.P, max(width, 2 * self._w.shape[1])), np.nan)
            w[:, :self._w.shape[1]] = self._w
            self._w = w
        cnt = upto - have
        owner = np.repeat(rows, cnt)
        mode = np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt) + np.repeat(have, cnt) + 1
        self._w[owner, mode - 1] = _frequencies(mode, self.deps[owner])
        self._have[rows] = upto

    def share_frequencies(self):
        """Give each plant's own cache the frequencies computed here (the fallbacks and later calls use them)."""
        for i, p in enumerate(self.plants):
            have = p._cache.get("omega")
            if self._have[i] and (have is None or have.size < self._have[i]):
                w = self._w[i, :self._have[i]].copy()
                w.flags.writeable = False
                p._cache["omega"] = w

    def count_omega(self, idx, radius):
        """``RobustPlant._count_omega`` per plant."""
        radius = np.asarray(radius, dtype=float)
        out = np.zeros(idx.size, np.int64)
        pos = radius > 0
        if not np.any(pos):
            return out
        guess = np.zeros(idx.size, np.int64)
        with np.errstate(invalid="ignore"):
            guess[pos] = (np.sqrt(radius[pos]) / math.pi).astype(np.int64) + 3
        top = int(guess.max())
        cols = np.arange(1, top + 1)[None, :]
        g = guess[pos, None]
        w = self.omega(idx[pos, None], np.where(cols <= g, cols, 1))  # each plant's frequencies 1..guess
        out[pos] = np.sum((w <= radius[pos, None]) & (cols <= g), axis=1)
        return out

    def mode_count(self, idx, radius):
        n = self.n_real[idx] + self.count_omega(idx, np.minimum(radius, self.cut[idx]))
        return np.minimum(n, self.max_modes[idx])

    def poles(self, idx, n):
        n = np.asarray(n, dtype=np.int64)
        out = np.zeros(n.shape, complex)
        m = n - self.n_real[idx]
        osc = m >= 1
        if np.any(osc):
            w = self.omega(idx[osc], m[osc])
            cut = self.cut[idx[osc]]
            w = np.where(np.isfinite(cut) & ~(w <= cut * 1.0000001), np.inf, w)
            c = self.c[idx[osc]]
            if np.any(c != 0):
                zeta = 0.5 * c * w
                with np.errstate(invalid="ignore"):
                    dam = w * (-zeta + 1j * np.sqrt(1.0 - zeta * zeta))
                dam = np.where(np.isfinite(w), dam, 1j * np.inf)
                with np.errstate(invalid="ignore"):
                    out[osc] = np.where(c == 0, 1j * w, dam)
            else:
                out[osc] = 1j * w
        r = self.n_real[idx] > 0
        out[r & (n == 1)] = self.p1[idx[r & (n == 1)]]
        out[r & (n == 2)] = self.p2[idx[r & (n == 2)]]
        return out

    # -- the transfer function ---------------------------------------------------------
    def _num_den(self, idx, s, derivative):
        """``RobustPlant.num_den`` with per-element parameters (:func:`_reduced`: the same functions)."""
        s = np.asarray(s, dtype=complex)
        c = self.c[idx]
        damped = c > 0
        if np.any(damped):
            wsq = np.sqrt(1.0 + c * s)
            se = np.where(damped, s / wsq, s)
            dse = np.where(damped, (1.0 + 0.5 * c * s) / wsq**3, 1.0)
        else:
            se, dse = s, 1.0
        t, d = _reduced(se, derivative)
        ke, g, de, l = self.keff[idx], self.g[idx], self.deps[idx], self.l[idx]
        z2 = se * se
        num = g * (2.0 * t["scale"] + (1.0 - ke) * t["Pr2"] + ke * t["Qr2"])
        den = 2.0 * l * (t["Sr"] + 0.5 * de * z2 * t["Rr"])
        tau = self.tau[idx]
        delayed = bool(np.any(tau > 0))
        if delayed:  # num e^{-s tau}; both times exp(min(0, Re s) tau) (|E| <= 1); no delay: factors 1
            extra = np.exp(np.minimum(0.0, s.real) * tau)
            E = np.exp(-s * tau + np.minimum(0.0, s.real) * tau)
        if not derivative:
            return (num * E, den * extra) if delayed else (num, den)
        dnum = g * ((1.0 - ke) * d["Pr"] + ke * d["Qr"]) * dse
        dden = 2.0 * l * (d["Sr"] + 0.5 * de * (2.0 * se * t["Rr"] + z2 * d["Rr"])) * dse
        if delayed:
            dnum = (dnum - tau * num) * E
            dden = dden * extra
            num = num * E
            den = den * extra
        return num, den, dnum, dden

    def chi(self, idx, s, K):
        """``(chi, dchi/ds, dchi/dK)`` of :func:`flexarm.control.continuation.characteristic`."""
        return _blocked(self._chi, 3, idx, s, K)

    def _chi(self, idx, s, K):
        plain = self.plain[idx]
        if plain.all():  # no inertia error, undamped: the lean form of G_yu with the delay
            return yu_delay_chi(s, self.keff[idx], K, self.l[idx], self.g[idx], self.tau[idx])
        if plain.any():
            s, K = np.broadcast_arrays(np.asarray(s, dtype=complex), K)
            out = [np.empty(s.shape, complex) for _ in range(3)]
            for part in (plain, ~plain):
                for o, v in zip(out, self._chi(idx[part], s[part], K[part]), strict=True):
                    o[part] = v
            return tuple(out)
        num, den, dnum, dden = self._num_den(idx, s, True)
        l = self.l[idx]
        return s * den + K * l * num, den + s * dden + K * l * dnum, l * num

    def residues(self, idx, n):
        """Residues of num/den at the open-loop poles n; without an inertia error or damping in closed form,
        ``j g c_n (n pi)^2 e^{-j (n pi)^2 tau} / l`` (``N = sinh(n pi) [(1 - k') (-1)^n + k']`` and
        ``d den/ds = -j l (-1)^n sinh(n pi)/(n pi)^3`` at ``beta = n pi``)."""
        p = self.poles(idx, n)
        out = np.full(p.shape, np.nan + 0j)
        ok = np.isfinite(p)
        plain = ok & (self.deps[idx] == 0) & ~self.damped[idx]  # no real poles: label n is beta = n pi
        if np.any(plain):
            i, nn = idx[plain], n[plain]
            B2 = (nn * math.pi) ** 2
            c = 1.0 - self.keff[i] + self.keff[i] * np.where(nn % 2 == 1, -1.0, 1.0)
            out[plain] = 1j * self.g[i] * c * B2 * np.exp(-1j * B2 * self.tau[i]) / self.l[i]
            ok &= ~plain
        if np.any(ok):
            out[ok] = _blocked(self._residue, 1, idx[ok], p[ok])[0]
        return out

    def _residue(self, idx, p):
        num, _, _, dden = self._num_den(idx, p, True)
        return (num / dden,)

    # -- high modes ----------------------------------------------------------------------
    def _asym_both(self, idx, beta):
        """``RobustPlant._asym_parts`` for both parities ``(odd, even)``, without trigonometry: with
        ``u = atan2(-x, 1 - x) + pi/4``, ``cos u = 1/(sqrt2 r)`` and ``sin u = (1 - 2x)/(sqrt2 r)``,
        ``r^2 = x^2 + (1 - x)^2`` (the same function; rounding differs)."""
        x = (0.5 * self.deps[idx]) * (beta * beta * beta)
        r2 = x * x + (1.0 - x) * (1.0 - x)
        ke, g = self.keff[idx], self.g[idx]
        a = g * (1.0 - ke) * (1.0 - 2.0 * x) / r2
        b = g * ke / np.sqrt(r2)
        return a - b, a + b

    def _profile(self, idx, K, beta):
        """``RobustPlant._profile``; ``idx``, ``K`` broadcast against ``beta``. With a delay the worst phase of
        ``w e^{w tau} = -d e^{zeta w tau} e^{-j phi}`` (principal Lambert W), evaluated only where there is one."""
        Kg = K * self.g[idx]
        with np.errstate(divide="ignore"):
            marg = np.where(beta >= 3.0 * Kg, (6.0 + 4.0 * Kg) / beta, np.inf)
        w = beta * beta
        c = self.c[idx]
        zw = 0.5 * c * w * w
        tau = np.broadcast_to(self.tau[idx], np.shape(beta))
        dl = np.flatnonzero(tau > 0) if np.any(tau > 0) else None
        if dl is not None:
            zeta = np.broadcast_to(0.5 * c * w, np.shape(beta)).ravel()[dl]
            td = tau.ravel()[dl]
            md = np.broadcast_to(marg, np.shape(beta)).ravel()[dl]
            wd = np.broadcast_to(w, np.shape(beta)).ravel()[dl]
        out = None
        for parts in self._asym_both(idx, beta):
            d = K * parts
            with np.errstate(invalid="ignore", over="ignore"):
                v = d - marg * np.abs(d)
                if dl is not None:
                    v = np.array(np.broadcast_to(v, np.shape(beta)), copy=True)
                    amp = np.abs(np.broadcast_to(d, np.shape(beta)).ravel()[dl]) * (1.0 + md) * \
                        np.exp(zeta * wd * td) / np.sqrt(1.0 - zeta**2)
                    v.ravel()[dl] = -_lambertw_real(amp * td) / td
            v = np.where(np.isfinite(marg), v, -np.inf) + zw
            out = v if out is None else np.minimum(out, v)
        return out

    def _rest_bound(self, idx, K, beta):
        """Lower bound of the profile at every grid point ``>= beta`` (per plant): the margin and the first-order
        decay shrink beyond it, the damping term grows (``-inf`` where no bound is known)."""
        Kg = K * self.g[idx]
        ke = self.keff[idx]
        x = 0.5 * np.abs(self.deps[idx]) * beta * beta * beta
        with np.errstate(divide="ignore", invalid="ignore"):
            marg = (6.0 + 4.0 * Kg) / beta
            # |x| >= 1: |(1 - 2x)/r^2| <= 3/|x|, 1/r <= 1/|x|; dI = 0: the decay k_I g c of each parity, constant
            dmax = np.where(self.deps[idx] == 0, Kg * (np.abs(1.0 - ke) + np.abs(ke)) * 2.0,
                            Kg * (3.0 * np.abs(1.0 - ke) + np.abs(ke)) / x)
            d0 = np.where(self.deps[idx] == 0, np.minimum(K * self.g[idx] * (1.0 - 2.0 * ke), K * self.g[idx]), -np.inf)
            zw = 0.5 * self.c[idx] * beta**4
            bound = np.where(self.deps[idx] == 0, d0 - marg * np.abs(dmax) * 0.5, -(1.0 + marg) * dmax) + zw
        tau = self.tau[idx]
        dl = np.flatnonzero(tau > 0)
        if dl.size:  # the worst-phase decay -W0(|d| (1 + margin) tau)/tau grows as |d| and the margin shrink
            dz = np.maximum(np.abs(1.0 - 2.0 * ke[dl]), 1.0) * np.abs(Kg[dl])
            amp = np.where(self.deps[idx][dl] == 0, dz, np.abs(dmax[dl])) * (1.0 + marg[dl])
            with np.errstate(invalid="ignore"):
                bd = -_lambertw_real(amp * tau[dl]) / tau[dl]
            bound[dl] = np.where(self.c[idx][dl] == 0, bd, -np.inf)  # damped: e^{zeta w tau} grows (no bound)
        ok = (beta >= 3.0 * Kg) & ((self.deps[idx] == 0) | (x >= 1.0)) & np.isfinite(bound)
        return np.where(ok, bound - 1e-6 * np.abs(bound), -np.inf)

    def _scan(self, idx, K, beta_from, best=None):
        """The minimum of the profile on each plant's grid from ``beta_from`` (and, with ``best``, the last grid point
        below it and the first point of the minimum), evaluated in blocks of 128 points until :meth:`_rest_bound`
        shows that the rest of the grid can change neither (the last point below ``best`` is known at once when it
        is the grid's last point). Returns ``(L, beta_last_bad, beta_argmin)``."""
        n = idx.size
        L = np.full(n, np.inf)
        at_min = np.full(n, np.nan)
        last_bad = np.full(n, np.nan)
        alive = np.arange(n)
        cut = self.cut[idx]
        with np.errstate(invalid="ignore", divide="ignore"):  # past the last point <= sqrt(omega_cut): no more
            stop = np.where(np.isfinite(cut), np.searchsorted(_GRID, np.sqrt(cut) / beta_from, side="right") + 1,
                            _GRID.size)
        known = np.zeros(n, bool)  # the last bad point is the grid's last point: only L and its place remain
        if best is not None:
            u = np.flatnonzero(~np.isfinite(cut))
            if u.size:
                end = beta_from[u] * _GRID[-1]
                known[u] = self._profile(idx[u], K[u], end) < best[u]
                last_bad[u[known[u]]] = end[known[u]]
        for lo in range(0, _GRID.size, 128):
            alive = alive[stop[alive] > lo]
            if alive.size == 0:
                break
            hi = min(lo + 128, _GRID.size)
            ii = idx[alive]
            g = beta_from[alive, None] * _GRID[None, lo:hi]
            with np.errstate(invalid="ignore"):  # the plant's own test of each point
                valid = ~np.isfinite(cut[alive])[:, None] | (g <= np.sqrt(cut[alive])[:, None])
            if lo == 0:
                valid[:, 0] = True  # the first point, beta_from (a grid with no point below the cut is [beta_from])
            v = np.where(valid, self._profile(ii[:, None], K[alive][:, None], g), np.inf)
            j = np.argmin(v, axis=1)
            vm = v[np.arange(alive.size), j]
            new = vm < L[alive]
            at_min[alive[new]] = g[np.flatnonzero(new), j[new]]
            L[alive] = np.minimum(L[alive], vm)
            if best is not None:
                bad = v < best[alive, None]
                has = bad.any(axis=1)
                lastc = bad.shape[1] - 1 - np.argmax(bad[:, ::-1], axis=1)
                rows = np.flatnonzero(has & ~known[alive])
                last_bad[alive[rows]] = g[rows, lastc[rows]]
            if hi >= _GRID.size:
                break
            rest = self._rest_bound(ii, K[alive], beta_from[alive] * _GRID[hi])
            done = rest > L[alive]
            if best is not None:
                done &= (rest >= best[alive]) | known[alive]
            alive = alive[~done]
        return L, last_bad, at_min

    def search_box(self, idx, ki):
        """``robust._search_box`` per plant: ``(X, X_r, Y, N)``, the box ``[-X, X_r] x [-Y, Y]`` whose count checks
        the roots found and the last mode label N inside it (doubled until the retarded chain has left the box)."""
        K = ki * self.g[idx]
        X = 3.0 * K * (1.0 + np.abs(self.keff[idx])) + 10.0
        c = self.c[idx]
        with np.errstate(divide="ignore"):
            X = np.where(c > 0, np.minimum(X, 0.5 / c), X)
        Xr = np.maximum(60.0, 3.0 * K * (1.0 + np.abs(self.keff[idx])) + 10.0)
        neg = np.flatnonzero(self.deps[idx] < 0)
        if neg.size:
            Xr[neg] = np.maximum(Xr[neg], 4.0 * self.poles(idx[neg], np.ones(neg.size, np.int64)).real)
        nr, mx = self.n_real[idx], self.max_modes[idx]
        N = np.minimum(np.maximum(self.mode_count(idx, np.maximum(200.0, 4.0 * ki * ki)), nr + 2), mx)
        Y = np.zeros(idx.size)
        a = np.arange(idx.size)
        for _ in range(12):
            ia = idx[a]
            m = N[a] - nr[a]
            Y[a] = 0.5 * (self.omega(ia, m) + self.omega(ia, m + 1))
            s = -X[a] + 1j * Y[a]
            num, den = self._num_den(ia, s, False)
            tau = self.tau[ia]
            # where the retarded chain is at height Y: |exp(-s tau)| = |s den| / (k_I l |num|) at s = -X + jY
            with np.errstate(divide="ignore", invalid="ignore"):
                num0 = np.abs(num) * np.exp(-X[a] * tau)
                re_chain = -np.log(np.abs(s * den) / (ki[a] * self.l[ia] * num0)) / tau
            stop = (tau == 0) | (re_chain < -X[a]) | ~np.isfinite(re_chain) | (N[a] >= mx[a])
            a = a[~stop]
            if a.size == 0:
                break
            N[a] = np.minimum(2 * N[a], mx[a])
        return X, Xr, Y, N

    def _beyond_cut(self, idx, K):
        with np.errstate(divide="ignore"):
            tau = self.tau[idx]
            return np.minimum(0.98 / self.c[idx], np.where(tau > 0, 1.0 / np.where(tau > 0, tau, 1.0), np.inf)) \
                - 3.0 * K * self.g[idx]

    def tail(self, idx, K, n_from):
        """``RobustPlant.tail`` (not sensor-only): ``(infimum, attained, above_cut)`` per plant."""
        inf = np.zeros(idx.size)
        att = np.zeros(idx.size, bool)
        cutk = np.zeros(idx.size, bool)
        m_from = np.maximum(n_from - self.n_real[idx], 1)
        damped = self.damped[idx]
        first = self.omega(idx, m_from)
        beyond = damped & ((n_from > self.max_modes[idx]) | (first > self.cut[idx]))
        b = np.where(damped, self._beyond_cut(idx, K), np.inf)
        inf[beyond], cutk[beyond] = b[beyond], True
        rest = np.flatnonzero(~beyond)
        if rest.size:
            ii = idx[rest]
            b0 = np.maximum(np.sqrt(first[rest]), (m_from[rest] - 0.75) * math.pi)
            dm = damped[rest]
            # dI = 0 with a delay (undamped): the decay rates come arbitrarily close to the Lambert limit, which
            # is the bound once the relative margin beyond the first mode is below 1e-3
            dz = (self.deps[ii] == 0) & (self.tau[ii] > 0) & ~dm
            Kg = K[rest] * self.g[ii]
            with np.errstate(divide="ignore"):
                mrel = np.where(b0 >= 3.0 * Kg, (6.0 + 4.0 * Kg) / b0, np.inf)
            at_limit = dz & (mrel <= 1e-3)
            L = np.full(rest.size, np.inf)
            sc = np.flatnonzero(~at_limit)
            if sc.size:
                L[sc] = self._scan(ii[sc], K[rest][sc], b0[sc])[0]
            lim = np.zeros(rest.size)
            if np.any(dz):
                lim[dz] = self.lambert_limit(ii[dz], K[rest][dz])
            bb = b[rest]
            use_cut = dm & (bb < L)
            lim_ok = ~dm & ~dz & (L >= 0.0)  # dI != 0 undamped: the decay rates tend to 0
            inf[rest] = np.where(use_cut, bb, np.where(lim_ok, 0.0, np.where(dz, np.minimum(L, lim), L)))
            att[rest] = ~use_cut & ~lim_ok & ~at_limit
            cutk[rest] = use_cut
        return inf, att, cutk

    def lambert_limit(self, idx, K):
        """``-W0(k_I g max|c_n| tau)/tau``, the limit of the decay rates with a delay and no inertia error (the
        worst phase, both parities); NaN for the other plants."""
        t, ke, Kg = self.tau[idx], self.keff[idx], K * self.g[idx]
        with np.errstate(invalid="ignore", divide="ignore"):
            lim = -np.maximum(_lambertw_real(np.abs(Kg * (1.0 - 2.0 * ke)) * t), _lambertw_real(np.abs(Kg) * t)) / t
        return np.where((self.deps[idx] == 0) & (t > 0), lim, np.nan)

    def tail_modes_needed(self, idx, K, best):
        """``RobustPlant.tail_modes_needed`` (not sensor-only) per plant."""
        dz = (self.deps[idx] == 0) & (self.tau[idx] > 0) & (self.c[idx] == 0)  # up to the margin 1e-3
        last, at_min = np.full(idx.size, np.nan), np.full(idx.size, np.nan)
        end = math.pi * _GRID[-1]
        known = np.zeros(idx.size, bool)  # the grid's last point is below best: b is the margin's point
        if np.any(dz):
            d = np.flatnonzero(dz)
            known[d] = self._profile(idx[d], K[d], np.full(d.size, end)) < best[d]
            last[known] = end
        sc = np.flatnonzero(~known)
        if sc.size:
            _, last[sc], at_min[sc] = self._scan(idx[sc], K[sc], np.full(sc.size, math.pi), best[sc])
        anyb = np.isfinite(last)
        with np.errstate(invalid="ignore"):
            b = np.minimum(last * 1.01, 2.0 * at_min)
            b = np.where(dz, np.minimum(last * 1.01, 1.01e3 * (6.0 + 4.0 * K * self.g[idx])), b)
            m = np.where(anyb, np.ceil(b / math.pi), 0).astype(np.int64) + 2
        n = np.minimum(np.minimum(self.n_real[idx] + m, TAIL_NMAX), self.max_modes[idx])
        return np.where(anyb, n, self.n_real[idx] + 2)


def _blocked(fun, n_out, idx, s, *more):
    """``fun(idx, s, *more)`` (elementwise, ``n_out`` complex arrays) on a long 1-d ``s`` in blocks of ``_BLOCK``
    elements: the same values, with the temporaries in cache."""
    s = np.asarray(s, dtype=complex)
    if s.ndim != 1 or s.size <= 2 * _BLOCK:
        return fun(idx, s, *more)
    idx = np.broadcast_to(idx, s.shape)
    more = [np.broadcast_to(m, s.shape) for m in more]
    out = [np.empty(s.shape, complex) for _ in range(n_out)]
    for lo in range(0, s.size, _BLOCK):
        sl = slice(lo, lo + _BLOCK)
        for o, v in zip(out, fun(idx[sl], s[sl], *(m[sl] for m in more)), strict=True):
            o[sl] = v
    return tuple(out)


def _cplx(re, im):
    z = np.empty(np.shape(re), complex)
    z.real, z.imag = re, im
    return z


def _reduced(s, derivative):
    """The reduced functions ``S/beta^2, P/beta - 2, Q/beta - 2, R/beta^3`` of :func:`flexarm.model.special.terms`
    (scaled) at ``beta = sqrt(-j s)`` and, with ``derivative``, their s-derivatives of
    :func:`flexarm.model.transfer.reduced_derivatives`: the closed forms from four real exponentials and
    sines for ``|beta| > 2`` (to rounding the same), those functions themselves for ``|beta| <= 2``."""
    beta = beta_from_shat(s)
    x, y = beta.real, beta.imag
    ay = np.abs(y)
    cy, sy, cx, sx = np.cos(y), np.sin(y), np.cos(x), np.sin(x)
    e2x, e2y = np.exp(-2.0 * x), np.exp(-2.0 * ay)
    px, mx, py = 0.5 * (1.0 + e2x), 0.5 * (1.0 - e2x), 0.5 * (1.0 + e2y)
    my = np.where(y >= 0, -0.5, 0.5) * (1.0 - e2y)
    chs, shs = _cplx(cy * px, sy * mx), _cplx(cy * mx, sy * px)
    sns, css = _cplx(sx * py, -cx * my), _cplx(cx * py, sx * my)
    ex, ey = np.exp(-x), np.exp(-ay)
    scale = ex * ey
    P = chs * sns + css * shs
    R = chs * sns - css * shs
    S = sns * shs
    Q = sns * ex + shs * ey
    with np.errstate(divide="ignore", invalid="ignore"):  # beta = 0 is in the series region
        b2 = beta * beta
        b3 = b2 * beta
        Pr, Qr = P / beta, Q / beta
        t = {"scale": scale, "Sr": S / b2, "Rr": R / b3, "Pr2": Pr - 2.0 * scale, "Qr2": Qr - 2.0 * scale}
        d = None
        if derivative:
            C = chs * css
            Qp = css * ex + chs * ey
            b4 = b2 * b2
            f = -0.5j
            Pb3, S2b4 = P / b3, 2.0 * S / b4
            d = {"Sr": f * (Pb3 - S2b4), "Pr": f * (2.0 * C / b2 - Pb3),
                 "Qr": f * (Qp / b2 - Q / b3), "Rr": f * (S2b4 - 3.0 * R / (b4 * beta))}
    small = np.abs(beta) <= SERIES_RADIUS
    if np.any(small):
        ts = terms(beta[small])
        sc = np.exp(-ts.log_scale)
        for name, v in (("scale", sc), ("Sr", ts.Sr), ("Rr", ts.Rr), ("Pr2", ts.Pr2), ("Qr2", ts.Qr2)):
            t[name] = np.array(t[name], copy=True) if np.ndim(t[name]) else t[name]
            t[name][small] = v
        if derivative:
            ds = reduced_derivatives(s[small], beta[small], ts, sc)
            for name in d:
                d[name][small] = ds[name]
    return t, d


def _frequencies(m, deps):
    """``w_m`` of ``robust._perturbed_frequencies(count, d_eps)`` for the pairs ``(m, d_eps)`` (1-based mode m)."""
    m = np.asarray(m, dtype=np.int64)
    out = (m * np.pi) ** 2
    nz = np.flatnonzero(deps != 0)
    if nz.size == 0:
        return out
    mi = m[nz]
    c = clamped_pinned_values(int(mi.max()))
    de = deps[nz]
    mm = mi.astype(float)
    cc = c[mi - 1]
    cprev = np.where(mi > 1, c[np.maximum(mi - 2, 0)], 0.0)
    pos = de > 0
    lo = np.where(pos, cprev, mm * np.pi)
    hi = np.where(pos, mm * np.pi, cc)
    sign_lo = np.where(pos & (mm == 1), 1.0, -((-1.0) ** mm))
    b = mm * np.pi
    for _ in range(3):
        x = 0.5 * de * b**3
        b = mm * np.pi + np.arctan2(-x, 1.0 - x)
    b = np.clip(b, lo + 1e-12 * hi, hi - 1e-12 * hi)

    def fun(xv, i):
        t = terms_real(xv)
        e = de[i]
        b3 = xv**3
        D = 2.0 * t.S - e * b3 * t.R
        dD = 2.0 * t.P - 3.0 * e * xv * xv * t.R - 2.0 * e * b3 * t.S
        return D, D / dD

    beta = newton_bracketed(fun, lo, hi, b, sign_lo, with_index=True)
    out[nz] = beta * beta
    return out


def _real_poles(deps, c, which):
    """The real open-loop pole pair of ``RobustPlant._real_poles`` (dI < 0) for every plant in ``which``:
    ``sigma`` of ``robust._real_root`` by a vectorised bracket and bisection to the last bit."""
    p1, p2 = np.zeros(deps.size), np.zeros(deps.size)
    i = np.flatnonzero(which)
    if i.size == 0:
        return p1, p2
    a = np.abs(deps[i])

    def f(sig):
        t = terms(beta_from_shat(sig + 0j))
        return (t.Sr - 0.5 * a * sig * sig * t.Rr).real

    s0 = (_SQRT2 / a) ** (2.0 / 3.0)
    lo, hi = 0.25 * s0, 4.0 * s0
    for _ in range(60):
        bad = f(lo) <= 0
        if not np.any(bad):
            break
        lo = np.where(bad, 0.25 * lo, lo)
    for _ in range(60):
        bad = f(hi) >= 0
        if not np.any(bad):
            break
        hi = np.where(bad, 4.0 * hi, hi)
    for _ in range(200):  # f(lo) > 0 > f(hi)
        mid = 0.5 * (lo + hi)
        if not np.any((mid > lo) & (mid < hi)):
            break
        pos = f(mid) > 0
        lo, hi = np.where(pos, mid, lo), np.where(pos, hi, mid)
    sig = 0.5 * (lo + hi)
    cc = c[i]
    aa = cc * sig * sig  # roots of s^2 - c sig^2 s - sig^2 = 0
    r = np.sqrt(aa * aa + 4.0 * sig * sig)
    p1[i] = np.where(cc == 0, sig, 0.5 * (aa + r))
    p2[i] = np.where(cc == 0, -sig, -2.0 * sig * sig / (aa + r))
    return p1, p2


def _solve_modes(fam, K, own, n, integrator, failed, cells=None):
    """:func:`flexarm.control.continuation.solve_modes` for the modes ``n`` of plants ``own`` (flattened,
    increasing n per plant), all plants together. Returns ``(owner, label, pole)`` sorted by (owner, label).

    ``cells = (n_c, X)`` per plant (:mod:`flexarm.control.delaycount`, ``n_c = -1``: none): each mode above
    ``n_c`` is the only zero of its cell right of ``-X``; Newton from its guess is kept where it lands there
    (instead of within a fifth of the mode spacing), else the mode is continued."""
    Ko = K[own]
    p_open = fam.poles(own, n)
    below = np.where(n == 1, 0.0, fam.poles(own, np.maximum(n - 1, 1)))
    above = fam.poles(own, n + 1)
    res = fam.residues(own, n)
    with np.errstate(invalid="ignore"):
        gap = np.minimum(np.abs(p_open - below), np.abs(above - p_open))
        shift = np.abs(Ko * fam.l[own] * res / p_open)
        easy = shift < 0.08 * gap
    celled = np.zeros(n.size, bool) if cells is None else (cells[0][own] >= 0) & (n > cells[0][own])
    easy |= celled
    out = np.zeros(n.size, complex)
    e = np.flatnonzero(easy)
    if e.size:
        pe_ = p_open[e]
        w0 = -Ko[e] * fam.l[own[e]] * res[e] / pe_  # first-order shift; with a delay one Lambert step more
        tau = fam.tau[own[e]]
        g = pe_ + (w0 * np.exp(-w0 * tau) if np.any(tau > 0) else w0)
        on_axis = pe_.imag == 0
        g = np.where(on_axis, g.real + 0j, g)
        oe = own[e]
        pe, conv = newton_batch(lambda i, s, kv: fam.chi(oe[i], s, kv), g, Ko[e], maxstep=0.1 * gap[e],
                                real=on_axis if np.any(on_axis) else None)
        moved = ~conv | (np.abs(pe - g) > 0.2 * gap[e])
        ce = np.flatnonzero(celled[e])
        if ce.size:  # the cell holds one zero: Newton's is it if it lies there
            moved[ce] = ~conv[ce] | ~_in_cell(pe[ce], n[e[ce]], cells[1][own[e[ce]]])
        out[e] = pe
        easy[e[moved]] = False
    hard = np.flatnonzero(~easy)
    ho, hl, hv = np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, complex)
    plants = np.unique(own) if integrator else np.unique(own[hard])
    if plants.size:
        # per plant: [integrator] + hard modes + conjugates of the complex ones (the order of solve_modes)
        parts_o, parts_l, parts_z, parts_s = [], [], [], []
        if integrator:
            first = np.flatnonzero(np.r_[True, own[1:] != own[:-1]])  # n = 1 of each plant
            parts_o.append(own[first])
            parts_l.append(np.zeros(first.size, np.int64))
            parts_z.append(np.zeros(first.size, complex))
            parts_s.append(np.abs(p_open[first]))
        cj = hard[p_open[hard].imag != 0]
        parts_o += [own[hard], own[cj]]
        parts_l += [n[hard], n[cj]]
        parts_z += [p_open[hard], np.conj(p_open[cj])]
        parts_s += [gap[hard], gap[cj]]
        o_all = np.concatenate(parts_o)
        l_all = np.concatenate(parts_l)
        z_all = np.concatenate(parts_z)
        s_all = np.concatenate(parts_s)
        rows, inv = np.unique(o_all, return_inverse=True)
        order = np.argsort(inv, kind="stable")
        cnt = np.bincount(inv, minlength=rows.size)
        slot = np.empty(inv.size, np.int64)
        slot[order] = np.arange(inv.size) - np.repeat(np.cumsum(cnt) - cnt, cnt)
        width = int(cnt.max())
        Z = np.zeros((rows.size, width), complex)
        S = np.ones((rows.size, width))
        M = np.zeros((rows.size, width), bool)
        Lb = np.zeros((rows.size, width), np.int64)
        Z[inv, slot], S[inv, slot], M[inv, slot], Lb[inv, slot] = z_all, s_all, True, l_all
        Zc, ok = continuation_batch(lambda r, s, kv: fam.chi(rows[r], s, kv), np.zeros(rows.size), K[rows], Z, M, S)
        ok &= _conjugate_closed(Zc, M)
        failed[rows[~ok]] = True
        keep = M & (Zc.imag >= 0)
        rr, cc = np.nonzero(keep)
        ho, hl, hv = rows[rr], Lb[rr, cc], Zc[rr, cc]
    eo, el, ev = own[easy], n[easy], out[easy]
    o_all = np.concatenate([ho, eo])
    l_all = np.concatenate([hl, el])
    v_all = np.concatenate([hv, ev])
    srt = _by_owner(o_all, l_all)
    return o_all[srt], l_all[srt], v_all[srt]


def _box_check(fam, K, o, val, box, which):
    """For the plants ``which``: the argument-principle count of chi in ``box = (X, X_r, Y)``,
    ``[-X, X_r] x [-Y, Y]``, equals the roots found there (``val`` of owners ``o``, Im >= 0, the others their
    conjugates); the count of ``robust._box_count`` (``n0 = 1024``, the distance-to-zero refinement) on every
    plant's contour at once."""
    X, Xr, Y = box
    inside = (val.real > -X[o]) & (val.real < Xr[o]) & (np.abs(val.imag) < Y[o])
    found = np.bincount(o, weights=inside * np.where(val.imag > 0, 2.0, 1.0), minlength=fam.P)[which]
    boxes = np.stack([-X[which], Xr[which], -Y[which], Y[which]], axis=1)
    count, bad = rectangle_windings(lambda r, z: fam.chi(which[r], z, K[which[r]])[:2], boxes, n0=1024)
    return ~bad & (count == np.rint(found))


def _in_cell(val, lab, X, beta=None):
    """The pole ``val`` (Im >= 0) of mode ``lab`` lies in its cell ``|Re beta - lab pi| < pi/2`` right of ``-X``
    (``beta = sqrt(-j val)``, computed when not given)."""
    beta = np.sqrt(-1j * val) if beta is None else beta
    return (val.real > -X) & (np.abs(beta.real - lab * math.pi) < 0.5 * math.pi) & (val.imag >= 0)


def _region_check(o, lab, val, X, nc, P):
    """Per plant: the roots found fill the closed-form count of :mod:`flexarm.control.delaycount` -- ``2 n_c + 1``
    of them (conjugates counted) in ``{Re beta < (n_c + 1/2) pi, Re s_hat > -X}``, labels ``<= n_c``, and every
    mode above ``n_c`` in its own cell."""
    ncp, Xp = nc[o], X[o]
    beta = np.sqrt(-1j * val)
    in_d = (val.real > -Xp) & (beta.real < (ncp + 0.5) * math.pi)
    found = np.bincount(o, weights=in_d * np.where(val.imag > 0, 2.0, 1.0), minlength=P)
    placed = np.where(lab <= ncp, in_d, _in_cell(val, lab, Xp, beta))
    wrong = np.bincount(o, weights=~placed, minlength=P)
    return (found == 2 * nc + 1) & (wrong == 0)


def _family_stability_degrees(fam, K, boxed=False):
    """:func:`flexarm.control.stability.stability_degree` for every plant of ``fam`` at its gain ``K``; with
    ``boxed`` (a delay) the path of ``robust._boxed_stability_degree``: the integrator and the modes of the
    search box, their count checked in the box (a plant whose count differs is marked failed), then the tail."""
    P = fam.P
    idx = np.arange(P)
    failed = np.zeros(P, bool)
    # no inertia error (so no real poles: labels n = B/pi), undamped: the tail's limit is the Lambert limit, and
    # the count right of -X has a closed form (nc; Xc its half-plane)
    lambertian = boxed & (fam.deps == 0) & (fam.tau > 0) & ~fam.damped
    nc = np.full(P, -1, np.int64)
    cells = None
    if boxed:
        X, Xr, Y, n_base = fam.search_box(idx, K)
        Xc = X.copy()
        lm = np.flatnonzero(lambertian)
        if lm.size:
            nc[lm], Xc[lm] = region_modes(K[lm] * fam.g[lm], fam.keff[lm], fam.tau[lm], X[lm])
            nc[nc > n_base] = -1
            cells = (nc, Xc)
    else:
        n_base = np.maximum(fam.mode_count(idx, np.maximum(200.0, 4.0 * K * K)), 2)
    own, n = _pairs(n_base)
    o, lab, val = _solve_modes(fam, K, own, n, True, failed, cells)
    who, best = _first_minimum(o, -val.real, P)
    label = np.where(who >= 0, lab[np.maximum(who, 0)], 0)
    nmax = np.zeros(P, np.int64)
    np.maximum.at(nmax, o, lab)
    counted = np.zeros(P, bool)
    if boxed:
        counted = nc >= 0
        counted &= _region_check(o, lab, val, Xc, nc, P) | ~counted
        rest = np.flatnonzero(~counted)
        if rest.size:
            failed[rest] |= ~_box_check(fam, K, o, val, (X, Xr, Y), rest)
        nmax = n_base.copy()
    tinf, tatt, tcut = np.full(P, -np.inf), np.ones(P, bool), np.zeros(P, bool)
    # the Lambert limit at most the minimum: the tail's profile is below it, so modes are needed (no scan)
    ahead = lambertian & (fam.lambert_limit(idx, K) <= best) & (nmax < TAIL_NMAX)
    rest = np.flatnonzero(~ahead)
    if rest.size:
        tinf[rest], tatt[rest], tcut[rest] = fam.tail(rest, K[rest], nmax[rest] + 1)
    loop = ~failed & ~((tinf >= best) | ~tatt | (nmax >= TAIL_NMAX))
    while np.any(loop):
        i = np.flatnonzero(loop)
        need = fam.tail_modes_needed(i, K[i], best[i])
        top = np.minimum(np.minimum(np.maximum(need, 2 * nmax[i]), TAIL_NMAX), fam.max_modes[i])
        cnt = np.maximum(top - nmax[i], 0)
        lam = lambertian[i]
        if np.any(lam):  # undamped, no inertia error: only the modes whose enclosure may reach the limit are solved
            il, other = np.flatnonzero(lam), np.flatnonzero(~lam)
            ol, nl = unproven_modes(K[i[il]] * fam.g[i[il]], fam.keff[i[il]], fam.tau[i[il]], nmax[i[il]], top[il])
            op, npr = _pairs(cnt[other], nmax[i[other]])
            oo, nn = np.concatenate([il[ol], other[op]]), np.concatenate([nl, npr])
            srt = _by_owner(oo, nn)
            oo, nn = oo[srt], nn[srt]
        else:
            oo, nn = _pairs(cnt, nmax[i])
        for lo in range(0, oo.size, _CHUNK):  # in increasing labels per plant; chunks keep the memory small
            o2, l2, v2 = _solve_modes(fam, K, i[oo[lo:lo + _CHUNK]], nn[lo:lo + _CHUNK], False, failed)
            if np.any(counted):  # the closed-form count needs each mode's pole in its own cell
                c2 = counted[o2]
                failed[o2[c2 & ~_in_cell(v2, l2, Xc[o2])]] = True
            w2, d2 = _first_minimum(o2, -v2.real, P)
            better = (w2 >= 0) & (d2 < best)
            best[better] = d2[better]
            label[better] = l2[w2[better]]
        nmax[i] = top
        tinf[i], tatt[i], tcut[i] = fam.tail(i, K[i], nmax[i] + 1)
        loop[i] = ~failed[i] & ~((tinf[i] >= best[i]) | ~tatt[i] | (nmax[i] >= TAIL_NMAX))
    return best, label, nmax, tinf, tatt, tcut, failed


def robust_stability_degrees(plants, ki, *, group=None) -> list:
    """:func:`~flexarm.control.robust.robust_stability_degree` of every plant at its gain, computed together.

    Parameters
    ----------
    plants : sequence of RobustPlant
    ki : float or array_like
        Integral gain per plant (broadcast).
    group : array_like, optional
        Per plant: the sensor-only plants are continued in k_I only within a group
        (:func:`flexarm.control.batch.yu_stability_degrees`).

    Returns
    -------
    list of StabilityDegree
        The same numbers as ``[robust_stability_degree(p, k) for p, k in zip(plants, ki)]`` (to
        rounding: value, attained, limited_by, modes_computed); ``tail`` is None for the plants solved
        together (``limited_by`` says what bounds the value).
    """
    plants = list(plants)
    P = len(plants)
    K = np.broadcast_to(np.asarray(ki, dtype=float), (P,)).copy()
    for p in plants:
        if not isinstance(p, RobustPlant):
            raise TypeError(f"robust_stability_degrees needs RobustPlant objects, got {type(p).__name__}")
    out: list = [None] * P
    # gains the exact solver refuses, a delay beyond MAX_KI_DELAY and a delay with damping go one by one
    alone = [i for i, p in enumerate(plants) if not (math.isfinite(K[i]) and K[i] > 0) or
             (p.tau_hat != 0 and (p.damping != 0 or K[i] * p.gain * p.tau_hat > MAX_KI_DELAY))]
    sensor = [i for i, p in enumerate(plants) if p._sensor_only and i not in alone]
    family = [i for i, p in enumerate(plants) if not p._sensor_only and i not in alone and p.tau_hat == 0]
    delayed = [i for i, p in enumerate(plants) if i not in alone and p.tau_hat != 0]
    if sensor:
        s = np.array(sensor)
        ke = np.array([plants[i].k_eff for i in s])
        g = np.array([plants[i].gain for i in s])
        b = yu_stability_degrees(ke, K[s] * g, np.array([plants[i].length for i in s]), certify=False,
                                 base_ki=K[s], group=None if group is None else np.asarray(group)[s])
        for j, i in enumerate(s):
            if b.failed[j]:
                alone.append(int(i))
                continue
            T = plants[i].arm.T
            out[i] = StabilityDegree(float(b.value[j]), float(b.value[j]) / T, bool(b.attained[j]), b.limited_by(j),
                                     int(b.modes_computed[j]), None)
    for members, boxed in ((family, False), (delayed, True)):
        if not members:
            continue
        f = np.array(members)
        fam = _Family([plants[i] for i in f])
        best, label, nmax, tinf, tatt, tcut, failed = _family_stability_degrees(fam, K[f], boxed)
        fam.share_frequencies()
        for j, i in enumerate(f):
            if failed[j]:
                alone.append(int(i))
                continue
            value, attained = float(best[j]), True
            who = "integrator" if label[j] == 0 else f"mode {int(label[j])}"
            if tinf[j] < best[j]:
                value, attained = float(tinf[j]), bool(tatt[j])
                who = f"tail bound beyond mode {int(nmax[j])} (lower bound)" if tatt[j] else "high-mode limit"
                if tcut[j]:
                    attained, who = False, _CUT_NOTE
            T = plants[i].arm.T
            out[i] = StabilityDegree(value, value / T, attained, who, int(nmax[j]), None)
    for i in sorted(alone):
        out[i] = robust_stability_degree(plants[i], float(K[i]))
    return out
