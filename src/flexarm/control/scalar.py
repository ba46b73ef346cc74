r"""Brent's methods for one real variable: a root in a sign-changing bracket, a minimum on an interval.

:func:`brent_root` is Brent's zero finder (inverse quadratic interpolation and secant steps safeguarded by
bisection) and :func:`brent_minimum` Brent's minimiser (parabolic steps safeguarded by golden sections, the
bounded form of Forsythe, Malcolm and Moler). They take the same steps as ``scipy.optimize.brentq`` and
``scipy.optimize.minimize_scalar(method="bounded")`` and return the same numbers (``tests/control/test_scalar.py``
holds them to each other, bit for bit), without importing ``scipy.optimize``: that import takes about half a
second, longer than all the solves of a report that need it.

Both stop as documented: the root when the bracket is below ``xtol + rtol |x|``, the minimum when the
interval around it is below ``2 (sqrt(2.2e-16) |x| + xatol/3)``; both raise :class:`RuntimeError` after
``maxiter`` function values without converging.
"""

from __future__ import annotations

import math

__all__ = ["brent_minimum", "brent_root"]

#: the smallest relative tolerance the root finder accepts (4 ulp, as ``scipy.optimize.brentq``)
RTOL_MIN = 4 * 2.220446049250313e-16


def brent_root(f, a: float, b: float, *, xtol: float = 2e-12, rtol: float = RTOL_MIN, maxiter: int = 100) -> float:
    """A zero of ``f`` in ``[a, b]``, where ``f(a)`` and ``f(b)`` differ in sign.

    Parameters
    ----------
    f : callable
        ``f(x) -> float``; a NaN value raises :class:`ValueError`.
    a, b : float
        The bracket.
    xtol, rtol : float
        Converged when half the bracket is below ``(xtol + rtol |x|)/2``; ``xtol > 0``, ``rtol >= 4 eps``.
    maxiter : int
        Iterations before :class:`RuntimeError`.
    """
    if not xtol > 0:
        raise ValueError(f"xtol must be > 0, got {xtol!r}")
    if not rtol >= RTOL_MIN:
        raise ValueError(f"rtol must be >= {RTOL_MIN:g}, got {rtol!r}")

    def value(x):
        v = float(f(x))
        if math.isnan(v):
            raise ValueError(f"the function value at x={x} is NaN; the root cannot be bracketed")
        return v

    xpre, xcur = float(a), float(b)
    xblk = fblk = spre = scur = 0.0
    fpre, fcur = value(xpre), value(xcur)
    if fpre == 0:
        return xpre
    if fcur == 0:
        return xcur
    if math.copysign(1.0, fpre) == math.copysign(1.0, fcur):
        raise ValueError(f"f(a) and f(b) must have different signs, got f({xpre}) = {fpre}, f({xcur}) = {fcur}")
    for _ in range(maxiter):
        if fpre != 0 and fcur != 0 and math.copysign(1.0, fpre) != math.copysign(1.0, fcur):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):  # the best point is the one with the smaller |f|
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            try:
                if xpre == xblk:  # secant
                    stry = -fcur * (xcur - xpre) / (fcur - fpre)
                else:  # inverse quadratic interpolation
                    dpre = (fpre - fcur) / (xpre - xcur)
                    dblk = (fblk - fcur) / (xblk - xcur)
                    stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            except ZeroDivisionError:  # an infinite or undefined step (IEEE): bisect
                stry = math.nan
            if 2 * abs(stry) < min(abs(spre), 3 * abs(sbis) - delta):
                spre, scur = scur, stry  # a short step: taken
            else:
                spre = scur = sbis
        else:
            spre = scur = sbis
        xpre, fpre = xcur, fcur
        xcur += scur if abs(scur) > delta else (delta if sbis > 0 else -delta)
        fcur = value(xcur)
    raise RuntimeError(f"no convergence after {maxiter} iterations (x = {xcur!r}, f(x) = {fcur!r})")


_SQRT_EPS = math.sqrt(2.2e-16)
_GOLDEN = 0.5 * (3.0 - math.sqrt(5.0))


def brent_minimum(f, a: float, b: float, *, xatol: float = 1e-5, maxiter: int = 500) -> tuple:
    """``(x, f(x))`` at a local minimum of ``f`` on ``[a, b]`` (the global one if ``f`` is unimodal there).

    Parameters
    ----------
    f : callable
        ``f(x) -> float``.
    a, b : float
        The interval, ``a <= b``, finite.
    xatol : float
        Absolute tolerance in x (the relative part is ``sqrt(2.2e-16) |x|``).
    maxiter : int
        Function values before :class:`RuntimeError`.
    """
    a, b = float(a), float(b)
    if not (math.isfinite(a) and math.isfinite(b)):
        raise ValueError(f"the interval must be finite, got [{a}, {b}]")
    if a > b:
        raise ValueError(f"the lower end exceeds the upper end: [{a}, {b}]")
    # xf: the best point, nfc: the second best, fulc: the previous value of nfc
    fulc = a + _GOLDEN * (b - a)
    nfc = xf = fulc
    rat = e = 0.0
    fx = float(f(xf))
    num = 1
    fu = math.inf
    ffulc = fnfc = fx
    xm = 0.5 * (a + b)
    tol1 = _SQRT_EPS * abs(xf) + xatol / 3.0
    tol2 = 2.0 * tol1
    while abs(xf - xm) > tol2 - 0.5 * (b - a):
        golden = True
        if abs(e) > tol1:  # try a parabola through the three best points
            golden = False
            r = (xf - nfc) * (fx - ffulc)
            q = (xf - fulc) * (fx - fnfc)
            p = (xf - fulc) * q - (xf - nfc) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            r, e = e, rat
            if abs(p) < abs(0.5 * q * r) and p > q * (a - xf) and p < q * (b - xf):
                rat = (p + 0.0) / q
                x = xf + rat
                if (x - a) < tol2 or (b - x) < tol2:
                    rat = tol1 if xm - xf >= 0 else -tol1
            else:
                golden = True
        if golden:
            e = (a - xf) if xf >= xm else (b - xf)
            rat = _GOLDEN * e
        x = xf + (-1.0 if rat < 0 else 1.0) * max(abs(rat), tol1)
        fu = float(f(x))
        num += 1
        if fu <= fx:
            if x >= xf:
                a = xf
            else:
                b = xf
            fulc, ffulc = nfc, fnfc
            nfc, fnfc = xf, fx
            xf, fx = x, fu
        else:
            if x < xf:
                a = x
            else:
                b = x
            if fu <= fnfc or nfc == xf:
                fulc, ffulc = nfc, fnfc
                nfc, fnfc = x, fu
            elif fu <= ffulc or fulc == xf or fulc == nfc:
                fulc, ffulc = x, fu
        xm = 0.5 * (a + b)
        tol1 = _SQRT_EPS * abs(xf) + xatol / 3.0
        tol2 = 2.0 * tol1
        if num >= maxiter:
            raise RuntimeError(f"no convergence after {maxiter} function values (x = {xf!r}, f(x) = {fx!r})")
    if math.isnan(xf) or math.isnan(fx) or math.isnan(fu):
        raise ValueError(f"the function value is NaN near x = {xf!r}")
    return xf, fx
