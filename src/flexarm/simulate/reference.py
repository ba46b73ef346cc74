r"""Reference signals y_d(t) (and input disturbances d(t)) for the simulation engines.

Two kinds, both in physical time t [s]:

* :class:`ExpPolyReference` -- a finite sum of terms
  ``c H(t - t0) (t - t0)^m exp(r (t - t0))`` (H the unit step, ``r`` complex):
  steps, ramps, sinusoids, ``1 - exp(-a t)`` and anything built from them with
  ``+ - *`` and constant powers. The engines convolve each term with each
  closed-loop mode **exactly** (``docs/simulation.md`` §3).
* :class:`SampledReference` -- samples ``(t_k, y_k)``, linear in between (first-order
  hold), held constant after the last sample. The engines convolve the
  piecewise-linear signal exactly; the only approximation is the hold itself.

:func:`step`, :func:`ramp`, :func:`sinusoid`, :func:`exponential` build the first
kind; :func:`expression` parses a formula in ``t`` with a small whitelist of the
Python AST (no ``eval``): numbers, ``t``, ``pi``, ``e``, ``+ - * / **``, and the
functions ``exp sin cos sinh cosh step heaviside ramp`` (exactly representable)
and ``tanh sqrt log abs min max clip sign`` (sampled on the output grid).
:func:`from_csv` reads samples with full validation (missing, NaN, non-numeric,
unsorted values are rejected with the row number); :func:`as_reference` turns
what a user passes (number, formula, file name, samples, Reference) into one.
"""

from __future__ import annotations

import ast
import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..validation import InputError

__all__ = [
    "ExpPolyReference",
    "Reference",
    "SampledReference",
    "Term",
    "as_reference",
    "constant",
    "expression",
    "exponential",
    "from_csv",
    "ramp",
    "samples",
    "sinusoid",
    "step",
]

MAX_EXPRESSION_LENGTH = 500
_MAX_POWER = 12


class Reference:
    """A signal of physical time; call it on an array of times [s]."""

    description: str = ""

    def __call__(self, t) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def derivative(self, t, order: int = 1) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    @property
    def final_value(self) -> float | None:
        """The limit as t -> infinity, or None if it does not exist."""
        return None

    def __str__(self) -> str:
        return self.description


@dataclass(frozen=True)
class Term:
    """``coef * H(t - delay) * (t - delay)**power * exp(rate * (t - delay))`` (delay >= 0)."""

    coef: complex
    delay: float
    power: int
    rate: complex

    def scaled(self, T: float) -> Term:
        """The same term in dimensionless time ``t_hat = t / T``."""
        return Term(self.coef * T**self.power, self.delay / T, self.power, self.rate * T)


def _combine(terms) -> tuple[Term, ...]:
    acc: dict[tuple, complex] = {}
    for tm in terms:
        key = (float(tm.delay), int(tm.power), complex(tm.rate))
        acc[key] = acc.get(key, 0.0) + complex(tm.coef)
    return tuple(Term(c, d, m, r) for (d, m, r), c in sorted(acc.items(), key=lambda kv: (kv[0][0], kv[0][1],
                                                                                             kv[0][2].real,
                                                                                             kv[0][2].imag))
                 if c != 0)


def _shift(tm: Term, new_delay: float) -> list[Term]:
    """Rewrite a term with a later (or, for delay < 0, zero) step time: expand (t - d)^m binomially."""
    d = new_delay - tm.delay  # (t - d0) = (t - d1) + d
    out = []
    scale = tm.coef * np.exp(tm.rate * d)
    for j in range(tm.power + 1):
        out.append(Term(scale * math.comb(tm.power, j) * d ** (tm.power - j), new_delay, j, tm.rate))
    return out


