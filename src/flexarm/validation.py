"""Input checking shared by the API and the CLI: one rule for numbers, one :class:`Range` per parameter.

Every public function checks its inputs first and raises :class:`InputError`
(a :class:`ValueError`) whose message names the parameter, what is allowed and
what was received, in one line; a value of the wrong type (a string, None, a
complex number where a real one is needed) raises :class:`InputTypeError`,
which is both an :class:`InputError` and a :class:`TypeError`. The CLI turns
either into ``Error: ...`` and exit code 2.

**The rule for numbers.** A numeric parameter of the Python API takes a
number: ``int``, ``float``, a numpy real scalar or a 0-d real array
(``bool`` is not a number here). A string is refused, even ``"0.4"``
(:class:`InputTypeError`): text is parsed only where the API takes text by
design -- the ranges and distributions of a study (``"0.3:0.6:31"``,
``"normal:0:0.01"``), formulas of t, arm and study files -- and on the
command line (:func:`parse_float`).

**Ranges.** Each numeric parameter has a :class:`Range`: an interval, open or
closed at each end, the reason for its ends (what the method can verify) and
its unit. :meth:`Range.check` refuses NaN, infinities and values outside with
a message that gives the range and the reason; the command line types its
options with the same ranges (``flexarm.cli._common.Number``), so the help text,
the CLI check and the API check cannot disagree. :data:`K_RANGE` and
:data:`KI_RANGE` are the ranges of the loop's two parameters (Eqs. 18 and 28),
shared by the control and simulation layers.
"""

from __future__ import annotations

import math
import numbers
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

__all__ = [
    "InputError",
    "InputTypeError",
    "KI_RANGE",
    "NotFiniteError",
    "K_RANGE",
    "Range",
    "as_number",
    "check_count",
    "check_finite",
    "check_k",
    "check_ki",
    "check_nonnegative",
    "check_positive",
    "check_result",
    "format_number",
    "parse_finite",
    "parse_float",
    "read_toml",
]

#: the deepest nesting of tables/arrays accepted in a TOML file (arm files and study specs are 3 deep)
TOML_MAX_DEPTH = 32
#: the largest TOML file read (arm files and study specs are a few hundred bytes)
TOML_MAX_BYTES = 1_000_000


class InputError(ValueError):
    """A parameter is outside what is allowed; the message says which and why.

    ``param`` (optional) is the name of the parameter, so that the command line
    can name its option instead.
    """

    def __init__(self, message: str = "", param: str | None = None):
        super().__init__(message)
        self.param = param


class InputTypeError(InputError, TypeError):
    """A parameter has the wrong type (e.g. a string where a number is needed)."""


class NotFiniteError(InputError):
    """A computed quantity overflowed (or is NaN) for these inputs: never returned as data.

    An :class:`InputError` because the inputs, though each in its range, ask for a result that
    floating point cannot hold (an unstable loop over a long time, an input that grows too fast);
    the message says which quantity, where, and why.
    """


def check_result(name: str, values, why: str = "") -> None:
    """Raise :class:`NotFiniteError` naming ``name`` (and the first bad index) if ``values`` is not all finite."""
    import numpy as np

    v = np.asarray(values)
    if v.dtype.kind not in "fc":
        return
    ok = np.isfinite(v)
    if np.all(ok):
        return
    i = int(np.argmin(ok.ravel()))
    what = "NaN" if np.isnan(v.ravel()[i]) else "infinite"
    where = f" (element {i} of {v.size})" if v.size > 1 else ""
    raise NotFiniteError(f"{name} is {what}{where}: the result overflowed floating point" + (f"; {why}" if why else ""),
                         name)


def format_number(x) -> str:
    """Short text of a range end: ``1e6``, ``1e-6``, ``0.5``, ``2000``, ``-inf``."""
    x = float(x)
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if x == int(x) and abs(x) < 1e5:
        return str(int(x))
    s = f"{x:g}"
    if "e" in s:
        mant, exp = s.split("e")
        return f"{mant}e{int(exp)}"
    return s


def _describe(value) -> str:
    if isinstance(value, str):
        return f"the string {value!r}"
    if value is None:
        return "None"
    return f"{type(value).__name__} {value!r}"


