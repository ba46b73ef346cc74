r"""The reduced entire functions of the general arm's boundary problem, scaled, with their derivatives.

The transfer functions of an arm with a tip body and a compliant contact
(:mod:`flexarm.model.bvp`, ``docs/real-arms.md``) and the beam's dynamic stiffness
(:mod:`flexarm.model.modes`) are combinations, with polynomial coefficients in ``s_hat``, of eight
entire functions of ``z = beta^4``:

=============  =========================================  ==================  ===============
name           function                                   value at z = 0      d/dz
=============  =========================================  ==================  ===============
``Sr``         ``sin b sinh b / b^2``                     1                   ``(Pr - 2 Sr)/(4z)``
``Pr``         ``(cosh b sin b + cos b sinh b) / b``      2                   ``(2C - Pr)/(4z)``
``Rr``         ``(cosh b sin b - cos b sinh b) / b^3``    2/3                 ``(2Sr - 3Rr)/(4z)``
``C``          ``cosh b cos b``                           1                   ``-Rr/4``
``Qr``         ``(sin b + sinh b) / b``                   2                   ``(Qp - Qr)/(4z)``
``Qmr``        ``(cosh b - cos b) / b^2``                 1                   ``(Qr - 2 Qmr)/(4z)``
``Tr``         ``(1 - cosh b cos b) / b^4``               1/6                 ``(Rr - 4 Tr)/(4z)``
``Q3r``        ``(sinh b - sin b) / b^3``                 1/3                 ``(Qmr - 3 Q3r)/(4z)``
``One``        the constant 1                             1                   0
=============  =========================================  ==================  ===============

(``Qp = cos b + cosh b``; ``S, P, R, C, Q`` are those of :mod:`flexarm.model.special`). Every value
and every z-derivative is returned multiplied by the same positive factor
``exp(-(|Re beta| + |Im beta|))``, built from exponentials with non-positive real parts, so that
nothing overflows for any complex ``beta``; for ``|beta| <= 2`` all of them come from their Taylor
series in z (16 terms), which keeps full relative accuracy where the closed forms cancel (``Rr``,
``Tr``, ``Qmr`` near 0). The functions are entire in ``z``, so the branch of ``beta`` does not
matter.
"""

from __future__ import annotations

from math import factorial
from typing import NamedTuple

import numpy as np

from .special import polyval_rows, series_matrix

__all__ = ["NAMES", "ReducedValues", "SERIES_RADIUS", "SERIES", "beta_of_z", "reduced", "reduced_real"]

#: the functions, in the order of :class:`ReducedValues`
NAMES = ("Sr", "Pr", "Rr", "C", "Qr", "Qmr", "Tr", "Q3r", "One")
#: for ``|beta| <= SERIES_RADIUS`` the Taylor series in z are used
SERIES_RADIUS = 2.0
_NSER = 16


def _series(offset: int, alternating: bool, power2: int | None, shift: int = 0) -> np.ndarray:
    """Horner-ordered coefficients c_n (n = 0.._NSER-1) of sum c_n z^n.

    ``c_n = (-1)^n 2^(2n + power2) / (4n + offset)!`` (``alternating``; mixed circular-hyperbolic
    products) or ``1 / (4n + offset)!`` (``power2 is None``); ``shift`` starts the sum at n + shift
    (for ``(1 - C)/beta^4`` whose n = 0 term is dropped).
    """
    out = []
    for m in range(_NSER):
        n = m + shift
        c = (1.0 if power2 is None else 2.0 ** (2 * n + power2)) / factorial(4 * n + offset)
        out.append((-1) ** n * c if alternating else c)
    return np.array(out[::-1])


#: the Taylor series in z of each function (highest power first, for numpy.polyval)
SERIES = {
    "Sr": _series(2, True, 1),
    "Pr": _series(1, True, 1),
    "Rr": _series(3, True, 2),
    "C": _series(0, True, 0),
    "Qr": 2.0 * _series(1, False, None),
    "Qmr": 2.0 * _series(2, False, None),
    "Tr": -_series(0, True, 0, shift=1),  # (1 - C)/z = -sum_{n>=1} (-1)^n 4^n z^(n-1)/(4n)!
    "Q3r": 2.0 * _series(3, False, None),
    "One": np.array([1.0]),
}
_DSERIES = {name: (np.polyder(c) if c.size > 1 else np.array([0.0])) for name, c in SERIES.items()}
#: the series (and those of the derivatives) as the rows of one matrix each, in the order of NAMES
_SERIES_MATRIX = series_matrix([SERIES[n] for n in NAMES])
_DSERIES_MATRIX = series_matrix([_DSERIES[n] for n in NAMES])
_ROW = {n: i for i, n in enumerate(NAMES)}