@dataclass(frozen=True)
class ExpPolyReference(Reference):
    """A finite sum of :class:`Term` (exactly convolvable); real-valued by construction."""

    terms: tuple[Term, ...]
    description: str = field(default="", compare=False)

    def __post_init__(self):
        fixed = []
        for tm in self.terms:
            fixed.extend(_shift(tm, 0.0) if tm.delay < 0 else [tm])
        object.__setattr__(self, "terms", _combine(fixed))

    def _eval(self, t, order=0):
        t = np.asarray(t, dtype=float)
        out = np.zeros(t.shape, dtype=complex)
        for tm in self.terms:
            tt = t - tm.delay
            on = tt >= 0
            ttp = np.where(on, tt, 0.0)
            # d^order/dt^order of tt^m e^{r tt} by Leibniz
            val = np.zeros(t.shape, dtype=complex)
            for j in range(order + 1):
                mj = tm.power - j
                if mj < 0:
                    break
                poly = math.perm(tm.power, j) * ttp**mj
                val += math.comb(order, j) * poly * tm.rate ** (order - j)
            out += np.where(on, tm.coef * val * np.exp(tm.rate * ttp), 0.0)
        return out.real

    def __call__(self, t):
        return self._eval(t, 0)

    def derivative(self, t, order: int = 1):
        """Derivative of the given order (right-sided at the step times)."""
        return self._eval(t, order)

    @property
    def final_value(self) -> float | None:
        # expand every term to the latest delay: then all steps are 'on' and terms are t^m e^{r t}
        if not self.terms:
            return 0.0
        dmax = max(tm.delay for tm in self.terms)
        expanded = _combine([x for tm in self.terms for x in _shift(tm, dmax)])
        value = 0.0
        for tm in expanded:
            if tm.rate == 0 and tm.power == 0:
                value += tm.coef.real
            elif tm.rate.real < 0:
                continue
            elif abs(tm.coef) > 1e-12:
                return None
        return float(value)

    # algebra used by the expression parser
    def __add__(self, other):
        return ExpPolyReference(self.terms + _as_terms(other))

    __radd__ = __add__

    def __neg__(self):
        return ExpPolyReference(tuple(Term(-tm.coef, tm.delay, tm.power, tm.rate) for tm in self.terms))

    def __sub__(self, other):
        return self + (-_as_expoly(other))

    def __rsub__(self, other):
        return _as_expoly(other) + (-self)

    def __mul__(self, other):
        other = _as_expoly(other)
        out = []
        for a in self.terms:
            for b in other.terms:
                d = max(a.delay, b.delay)
                for x in _shift(a, d):
                    for y in _shift(b, d):
                        out.append(Term(x.coef * y.coef, d, x.power + y.power, x.rate + y.rate))
        if any(tm.power > _MAX_POWER for tm in out):
            raise _NotExpPoly
        return ExpPolyReference(tuple(out))

    __rmul__ = __mul__


def _as_terms(x) -> tuple[Term, ...]:
    return _as_expoly(x).terms


def _as_expoly(x) -> ExpPolyReference:
    if isinstance(x, ExpPolyReference):
        return x
    if isinstance(x, (int, float, complex)) and not isinstance(x, bool):
        return ExpPolyReference((Term(complex(x), 0.0, 0, 0j),))
    raise _NotExpPoly


@dataclass(frozen=True)
class SampledReference(Reference):
    """Samples ``(t_k, y_k)``, linear in between, constant before t_0 and after the last sample."""

    t: np.ndarray
    y: np.ndarray
    description: str = field(default="samples", compare=False)

    def __call__(self, t):
        return np.interp(np.asarray(t, dtype=float), self.t, self.y)

    def derivative(self, t, order: int = 1):
        """Slope of the interval each time falls in (right-sided inside, left at the last sample); 0 if order >= 2."""
        t = np.asarray(t, dtype=float)
        if order >= 2 or self.t.size < 2:
            return np.zeros(t.shape)
        slope = np.diff(self.y) / np.diff(self.t)
        idx = np.searchsorted(self.t, t, side="right") - 1
        idx = np.where(t == self.t[-1], slope.size - 1, idx)  # left slope at the last sample
        inside = (idx >= 0) & (idx < slope.size)
        return np.where(inside, slope[np.clip(idx, 0, slope.size - 1)], 0.0)

    @property
    def final_value(self) -> float | None:
        return float(self.y[-1])

    def knots(self, t_end: float):
        """Knots and values covering [0, t_end] (interpolated at 0, held to t_end)."""
        inner = (self.t > 0) & (self.t < t_end)
        tk = np.concatenate([[0.0], self.t[inner], [t_end]])
        return tk, self(tk)