def as_number(name: str, value) -> float:
    """``value`` as a float under the rule for numbers (no strings, no bool); may be NaN or infinite.

    Raises :class:`InputTypeError` for anything that is not a real number.
    """
    if isinstance(value, bool) or value is None or isinstance(value, (str, bytes)):
        hint = " (the Python API takes numbers; text is parsed on the command line)" if isinstance(value, str) \
            else ""
        raise InputTypeError(f"{name} must be a real number, got {_describe(value)}{hint}", name)
    if not isinstance(value, numbers.Real):
        ndim = getattr(value, "ndim", None)
        kind = getattr(getattr(value, "dtype", None), "kind", "")
        if ndim == 0 and kind in "iuf" and kind:
            value = value.item()
        else:
            raise InputTypeError(f"{name} must be a real number, got {_describe(value)}", name)
    try:
        return float(value)
    except OverflowError:  # an int too large for a float
        raise InputError(f"{name} is too large for a floating-point number, got {value!r}", name) from None
    except (TypeError, ValueError):
        raise InputTypeError(f"{name} must be a real number, got {_describe(value)}", name) from None


def parse_float(name: str, text) -> float:
    """A number from text (the command line, study ranges) or a number; NaN and infinities are kept.

    Raises :class:`InputError` when the text is not a number.
    """
    if isinstance(text, str):
        s = text.strip()
        try:
            return float(s)
        except ValueError:
            raise InputError(f"{name} must be a number, got {text!r}", name) from None
    return as_number(name, text)


def parse_finite(name: str, text) -> float:
    """A finite number from text or a number (:func:`parse_float`, then NaN and infinities refused)."""
    x = parse_float(name, text)
    if not math.isfinite(x):
        raise InputError(f"{name} must be finite, got {text!r}", name)
    return x


