r"""Scaled, overflow-free transcendental functions of the constrained arm.

Every transfer function of the arm is a ratio of the entire functions (see
``docs/derivation.md``)

.. math::

    P = \cosh\beta\sin\beta + \cos\beta\sinh\beta, \quad
    Q = \sin\beta + \sinh\beta, \quad
    R = \cosh\beta\sin\beta - \cos\beta\sinh\beta, \quad
    S = \sin\beta\sinh\beta, \quad C = \cosh\beta\cos\beta,

with :math:`\beta^4 = -\hat s^2`. They satisfy the closed differential
algebra :math:`S' = P,\ P' = 2C,\ C' = -R,\ R' = 2S` and
:math:`Q' = \cos\beta + \cosh\beta`, :math:`Q'' = \sinh\beta - \sin\beta`.

``cosh``/``sinh`` are never formed: for :math:`\beta = x + iy` every product
of one hyperbolic and one circular factor is returned multiplied by
:math:`e^{-(|x| + |y|)}`, built from exponentials whose real parts are <= 0.
Ratios of such terms (all transfer functions) are therefore exact to a few
ulp for any :math:`|\beta|` (tested to 1e4 and beyond). Near the origin the
terms are evaluated from their Taylor series in :math:`z = \beta^4` so that
the reduced forms :math:`P/\beta,\ Q/\beta,\ R/\beta^3,\ S/\beta^2` keep full
relative accuracy (``R`` would otherwise cancel catastrophically).

Two entry points:

* :func:`terms` for complex ``beta`` (any array shape), and
* :func:`terms_real` for real ``beta >= 0`` (scale :math:`e^{-\beta}`),
  the fast path used by the root finders.
"""

from __future__ import annotations

from math import factorial
from typing import NamedTuple

import numpy as np

__all__ = [
    "REDUCED_SERIES",
    "SERIES_RADIUS",
    "Terms",
    "beta_from_shat",
    "force_pole_function",
    "output_zero_coefficient",
    "output_zero_function",
    "polyval_rows",
    "series_matrix",
    "sin_scaled",
    "sinh_scaled",
    "terms",
    "terms_real",
]

#: For ``|beta| <= SERIES_RADIUS`` the Taylor series in beta^4 is used.
SERIES_RADIUS = 2.0
_NSER = 16


def _coeffs(offset: int, alternating: bool, power2: int | None):
    """Horner-ordered c_n of sum_n c_n z^n (z = beta^4) for terms in beta^(4n+offset).

    c_n = (-1)^n 2^(2n+power2) / (4n+offset)! when ``alternating`` (the mixed
    circular-hyperbolic products), c_n = 1/(4n+offset)! when ``power2`` is None.
    """
    out = []
    for n in range(_NSER):
        c = (1.0 if power2 is None else 2.0 ** (2 * n + power2)) / factorial(4 * n + offset)
        out.append((-1) ** n * c if alternating else c)
    return np.array(out[::-1])  # highest first for Horner


#: The reduced functions as power series in ``z = beta^4`` (16 terms, unscaled), used for
#: ``|beta| <= SERIES_RADIUS``: ``{name: coefficients}``, highest power first (``numpy.polyval``), for
#: Sr = S/beta^2, Pr = P/beta, Rr = R/beta^3, C, Qr = Q/beta, Qp = cos + cosh, Qppr = (sinh - sin)/beta^3
#: (sin b + sinh b = 2 sum b^(4n+1)/(4n+1)!, cos b + cosh b = 2 sum b^(4n)/(4n)!, ...).
REDUCED_SERIES = {
    "Sr": _coeffs(2, True, 1),  # S / beta^2
    "Pr": _coeffs(1, True, 1),  # P / beta
    "Rr": _coeffs(3, True, 2),  # R / beta^3
    "C": _coeffs(0, True, 0),  # C
    "Qr": 2.0 * _coeffs(1, False, None),  # Q / beta
    "Qp": 2.0 * _coeffs(0, False, None),  # cos + cosh
    "Qppr": 2.0 * _coeffs(3, False, None),  # (sinh - sin) / beta^3
}


class Terms(NamedTuple):
    """Scaled values of the arm's entire functions at ``beta``.

    All fields except ``log_scale`` are multiplied by ``exp(-log_scale)``
    with ``log_scale = |Re beta| + |Im beta|`` (``beta`` for real input).
    Reduced fields ``Pr = P/beta``, ``Qr = Q/beta``, ``Rr = R/beta^3``,
    ``Sr = S/beta^2`` are finite at ``beta = 0``. ``Pr2 = P/beta - 2`` and
    ``Qr2 = Q/beta - 2`` are accurate near the origin (used when two terms
    nearly cancel, e.g. k -> -inf in N(beta, k)).
    """

    P: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    S: np.ndarray
    C: np.ndarray
    Qp: np.ndarray  # cos + cosh
    Qpp: np.ndarray  # sinh - sin
    Pr: np.ndarray
    Qr: np.ndarray
    Rr: np.ndarray
    Sr: np.ndarray
    Pr2: np.ndarray
    Qr2: np.ndarray
    log_scale: np.ndarray