@dataclass(frozen=True)
class FunctionReference(Reference):
    """A formula that is not exactly convolvable; the engines sample it on the output grid."""

    func: object
    description: str = ""

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        with np.errstate(all="ignore"):
            y = np.broadcast_to(np.asarray(self.func(t), dtype=float), t.shape).copy()
        bad = ~np.isfinite(y)
        if np.any(bad):
            raise InputError(f"reference {self.description!r} is not finite at t = {t[bad][0]:g} s")
        return y

    def sampled(self, t) -> SampledReference:
        t = np.asarray(t, dtype=float)
        return SampledReference(t.copy(), self(t), description=f"{self.description} (sampled, linear between samples)")

    def derivative(self, t, order: int = 1):
        return self.sampled(t).derivative(t, order)

    @property
    def final_value(self):
        return None


# ---------------------------------------------------------------------------------------------------- builders
def _check_num(name, value, *, positive=False, nonneg=False):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"{name} must be a real number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise InputError(f"{name} must be finite, got {value!r}")
    if positive and x <= 0:
        raise InputError(f"{name} must be > 0, got {value!r}")
    if nonneg and x < 0:
        raise InputError(f"{name} must be >= 0, got {value!r}")
    return x


def constant(value: float) -> ExpPolyReference:
    """y_d(t) = value for t >= 0."""
    v = _check_num("value", value)
    return ExpPolyReference((Term(v, 0.0, 0, 0j),), description=f"{v:g}")


def step(amplitude: float = 1.0, t0: float = 0.0) -> ExpPolyReference:
    """``amplitude * H(t - t0)`` [N]."""
    a = _check_num("amplitude", amplitude)
    t0 = _check_num("t0", t0, nonneg=True)
    return ExpPolyReference((Term(a, t0, 0, 0j),), description=f"step({a:g}, t0={t0:g} s)")


def ramp(slope: float, t0: float = 0.0) -> ExpPolyReference:
    """``slope * (t - t0) * H(t - t0)`` [N/s]."""
    s = _check_num("slope", slope)
    t0 = _check_num("t0", t0, nonneg=True)
    return ExpPolyReference((Term(s, t0, 1, 0j),), description=f"ramp({s:g} N/s, t0={t0:g} s)")


def sinusoid(amplitude: float, frequency: float, phase: float = 0.0, offset: float = 0.0) -> ExpPolyReference:
    """``offset + amplitude * sin(2 pi frequency t + phase)`` (frequency in Hz, phase in rad)."""
    a = _check_num("amplitude", amplitude)
    f = _check_num("frequency", frequency, positive=True)
    ph = _check_num("phase", phase)
    off = _check_num("offset", offset)
    w = 2 * np.pi * f
    c = a * np.exp(1j * ph) / 2j  # a sin(x) = a (e^{ix} - e^{-ix}) / 2j
    terms = (Term(c, 0.0, 0, 1j * w), Term(np.conj(c), 0.0, 0, -1j * w), Term(off, 0.0, 0, 0j))
    return ExpPolyReference(terms, description=f"{off:g} + {a:g} sin(2 pi {f:g} t + {ph:g})")


def exponential(amplitude: float = 1.0, rate: float = 10.0) -> ExpPolyReference:
    """``amplitude * (1 - exp(-rate t))`` -- Eq. (31) with the defaults (rate in 1/s)."""
    a = _check_num("amplitude", amplitude)
    r = _check_num("rate", rate, positive=True)
    return ExpPolyReference((Term(a, 0.0, 0, 0j), Term(-a, 0.0, 0, -r + 0j)),
                            description=f"{a:g} (1 - exp(-{r:g} t))")