@dataclass(frozen=True)
class Range:
    """The valid values of one numeric parameter: an interval, open or closed at each end, and why.

    Attributes
    ----------
    lo, hi : float
        The ends (``-inf``/``inf`` for none).
    lo_open, hi_open : bool
        Whether the end itself is excluded.
    why : str
        What limits the range (what the method can verify), shown in every error.
    unit : str
        Unit of the values (``"s"``, ``"N"``, ...), shown in the text.
    integer : bool
        Only integers.
    special : tuple of float
        Values allowed outside the interval (``-inf`` for k in the root families).

    Examples
    --------
    >>> r = Range(0.0, 1e6, lo_open=True, why="the integral gain of Eq. 28")
    >>> r.text()
    '(0, 1e6]'
    >>> r.check("k_I", 7.533)
    7.533
    """

    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False
    hi_open: bool = False
    why: str = ""
    unit: str = ""
    integer: bool = False
    special: tuple = ()

    def text(self) -> str:
        """The interval as text: ``(0, 1e6]``, ``[1, 2000]`` (integers), ``[-1e6, 1) or -inf``."""
        a = "(" if self.lo_open or math.isinf(self.lo) else "["
        b = ")" if self.hi_open or math.isinf(self.hi) else "]"
        s = f"{a}{format_number(self.lo)}, {format_number(self.hi)}{b}"
        if self.special:
            s += " or " + ", ".join(format_number(v) for v in self.special)
        return s

    def describe(self) -> str:
        """For help texts: ``integer in [1, 2000]``, ``(0, 1e6] s``."""
        s = ("integer in " if self.integer else "") + self.text()
        return s + (f" {self.unit}" if self.unit else "")

    def contains(self, x) -> bool:
        """Whether the number ``x`` is allowed."""
        x = float(x)
        if x in self.special:
            return True
        if math.isnan(x) or not math.isfinite(x) and x not in (self.lo, self.hi):
            return False
        if self.integer and math.isfinite(x) and x != int(x):
            return False
        ok_lo = x > self.lo if self.lo_open else x >= self.lo
        ok_hi = x < self.hi if self.hi_open else x <= self.hi
        return bool(ok_lo and ok_hi and math.isfinite(x))

    def _why(self) -> str:
        return f"; {self.why}" if self.why else ""

    def error(self, name: str, value, x: float) -> InputError:
        """The one-line error for ``value`` (its float ``x``) outside the range."""
        got = f", got {value!r}"
        rng = f"valid range {self.text()}{(' ' + self.unit) if self.unit else ''}{self._why()}"
        if math.isnan(x):
            return InputError(f"{name} must be finite ({rng}){got}", name)
        if self.integer and math.isfinite(x) and x != int(x):
            return InputError(f"{name} must be an integer ({rng}){got}", name)
        if not math.isfinite(x) and math.isfinite(self.lo) and math.isfinite(self.hi):
            return InputError(f"{name} must be finite ({rng}){got}", name)
        kind = "an integer " if self.integer else ""
        if x <= 0 < self.lo and not self.integer and 0.0 not in self.special:
            return InputError(f"{name} must be > 0 ({rng}){got}", name)
        if x < self.lo or (self.lo_open and x == self.lo):
            op = ">" if self.lo_open else ">="
            also = "".join(f"{format_number(v)} or " for v in self.special if v < self.lo)
            return InputError(f"{name} must be {also}{kind}{op} {format_number(self.lo)} ({rng}){got}", name)
        if x > self.hi or (self.hi_open and x == self.hi):
            op = "<" if self.hi_open else "<="
            return InputError(f"{name} must be {kind}{op} {format_number(self.hi)} ({rng}){got}", name)
        return InputError(f"{name} must be finite ({rng}){got}", name)  # +-inf at an open infinite end

    def check(self, name: str, value):
        """``value`` as a float (an int for integer ranges) if it is a number in the range, else an error.

        Raises :class:`InputTypeError` (not a number, :func:`as_number`) or :class:`InputError`.
        """
        if self.integer and isinstance(value, numbers.Integral) and not isinstance(value, bool):
            n = int(value)
            if (n > self.lo or not self.lo_open and n == self.lo) and (n < self.hi or not self.hi_open and
                                                                       n == self.hi):
                return n
            raise self.error(name, value, float(n) if abs(n) < 1e308 else math.copysign(math.inf, n))
        x = as_number(name, value)
        if not self.contains(x):
            raise self.error(name, value, x)
        return int(x) if self.integer else x

    def with_hi(self, hi: float, why: str | None = None) -> Range:
        """The same range with another upper end (and reason)."""
        return Range(self.lo, hi, self.lo_open, self.hi_open, self.why if why is None else why, self.unit,
                     self.integer, self.special)


#: the output weight k of Eq. (18)
K_RANGE = Range(-1e6, 1.0, lo_open=False, hi_open=True,
                why="k = 1 is the contact force itself; below -1e6 the zeros n >= 2 of G_yu are within 1e-6 of "
                    "their k -> -inf limit, which the root families and Table 1 take as k = -inf")
#: k where the k -> -inf limit is allowed (root families, Table 1)
K_RANGE_LIMIT = Range(K_RANGE.lo, K_RANGE.hi, False, True, K_RANGE.why, special=(-math.inf,))
#: the integral gain k_I of Eq. (28) (dimensionless)
KI_RANGE = Range(1e-6, 1e6, why="below 1e-6 the pole shifts k_I c_n approach the root finder's resolution "
                                "1e-14 |s_hat|; above 1e6 the high-mode tail bound needs more than 10^6 modes "
                                "solved exactly")


def check_finite(name: str, value) -> float:
    """Return ``value`` as a finite float or raise :class:`InputError` (a number, see the rule above)."""
    x = as_number(name, value)
    if not math.isfinite(x):
        raise InputError(f"{name} must be finite, got {value!r}", name)
    return x


def check_positive(name: str, value) -> float:
    """Return ``value`` as a finite float > 0 or raise :class:`InputError`."""
    x = check_finite(name, value)
    if x <= 0:
        raise InputError(f"{name} must be > 0 (finite), got {value!r}", name)
    return x


def check_nonnegative(name: str, value, unit: str = "") -> float:
    """Return ``value`` as a finite float >= 0 or raise :class:`InputError` (``unit`` is named in the message)."""
    x = check_finite(name, value)
    if x < 0:
        raise InputError(f"{name} must be >= 0{f' [{unit}]' if unit else ''}, got {value!r}", name)
    return x


