r"""The certificate of the exact stability degree of G_yu: no closed-loop pole is missed or slower, in closed form.

For ``G = G_yu`` (Eq. 20) the characteristic function is, with ``s_hat = j beta^2``,

.. math:: \chi = l\,\bigl[2j S(\beta) + K N(\beta)/\beta\bigr]
          = l \sinh\beta\,\bigl(g(\beta) + h(\beta)\bigr),\qquad g = 2j\sin\beta,

.. math:: h = \frac{K}{\beta}\Bigl[(1-k)(\sin\beta\coth\beta + \cos\beta) + k\bigl(1 + \frac{\sin\beta}{\sinh\beta}
          \bigr)\Bigr],

``K = k_I``. The closed upper half ``s_hat``-plane is the sector ``|arg beta| <= pi/4``; the lower
half holds the conjugates. Two Rouche arguments, both evaluated in closed form (docs/closedloop.md
Sec. 4a), make the pole set complete:

**The lens** ``Lambda = {Re beta < x_c}``, ``x_c = (n_c + 1/2) pi``. On the line ``Re beta = x_c``
``sin beta = (-1)^{n_c} cosh(Im beta)`` is real and ``|h/g| <= K [|1-k|(1 + coth x_c) + |k|(1 + csch x_c)]
/ (2 x_c)``. When this is < 1 (:func:`yu_lens_modes` returns the smallest such ``n_c``) the winding
of chi on the boundary of ``Lambda`` (the parabola ``beta = x_c + j y`` and its conjugate) is that of
``sinh beta`` plus less than half a turn, and chi is real where the parabola meets the real axis:
chi has **exactly 2 n_c + 1 zeros in Lambda** (the integrator and the modes 1..n_c, with their
conjugates; real zeros once).

**The cells** ``C_m = {(m - 1/2) pi <= Re beta <= (m + 1/2) pi}``, ``m > n_c``: the same bound holds
on their sides (on the rays ``arg beta = +-pi/4`` it is smaller), so each holds **exactly one zero**.
Near ``beta = m pi + eta`` chi is compared with the linear ``L = 2j eta + eps c + eps (a - c/B) eta``
(``B = m pi``, ``eps = K/B``, ``a = 1 - k``, ``c = a + k (-1)^m``) on a disc of radius
``rho = eps^3 rho_hat`` around the zero of L; the remainder bound, divided by ``eps^3``, increases
with ``eps``, so one ``rho_hat`` serves every mode ``m >= M`` of a parity (:func:`yu_cell_bounds`).
This brackets the decay rate ``2 Re beta Im beta`` of **every** mode ``m >= M``:
``K c - O(K eps_M^2)`` from below and ``K c + O(K eps_M^2)`` from above.

What is proven and what is checked: the two counts and the brackets are theorems (with the bound
formulas evaluated in floating point, a relative margin of 1e-9 added); that the zeros a solver
returns are zeros of chi (Newton converged, residual at rounding level) and distinct is checked,
not proven. :func:`yu_tail_certificate` combines the pieces for the modes beyond a given one.
"""

from __future__ import annotations

import numpy as np

__all__ = ["yu_cell_bounds", "yu_lens_modes", "yu_line_ratio", "yu_tail_certificate"]

_MARGIN = 1e-9  # relative margin on every floating-point bound


def _coth(x):
    e = np.exp(-2.0 * x)
    return (1.0 + e) / (1.0 - e)


def _csch(x):
    e = np.exp(-x)
    return 2.0 * e / (1.0 - e * e)


def yu_line_ratio(k, ki, x):
    """Upper bound of ``|h/g|`` on the line ``Re beta = x = (n + 1/2) pi`` (and on the rays beyond it).

    ``K [|1-k| (1 + coth x) + |k| (1 + csch x)] / (2 x)``, with the margin; vectorised. Below 1 the
    Rouche comparison with the open loop ``2j sin(beta) sinh(beta)`` holds there.
    """
    k, K, x = (np.asarray(v, dtype=float) for v in (k, ki, x))
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        r = K * (np.abs(1.0 - k) * (1.0 + _coth(x)) + np.abs(k) * (1.0 + _csch(x))) / (2.0 * x)
    return r * (1.0 + _MARGIN)


def yu_lens_modes(k, ki) -> np.ndarray:
    """Smallest ``n_c >= 0`` with :func:`yu_line_ratio` ``< 1`` at ``x_c = (n_c + 1/2) pi`` (vectorised).

    Then chi has exactly ``2 n_c + 1`` zeros in the lens ``Re beta < x_c`` and one in every cell
    beyond it.
    """
    k, K = np.broadcast_arrays(np.asarray(k, dtype=float), np.asarray(ki, dtype=float))
    # x > K (2|1-k| + |k|)/2 suffices once coth, csch ~ 1, 0; start a little below and step up
    guess = K * (2.0 * np.abs(1.0 - k) + np.abs(k)) / (2.0 * np.pi) - 0.5
    n = np.maximum(np.floor(guess) - 1.0, 0.0)
    for _ in range(200):
        bad = yu_line_ratio(k, K, (n + 0.5) * np.pi) >= 1.0
        if not np.any(bad):
            break
        n = np.where(bad, n + 1.0, n)
    return n.astype(np.int64)