def samples(t, y, *, name: str = "samples") -> SampledReference:
    """Samples (t_k [s], y_k), linear in between; checked: finite, strictly increasing, t_0 <= 0."""
    t = np.asarray(t, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if t.size != y.size:
        raise InputError(f"{name}: t and values must have the same length, got {t.size} and {y.size}")
    if t.size < 2:
        raise InputError(f"{name}: need at least 2 samples, got {t.size}")
    for arr, col in ((t, "t"), (y, "value")):
        bad = np.nonzero(~np.isfinite(arr))[0]
        if bad.size:
            raise InputError(f"{name}: {'NaN' if np.isnan(arr[bad[0]]) else 'non-finite'} {col} at sample "
                             f"{bad[0] + 1}")
    dec = np.nonzero(np.diff(t) <= 0)[0]
    if dec.size:
        j = dec[0] + 1
        raise InputError(f"{name}: times not strictly increasing at sample {j + 1} (t = {t[j]:g} s after "
                         f"{t[j - 1]:g} s)")
    if t[0] > 0:
        raise InputError(f"{name}: the first sample is at t = {t[0]:g} s; samples must start at t <= 0")
    return SampledReference(t, y, description=name)


def from_csv(path, column: str | None = None) -> SampledReference:
    """Read samples from a CSV file with columns ``t`` and a value column.

    The first row may be a header; then the times are the column named ``t`` (or
    ``time``) and the values the column ``column`` (default: ``y_d`` if present,
    else the first other column). Without a header the first two columns are used.
    Any missing, non-numeric or NaN entry, too few rows, or times that are not
    strictly increasing raise :class:`InputError` naming the row.
    """
    p = Path(path)
    if not p.is_file():
        raise InputError(f"reference file {str(p)!r} does not exist or is not a file")
    try:
        text = p.read_text(encoding="utf-8")
    except (UnicodeDecodeError, OSError) as e:
        raise InputError(f"reference file {str(p)!r} cannot be read: {e}") from None
    rows = [r for r in csv.reader(text.splitlines()) if r and any(c.strip() for c in r)]
    rows = [r for r in rows if not r[0].lstrip().startswith("#")]
    if not rows:
        raise InputError(f"reference file {str(p)!r} is empty")
    name = f"reference file {str(p)!r}"

    def isnum(s):
        try:
            float(s)
            return True
        except ValueError:
            return False

    header = None
    if not isnum(rows[0][0].strip()):
        header = [h.strip() for h in rows[0]]
        rows = rows[1:]
    if header is not None:
        lower = [h.lower() for h in header]
        tcol = next((i for i, h in enumerate(lower) if h in ("t", "time", "t_s", "t [s]")), None)
        if tcol is None:
            raise InputError(f"{name}: no time column (a header named 't'); columns: {', '.join(header)}")
        if column is not None:
            if column not in header:
                raise InputError(f"{name}: no column {column!r}; columns: {', '.join(header)}")
            vcol = header.index(column)
        else:
            vcol = next((i for i, h in enumerate(lower) if h in ("y_d", "yd")), None)
            if vcol is None:
                others = [i for i in range(len(header)) if i != tcol]
                if not others:
                    raise InputError(f"{name}: needs a value column besides 't'")
                vcol = others[0]
    else:
        tcol, vcol = 0, 1
    first_data_row = 2 if header is not None else 1
    tv, yv = [], []
    for n, r in enumerate(rows):
        rowno = first_data_row + n
        for col, out, label in ((tcol, tv, "t"), (vcol, yv, header[vcol] if header else "value")):
            if col >= len(r) or not r[col].strip():
                raise InputError(f"{name}: missing {label} in row {rowno}")
            s = r[col].strip()
            try:
                x = float(s)
            except ValueError:
                raise InputError(f"{name}: non-numeric {label} {s!r} in row {rowno}") from None
            if math.isnan(x):
                raise InputError(f"{name}: NaN {label} in row {rowno}")
            if not math.isfinite(x):
                raise InputError(f"{name}: infinite {label} in row {rowno}")
            out.append(x)
    if len(tv) < 2:
        raise InputError(f"{name}: need at least 2 samples, got {len(tv)}")
    t = np.array(tv)
    dec = np.nonzero(np.diff(t) <= 0)[0]
    if dec.size:
        j = dec[0] + 1
        raise InputError(f"{name}: times not strictly increasing in row {first_data_row + j} "
                         f"(t = {t[j]:g} s after {t[j - 1]:g} s)")
    return samples(t, np.array(yv), name=name)


# ---------------------------------------------------------------------------------------------- expression parser
class _NotExpPoly(Exception):
    """The expression is valid but not a finite exp-polynomial; sample it instead."""


_EXACT_FUNCS = {"exp", "sin", "cos", "sinh", "cosh", "step", "heaviside", "ramp"}
_NUMERIC_FUNCS = {
    "exp": np.exp, "sin": np.sin, "cos": np.cos, "sinh": np.sinh, "cosh": np.cosh, "tanh": np.tanh,
    "sqrt": np.sqrt, "log": np.log, "abs": np.abs, "sign": np.sign,
    "step": lambda x: np.where(np.asarray(x) >= 0, 1.0, 0.0),
    "heaviside": lambda x: np.where(np.asarray(x) >= 0, 1.0, 0.0),
    "ramp": lambda x: np.maximum(x, 0.0),
    "min": np.minimum, "max": np.maximum,
    "clip": lambda x, lo, hi: np.clip(x, lo, hi),
}
_ARITY = {"min": 2, "max": 2, "clip": 3}
_CONSTS = {"pi": math.pi, "e": math.e}


def _linear_in_t(x) -> tuple[float, float] | None:
    """(a, b) if x == a + b t with no steps, else None."""
    if isinstance(x, (int, float)):
        return float(x), 0.0
    if not isinstance(x, ExpPolyReference):
        return None
    a = b = 0.0
    for tm in x.terms:
        if tm.delay != 0 or tm.rate != 0 or tm.power > 1 or abs(tm.coef.imag) > 0:
            return None
        if tm.power == 0:
            a += tm.coef.real
        else:
            b += tm.coef.real
    return a, b


def _exact_call(fname, args):
    if len(args) != 1:
        raise _NotExpPoly
    lin = _linear_in_t(args[0])
    if lin is None:
        raise _NotExpPoly
    a, b = lin
    if fname == "exp":
        return ExpPolyReference((Term(math.exp(a) if b == 0 else np.exp(a), 0.0, 0, complex(b)),))
    if fname in ("sin", "cos", "sinh", "cosh"):
        rot = 1j if fname in ("sin", "cos") else 1.0
        ep = Term(np.exp(rot * a) / 2, 0.0, 0, rot * b)
        em = Term(np.exp(-rot * a) / 2, 0.0, 0, -rot * b)
        if fname == "sin":
            ep, em = Term(ep.coef / 1j, 0, 0, ep.rate), Term(-em.coef / 1j, 0, 0, em.rate)
        elif fname == "sinh":
            em = Term(-em.coef, 0, 0, em.rate)
        return ExpPolyReference((ep, em))
    if fname in ("step", "heaviside", "ramp"):
        if b <= 0:
            raise _NotExpPoly  # constant or decreasing argument: sample it
        t0 = -a / b  # a + b t >= 0  <=>  t >= t0
        if fname == "ramp":
            return ExpPolyReference((Term(b, t0, 1, 0j),))
        return ExpPolyReference((Term(1.0, t0, 0, 0j),))
    raise _NotExpPoly


class _Evaluator:
    """Walk a whitelisted AST; backend 'exact' builds an ExpPolyReference, 'numeric' evaluates on arrays."""

    def __init__(self, text, backend, t=None):
        self.text = text
        self.backend = backend
        self.t = t

    def fail(self, what):
        raise InputError(f"reference expression {self.text!r}: {what}")

    def run(self, node):
        m = getattr(self, f"_{type(node).__name__}", None)
        if m is None:
            self.fail(f"{type(node).__name__} is not allowed (allowed: numbers, t, pi, e, + - * / **, "
                      f"functions {', '.join(sorted(_NUMERIC_FUNCS))})")
        return m(node)

    def _Expression(self, node):
        return self.run(node.body)

    def _Constant(self, node):
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
            self.fail(f"constant {node.value!r} is not a real number")
        return float(node.value)

    def _Name(self, node):
        if node.id == "t":
            if self.backend == "exact":
                return ExpPolyReference((Term(1.0, 0.0, 1, 0j),))
            return self.t
        if node.id in _CONSTS:
            return _CONSTS[node.id]
        self.fail(f"unknown name {node.id!r} (allowed: t, pi, e)")

    def _UnaryOp(self, node):
        v = self.run(node.operand)
        if isinstance(node.op, ast.USub):
            return -v
        if isinstance(node.op, ast.UAdd):
            return v
        self.fail(f"operator {type(node.op).__name__} is not allowed")

    def _BinOp(self, node):
        a, b = self.run(node.left), self.run(node.right)
        op = node.op
        exact = self.backend == "exact"
        if isinstance(op, ast.Add):
            return a + b
        if isinstance(op, ast.Sub):
            return a - b
        if isinstance(op, ast.Mult):
            return a * b
        if isinstance(op, ast.Div):
            if exact:
                if isinstance(b, ExpPolyReference):
                    raise _NotExpPoly
                if b == 0:
                    self.fail("division by zero")
                return a * (1.0 / b)
            with np.errstate(all="ignore"):
                return np.true_divide(a, b)
        if isinstance(op, ast.Pow):
            if exact:
                if isinstance(b, ExpPolyReference):
                    raise _NotExpPoly
                if isinstance(a, ExpPolyReference):
                    if not float(b).is_integer() or not 0 <= b <= _MAX_POWER:
                        raise _NotExpPoly
                    out = ExpPolyReference((Term(1.0, 0.0, 0, 0j),))
                    for _ in range(int(b)):
                        out = out * a
                    return out
            with np.errstate(all="ignore"):
                return np.power(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
        self.fail(f"operator {type(op).__name__} is not allowed")

    def _Call(self, node):
        if not isinstance(node.func, ast.Name):
            self.fail("only plain function calls like exp(...) are allowed")
        fname = node.func.id
        if fname not in _NUMERIC_FUNCS:
            self.fail(f"unknown function {fname!r} (allowed: {', '.join(sorted(_NUMERIC_FUNCS))})")
        if node.keywords:
            self.fail(f"{fname}() takes no keyword arguments")
        nargs = _ARITY.get(fname, 1)
        if len(node.args) != nargs:
            self.fail(f"{fname}() takes {nargs} argument{'s' if nargs > 1 else ''}, got {len(node.args)}")
        args = [self.run(a) for a in node.args]
        if self.backend == "exact":
            if fname not in _EXACT_FUNCS:
                raise _NotExpPoly
            return _exact_call(fname, args)
        with np.errstate(all="ignore"):
            return _NUMERIC_FUNCS[fname](*args)


def expression(text: str) -> Reference:
    """Parse a formula in ``t`` [s] (safe: a whitelist of the Python AST, never ``eval``).

    Returns an :class:`ExpPolyReference` (exactly convolvable) when the formula is a
    finite sum of ``H(t - t0) (t - t0)^m exp(r t)`` terms, otherwise a reference that
    the engines sample on the output grid (linear between samples).

    Examples
    --------
    >>> expression("1 - exp(-10*t)").final_value
    1.0
    >>> type(expression("tanh(5*t)")).__name__
    'FunctionReference'
    """
    if not isinstance(text, str):
        raise InputError(f"reference expression must be a string, got {type(text).__name__}")
    src = text.strip()
    if not src:
        raise InputError("reference expression is empty")
    if len(src) > MAX_EXPRESSION_LENGTH:
        raise InputError(f"reference expression is too long ({len(src)} > {MAX_EXPRESSION_LENGTH} characters)")
    try:
        tree = ast.parse(src, mode="eval")
    except SyntaxError as e:
        raise InputError(f"reference expression {src!r} is not valid: {e.msg}") from None
    # validate names/nodes and arity numerically once (catches errors even for exact expressions)
    probe = np.linspace(0.0, 1.0, 5)
    num = _Evaluator(src, "numeric", probe).run(tree)
    if np.ndim(num) == 0 and not isinstance(num, np.ndarray):
        pass
    try:
        ex = _Evaluator(src, "exact").run(tree)
        ref = _as_expoly(ex)
        return ExpPolyReference(ref.terms, description=src)
    except _NotExpPoly:
        pass

    def func(t):
        return _Evaluator(src, "numeric", t).run(tree)

    return FunctionReference(func, description=src)


def as_reference(spec, *, name: str = "reference") -> Reference:
    """A :class:`Reference` from a number, a formula, a CSV file name, a ``(t, y)`` pair or a Reference."""
    if isinstance(spec, Reference):
        return spec
    if spec is None:
        raise InputError(f"{name} is missing")
    if isinstance(spec, (int, float, np.integer, np.floating)) and not isinstance(spec, bool):
        return constant(float(spec))
    if isinstance(spec, Path) or (isinstance(spec, str) and spec.strip().lower().endswith((".csv", ".txt"))):
        return from_csv(spec)
    if isinstance(spec, str):
        return expression(spec)
    if isinstance(spec, tuple) and len(spec) == 2:
        return samples(spec[0], spec[1], name=name)
    raise InputError(f"{name} must be a number, a formula in t, a CSV file or (t, values) samples, got {spec!r}")