def beta_from_shat(shat):
    """The branch ``beta = sqrt(-i s_hat)`` of ``beta^4 = -s_hat^2`` (Eq. 6).

    On the positive imaginary axis ``s_hat = j omega`` it gives the real
    ``beta = sqrt(omega)``. Every transfer function depends on ``beta^4``
    only, so the branch does not matter for their values.
    """
    return np.sqrt(-1j * np.asarray(shat, dtype=complex))


def series_matrix(series) -> np.ndarray:
    """Horner-ordered coefficient arrays (highest power first) as the rows of one matrix, shorter rows padded
    with leading zeros: one :func:`polyval_rows` evaluates them all."""
    width = max(len(c) for c in series)
    out = np.zeros((len(series), width))
    for i, c in enumerate(series):
        out[i, width - len(c):] = c
    return out


def polyval_rows(coef: np.ndarray, z) -> np.ndarray:
    """Each row of ``coef`` (highest power first) at ``z`` by Horner's rule, shape ``(rows, *z.shape)``.

    Row by row the operations of :func:`numpy.polyval`, so the same values, but in one pass over the
    powers for all rows: the series of the reduced functions cost one loop of 16 steps instead of one
    per function.
    """
    z = np.asarray(z)
    c = coef.reshape(coef.shape + (1,) * z.ndim)
    out = np.zeros((coef.shape[0],) + z.shape, dtype=np.result_type(coef, z))
    for j in range(coef.shape[1]):
        out = out * z + c[:, j]
    return out


#: the rows of :data:`REDUCED_SERIES` and the tails of Pr, Qr (``sum_{n>=1} c_n z^(n-1)``: the constant dropped)
_SERIES_ROWS = (*REDUCED_SERIES, "Pr_tail", "Qr_tail")
_SERIES_MATRIX = series_matrix([*REDUCED_SERIES.values(), REDUCED_SERIES["Pr"][:-1], REDUCED_SERIES["Qr"][:-1]])


def _apply_series(vals: dict, beta, scale, small):
    """Overwrite entries of ``vals`` where ``small`` with the Taylor series."""
    b = beta[small]
    z = b**4
    sc = scale[small]
    rows = polyval_rows(_SERIES_MATRIX, z)
    red = dict(zip(_SERIES_ROWS, rows, strict=True))
    vals["Sr"][small] = red["Sr"] * sc
    vals["Pr"][small] = red["Pr"] * sc
    vals["Rr"][small] = red["Rr"] * sc
    vals["Qr"][small] = red["Qr"] * sc
    vals["C"][small] = red["C"] * sc
    vals["Qp"][small] = red["Qp"] * sc
    vals["Qpp"][small] = red["Qppr"] * b**3 * sc
    vals["S"][small] = red["Sr"] * b**2 * sc
    vals["P"][small] = red["Pr"] * b * sc
    vals["R"][small] = red["Rr"] * b**3 * sc
    vals["Q"][small] = red["Qr"] * b * sc
    # P/beta - 2 and Q/beta - 2 without cancellation: drop the n = 0 term
    vals["Pr2"][small] = red["Pr_tail"] * z * sc
    vals["Qr2"][small] = red["Qr_tail"] * z * sc


def terms(beta) -> Terms:
    """Scaled P, Q, R, S, C (and derivatives, reduced forms) at complex ``beta``.

    Parameters
    ----------
    beta : array_like of complex
        Any shape.

    Returns
    -------
    Terms
        Each field scaled by ``exp(-(|Re beta| + |Im beta|))``.
    """
    beta = np.asarray(beta, dtype=complex)
    x, y = beta.real, beta.imag
    ax, ay = np.abs(x), np.abs(y)
    e1 = np.exp((x - ax) + 1j * y)  # e^{beta} e^{-|x|}
    e2 = np.exp((-x - ax) - 1j * y)  # e^{-beta} e^{-|x|}
    chs, shs = 0.5 * (e1 + e2), 0.5 * (e1 - e2)
    f1 = np.exp((-y - ay) + 1j * x)  # e^{i beta} e^{-|y|}
    f2 = np.exp((y - ay) - 1j * x)  # e^{-i beta} e^{-|y|}
    sns, css = (f1 - f2) / 2j, 0.5 * (f1 + f2)
    ex, ey = np.exp(-ax), np.exp(-ay)
    P = chs * sns + css * shs
    R = chs * sns - css * shs
    S = sns * shs
    C = chs * css
    Q = sns * ex + shs * ey
    Qp = css * ex + chs * ey
    Qpp = shs * ey - sns * ex
    scale = ex * ey
    with np.errstate(divide="ignore", invalid="ignore"):
        b2 = beta * beta
        vals = {
            "P": P, "Q": Q, "R": R, "S": S, "C": C, "Qp": Qp, "Qpp": Qpp,
            "Pr": P / beta, "Qr": Q / beta, "Rr": R / (b2 * beta), "Sr": S / b2,
        }
        vals["Pr2"] = vals["Pr"] - 2.0 * scale
        vals["Qr2"] = vals["Qr"] - 2.0 * scale
    vals = {k: np.array(v, dtype=complex, copy=True).reshape(beta.shape) for k, v in vals.items()}
    small = np.abs(beta) <= SERIES_RADIUS
    if np.any(small):
        _apply_series(vals, beta, scale.reshape(beta.shape), small)
    return Terms(**vals, log_scale=ax + ay)