class ReducedValues(NamedTuple):
    """Scaled values (``*_``-less fields) and z-derivatives (``d*``) of the functions of :data:`NAMES`.

    All are multiplied by ``scale = exp(-(|Re beta| + |Im beta|))``.
    """

    Sr: np.ndarray
    Pr: np.ndarray
    Rr: np.ndarray
    C: np.ndarray
    Qr: np.ndarray
    Qmr: np.ndarray
    Tr: np.ndarray
    Q3r: np.ndarray
    One: np.ndarray
    dSr: np.ndarray
    dPr: np.ndarray
    dRr: np.ndarray
    dC: np.ndarray
    dQr: np.ndarray
    dQmr: np.ndarray
    dTr: np.ndarray
    dQ3r: np.ndarray
    dOne: np.ndarray
    scale: np.ndarray
    beta: np.ndarray


def beta_of_z(z) -> np.ndarray:
    """A fourth root ``beta`` of ``z`` (principal); every function here depends on ``beta^4`` only."""
    return np.sqrt(np.sqrt(np.asarray(z, dtype=complex)))


def reduced(z, beta=None, *, derivative: bool = True) -> ReducedValues:
    """The functions of :data:`NAMES` and their z-derivatives at ``z = beta^4``, scaled.

    Parameters
    ----------
    z : array_like of complex
        ``beta^4`` (any shape).
    beta : array_like of complex, optional
        A fourth root of ``z`` (default :func:`beta_of_z`); passing the one the caller has saves a
        square root and keeps ``z`` exact where it was formed directly (e.g. ``-s_hat^2/kappa``).
    derivative : bool
        Also compute the z-derivatives (otherwise their fields are None).
    """
    z = np.asarray(z, dtype=complex)
    b = beta_of_z(z) if beta is None else np.asarray(beta, dtype=complex)
    x, y = b.real, b.imag
    ax, ay = np.abs(x), np.abs(y)
    e1 = np.exp((x - ax) + 1j * y)  # e^{b} e^{-|x|}
    e2 = np.exp((-x - ax) - 1j * y)  # e^{-b} e^{-|x|}
    chs, shs = 0.5 * (e1 + e2), 0.5 * (e1 - e2)
    f1 = np.exp((-y - ay) + 1j * x)  # e^{ib} e^{-|y|}
    f2 = np.exp((y - ay) - 1j * x)  # e^{-ib} e^{-|y|}
    sns, css = (f1 - f2) / 2j, 0.5 * (f1 + f2)
    ex, ey = np.exp(-ax), np.exp(-ay)
    scale = ex * ey
    S = sns * shs
    P = chs * sns + css * shs
    R = chs * sns - css * shs
    C = chs * css
    Q = sns * ex + shs * ey
    Qp = css * ex + chs * ey
    Qm = chs * ey - css * ex
    Q3 = shs * ey - sns * ex
    with np.errstate(divide="ignore", invalid="ignore"):
        b2 = b * b
        vals = {"Sr": S / b2, "Pr": P / b, "Rr": R / (b2 * b), "C": C, "Qr": Q / b, "Qmr": Qm / b2,
                "Tr": (scale - C) / (b2 * b2), "Q3r": Q3 / (b2 * b), "One": scale}
        if derivative:
            z4 = 4.0 * z
            der = {"Sr": (vals["Pr"] - 2.0 * vals["Sr"]) / z4, "Pr": (2.0 * C - vals["Pr"]) / z4,
                   "Rr": (2.0 * vals["Sr"] - 3.0 * vals["Rr"]) / z4, "C": -0.25 * vals["Rr"],
                   "Qr": (Qp - vals["Qr"]) / z4, "Qmr": (vals["Qr"] - 2.0 * vals["Qmr"]) / z4,
                   "Tr": (vals["Rr"] - 4.0 * vals["Tr"]) / z4, "Q3r": (vals["Qmr"] - 3.0 * vals["Q3r"]) / z4,
                   "One": np.zeros_like(scale)}
    shape = z.shape
    small = np.abs(b) <= SERIES_RADIUS
    any_small = bool(np.any(small))

    def own(v):  # an array of the full shape that may be written (only copies what is not one already)
        if any_small or np.shape(v) != shape:
            return np.array(np.broadcast_to(v, shape), dtype=complex)
        return v

    vals = {k: own(v) for k, v in vals.items()}
    if derivative:
        der = {k: own(v) for k, v in der.items()}
    if any_small:
        zs = z[small]
        sc = scale[small] if np.ndim(scale) else scale
        for name, v in zip(NAMES, polyval_rows(_SERIES_MATRIX, zs), strict=True):
            vals[name][small] = v * sc
        if derivative:
            for name, v in zip(NAMES, polyval_rows(_DSERIES_MATRIX, zs), strict=True):
                der[name][small] = v * sc
    if np.shape(scale) != shape:
        scale = np.array(np.broadcast_to(scale, shape), dtype=float)
    if not derivative:
        der = dict.fromkeys(NAMES)
    return ReducedValues(**vals, **{"d" + k: v for k, v in der.items()}, scale=scale, beta=b)


