r"""Root families of the arm, complete and fast.

Five families of positive real roots (``docs/derivation.md`` derives the
brackets):

===================  ==============================  ============================
family               equation                        bracket of root n
===================  ==============================  ============================
``output-zeros``     N(beta, k) = 0 (Eq. 22)         (c_{n-1}, c_n), c_0 = 0
``force-zeros``      tan a + tanh a = 0 (A1, A5)     ((n - 1/2) pi, n pi)
``clamped-pinned``   tan c = tanh c (A3)             (n pi, (n + 1/2) pi)
``pinned``           sin beta = 0 (A2)               exactly n pi
``force-poles``      2S - eps beta^3 R = 0 (A4)      (c_{n-1}, n pi)
===================  ==============================  ============================

The output zeros are bracketed by an exact argument, not a heuristic: with
``g = P/Q`` the zeros of N are the solutions of ``g(beta) = -k/(1-k)``, and
``g'(beta) = (cos beta - cosh beta) R(beta) / Q^2`` vanishes exactly at the
clamped-pinned roots ``c_j``. On each piece ``(c_{n-1}, c_n)`` g is strictly
monotone, so the piece holds one simple root when ``g + c`` changes sign over
it and none otherwise -- then roots n and n+1 have merged at ``c_j`` (a double
root, the breakaway of Fig. 2) and left the real axis; they are located as a
complex-conjugate pair and reported with status ``"complex"``, never dropped.

Every root is refined by a vectorised Newton iteration safeguarded by
bisection inside its bracket until the step is below 4 ulp; asymptotic forms
(Eq. 23, A1-A5) give the starting points, which for large n are already
correct to machine precision.
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from ..display import TableDisplay, new_axes
from ..validation import InputError, check_count, check_k, check_positive
from .special import force_pole_function, output_zero_coefficient, output_zero_function, terms, terms_real

__all__ = [
    "FAMILIES",
    "RootSet",
    "clamped_pinned_roots",
    "clamped_pinned_values",
    "force_pole_roots",
    "force_zero_roots",
    "output_zero_roots",
    "output_zero_roots_many",
    "pinned_roots",
    "remembered_roots",
    "find_roots",
    "newton_bracketed",
]

FAMILIES = ("output-zeros", "force-zeros", "clamped-pinned", "pinned", "force-poles")
MAX_COUNT = 10_000_000
_EPS = np.finfo(float).eps


@dataclass(frozen=True)
class RootSet(TableDisplay):
    """The first ``count`` roots of one family.

    Attributes
    ----------
    family : str
        One of :data:`FAMILIES`.
    n : ndarray of int
        Root indices 1..count.
    beta : ndarray of float
        The real roots; NaN where root n is not real (see ``status``).
    omega : ndarray of float
        Dimensionless frequency of each root (``s_hat = +-j omega`` for
        zeros/poles on the imaginary axis; ``s_hat = +-omega`` for the real
        force zeros): beta^2, or 2 a_n^2 for ``force-zeros``.
    status : ndarray of str
        ``"simple"``, ``"double"`` (two roots merged at a breakaway),
        ``"origin"`` (k = -inf: root at beta = 0) or ``"complex"`` (merged and
        left the real axis).
    complex_beta : ndarray of complex
        The root in the complex beta plane: equal to ``beta`` for real roots,
        the located complex root (Im > 0 for the lower index of a pair) for
        ``"complex"`` ones, NaN if it could not be located.
    residual : ndarray of float
        ``|f(root)| / (|f'(root)| max(|root|, 1))`` in scaled form: the
        relative distance to the exact root implied by the residual. For a
        ``"double"`` root (``|g(c_j) + c|`` below rounding) it is the relative
        half-width within which the two merged roots are known.
    bracket : tuple of ndarray
        (lo, hi) of each root.
    parameter : dict
        ``{"k": k}`` or ``{"epsilon": eps}`` or empty.
    """

    family: str
    n: np.ndarray
    beta: np.ndarray
    omega: np.ndarray
    status: np.ndarray
    complex_beta: np.ndarray
    residual: np.ndarray
    bracket: tuple
    parameter: dict = field(default_factory=dict)

    def _display_table(self):
        rows = [[int(self.n[i]), float(self.beta[i]) if np.isfinite(self.beta[i]) else complex(self.complex_beta[i]),
                 float(self.omega[i]) if np.isfinite(self.omega[i]) else None, str(self.status[i])]
                for i in range(len(self))]
        par = "".join(f", {k} = {v:g}" for k, v in self.parameter.items())
        return f"RootSet {self.family}{par}: {len(self)} roots", ["n", "beta", "omega = beta^2", "status"], rows

    @property
    def all_real(self) -> bool:
        """True when every requested root is real (simple, double or origin)."""
        return not bool(np.any(self.status == "complex"))

    @property
    def not_real(self) -> list[dict]:
        """One entry per root that is not real, with the reason."""
        out = []
        for i in np.flatnonzero(self.status == "complex"):
            n = int(self.n[i])
            j = n if n % 2 == 1 else n - 1  # the merge point c_j of the pair (n, n+1) or (n-1, n)
            b = self.complex_beta[i]
            out.append(
                {
                    "n": n,
                    "beta": [float(b.real), float(b.imag)],
                    "s_hat": _zero_shat(b),
                    "reason": f"roots {j} and {j + 1} merged at beta = c_{j} and left the real axis",
                }
            )
        return out

    def to_dict(self) -> dict:
        """JSON-ready: ``{"family", "beta", "omega", "status", "not_real", ...}``."""
        def clean(a):
            return [None if not np.isfinite(v) else float(v) for v in a]

        d = {"family": self.family, **{k: _json_num(v) for k, v in self.parameter.items()}}
        d.update(
            n=[int(v) for v in self.n],
            beta=clean(self.beta),
            omega=clean(self.omega),
            status=[str(s) for s in self.status],
            all_real=self.all_real,
            not_real=self.not_real,
            max_residual=float(np.nanmax(self.residual)) if len(self.residual) else 0.0,
        )
        return d

    def __len__(self) -> int:
        return len(self.n)

    def __str__(self) -> str:
        par = ", ".join(f"{k}={v:g}" for k, v in self.parameter.items())
        lines = [f"RootSet {self.family}" + (f" ({par})" if par else "") + f": {len(self)} roots"]
        lines.append(f"{'n':>6} {'beta':>20} {'omega':>22}  status")
        show = list(range(min(len(self), 12)))
        if len(self) > 12:
            show += [len(self) - 1]
        for i in show:
            if i == len(self) - 1 and len(self) > 12:
                lines.append("   ...")
            b = self.complex_beta[i]
            bs = f"{self.beta[i]:.14g}" if np.isfinite(self.beta[i]) else f"{b.real:.6g}{b.imag:+.6g}j"
            om = f"{self.omega[i]:.14g}" if np.isfinite(self.omega[i]) else "-"
            lines.append(f"{int(self.n[i]):>6} {bs:>20} {om:>22}  {self.status[i]}")
        return "\n".join(lines)

    def plot(self, ax=None):
        """Plot omega_n against n (complex roots marked); returns the matplotlib Figure."""
        fig, ax = new_axes(ax)
        real = self.status != "complex"
        ax.semilogy(self.n[real], np.where(self.omega[real] > 0, self.omega[real], np.nan), "o", ms=3, label="real")
        if np.any(~real):
            ax.semilogy(self.n[~real], np.abs(self.complex_beta[~real]) ** 2, "x", label="not real (|beta|^2)")
        ax.set_xlabel("n")
        ax.set_ylabel("omega_n (dimensionless)")
        ax.set_title(self.family + "".join(f", {k} = {v:g}" for k, v in self.parameter.items()))
        ax.legend()
        return fig


def _json_num(v):
    v = float(v)
    if v == -np.inf:
        return "-inf"
    return v


def _zero_shat(b):
    """The s_hat = j beta^2 of a zero (the one in the upper half for Im beta > 0 pairs)."""
    if not np.isfinite(b):
        return None
    s = 1j * b * b
    return [float(s.real), float(s.imag)]


# ---------------------------------------------------------------------------
# safeguarded vectorised Newton
# ---------------------------------------------------------------------------


def newton_bracketed(fun, lo, hi, x0, sign_lo, maxiter=200, *, with_index: bool = False) -> np.ndarray:
    """Solve ``f(x) = 0`` on ``(lo, hi)`` elementwise: vectorised Newton safeguarded by bisection.

    ``fun(x)`` returns ``(f, step)`` where ``step = f / f'`` (any positive rescaling of
    f is allowed as long as the sign is consistent with ``sign_lo``, the sign
    of f at ``lo``). A Newton step that leaves the current bracket is replaced
    by bisection; the bracket shrinks with every sign evaluation. Converged when
    the step or the bracket is below 4 ulp of x, or after ``maxiter`` sweeps.

    Parameters
    ----------
    fun : callable
        ``fun(x) -> (f, step)`` on an array of the still active points (``fun(x, index)``
        with ``with_index=True``: ``index`` says which elements they are, for per-element
        parameters).
    lo, hi : array_like
        Brackets with exactly one sign change of f each.
    x0 : array_like
        Starting points (replaced by the midpoint when outside the bracket).
    sign_lo : array_like
        ``sign(f(lo))``.

    Returns
    -------
    ndarray
        The roots, one per bracket.
    """
    lo = np.array(lo, dtype=float, copy=True)
    hi = np.array(hi, dtype=float, copy=True)
    x = np.array(x0, dtype=float, copy=True)
    bad0 = ~((x > lo) & (x < hi))
    x[bad0] = 0.5 * (lo[bad0] + hi[bad0])
    active = np.arange(x.size)
    for _ in range(maxiter):
        if active.size == 0:
            break
        xa = x[active]
        f, step = fun(xa, active) if with_index else fun(xa)
        s = np.sign(f)
        exact = s == 0
        same = s == sign_lo[active]
        la, ha = lo[active], hi[active]
        la = np.where(same & ~exact, xa, la)
        ha = np.where(~same & ~exact, xa, ha)
        xn = xa - step
        tol = 4.0 * _EPS * np.maximum(np.abs(xa), 1e-300)
        conv = np.abs(step) <= tol  # converged: take the (sub-ulp) last step as it is
        bad = ~conv & (~np.isfinite(xn) | (xn <= la) | (xn >= ha))
        xn = np.where(bad, 0.5 * (la + ha), xn)
        xn = np.where(conv, np.clip(xn, la, ha), xn)
        xn = np.where(exact, xa, xn)
        done = exact | conv | (ha - la <= tol)
        x[active] = xn
        lo[active], hi[active] = la, ha
        active = active[~done]
    return x


# ---------------------------------------------------------------------------
# the families
# ---------------------------------------------------------------------------


def _result(family, beta, omega, status, cbeta, residual, lo, hi, parameter=None):
    n = np.arange(1, len(beta) + 1)
    return RootSet(family, n, beta, omega, status, cbeta, residual, (lo, hi), parameter or {})


def _rel_residual(f, df, x):
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.abs(f) / (np.abs(df) * np.maximum(np.abs(x), 1.0))
    return np.where(np.isfinite(r), r, 0.0)


def clamped_pinned_roots(count: int) -> RootSet:
    """Roots c_n of tan c = tanh c (A3), c_n -> (n + 1/4) pi; omega = c_n^2.

    These are the clamped-pinned beam eigenvalues (c_1 = 3.92660231...) and,
    exactly, the breakaway points of the zeros of G_yu (see
    :func:`output_zero_roots`).
    """
    count = check_count("count", count, maximum=MAX_COUNT)
    c = clamped_pinned_values(count)
    t = terms_real(c)
    res = _rel_residual(t.R, 2 * t.S, c)
    return _result("clamped-pinned", c, c * c, np.full(count, "simple"), c.astype(complex), res,
                   np.arange(1, count + 1) * np.pi, (np.arange(1, count + 1) + 0.5) * np.pi)


def clamped_pinned_values(count: int) -> np.ndarray:
    """The first ``count`` roots c_n of tan c = tanh c (A3) as an array (no checks, no RootSet).

    The values of :func:`clamped_pinned_roots`, for the modules that need only the numbers (the
    brackets ``(c_{n-1}, n pi)``, ``(n pi, c_n)`` of perturbed force poles in :mod:`flexarm.control.robust`).
    """
    n = np.arange(1, count + 1, dtype=float)
    lo, hi = n * np.pi, (n + 0.5) * np.pi
    x0 = (n + 0.25) * np.pi - np.exp(-2 * (n + 0.25) * np.pi)
    sign_lo = -((-1.0) ** n)  # R(n pi) = -(-1)^n sinh(n pi)

    def fun(x):
        t = terms_real(x)
        return t.R, t.R / (2.0 * t.S)

    return newton_bracketed(fun, lo, hi, x0, sign_lo)


def force_zero_roots(count: int) -> RootSet:
    """Roots a_n of tan a + tanh a = 0 (A1, A5), a_n -> (n - 1/4) pi.

    The zeros of G_lambda_tau (Eq. 17) are the real s_hat = +-omega_2n with
    omega_2n = 2 a_n^2 (non-minimum phase); ``omega`` holds 2 a_n^2. The a_n
    are also the zeros of G_yu at k = 0 (a_1 = 2.36502037...).
    """
    count = check_count("count", count, maximum=MAX_COUNT)
    n = np.arange(1, count + 1, dtype=float)
    lo, hi = (n - 0.5) * np.pi, n * np.pi
    x0 = (n - 0.25) * np.pi + np.exp(-2 * (n - 0.25) * np.pi)
    sign_lo = -((-1.0) ** n)  # P((n - 1/2) pi) = -(-1)^n cosh

    def fun(x):
        t = terms_real(x)
        return t.P, t.P / (2.0 * t.C)

    a = newton_bracketed(fun, lo, hi, x0, sign_lo)
    t = terms_real(a)
    return _result("force-zeros", a, 2 * a * a, np.full(count, "simple"), a.astype(complex),
                   _rel_residual(t.P, 2 * t.C, a), lo, hi)


def pinned_roots(count: int) -> RootSet:
    """Roots n pi of sin beta = 0 (A2): the poles of G_yu, omega = n^2 pi^2."""
    count = check_count("count", count, maximum=MAX_COUNT)
    b = np.arange(1, count + 1) * np.pi
    return _result("pinned", b, b * b, np.full(count, "simple"), b.astype(complex), np.zeros(count), b, b)


def force_pole_roots(count: int, epsilon: float) -> RootSet:
    """Roots beta_n(eps) of 2 sin b sinh b - eps b^3 (cosh b sin b - sinh b cos b) = 0 (A4).

    The poles of G_lambda_tau (Eq. 16) at s_hat = +-j beta_n^2. Root n lies in
    (c_{n-1}, n pi) (c_0 = 0): it starts at n pi for eps = 0 (pinned-pinned)
    and tends to c_{n-1} (clamped-pinned) as eps -> inf; asymptotically
    beta_n = (n - 3/4) pi + 1 / (eps (n - 3/4)^3 pi^3).
    """
    count = check_count("count", count, maximum=MAX_COUNT)
    eps = check_positive("epsilon", epsilon)
    n = np.arange(1, count + 1, dtype=float)
    c = np.concatenate([[0.0], clamped_pinned_values(count - 1)]) if count > 1 else np.array([0.0])
    lo, hi = c, n * np.pi
    # sign of D at lo: D ~ 2 beta^2 > 0 at 0+; D(c_{n-1}) = 2 S(c_{n-1}), S(c_{n-1}) has sign -(-1)^n
    sign_lo = np.where(n == 1, 1.0, -((-1.0) ** n))
    m = np.maximum(n - 0.75, 0.25)
    x0 = (n - 0.75) * np.pi + 1.0 / (eps * (m * np.pi) ** 3)
    x0 = np.where(n == 1, 0.5 * (lo + hi), x0)

    def fun(x):
        D, dD = force_pole_function(x, eps, derivative=True)
        return D, D / dD

    b = newton_bracketed(fun, lo, hi, x0, sign_lo)
    D, dD = force_pole_function(b, eps, derivative=True)
    return _result("force-poles", b, b * b, np.full(count, "simple"), b.astype(complex),
                   _rel_residual(D, dD, b), lo, hi, {"epsilon": eps})


def breakaway_values(count: int):
    """The critical points c_j of g = P/Q and ``g(c_j)`` for j = 0..count (c_0 = 0, g = 1).

    Returns (c, g) arrays of length count + 1. ``k_j* = -g_j / (1 - g_j)``
    is the value of k at which roots j and j+1 of N(beta, k) merge at
    beta = c_j; only odd j give k_j* < 1.
    """
    c = np.concatenate([[0.0], clamped_pinned_values(count)])
    # g = P/Q is stationary at c_j, so evaluating P/Q (not a form that uses
    # R(c_j) = 0) makes g_j insensitive to the rounding of c_j
    t = terms_real(c[1:])
    return c, np.concatenate([[1.0], t.P / t.Q])


def output_zero_roots(count: int, k: float) -> RootSet:
    """Positive roots beta_n(k) of N(beta, k) = (1-k)(cosh b sin b + sinh b cos b) + k (sin b + sinh b).

    The zeros of G_yu (Eq. 20) are s_hat = +-j omega_alpha_n with
    omega_alpha_n = beta_n^2 (Table 1). ``k = -inf`` is allowed (then
    beta_1 = 0, status ``"origin"``).

    For k <= 2 - sqrt(2) every root is real. Above, pairs of roots merge at
    the clamped-pinned roots c_j (j odd) when k passes k_j* and become
    complex; such roots have status ``"complex"`` and their location in
    ``complex_beta``.

    Examples
    --------
    >>> r = output_zero_roots(3, 0.0)
    >>> [round(float(b), 4) for b in r.beta]
    [2.365, 5.4978, 8.6394]
    """
    count = check_count("count", count, maximum=MAX_COUNT)
    k = check_k(k, allow_minus_inf=True)
    if _MEMO is not None and (count, k) in _MEMO:
        return _MEMO[(count, k)]
    part = _output_zeros_real(count, k)
    if part["nonreal"].size:
        part["cbeta"][part["nonreal"]] = _locate_complex_pairs(part["nonreal"], part["cj"], k)
    return _remember(count, k, _output_zeros_result(part))


#: the RootSets of :func:`output_zero_roots` by ``(count, k)`` while :func:`remembered_roots` is active
_MEMO: dict | None = None


@contextmanager
def remembered_roots():
    """Within the block :func:`output_zero_roots` computes each ``(count, k)`` once and returns the same
    (read-only) RootSet again: a study that asks for the same roots in several places (the report) shares them."""
    global _MEMO
    outer = _MEMO
    if outer is None:
        _MEMO = {}
    try:
        yield
    finally:
        _MEMO = outer


def _remember(count, k, rs):
    if _MEMO is not None:
        for name in ("n", "beta", "omega", "status", "complex_beta", "residual"):
            getattr(rs, name).flags.writeable = False
        _MEMO[(count, k)] = rs
    return rs


def output_zero_roots_many(count: int, ks) -> list:
    """:func:`output_zero_roots` ``(count, k)`` for every k of ``ks``: the same RootSets, computed together.

    The pairs that left the real axis (each followed by continuation in k from its merge point) are
    followed for all k at once, each k with its own steps and stopping rule, so every RootSet is the
    one :func:`output_zero_roots` returns, to the bit.
    """
    count = check_count("count", count, maximum=MAX_COUNT)
    ks = [check_k(v, allow_minus_inf=True) for v in np.atleast_1d(ks)]
    known = {k: _MEMO[(count, k)] for k in ks if _MEMO is not None and (count, k) in _MEMO}
    todo = list(dict.fromkeys(k for k in ks if k not in known))
    parts = [_output_zeros_real(count, k) for k in todo]
    groups = [(p["nonreal"], k) for p, k in zip(parts, todo, strict=True) if p["nonreal"].size]
    if groups:
        vals = iter(_locate_complex_pairs_groups(groups, parts[0]["cj"]))
        for p in parts:
            if p["nonreal"].size:
                p["cbeta"][p["nonreal"]] = next(vals)
    for k, p in zip(todo, parts, strict=True):
        known[k] = _remember(count, k, _output_zeros_result(p))
    return [known[k] for k in ks]


def _output_zeros_real(count, k) -> dict:
    """The real roots of :func:`output_zero_roots` and where the complex ones are (``nonreal``)."""
    cpar = output_zero_coefficient(k)
    cj, gj = breakaway_values(count)
    lo, hi = cj[:-1], cj[1:]
    h = gj + cpar  # sign of N on the piece ends (N has the sign of Q (g + c), Q > 0)
    tol = 8 * _EPS * (np.abs(gj) + abs(cpar))
    zero_end = np.abs(h) <= tol
    hs = np.where(zero_end, 0.0, np.sign(h))
    status = np.full(count, "simple", dtype=object)
    simple = hs[:-1] * hs[1:] < 0
    # a double root at an interior end c_j (j >= 1): roots j and j+1
    dbl_end = np.flatnonzero(zero_end[1:]) + 1  # j indices
    for j in dbl_end:
        status[[i for i in (j - 1, j) if i < count]] = "double"
    if zero_end[0]:
        status[0] = "origin"
    beta = np.full(count, np.nan)
    for j in dbl_end:  # roots j and j+1 (0-based j-1, j) sit at c_j
        beta[[i for i in (j - 1, j) if i < count]] = cj[j]
    beta[status == "origin"] = 0.0
    # simple roots: safeguarded Newton from the Eq. (23) asymptote
    idx = np.flatnonzero(simple & (status == "simple"))
    if idx.size:
        x0 = _asymptotic_guess(lo[idx], hi[idx], cpar)

        def fun(x):
            F, dF = output_zero_function(x, k, derivative=True)
            return F, F / dF

        beta[idx] = newton_bracketed(fun, lo[idx], hi[idx], x0, hs[:-1][idx])
    nonreal = np.flatnonzero((status == "simple") & ~simple)
    status[nonreal] = "complex"
    cbeta = np.where(np.isfinite(beta), beta, np.nan).astype(complex)
    cbeta[~np.isfinite(beta)] = complex(np.nan, np.nan)
    return {"k": k, "cpar": cpar, "cj": cj, "lo": lo, "hi": hi, "tol": tol, "beta": beta, "status": status,
            "cbeta": cbeta, "nonreal": nonreal}


def _output_zeros_result(part) -> RootSet:
    """The RootSet of :func:`output_zero_roots` from :func:`_output_zeros_real` with the complex roots filled in."""
    k, cpar, cj, lo, hi, tol = (part[n] for n in ("k", "cpar", "cj", "lo", "hi", "tol"))
    beta, status, cbeta = part["beta"], part["status"], part["cbeta"]
    F, dF = output_zero_function(np.where(np.isfinite(beta), beta, 1.0), k, derivative=True)
    res = np.where(status == "simple", _rel_residual(F, dF, beta), 0.0)
    # a double root is known only to within the rounding of g(c_j) + c: the two
    # roots lie within sqrt(2 tol Q / |F''|) of c_j (quadratic model of N)
    dbl = np.flatnonzero(status == "double")
    if dbl.size:
        t = terms_real(beta[dbl])
        j = np.searchsorted(cj, beta[dbl])
        spread = np.sqrt(2 * tol[j] * np.abs(t.Q) / np.maximum(np.abs(cpar * t.Qpp), 1e-300))
        res[dbl] = spread / beta[dbl]
    return _result("output-zeros", beta, beta * beta, status.astype(str), cbeta, res, lo, hi, {"k": k})


def _asymptotic_guess(lo, hi, c):
    """Root of sqrt(2) sin(beta + pi/4) = -c (Eq. 23) inside (lo, hi), else the midpoint."""
    mid = 0.5 * (lo + hi)
    if abs(c) > np.sqrt(2):
        return mid
    phi = np.arcsin(-c / np.sqrt(2))
    best = mid.copy()
    bestd = np.full(mid.shape, np.inf)
    for r in (phi - np.pi / 4, 3 * np.pi / 4 - phi):
        cand = r + 2 * np.pi * np.round((mid - r) / (2 * np.pi))
        for shift in (-2 * np.pi, 0.0, 2 * np.pi):
            x = cand + shift
            ok = (x > lo) & (x < hi) & (np.abs(x - mid) < bestd)
            best = np.where(ok, x, best)
            bestd = np.where(ok, np.abs(x - mid), bestd)
    return best


def _locate_complex_pairs(nonreal, cj, k, maxiter=8, max_steps=4000):
    """Locate the roots that left the axis by continuation in k from their merge point.

    Root n belongs to the pair merged at c_j with j = n if n is odd (the root
    with Im beta > 0) or j = n - 1 (its complex conjugate, Im beta < 0). Pair
    j is a double root at ``(beta, k) = (c_j, k_j*)``; for k slightly above
    k_j* the quadratic model of N at c_j,
    ``N ~ (c - c_j*) Q + N'' (beta - c_j)^2 / 2`` (c = k/(1-k), N' = 0),
    gives ``beta = c_j + i sqrt(2 (c - c_j*) Q / N'')``. From there the root
    is followed along ``k(u) = k_j* + (k - k_j*) u^2``, u from 0 to 1 (in u
    the path is smooth through the merge point), with a secant predictor,
    a Newton corrector (at most ``maxiter`` steps, all pairs vectorised) and
    per-pair step control: a step is accepted only if Newton converges and the
    correction is small against the step, else it is halved. This follows
    each pair to its own root for every k < 1, however far from the axis
    (the Newton-from-asymptote starts fail there). The conjugate partner is
    the exact complex conjugate while the pair is off the real s-axis.

    The pair stays off both axes until its **break-in** on the real s-axis:
    on the ray ``beta = r e^{i pi/4}`` (``z = beta^4 < 0``, real ``s_hat``)
    ``g = P/Q`` is real and ``g' = (cos b - cosh b) R / Q^2`` vanishes only
    where ``cos beta = cosh beta``, i.e. at ``beta = m pi (1 + i)``, where
    ``g = (-1)^m cosh(m pi)``. So for odd m two real zeros ``s_hat = +-2 m^2 pi^2``
    are born at ``k_m^b = cosh(m pi) / (1 + cosh(m pi))`` (0.9206 for m = 1)
    and for k above it exactly one zero lies in each of
    ``(sqrt2 a_m, sqrt2 m pi)`` and ``(sqrt2 m pi, sqrt2 a_{m+1})`` on the ray
    (g is monotone there, a_n the roots of P: the poles of g on the ray are
    the zeros ``a_n (1 + i)`` of Q). Pair j breaks in at m = j (checked by the
    continuation, which ends at ``j pi (1 + i)``, and by the argument-principle
    counts in ``flexarm.analysis.minphase``); for ``k > k_j^b`` root n is ``r_1 e^{i pi/4}``
    and root n + 1 is ``r_2 e^{-i pi/4}``, both found by safeguarded Newton in
    their brackets. A pair that cannot be followed within ``max_steps`` steps
    is NaN (its status stays ``"complex"``).
    """
    return _locate_complex_pairs_groups([(nonreal, k)], cj, maxiter, max_steps)[0]


def _locate_complex_pairs_groups(groups, cj, maxiter=8, max_steps=4000):
    """:func:`_locate_complex_pairs` for several ``(nonreal, k)`` groups at once (one array pass).

    Every group keeps its own stopping rules (a corrector stops when all of *its* pairs have
    converged, as when it runs alone), so each group's roots are the bits of a call of its own.
    """
    n_all, j_all, grp_pairs = [], [], []
    uj_l, inv_l, kt_l, cp_l = [], [], [], []
    for gi, (nonreal, k) in enumerate(groups):
        n = nonreal + 1
        j = np.where(n % 2 == 1, n, n - 1)
        uj, inv = np.unique(j, return_inverse=True)
        n_all.append(n)
        j_all.append(j)
        uj_l.append(uj)
        inv_l.append(inv)
        kt_l.append(np.full(uj.size, float(k)))
        cp_l.append(np.full(uj.size, output_zero_coefficient(k)))
        grp_pairs.append(np.full(uj.size, gi))
    uj = np.concatenate(uj_l)
    grp = np.concatenate(grp_pairs)
    kt = np.concatenate(kt_l)
    cpv = np.concatenate(cp_l)
    cc = cj[uj]
    t0 = terms_real(cc)
    cstar = -t0.P / t0.Q  # -g(c_j): the c at which pair j is double
    kstar = cstar / (1.0 + cstar)
    # break-in on the real s-axis at k_j^b = cosh(j pi)/(1 + cosh(j pi)) = 1/(1 + sech(j pi))
    kb = 1.0 / (1.0 + 2.0 * np.exp(-uj * np.pi) / (1.0 + np.exp(-2.0 * uj * np.pi)))
    ray = np.flatnonzero(kt >= kb)  # at k = k_j^b exactly: the double zero j pi (1 + i) itself
    dk = kt - kstar  # > 0: the pair has merged

    def corrector(z, kk, g):
        # Newton until the step is below 16 ulp or below the rounding level of
        # N (|P| + |c| |Q|) eps / |N'|, which near a double root exceeds 16 ulp; a group iterates until all
        # of its pairs have converged (the rule of one group alone)
        c = kk / (1.0 - kk)
        ok = np.zeros(z.shape, dtype=bool)
        live = np.ones(z.shape, dtype=bool)
        with np.errstate(all="ignore"):
            for _ in range(maxiter):
                i = np.flatnonzero(live)
                if i.size == 0:
                    break
                zi, ci = z[i], c[i]
                t = terms(zi)
                F = zi * (2.0 * (1.0 + ci) * np.exp(-t.log_scale) + t.Pr2 + ci * t.Qr2)
                dF = 2.0 * t.C + ci * t.Qp
                step = F / dF
                zi = zi - step
                noise = 64 * _EPS * (np.abs(t.P) + np.abs(ci * t.Q)) / np.abs(dF)
                z[i] = zi
                ok[i] = np.isfinite(zi) & (np.abs(step) <= np.maximum(16 * _EPS * np.abs(zi), noise))
                settled = ok[i] | ~np.isfinite(zi)
                busy = np.unique(g[i][~settled])
                live[i] = np.isin(g[i], busy)
        return z, ok

    m = uj.size
    u = np.zeros(m)
    beta = cc.astype(complex)
    beta_prev = beta.copy()
    u_prev = np.zeros(m)
    h = np.full(m, 1.0 / 32)
    done = np.zeros(m, dtype=bool)
    done[ray] = True
    active = np.flatnonzero(~done)
    for _ in range(max_steps):
        if active.size == 0:
            break
        ua, ha = u[active], h[active]
        un = np.minimum(ua + ha, 1.0)
        kn = kstar[active] + dk[active] * un * un
        first = ua == 0.0
        cn = kn / (1.0 - kn)
        with np.errstate(all="ignore"):
            quad = cc[active] + 1j * np.sqrt(np.abs(2.0 * (cn - cstar[active]) * t0.Q[active]
                                                    / (cn * t0.Qpp[active] - 2.0 * t0.R[active])))
            sec = beta[active] + (beta[active] - beta_prev[active]) * (un - ua) / np.where(
                first, 1.0, ua - u_prev[active])
        pred = np.where(first, quad, sec)
        z, ok = corrector(pred.copy(), kn, grp[active])
        move = np.abs(pred - beta[active])
        ok &= np.abs(z - pred) <= 0.25 * move + 1e-12 * np.abs(pred)
        ok &= (z.imag > 0) & (z.real > 0)
        acc = active[ok]
        beta_prev[acc], u_prev[acc] = beta[acc], u[acc]
        beta[acc], u[acc] = z[ok], un[ok]
        h[acc] = h[acc] * 1.5
        rej = active[~ok]
        h[rej] = h[rej] * 0.5
        done[acc[u[acc] >= 1.0]] = True
        dead = rej[h[rej] < 1e-12]
        beta[dead] = complex(np.nan, np.nan)
        done[dead] = True
        active = active[~done[active]]
    beta[~done] = complex(np.nan, np.nan)
    partner = np.conj(beta)
    # pairs past their break-in on the real s-axis: two zeros on the ray arg beta = pi/4
    if ray.size:
        jr = uj[ray].astype(float)
        a = force_zero_roots(int(uj[ray].max()) + 1).beta
        w = np.exp(0.25j * np.pi)
        rb = np.sqrt(2.0) * jr * np.pi
        cr = cpv[ray]

        def phi(r, i=None):  # (P + cQ)/beta on the ray: real there (a real series in z = beta^4 = -r^4)
            c = cr if i is None else cr[i]
            t = terms(r * w)
            f = t.Pr + c * t.Qr
            df = w * ((2.0 * t.C + c * t.Qp) - f) / (r * w)  # d f(r w)/dr = w (F' - f)/beta
            return f.real, f.real / df.real

        for lo, hi, member in ((np.sqrt(2.0) * a[uj[ray] - 1], rb, 0), (rb, np.sqrt(2.0) * a[uj[ray]], 1)):
            sign_lo = np.sign(phi(lo)[0])
            r = newton_bracketed(phi, lo, hi, 0.5 * (lo + hi), sign_lo, with_index=True)
            fr, step = phi(r)
            ok = np.isfinite(step) & (np.abs(step) <= 1e-10 * r)  # Newton distance to the root
            val = np.where(ok, r * w, complex(np.nan, np.nan))
            val = np.where(kt[ray] == kb[ray], rb * w, val)
            if member == 0:
                beta[ray] = val
            else:
                partner[ray] = np.conj(val)
    # two pairs of one group followed to the same root would be a failure: keep neither
    fin = np.flatnonzero(np.isfinite(beta))
    if fin.size:
        key = np.round(beta[fin] * 1e9)
        _, kinv, cnt = np.unique(np.stack([grp[fin].astype(complex), key]), axis=1, return_inverse=True,
                                 return_counts=True)
        kinv = kinv.ravel()
        bad = fin[cnt[kinv] > 1]
        beta[bad] = complex(np.nan, np.nan)
        partner[bad] = complex(np.nan, np.nan)
    out, start = [], 0
    for n, inv, ujg in zip(n_all, inv_l, uj_l, strict=True):
        sl = slice(start, start + ujg.size)
        out.append(np.where(n % 2 == 1, beta[sl][inv], partner[sl][inv]))
        start += ujg.size
    return out


def find_roots(family: str, count: int, *, k: float | None = None, epsilon: float | None = None) -> RootSet:
    """Dispatch by family name (see :data:`FAMILIES`)."""
    if family == "output-zeros":
        if k is None:
            raise InputError("family 'output-zeros' needs k (a real number < 1 or -inf)")
        return output_zero_roots(count, k)
    if family == "force-zeros":
        return force_zero_roots(count)
    if family == "clamped-pinned":
        return clamped_pinned_roots(count)
    if family == "pinned":
        return pinned_roots(count)
    if family == "force-poles":
        if epsilon is None:
            raise InputError("family 'force-poles' needs epsilon (> 0; from the arm)")
        return force_pole_roots(count, epsilon)
    raise InputError(f"family must be one of {', '.join(FAMILIES)}; got {family!r}")