def check_k(value, *, allow_minus_inf: bool = False) -> float:
    """Check the output weight ``k`` of Eq. (18): a number in :data:`K_RANGE` (``k < 1``).

    ``k = 1`` gives y = lambda (the non-minimum-phase force itself) and k > 1
    is outside the paper's range. ``-inf`` is accepted where the limit makes
    sense (root families, Table 1).
    """
    return (K_RANGE_LIMIT if allow_minus_inf else K_RANGE).check("k", value)


def check_ki(value, name: str = "k_I") -> float:
    """The integral gain k_I of Eq. (28): a number in :data:`KI_RANGE`."""
    return KI_RANGE.check(name, value)


def check_count(name: str, value, *, maximum: int | None = None) -> int:
    """Return ``value`` as an int >= 1 (and <= maximum) or raise :class:`InputError`.

    Integers and integral floats are accepted (``3.0``), strings are not (the rule for numbers).
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real) and getattr(value, "ndim", None) != 0:
        raise InputTypeError(f"{name} must be an integer >= 1, got {_describe(value)}", name)
    try:
        x = float(value)
    except OverflowError:
        x = math.inf
    except (TypeError, ValueError):
        raise InputTypeError(f"{name} must be an integer >= 1, got {_describe(value)}", name) from None
    if math.isnan(x) or (math.isfinite(x) and x != int(x)):
        raise InputError(f"{name} must be an integer >= 1, got {value!r}", name)
    if x < 1:
        raise InputError(f"{name} must be an integer >= 1, got {value!r}", name)
    if maximum is not None and x > maximum:
        raise InputError(f"{name} must be <= {maximum}, got {value!r}", name)
    if math.isinf(x):
        raise InputError(f"{name} must be a finite integer, got {value!r}", name)
    return int(value) if isinstance(value, numbers.Integral) else int(x)


def _toml_depth_ok(text: str) -> bool:
    """A cheap upper bound on the nesting of ``[``/``{`` outside strings (tomllib recurses per level)."""
    depth = best = 0
    quote = None
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if quote:
            if c == "\\" and quote == '"':
                i += 2
                continue
            if c == quote:
                quote = None
        elif c in "\"'":
            quote = c
        elif c == "#":
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        elif c in "[{":
            depth += 1
            best = max(best, depth)
            if best > TOML_MAX_DEPTH:
                return False
        elif c in "]}":
            depth = max(depth - 1, 0)
        i += 1
    return True


def read_toml(path, what: str) -> dict:
    """Parse the TOML file ``path``; ``what`` names it in the one-line error ("params file", "spec file").

    Refused with :class:`InputError`: a missing path, anything but a regular file (a device, a FIFO,
    ``/proc`` files), a file that cannot be read, more than :data:`TOML_MAX_BYTES`, nesting deeper than
    :data:`TOML_MAX_DEPTH`, text that is not UTF-8 or not TOML.
    """
    p = Path(path)
    label = str(p)
    try:
        st = p.stat()
    except OSError as e:
        raise InputError(f"{what} {label!r} does not exist or is not a file ({e.strerror or e})") from None
    import stat as _stat

    if not _stat.S_ISREG(st.st_mode):
        raise InputError(f"{what} {label!r} does not exist or is not a file")
    try:
        with open(p, "rb") as f:
            raw = f.read(TOML_MAX_BYTES + 1)
    except OSError as e:
        raise InputError(f"{what} {label!r} cannot be read: {e.strerror or e}") from None
    if len(raw) > TOML_MAX_BYTES:
        raise InputError(f"{what} {label!r} is larger than {TOML_MAX_BYTES} bytes; not an arm or study file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError(f"{what} {label!r} is not valid TOML: not UTF-8 text ({e.reason} at byte {e.start})") \
            from None
    if not _toml_depth_ok(text):
        raise InputError(f"{what} {label!r} nests tables or arrays deeper than {TOML_MAX_DEPTH} levels")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"{what} {label!r} is not valid TOML: {e}") from None
    except RecursionError:  # pragma: no cover - the depth check comes first
        raise InputError(f"{what} {label!r} nests too deeply (limit {sys.getrecursionlimit()})") from None
