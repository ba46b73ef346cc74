"""Claims of the paper and their verdicts: the audit record of ``flexarm reproduce``.

A :class:`Claim` is one statement of Liu & Lin (2013) -- a printed number or
a qualitative assertion -- held against what ``flexarm`` computes:

``{"id", "statement", "equation_or_figure", "paper_value", "computed_value", "verdict", "evidence"}``

plus, for numeric claims, ``difference`` (computed - printed), ``tolerance``
(half a unit of the last printed digit) and ``decimals``.

Verdicts (:data:`VERDICTS`):

``"agrees within printed precision"``
    a number: ``|computed - printed| <= tolerance``, i.e. the computed value
    rounds to the printed digits.
``"disagrees"``
    a number that does not round to the printed digits (the size of the
    difference is in ``difference`` and in the evidence), or a printed value
    for which the exact model has no counterpart (e.g. a printed real root
    where the exact roots are complex).
``"holds"`` / ``"does not hold"``
    a qualitative claim (an ordering, a property), with the evidence.
``"not applicable"``
    the claim concerns the paper's arm and the study is for another arm
    (``--params``): the paper's value is shown for reference, not compared.

A result that is *not* a claim of the paper -- a finding beyond it, such as the
robustness results of ``flexarm reproduce --robustness`` -- has the kind
:data:`FINDING` (``"finding"``) instead of a verdict (:func:`finding`): it is
never compared with a printed value, never an erratum, and the report lists it
apart from the paper's claims (``results.json`` ``"findings"``).

The printed precision of a value is read from :mod:`flexarm.paper`, which
stores each number as printed: the shortest ``repr`` of the float gives its
decimals (``0.157`` -> 3, ``4.439e-2`` -> 5, ``1.0`` -> 0 since ``1`` is
printed). A printed trailing zero is lost in a float (``4.730`` is stored as
``4.73``), so callers pass ``decimals=`` wherever the paper states the
precision (Table 1: :data:`flexarm.paper.TABLE1_DECIMALS`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

__all__ = [
    "AGREES",
    "DISAGREES",
    "DOES_NOT_HOLD",
    "FINDING",
    "HOLDS",
    "NOT_APPLICABLE",
    "VERDICTS",
    "Claim",
    "finding",
    "numeric_claim",
    "printed_decimals",
    "qualitative_claim",
]

AGREES = "agrees within printed precision"
DISAGREES = "disagrees"
HOLDS = "holds"
DOES_NOT_HOLD = "does not hold"
NOT_APPLICABLE = "not applicable"
VERDICTS = (AGREES, DISAGREES, HOLDS, DOES_NOT_HOLD, NOT_APPLICABLE)
#: the kind of a result beyond the paper: not a verdict on a claim of the paper (see :func:`finding`)
FINDING = "finding"

#: verdicts that make a claim an erratum (listed in the report's errata section)
ERRATA_VERDICTS = (DISAGREES, DOES_NOT_HOLD)


@dataclass
class Claim:
    """One claim of the paper with its verdict.

    Attributes
    ----------
    id : str
        Unique, stable identifier (``"table1.k=0.592.n=1"``); the report uses
        it for anchors and the claims table.
    statement : str
        The claim in words, as the paper makes it.
    equation_or_figure : str
        Where it is printed (``"Table 1"``, ``"Sec. 2.2, Eq. (22)"``, ...).
    paper_value : float or str
        The value as printed (a number, or a short text for qualitative claims).
    computed_value : float or str or None
        What ``flexarm`` computes (a number, a text, or None if not computed).
    verdict : str
        One of :data:`VERDICTS`, or :data:`FINDING` for a result beyond the
        paper (:func:`finding`; then ``paper_value`` is None).
    evidence : dict
        ``{"summary": str, "command": str, "figure": str, ...}``: the
        explanation, the command that shows it, and the key of the figure in
        the report (``"step/name"``) that supports it; free extra details.
    difference, tolerance : float or None
        Numeric claims only: computed - printed, and half a unit of the last
        printed digit.
    decimals : int or None
        Numeric claims only: printed decimals.
    step : str
        Name of the report step that produced it (set by the runner).
    """

    id: str
    statement: str
    equation_or_figure: str
    paper_value: object
    computed_value: object
    verdict: str
    evidence: dict = field(default_factory=dict)
    difference: float | None = None
    tolerance: float | None = None
    decimals: int | None = None
    step: str = ""

    def __post_init__(self):
        if self.verdict not in VERDICTS + (FINDING,):
            raise ValueError(f"verdict must be one of {VERDICTS} (or {FINDING!r}), got {self.verdict!r}")
        if not isinstance(self.id, str) or not self.id.strip():
            raise ValueError(f"claim id must be a non-empty string, got {self.id!r}")

    @property
    def is_erratum(self) -> bool:
        """True when the claim does not hold (verdict disagrees / does not hold)."""
        return self.verdict in ERRATA_VERDICTS

    @property
    def is_finding(self) -> bool:
        """True for a result beyond the paper (:func:`finding`), not a claim of the paper."""
        return self.verdict == FINDING

    @property
    def holds(self) -> bool:
        """True when the claim was checked and holds."""
        return self.verdict in (AGREES, HOLDS)

    def to_dict(self) -> dict:
        return asdict(self)

    def __str__(self) -> str:
        diff = "" if self.difference is None else f" (difference {self.difference:+.3g})"
        return (f"{self.id}: {self.statement} [{self.equation_or_figure}] printed {self.paper_value!r}, "
                f"computed {self.computed_value!r}: {self.verdict}{diff}")


def printed_decimals(value: float) -> int:
    """Decimals of a value stored as printed: the shortest repr of the float.

    Examples
    --------
    >>> printed_decimals(0.157), printed_decimals(4.439e-2), printed_decimals(1.0), printed_decimals(15.372)
    (3, 5, 0, 3)
    """
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"a printed value must be finite, got {value!r}")
    text = repr(abs(x)).lower()
    mantissa, _, exponent = text.partition("e")
    exp = int(exponent) if exponent else 0
    whole, _, frac = mantissa.partition(".")
    if frac == "0":
        frac = ""
    return max(len(frac) - exp, 0)


def _units(diff: float, decimals: int) -> float:
    return abs(diff) * 10.0**decimals


def _join(first: str, more: str | None) -> str:
    """``first`` then ``more`` as a second sentence (capitalised, full stop)."""
    if not more:
        return first
    more = more[0].upper() + more[1:]
    return f"{first.rstrip('.')}. {more}" + ("" if more.endswith(".") else ".")


def numeric_claim(id: str, statement: str, where: str, paper_value: float, computed: float | None, *,
                  decimals: int | None = None, applies: bool = True, absent: str | None = None,
                  evidence: dict | None = None, not_applicable_reason: str | None = None) -> Claim:
    """A printed number held against the computed one.

    Parameters
    ----------
    id, statement, where : str
        See :class:`Claim` (``where`` is ``equation_or_figure``).
    paper_value : float
        The printed number (from :mod:`flexarm.paper`, never retyped).
    computed : float or None
        The computed value; None when the exact model has no such quantity
        (then ``absent`` says why and the verdict is ``"disagrees"``).
    decimals : int, optional
        Printed decimals; default :func:`printed_decimals` of ``paper_value``.
    applies : bool
        False when the claim is about the paper's arm and the study is for
        another: verdict ``"not applicable"``, nothing compared.
    evidence : dict, optional
        ``summary``, ``command``, ``figure`` and any details.

    Returns
    -------
    Claim
        Verdict ``"agrees within printed precision"`` when
        ``|computed - paper_value| <= 0.5 * 10**-decimals`` (plus 1e-12
        relative for the binary representation of the printed value),
        ``"disagrees"`` otherwise; the difference and its size in units of
        the last printed digit are in the evidence summary.
    """
    ev = dict(evidence or {})
    dec = printed_decimals(paper_value) if decimals is None else int(decimals)
    tol = 0.5 * 10.0 ** (-dec)
    if not applies:
        ev["summary"] = not_applicable_reason or ("the printed value is for the paper's arm (Sec. 3); this study "
                                                  "is for another arm, so it is shown for reference only")
        ev.setdefault("applies", False)
        return Claim(id, statement, where, paper_value, computed, NOT_APPLICABLE, ev, None, tol, dec)
    if computed is None:
        if not absent:
            raise ValueError(f"claim {id!r}: computed is None, so 'absent' must say why")
        ev["summary"] = _join(absent, ev.get("summary"))
        return Claim(id, statement, where, paper_value, absent, DISAGREES, ev, None, tol, dec)
    computed = float(computed)
    if not math.isfinite(computed):
        raise ValueError(f"claim {id!r}: computed value must be finite, got {computed!r}")
    diff = computed - float(paper_value)
    ok = abs(diff) <= tol + 1e-12 * max(abs(float(paper_value)), 1.0)
    verdict = AGREES if ok else DISAGREES
    size = f"computed {computed:.{dec + 3}f} vs printed {paper_value:.{dec}f}: difference {diff:+.3g}"
    if ok:
        text = f"{size}, within half a unit of the last printed digit ({tol:g})"
    else:
        rel = f", {abs(diff) / abs(paper_value):.2g} relative" if paper_value else ""
        text = f"{size} ({_units(diff, dec):.1f} units of the last printed digit{rel})"
        if math.trunc(computed * 10.0**dec) / 10.0**dec == float(paper_value):
            text += "; it would agree if the printed digits were truncated rather than rounded"
    ev["summary"] = _join(text, ev.get("summary"))
    return Claim(id, statement, where, paper_value, computed, verdict, ev, diff, tol, dec)


def qualitative_claim(id: str, statement: str, where: str, paper_value: str, computed: str, holds: bool, *,
                      applies: bool = True, evidence: dict | None = None,
                      not_applicable_reason: str | None = None) -> Claim:
    """A qualitative claim (an ordering, a property) with its verdict.

    ``holds`` must come from a computation whose result is summarised in
    ``computed`` and detailed in ``evidence`` (``summary``, ``command``,
    ``figure``).
    """
    ev = dict(evidence or {})
    if not applies:
        ev["summary"] = not_applicable_reason or "the claim concerns the paper's arm; this study is for another arm"
        ev.setdefault("applies", False)
        return Claim(id, statement, where, paper_value, computed, NOT_APPLICABLE, ev)
    if not isinstance(holds, bool):
        holds = bool(holds)
    return Claim(id, statement, where, paper_value, computed, HOLDS if holds else DOES_NOT_HOLD, ev)


def finding(id: str, statement: str, computed: str, *, where: str = "beyond the paper",
            evidence: dict | None = None) -> Claim:
    """A result beyond the paper: what was computed, with its evidence; no printed value, no verdict.

    The report lists findings apart from the paper's claims (their own table in
    the "Beyond the paper" section, ``results.json`` ``"findings"``); they are
    never errata. ``computed`` states the result in words (with its numbers),
    ``evidence`` needs a ``summary`` (how it was computed) and should give a
    ``command`` and a ``figure``, as for a claim. A finding that bears on a claim
    of the paper does not replace that claim: add the claim as well, with its
    verdict (:func:`qualitative_claim`).
    """
    ev = dict(evidence or {})
    if not str(ev.get("summary", "")).strip():
        raise ValueError(f"finding {id!r}: evidence['summary'] must say how it was computed")
    if not isinstance(computed, str) or not computed.strip():
        raise ValueError(f"finding {id!r}: computed must state the result in words, got {computed!r}")
    return Claim(id, statement, where, None, computed, FINDING, ev)
