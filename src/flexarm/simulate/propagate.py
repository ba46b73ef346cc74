r"""Exact convolution of first-order modes with the reference signals.

A closed-loop mode ``c' = p c + g(t)`` (dimensionless time) has the response
``c(t) = c(0) e^{pt} + \int_0^t e^{p(t-s)} g(s) ds``. For the two kinds of
:mod:`~flexarm.simulate.reference` the integral is evaluated in closed form:

* a term ``H(t - t0)(t - t0)^m e^{z (t - t0)}`` gives, with ``tau = t - t0 >= 0`` and
  ``w = (p - z) tau``,

  .. math:: \int_{t_0}^t e^{p(t-s)} (s - t_0)^m e^{z(s - t_0)} ds
            = m!\, \tau^{m+1} e^{z\tau} \varphi_{m+1}(w),
            \qquad \varphi_k(w) = \sum_{n \ge 0} \frac{w^n}{(n+k)!},

  evaluated from its Taylor series for ``|w| < 2 + m`` and otherwise as
  ``m! (e^{p\tau} - e^{z\tau} \sum_{n \le m} w^n/n!) / (p - z)^{m+1}`` (no cancellation
  in either branch, no overflow for stable modes);
* a piecewise-linear signal (first-order hold) gives on each interval of length h
  ``c_{k+1} = e^{ph} c_k + h(\varphi_1 - \varphi_2)(ph)\, y_k + h \varphi_2(ph)\, y_{k+1}``
  -- exact, not a discretisation: only the hold of the samples is an assumption.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import factorial

import numpy as np

from .reference import ExpPolyReference, FunctionReference, SampledReference

__all__ = ["Parts", "exp_grid", "mode_parts", "mode_response", "phi"]

_NSERIES = 40


def phi(k: int, w):
    r"""``phi_k(w) = sum_n w^n/(n+k)!`` (phi_0 = exp), accurate for every complex w."""
    w = np.asarray(w, dtype=complex)
    out = np.empty(w.shape, dtype=complex)
    small = np.abs(w) < 2.0 + k
    if np.any(small):
        ws = w[small]
        acc = np.full(ws.shape, 1.0 / factorial(_NSERIES + k), dtype=complex)
        for n in range(_NSERIES - 1, -1, -1):
            acc = acc * ws + 1.0 / factorial(n + k)
        out[small] = acc
    big = ~small
    if np.any(big):
        wb = w[big]
        poly = np.zeros(wb.shape, dtype=complex)
        for n in range(k - 1, -1, -1):
            poly = poly * wb + 1.0 / factorial(n)
        out[big] = (np.exp(wb) - poly) / wb**k
    return out


def _series_fix(_unused, p, z, m, tau, coef):
    """Overwrite the entries with |(p - z) tau| < 2 + m by the Taylor series (tau sorted: a prefix per row)."""
    dz = p - z
    lim = (2.0 + m) / np.maximum(np.abs(dz), 1e-300)
    counts = np.searchsorted(tau, lim, side="left")
    if not np.any(counts):
        return
    rows = np.repeat(np.arange(p.size), counts)
    cols = np.concatenate([np.arange(c) for c in counts if c])
    taub = tau[cols]
    ws = dz[rows] * taub
    acc = np.full(ws.shape, 1.0 / factorial(_NSERIES + m + 1), dtype=complex)
    for n in range(_NSERIES - 1, -1, -1):
        acc = acc * ws + 1.0 / factorial(n + m + 1)
    return rows, cols, coef * factorial(m) * taub ** (m + 1) * np.exp(z * taub) * acc


def _term_response(p, term, t, E):
    """m! tau^{m+1} e^{z tau} phi_{m+1}((p - z) tau) for tau = t - t0 >= 0 (0 before), shape (M, nt)."""
    m, z, t0 = term.power, term.rate, term.delay
    tau = t - t0
    on = tau >= 0
    out = np.zeros((p.size, t.size), dtype=complex)
    if not np.any(on):
        return out
    tau_on = tau[on]
    dz = p - z
    ez = np.exp(z * tau_on)[None, :]
    ep = E[:, on] if (t0 == 0.0 and E is not None) else np.exp(p[:, None] * tau_on[None, :])
    fm = factorial(m)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # p = z or nearly: the series below
        w = dz[:, None] * tau_on[None, :]
        poly = np.zeros(w.shape, dtype=complex)
        for n in range(m, -1, -1):
            poly = poly * w + 1.0 / factorial(n)
        res = fm * (ep - ez * poly) / (dz ** (m + 1))[:, None]
    fix = _series_fix(res, p, z, m, tau_on, 1.0)
    if fix is not None:
        res[fix[0], fix[1]] = fix[2]
    out[:, on] = res
    return out


@dataclass
class Parts:
    """``Y = s[:, None] * E - W @ Ez + dense + sparse`` (E = exp(p t)); any part may be empty."""

    s: np.ndarray
    W: np.ndarray
    Ez: np.ndarray
    dense: np.ndarray | None
    rows: np.ndarray
    cols: np.ndarray
    vals: np.ndarray

    def full(self, E):
        out = E * self.s[:, None] - self.W @ self.Ez
        if self.dense is not None:
            out += self.dense
        np.add.at(out, (self.rows, self.cols), self.vals)
        return out


def _fast_parts(p, terms, t, E):
    """Undelayed m = 0 terms: sum_z c (E - e^{zt})/(p - z) = E * sum c/(p - z) - W @ e^{zt}, fixed near p = z."""
    z = np.array([tm.rate for tm in terms], dtype=complex)
    c = np.array([tm.coef for tm in terms], dtype=complex)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # p = z or nearly: fixed below
        W = c[None, :] / (p[:, None] - z[None, :])
    W = np.where(np.isfinite(W), W, 0.0)
    Ez = np.exp(z[:, None] * t[None, :])
    rows, cols, vals = [], [], []
    for j, tm in enumerate(terms):
        fix = _series_fix(None, p, tm.rate, 0, t, tm.coef)
        if fix is None:
            continue
        r, cc, val = fix
        naive = E[r, cc] * W[r, j] - W[r, j] * Ez[j, cc]
        rows.append(r)
        cols.append(cc)
        vals.append(val - naive)
    cat = (lambda x, dt: np.concatenate(x) if x else np.zeros(0, dtype=dt))  # noqa: E731
    return Parts(W.sum(axis=1), W, Ez, None, cat(rows, int), cat(cols, int), cat(vals, complex))


def _foh_at_knots(p, tk, yk):
    """Unit response of each mode at the knots of a piecewise-linear input (exact), shape (M, K)."""
    h = np.diff(tk)
    M, K = p.size, tk.size
    out = np.zeros((M, K), dtype=complex)
    if K < 2:
        return out
    if np.allclose(h, h[0], rtol=1e-10, atol=0.0):   # uniform knots: one step map for all of them
        ph = p * h[0]
        a = np.exp(ph)
        f1 = h[0] * phi(1, ph)
        f2 = h[0] * phi(2, ph)
        c = (f1 - f2)[:, None] * yk[None, :-1] + f2[:, None] * yk[None, 1:]   # b0 y_k + b1 y_{k+1}
        acc = np.zeros(M, dtype=complex)
        for k in range(K - 1):   # out[n] = a out[n-1] + b0 y_{n-1} + b1 y_n, out[0] = 0; vectorised over modes
            acc = a * acc + c[:, k]
            out[:, k + 1] = acc
        return out
    ph = p[:, None] * h[None, :]
    a = np.exp(ph)
    f1 = h * phi(1, ph)
    f2 = h * phi(2, ph)
    c0 = (f1 - f2) * yk[None, :-1]
    c1 = f2 * yk[None, 1:]
    acc = np.zeros(M, dtype=complex)
    for k in range(K - 1):
        acc = a[:, k] * acc + c0[:, k] + c1[:, k]
        out[:, k + 1] = acc
    return out


def _foh_response(p, tk, yk, t):
    """Unit response at arbitrary times t of a piecewise-linear input through knots (tk, yk), held after."""
    Yk = _foh_at_knots(p, tk, yk)
    idx = np.clip(np.searchsorted(tk, t, side="right") - 1, 0, tk.size - 1)
    hh = t - tk[idx]
    if np.all(np.abs(hh) <= 1e-13 * np.maximum(np.abs(t), 1.0)):
        return Yk[:, idx]
    slope = np.concatenate([np.diff(yk) / np.diff(tk), [0.0]])
    w = p[:, None] * hh[None, :]
    return (np.exp(w) * Yk[:, idx] + yk[idx][None, :] * hh[None, :] * phi(1, w)
            + slope[idx][None, :] * hh[None, :] ** 2 * phi(2, w))


def mode_parts(p, ref, t_hat, T: float, E=None) -> Parts:
    r"""The response ``\int_0^t e^{p(t-s)} r(s) ds`` of every mode as :class:`Parts` (dimensionless time).

    Parameters
    ----------
    p : complex ndarray (M,)
    ref : Reference
        In physical time (scaled here by T).
    t_hat : ndarray (nt,)
        Dimensionless times, increasing, starting at 0.
    E : ndarray (M, nt), optional
        ``exp(p t_hat)`` if already computed.
    """
    p = np.asarray(p, dtype=complex)
    M, nt = p.size, t_hat.size
    empty = Parts(np.zeros(M, complex), np.zeros((M, 0), complex), np.zeros((0, nt), complex), None,
                  np.zeros(0, int), np.zeros(0, int), np.zeros(0, complex))
    if isinstance(ref, ExpPolyReference):
        terms = [tm.scaled(T) for tm in ref.terms]
        fast = [tm for tm in terms if tm.delay == 0.0 and tm.power == 0]
        slow = [tm for tm in terms if not (tm.delay == 0.0 and tm.power == 0)]
        if E is None:
            E = np.exp(p[:, None] * t_hat[None, :])
        parts = _fast_parts(p, fast, t_hat, E) if fast else empty
        if slow:
            dense = np.zeros((M, nt), dtype=complex)
            for term in slow:
                dense += term.coef * _term_response(p, term, t_hat, E)
            parts.dense = dense
        return parts
    if isinstance(ref, FunctionReference):
        ref = ref.sampled(t_hat * T)
    if isinstance(ref, SampledReference):
        tk, yk = ref.knots(t_hat[-1] * T)
        empty.dense = _foh_response(p, tk / T, yk, t_hat)
        return empty
    raise TypeError(f"unsupported reference {type(ref).__name__}")


def mode_response(p, ref, t_hat, T: float, E=None):
    r"""``\int_0^t e^{p(t-s)} r(s) ds`` for every mode p and time (dimensionless), shape (M, nt)."""
    p = np.asarray(p, dtype=complex)
    if E is None:
        E = np.exp(p[:, None] * t_hat[None, :])
    return mode_parts(p, ref, t_hat, T, E).full(E)


def exp_grid(p, t):
    """``exp(p t)`` (M, nt); on a uniform grid from products of two short exponential tables."""
    p = np.asarray(p, dtype=complex)
    nt = t.size
    h = t[1] - t[0] if nt > 1 else 0.0
    if nt < 64 or not np.allclose(np.diff(t), h, rtol=1e-12, atol=0.0) or t[0] != 0.0:
        return np.exp(p[:, None] * t[None, :])
    n0 = int(np.ceil(np.sqrt(nt)))
    nb = -(-nt // n0)
    small = np.exp(p[:, None] * (h * np.arange(n0))[None, :])
    big = np.exp(p[:, None] * (h * n0 * np.arange(nb))[None, :])
    return (big[:, :, None] * small[:, None, :]).reshape(p.size, nb * n0)[:, :nt]