def reduced_real(beta, derivative: bool = False, names=NAMES) -> dict:
    """The functions of :data:`NAMES` at real ``beta >= 0`` (``z = beta^4``), real, scaled by ``exp(-beta)``.

    The fast path of :func:`reduced` for the real axis of beta (the imaginary s_hat-axis), where every
    function is real: ``cosh``, ``sinh`` times ``e^{-beta}`` from ``e^{-2 beta}``. Returns
    ``{name: ndarray}`` for ``names`` (and what their derivatives need) plus ``"scale"``, and with
    ``derivative=True`` the z-derivatives of ``names`` as ``"d" + name``.
    """
    b = np.asarray(beta, dtype=float)
    need = set(names)
    if derivative:
        need |= {n for name in names for n in _DNEEDS[name]}
    em = np.exp(-2.0 * b)
    chs, shs = 0.5 * (1.0 + em), -0.5 * np.expm1(-2.0 * b)
    sn, cs = np.sin(b), np.cos(b)
    ex = np.exp(-b)
    out = {}
    with np.errstate(divide="ignore", invalid="ignore"):
        b2 = b * b
        b3 = b2 * b
        C = chs * cs
        make = {"Sr": lambda: sn * shs / b2, "Pr": lambda: (chs * sn + cs * shs) / b,
                "Rr": lambda: (chs * sn - cs * shs) / b3, "C": lambda: C, "Qr": lambda: (sn * ex + shs) / b,
                "Qmr": lambda: (chs - cs * ex) / b2, "Tr": lambda: (ex - C) / (b2 * b2),
                "Q3r": lambda: (shs - sn * ex) / b3, "One": lambda: ex}
        for name in NAMES:
            if name in need:
                out[name] = make[name]()
    small = b <= SERIES_RADIUS
    zs = b[small] ** 4 if np.any(small) else None
    if zs is not None:
        sc = ex[small]
        names_out = list(out)
        series = polyval_rows(_SERIES_MATRIX[[_ROW[n] for n in names_out]], zs)
        for name, s_ in zip(names_out, series, strict=True):
            v = np.array(np.broadcast_to(out[name], b.shape), dtype=float)
            v[small] = s_ * sc
            out[name] = v
    if derivative:
        with np.errstate(divide="ignore", invalid="ignore"):
            z4 = 4.0 * b2 * b2
            dmake = {"Sr": lambda: (out["Pr"] - 2.0 * out["Sr"]) / z4, "Pr": lambda: (2.0 * C - out["Pr"]) / z4,
                     "Rr": lambda: (2.0 * out["Sr"] - 3.0 * out["Rr"]) / z4, "C": lambda: -0.25 * out["Rr"],
                     "Qr": lambda: (cs * ex + chs - out["Qr"]) / z4,
                     "Qmr": lambda: (out["Qr"] - 2.0 * out["Qmr"]) / z4,
                     "Tr": lambda: (out["Rr"] - 4.0 * out["Tr"]) / z4,
                     "Q3r": lambda: (out["Qmr"] - 3.0 * out["Q3r"]) / z4, "One": lambda: np.zeros_like(ex)}
            for name in names:
                out["d" + name] = dmake[name]()
        if zs is not None:
            dseries = polyval_rows(_DSERIES_MATRIX[[_ROW[n] for n in names]], zs)
            for name, s_ in zip(names, dseries, strict=True):
                dv = np.array(np.broadcast_to(out["d" + name], b.shape), dtype=float)
                dv[small] = s_ * sc
                out["d" + name] = dv
    out["scale"] = ex
    return out


#: the functions each z-derivative is formed from (the closed algebra)
_DNEEDS = {"Sr": ("Pr", "Sr"), "Pr": ("C", "Pr"), "Rr": ("Sr", "Rr"), "C": ("Rr",), "Qr": ("Qr",),
           "Qmr": ("Qr", "Qmr"), "Tr": ("Rr", "Tr"), "Q3r": ("Qmr", "Q3r"), "One": ()}