def yu_cell_bounds(k, ki, M, parity):
    """Bracket of the decay rate of every mode ``m >= M`` of a parity (``"odd"``/``"even"``), vectorised.

    Returns ``(lower, upper, valid)``: for all modes ``m >= M`` with ``(-1)^m`` of the parity (and
    ``M > n_c`` of :func:`yu_lens_modes`, which the caller checks), the zero of chi in the cell of
    mode m has ``lower <= -Re s_hat <= upper``; ``valid`` is False where the disc argument fails
    (``eps_M = K/(M pi)`` not small enough) and the bracket is then ``(-inf, inf)``.
    """
    k, K, M = np.broadcast_arrays(np.asarray(k, dtype=float), np.asarray(ki, dtype=float),
                                  np.asarray(M, dtype=float))
    sig = -1.0 if parity == "odd" else 1.0
    M = np.maximum(M, 1.0)  # mode 0 is no cell (the caller's M > n_c >= 0 anyway)
    a = 1.0 - k
    b = k * sig
    c = a + b
    aa, ab, ac, ak = np.abs(a), np.abs(b), np.abs(c), np.abs(k)
    B = M * np.pi
    eps = K / B
    dmax = aa + ac / B
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        def excess(rho_hat):
            """Upper bound of |chi/(l sinh beta) - L| / eps^3 over the disc, at the largest eps."""
            rr = 0.5 * ac + eps * eps * rho_hat
            r = eps * rr
            ch, sh = np.cosh(r), np.sinh(r)
            t1 = 2.0 * (r**3 / 6.0) * ch
            t2 = eps * aa * r * r / B
            t3 = eps * (1.0 + r / B) * aa * ((r**3 / 6.0) * ch + 0.5 * r * r * ch)
            t4 = eps * r * r / (B * (B - r)) * (aa * (sh + ch) + ab)
            t5 = K / (B - r) * sh * (2.0 * aa / np.expm1(2.0 * (B - r)) + ak * _csch(B - r))
            return (t1 + t2 + t3 + t4 + t5) / eps**3 * (1.0 + _MARGIN), rr

        rho = np.maximum(excess(np.zeros_like(eps))[0] * 0.5, 1e-200)  # > 0: a disc, also where c = 0
        for _ in range(6):
            rho = np.maximum(excess(rho)[0] * 0.5 * (1.0 + 1e-6), 1e-200)
        e, rr = excess(rho)
        valid = (e < 2.0 * rho) & (eps * rr < 1.0) & (eps * eps * rr < 0.5 * K) & np.isfinite(rho)
        im_lo = np.where(c >= 0, 2.0 * c / (4.0 + eps * eps * dmax * dmax), 0.5 * c) - eps * eps * rho
        im_hi = np.where(c >= 0, 0.5 * c, 2.0 * c / (4.0 + eps * eps * dmax * dmax)) + eps * eps * rho
        lower = np.where(im_lo >= 0, 2.0 * (K - eps * eps * rr) * im_lo, 2.0 * (K + eps * eps * rr) * im_lo)
        upper = np.where(im_hi >= 0, 2.0 * (K + eps * eps * rr) * im_hi, 2.0 * (K - eps * eps * rr) * im_hi)
    lower = lower - _MARGIN * np.abs(lower)
    upper = upper + _MARGIN * np.abs(upper)
    lower = np.where(valid, lower, -np.inf)
    upper = np.where(valid, upper, np.inf)
    return lower, upper, valid


def yu_tail_certificate(k, ki, n_from):
    """Proven lower bound of the decay rates of all modes ``m >= n_from`` (both parities), vectorised.

    Returns ``(lower, valid)``; ``valid`` needs ``n_from > n_c`` (:func:`yu_lens_modes`, every such
    mode alone in its cell) and the disc bound of both parities.
    """
    k, K, n = np.broadcast_arrays(np.asarray(k, dtype=float), np.asarray(ki, dtype=float),
                                  np.asarray(n_from, dtype=np.int64))
    m_odd = np.where(n % 2 == 1, n, n + 1)
    m_even = np.where(n % 2 == 0, n, n + 1)
    lo_o, _, v_o = yu_cell_bounds(k, K, m_odd, "odd")
    lo_e, _, v_e = yu_cell_bounds(k, K, m_even, "even")
    valid = v_o & v_e & (n > yu_lens_modes(k, K)) & (n >= 1)
    return np.where(valid, np.minimum(lo_o, lo_e), -np.inf), valid