def terms_real(beta) -> Terms:
    """Fast path of :func:`terms` for real ``beta >= 0`` (scale ``exp(-beta)``)."""
    beta = np.asarray(beta, dtype=float)
    em = np.exp(-2.0 * beta)
    chs = 0.5 * (1.0 + em)
    shs = -0.5 * np.expm1(-2.0 * beta)
    sn, cs = np.sin(beta), np.cos(beta)
    ex = np.exp(-beta)
    P = chs * sn + cs * shs
    R = chs * sn - cs * shs
    S = sn * shs
    C = chs * cs
    Q = sn * ex + shs
    Qp = cs * ex + chs
    Qpp = shs - sn * ex
    with np.errstate(divide="ignore", invalid="ignore"):
        b2 = beta * beta
        vals = {
            "P": P, "Q": Q, "R": R, "S": S, "C": C, "Qp": Qp, "Qpp": Qpp,
            "Pr": P / beta, "Qr": Q / beta, "Rr": R / (b2 * beta), "Sr": S / b2,
        }
        vals["Pr2"] = vals["Pr"] - 2.0 * ex
        vals["Qr2"] = vals["Qr"] - 2.0 * ex
    vals = {k: np.array(v, dtype=float, copy=True).reshape(beta.shape) for k, v in vals.items()}
    small = np.abs(beta) <= SERIES_RADIUS
    if np.any(small):
        _apply_series(vals, beta, ex.reshape(beta.shape), small)
    return Terms(**vals, log_scale=np.abs(beta))


def output_zero_coefficient(k) -> float:
    """The coefficient ``c = k / (1 - k)`` of ``N/(1-k) = P + cQ`` (Eq. 22); ``c = -1`` for ``k = -inf``.

    Examples
    --------
    >>> output_zero_coefficient(0.4), output_zero_coefficient(float("-inf"))
    (0.6666666666666667, -1.0)
    """
    k = float(k)
    return -1.0 if np.isneginf(k) else k / (1.0 - k)


def output_zero_function(beta, k, *, derivative: bool = False):
    r"""Scaled :math:`N(\beta, k)/(1-k) = P + cQ`, c = k/(1-k) (Eq. 22).

    The zeros of G_yu (Eq. 20) are the roots of this function; dividing by
    ``1 - k`` keeps ``k = -inf`` (c = -1) in range. Near the origin it is
    evaluated as ``beta [2(1+c) + (P/beta - 2) + c (Q/beta - 2)]`` so that no
    cancellation occurs for c near -1. Real input takes the real fast path.

    With ``derivative=True`` returns ``(F, dF/dbeta)`` where both are scaled
    by the same factor ``exp(-log_scale)`` (``dF`` is the derivative of the
    *unscaled* function, scaled).
    """
    c = output_zero_coefficient(k)
    opc = 0.0 if np.isneginf(float(k)) else 1.0 / (1.0 - float(k))  # 1 + c, formed without cancellation
    b = np.asarray(beta)
    real = not np.iscomplexobj(b)
    t = terms_real(b) if real else terms(b)
    scale = np.exp(-t.log_scale)
    F = b * (2.0 * opc * scale + t.Pr2 + c * t.Qr2)
    if not derivative:
        return F
    dF = 2.0 * t.C + c * t.Qp
    return F, dF


def force_pole_function(beta, epsilon, *, derivative: bool = False):
    r"""Scaled :math:`D(\beta,\varepsilon) = 2S - \varepsilon\beta^3 R` (A4, Eq. 16).

    Its positive real roots are the poles of G_lambda_tau,
    :math:`\omega_{\theta n} = \beta_n(\varepsilon)^2`. With
    ``derivative=True`` also returns dD/dbeta (same scaling).
    """
    eps = float(epsilon)
    b = np.asarray(beta)
    t = terms_real(b) if not np.iscomplexobj(b) else terms(b)
    b3 = b**3
    D = 2.0 * t.S - eps * b3 * t.R
    if not derivative:
        return D
    dD = 2.0 * t.P - 3.0 * eps * b * b * t.R - 2.0 * eps * b3 * t.S
    return D, dD


def sinh_scaled(z):
    """``sinh(z) exp(-|Re z|)`` without overflow (complex array)."""
    z = np.asarray(z, dtype=complex)
    ax = np.abs(z.real)
    return 0.5 * (np.exp(z - ax) - np.exp(-z - ax))


def sin_scaled(z):
    """``sin(z) exp(-|Im z|)`` without overflow (complex array)."""
    z = np.asarray(z, dtype=complex)
    ay = np.abs(z.imag)
    return (np.exp(1j * z - ay) - np.exp(-1j * z - ay)) / 2j
