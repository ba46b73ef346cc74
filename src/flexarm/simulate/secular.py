r"""Closed-loop modes of the N-mode model: roots of the secular equation and the left/right eigenvectors.

The open loop from the root moment ``u`` to the output ``y`` of Eq. (18) is, with N
modes (dimensionless time, ``omega_m = m^2 pi^2``; ``docs/simulation.md`` §1),

.. math:: y = G_y(0) u + \sum_m a_m (u - \eta_m), \qquad
          \ddot\eta_m + \omega_m^2 \eta_m = \omega_m^2 u,

and the integral controller of Eq. (28) is ``u' = k_I l (y_d - y)``. The closed loop
``X' = A X + B y_d`` in the state ``X = (u_c, eta, eta')`` (dimension 2N + 1) has the
characteristic (secular) function, with ``b_m = l a_m``,

.. math:: F(s) = s + k_I + k_I \sum_m b_m \frac{s^2}{s^2 + \omega_m^2}
          = s + k_I l\, G_{y,N}(s),

i.e. Eq. (29) with the N-mode G_yu. Its 2N + 1 roots are found here without
forming or diagonalising A for large N:

* the low roots (those the gain moves far from their open-loop pole) from the
  eigenvalues of a small truncation, the others from the asymptotic start
  ``p ~ j omega_n - k_I b_n / 2``;
* every root refined by Newton's method on ``F`` regularised at its nearest
  pole, ``h(delta) = delta F(j omega_n + delta)``, written in the offset
  ``delta`` so that ``s^2 + omega_m^2 = (delta + j(omega_n - omega_m))
  (delta + j(omega_n + omega_m))`` keeps full relative accuracy at any N;
* completeness checked by two exact identities of the polynomial
  ``F(s) prod(s^2 + omega_m^2)``: ``sum p = -k_I (1 + sum b_m)`` (trace of A) and
  ``sum 1/p = -1/k_I`` (independent of N), by the count and by distinctness; if a
  check fails the roots are recomputed from the full eigenvalue problem.

Eigenvectors are never formed numerically. For a root p the right and left
eigenvectors are, in closed form (``rho = 1/F'(p)``),

* right: ``u_c = 1``, ``eta_m = omega_m^2/(p^2 + omega_m^2)``, ``eta_m' = p eta_m``;
* left: ``w_u = rho``, ``w_{eta'_m} = k_I b_m rho/(p^2 + omega_m^2)``,
  ``w_{eta_m} = p w_{eta'_m}``;

so the modal coordinate ``c = w^T X`` obeys ``c' = p c + k_I l rho y_d + p rho d``
(``d``: input disturbance) and an output ``o = C X`` contributes ``C v`` per mode.
Modes with ``k_I b_m = 0`` (odd modes at k = 1/2, every mode at k_I = 0) do not
enter F; they remain closed-loop poles ``j omega_m`` with their own (closed-form)
eigenvectors (:class:`ClosedLoopModes` ``decoupled``).

A real arm (:mod:`flexarm.model.modes`) has other open-loop frequencies ``omega_m``: every function
takes them as ``omega`` (None: ``m^2 pi^2``, with the differences ``omega_n - omega_m`` formed
exactly from the integers; otherwise from the given values).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ClosedLoopModes", "closed_loop_modes", "secular"]

PI2 = np.pi**2
_NEWTON_MAXITER = 60


@dataclass(frozen=True)
class ClosedLoopModes:
    """The closed-loop modes of the N-mode loop (roots with Im p >= 0 only; conjugates implied).

    Attributes
    ----------
    p : complex ndarray (M,)
        Roots of F (real ones have zero imaginary part) followed by the decoupled
        poles ``j omega_m``.
    weight : ndarray (M,)
        1 for a real root, 2 for a complex one (its conjugate is implied), so that
        a real signal is ``sum weight * Re(coef * c)``.
    near : int ndarray (M,)
        Index (0-based, into the open-loop modes) of the pole ``j omega_n`` the root
        is written against, or -1.
    delta : complex ndarray (M,)
        ``p - j omega_near`` (``p`` itself when ``near < 0``), accurate to full
        relative precision.
    rho : complex ndarray (M,)
        ``w_u``: ``1/F'(p)`` for a root of F; for a decoupled pole ``omega/(2j F(j omega))``.
    decoupled : bool ndarray (M,)
    mode : int ndarray (N,)
        Mode numbers m (omega_m = m^2 pi^2).
    kb : ndarray (N,)
        ``k_I b_m``.
    ki : float
    checks : dict
        Residuals of the identities used to certify completeness.
    """

    p: np.ndarray
    weight: np.ndarray
    near: np.ndarray
    delta: np.ndarray
    rho: np.ndarray
    decoupled: np.ndarray
    mode: np.ndarray
    kb: np.ndarray
    ki: float
    checks: dict
    omega_values: np.ndarray | None = None

    @property
    def omega(self) -> np.ndarray:
        return _w(self.mode, self.omega_values)

    @property
    def c0(self) -> float:
        """``k_I (1 + sum b_m)``: F(s) = s + c0 + O(s^-2)."""
        return float(self.ki + self.kb.sum())

    def s2_plus_omega2(self, rows=slice(None)) -> np.ndarray:
        """``p_j^2 + omega_m^2`` for the selected roots (rows) and every mode m, accurately."""
        return _s2w2(self.delta[rows], self.near[rows], self.mode, self.omega_values)

    def stability_degree(self) -> float:
        """``-max Re p`` (positive for a stable loop)."""
        return float(-np.max(self.p.real))


def _w(mode, omega=None):
    """The open-loop frequencies: ``m^2 pi^2`` (the paper's) or the given ``omega``."""
    return mode.astype(float) ** 2 * PI2 if omega is None else np.asarray(omega, dtype=float)


def _gaps(mode, omega=None):
    """Spacing of the open-loop frequencies at each mode (``pi^2 (2m - 1)`` for the paper's)."""
    if omega is None:
        return PI2 * np.maximum(2 * mode - 1, 1).astype(float)
    w = np.asarray(omega, dtype=float)
    left = np.diff(np.concatenate([[0.0], w]))
    right = np.concatenate([np.diff(w), [left[-1] if w.size else 1.0]])
    return np.minimum(left, right)


def _s2w2(delta, near, mode, omega=None):
    """(p - j w_m)(p + j w_m) with p = j w_near + delta, differences of w taken exactly."""
    if omega is not None:
        w = np.asarray(omega, dtype=float)
        wm = w[None, :]
        wn = np.where(near >= 0, w[np.maximum(near, 0)], 0.0)[:, None]
        d = delta[:, None]
        return (d + 1j * (wn - wm)) * (d + 1j * (wn + wm))
    m = mode.astype(float)[None, :]
    n = np.where(near >= 0, mode[np.maximum(near, 0)], 0).astype(float)[:, None]
    d = delta[:, None]
    return (d + 1j * PI2 * (n - m) * (n + m)) * (d + 1j * PI2 * (n * n + m * m))


def secular(s, mode, kb, ki, omega=None):
    """F(s) and F'(s) at arbitrary complex s (no regularisation), for checks."""
    s = np.asarray(s, dtype=complex)[..., None]
    w2 = _w(mode, omega) ** 2
    q = s * s + w2
    F = s[..., 0] + ki + np.sum(kb * s * s / q, axis=-1)
    dF = 1.0 + np.sum(kb * 2.0 * s * w2 / (q * q), axis=-1)
    return F, dF


def _regularised(delta, near, mode, kb, ki, omega=None):
    """h and h' for a block of roots: h = delta F (near >= 0, the near term in closed form) or F."""
    w = _w(mode, omega)
    w2 = w * w
    has = near >= 0
    nn = np.maximum(near, 0)
    wn = np.where(has, w[nn], 0.0)
    s = 1j * wn + delta
    q = _s2w2(delta, near, mode, omega)  # s^2 + w_m^2
    rows = np.nonzero(has)[0]
    q[rows, near[rows]] = 1.0  # the near term is handled in closed form below
    t1 = kb * (s * s)[:, None] / q
    t2 = kb * (2.0 * s)[:, None] * w2 / (q * q)
    t1[rows, near[rows]] = 0.0
    t2[rows, near[rows]] = 0.0
    Fr = s + ki + t1.sum(axis=1)
    dFr = 1.0 + t2.sum(axis=1)
    kbn = np.where(has, kb[nn], 0.0)
    spw = delta + 2j * wn  # s + j w_n
    with np.errstate(divide="ignore", invalid="ignore"):
        near_term = kbn * s * s / spw
        h = np.where(has, delta * Fr + near_term, Fr)
        dh = np.where(has, Fr + delta * dFr + kbn * s * (s + 2j * wn) / (spw * spw), dFr)
        # F'(p) = F'_rest + d/ds [kb_n s^2/((s - j w_n)(s + j w_n))]
        dF = dFr + np.where(has, kbn * 2.0 * s * wn * wn / (delta * spw) ** 2, 0.0)
    return h, dh, dF


def _blocks(n, size=256):
    return [slice(i, min(i + size, n)) for i in range(0, n, size)]


def _newton(delta, near, mode, kb, ki, omega=None):
    """Newton on h = delta F (near >= 0) or on F (near < 0); vectorised; returns (delta, converged, F')."""
    delta = delta.astype(complex).copy()
    if omega is None:
        gap = np.where(near >= 0, 0.45 * PI2 * np.maximum(2 * mode[np.maximum(near, 0)] - 1, 1), np.inf)
    else:
        gap = np.where(near >= 0, 0.45 * _gaps(mode, omega)[np.maximum(near, 0)], np.inf)
    done = np.zeros(delta.size, dtype=bool)
    step = np.full(delta.size, np.inf)
    for _ in range(_NEWTON_MAXITER):
        idx = np.nonzero(~done)[0]
        if idx.size == 0:
            break
        for blk in _blocks(idx.size):
            ii = idx[blk]
            h, dh, _ = _regularised(delta[ii], near[ii], mode, kb, ki, omega)
            with np.errstate(divide="ignore", invalid="ignore"):
                dx = h / dh
            dx = np.where(np.isfinite(dx), dx, 0.0)
            big = np.abs(dx) > gap[ii]  # never jump past a neighbouring pole
            dx[big] *= gap[ii][big] / np.abs(dx[big])
            delta[ii] -= dx
            rel = np.abs(dx) / np.maximum(np.abs(delta[ii]), 1e-300)
            step[ii] = rel
            done[ii[rel <= 1e-15]] = True
    dF = np.empty(delta.size, dtype=complex)
    for blk in _blocks(delta.size):
        dF[blk] = _regularised(delta[blk], near[blk], mode, kb, ki, omega)[2]
    return delta, done | (step < 1e-11), dF


def _assign_near(s, mode, omega=None):
    """Index of the open-loop pole j omega_m a root estimate is written against (-1: none)."""
    w = _w(mode, omega)
    idx = np.clip(np.searchsorted(w, s.imag), 1, w.size - 1) if w.size > 1 else np.zeros(s.size, dtype=int)
    if w.size > 1:
        left = idx - 1
        pick = np.where(np.abs(s.imag - w[left]) < np.abs(s.imag - w[idx]), left, idx)
    else:
        pick = idx
    if omega is None:
        m = mode[pick].astype(float)
        gap = PI2 * np.maximum(2 * m - 1, 1.0)
    else:
        gap = _gaps(mode, omega)[pick]
    ok = (np.abs(s - 1j * w[pick]) < 0.3 * gap) & (s.imag > 0)
    return np.where(ok, pick, -1)


def _closed_matrix(mode, kb, ki, omega=None):
    """The real (2N+1) closed-loop matrix in X = (u_c, eta, eta') (u_c' = k_I l(y_d - y) scaled by l)."""
    N = mode.size
    w2 = _w(mode, omega) ** 2
    A = np.zeros((2 * N + 1, 2 * N + 1))
    A[0, 0] = -(ki + kb.sum())
    A[0, 1:N + 1] = kb
    A[1:N + 1, N + 1:] = np.eye(N)
    A[N + 1:, 0] = w2
    A[N + 1:, 1:N + 1] = -np.diag(w2)
    return A


def _split(ev, tol):
    """Upper-half-plane and real members of a conjugate-symmetric set of eigenvalues."""
    real = ev[np.abs(ev.imag) <= tol * np.maximum(np.abs(ev), 1.0)].real
    upper = ev[ev.imag > tol * np.maximum(np.abs(ev), 1.0)]
    return np.sort(real), upper[np.argsort(upper.imag)]


def _starts(mode, kb, ki, full: bool, omega=None):
    """Initial estimates: small-truncation eigenvalues for the low roots, asymptotics for the rest."""
    N = mode.size
    w = _w(mode, omega)
    gap = _gaps(mode, omega)
    bad = np.abs(kb) > 0.05 * gap
    i_asym = int(np.nonzero(bad)[0].max()) + 1 if np.any(bad) else 0
    n_eig = N if full else min(N, max(2 * i_asym + 8, 32))
    keep = n_eig if n_eig == N else max(i_asym, n_eig // 2)
    sub = None if omega is None else w[:n_eig]
    ev = np.linalg.eigvals(_closed_matrix(mode[:n_eig], kb[:n_eig], ki, sub)) if n_eig else np.array([-ki + 0j])
    real, upper = _split(ev, 1e-10)
    if keep < n_eig:
        near = _assign_near(upper, mode[:n_eig], sub)
        upper = upper[(near < 0) | (near < keep)]
    if real.size + 2 * upper.size != 2 * keep + 1:
        return None
    # asymptotic starts for modes keep..N-1
    rest = np.arange(keep, N)
    d_rest = -0.5 * kb[rest] + 0j
    s_all = np.concatenate([real.astype(complex), upper])
    near_all = np.concatenate([np.full(real.size, -1),
                               _assign_near(upper, mode, omega) if upper.size else np.zeros(0, int)])
    delta_all = np.where(near_all >= 0, s_all - 1j * w[np.maximum(near_all, 0)], s_all)
    return (np.concatenate([delta_all, d_rest]), np.concatenate([near_all, rest]).astype(int),
            np.concatenate([np.ones(real.size, bool), np.zeros(upper.size + rest.size, bool)]))


def _solve(mode, kb, ki, full: bool, omega=None):
    st = _starts(mode, kb, ki, full, omega)
    if st is None:
        return None
    delta, near, is_real = st
    delta, conv, dF = _newton(delta, near, mode, kb, ki, omega)
    w = _w(mode, omega)
    p = np.where(near >= 0, 1j * w[np.maximum(near, 0)], 0.0) + delta
    p = np.where(is_real, p.real + 0j, p)
    weight = np.where(is_real, 1.0, 2.0)
    N = mode.size
    c0 = ki + kb.sum()
    tr = float(np.sum(weight * p.real))
    inv = float(np.sum(weight * (1.0 / p).real)) if np.all(p != 0) else np.nan
    scale_tr = float(np.sum(weight * np.abs(p.real))) + abs(c0)
    order = np.argsort(p.imag + 1e-300 * p.real)
    ps = p[order]
    gaps = np.abs(np.diff(ps)) / np.maximum(np.abs(ps[1:]), 1.0) if ps.size > 1 else np.array([np.inf])
    checks = {
        "count": int(np.sum(weight)), "expected_count": 2 * N + 1,
        "trace_residual": abs(tr + c0) / scale_tr,
        "inverse_sum_residual": abs(inv + 1.0 / ki) * ki if ki > 0 else 0.0,
        "min_relative_separation": float(gaps.min()) if gaps.size else np.inf,
        "newton_converged": bool(np.all(conv)),
        "upper_half": bool(np.all(p[~is_real].imag > 0)),
    }
    ok = (checks["count"] == checks["expected_count"] and checks["trace_residual"] < 1e-9
          and checks["inverse_sum_residual"] < 1e-8 and checks["min_relative_separation"] > 1e-11
          and checks["newton_converged"] and checks["upper_half"])
    return ok, p, weight, near, delta, dF, checks


def closed_loop_modes(mode, kb, ki, omega=None) -> ClosedLoopModes:
    """All closed-loop modes for open-loop mode numbers ``mode`` and gains ``kb = k_I b_m``.

    Parameters
    ----------
    mode : int array (N,)
        Mode numbers m >= 1, increasing (poles ``j m^2 pi^2``).
    kb : float array (N,)
        ``k_I b_m`` with ``b_m = l a_m`` the dimensionless residues of G_yu.
    ki : float
        Integral gain k_I >= 0 (dimensionless, Eq. 28).
    omega : float array (N,), optional
        The open-loop frequencies of a real arm (default ``m^2 pi^2``).

    Raises
    ------
    RuntimeError
        If the roots cannot be certified complete (never observed; try fewer modes).
    """
    mode = np.asarray(mode, dtype=int)
    kb = np.asarray(kb, dtype=float)
    active = kb != 0.0
    ma, kba = mode[active], kb[active]
    oma = None if omega is None else np.asarray(omega, dtype=float)[active]
    if ki == 0.0 or ma.size == 0:
        p = np.array([-ki + 0j])
        res = (True, p, np.ones(1), np.full(1, -1), p.copy(), np.ones(1, complex),
               {"count": 1, "expected_count": 1, "trace_residual": 0.0, "inverse_sum_residual": 0.0,
                "min_relative_separation": np.inf, "newton_converged": True, "upper_half": True})
    else:
        res = _solve(ma, kba, ki, full=False, omega=oma)
        if res is None or not res[0]:
            res = _solve(ma, kba, ki, full=True, omega=oma)
        if res is None or not res[0]:
            checks = None if res is None else res[-1]
            raise RuntimeError(f"closed-loop roots could not be certified complete ({checks}); "
                               "try fewer modes or report this case")
    _, p, weight, near_a, delta, dF, checks = res
    # map 'near' from active indices to all-mode indices
    idx_active = np.nonzero(active)[0]
    if idx_active.size:
        near = np.where(near_a >= 0, idx_active[np.maximum(near_a, 0)], -1)
    else:
        near = np.full(near_a.size, -1)
    rho = 1.0 / dF
    dec = np.zeros(p.size, dtype=bool)
    # decoupled poles j omega_m (k_I b_m = 0)
    md = np.nonzero(~active)[0]
    if md.size:
        wd = _w(mode, omega)[md]
        if ki == 0.0 or ma.size == 0:
            Fd = 1j * wd + ki
        else:
            Fd, _ = secular(1j * wd, ma, kba, ki, oma)
        p = np.concatenate([p, 1j * wd])
        weight = np.concatenate([weight, np.full(md.size, 2.0)])
        near = np.concatenate([near, md])
        delta = np.concatenate([delta, np.zeros(md.size, complex)])
        rho = np.concatenate([rho, wd / (2j * Fd)])
        dec = np.concatenate([dec, np.ones(md.size, bool)])
    return ClosedLoopModes(p=p, weight=weight, near=near.astype(int), delta=delta, rho=rho, decoupled=dec,
                           mode=mode, kb=kb, ki=float(ki), checks=checks,
                           omega_values=None if omega is None else np.asarray(omega, dtype=float))
