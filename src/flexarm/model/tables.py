"""Table 1 of the paper: the zeros omega_alpha_n(k) = beta_n(k)^2 of G_yu.

:func:`table1` computes beta_n(k) for the paper's k values (plus any others)
and holds every printed entry against the exact root: an entry agrees when
the computed beta rounds to the printed three decimals (|difference| <=
0.0005); otherwise the difference is reported, and where the exact equation
has no real root n at that k the entry is marked ``"no real root"`` with the
reason.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass

import numpy as np

from .. import paper
from ..display import TableDisplay
from ..validation import check_count, check_k
from .roots import RootSet, output_zero_roots_many

__all__ = ["Table1", "table1"]

_HALF_ULP = 0.5 * 10.0 ** (-paper.TABLE1_DECIMALS)


def _kstr(k: float):
    return "-inf" if k == -math.inf else k


@dataclass(frozen=True)
class Table1(TableDisplay):
    """Computed Table 1 with the comparison to the printed one.

    Attributes
    ----------
    rows : list of RootSet
        One per k, in increasing k (-inf first): the paper's and the extra ones.
    comparisons : list of dict
        One per printed entry: k, n, paper beta, computed beta, difference,
        verdict (``"agrees"``, ``"disagrees"``, ``"no real root"``) and reason.
    """

    rows: list
    comparisons: list

    def _display_table(self):
        count = max(len(r) for r in self.rows)
        cmp = {(c["k"], c["n"]): c for c in self.comparisons}
        rows = []
        for r in self.rows:
            k = _kstr(r.parameter["k"])
            cells = []
            for i in range(count):
                if i >= len(r):
                    cells.append(None)
                    continue
                c = cmp.get((k, i + 1))
                b = f"{r.beta[i]:.4f}" if np.isfinite(r.beta[i]) else "complex"
                cells.append(b + ("" if c is None or c["verdict"] == "agrees" else f" (printed {c['paper_beta']:.3f})"))
            rows.append([k, *cells])
        return (f"Table 1: exact beta_n(k) of Eq. (22); {self.n_agree} of {len(self.comparisons)} printed entries "
                "agree",
                ["k", *(f"beta_{n}" for n in range(1, count + 1))], rows)

    @property
    def n_agree(self) -> int:
        return sum(c["verdict"] == "agrees" for c in self.comparisons)

    @property
    def disagreements(self) -> list:
        return [c for c in self.comparisons if c["verdict"] != "agrees"]

    def to_dict(self) -> dict:
        rows = []
        for r in self.rows:
            k = r.parameter["k"]
            rows.append(
                {
                    "k": _kstr(k),
                    "beta": [None if not np.isfinite(b) else float(b) for b in r.beta],
                    "omega": [None if not np.isfinite(b) else float(b) for b in r.omega],
                    "status": [str(s) for s in r.status],
                    "not_real": r.not_real,
                }
            )
        return {
            "rows": rows,
            "comparison": self.comparisons,
            "summary": {
                "entries": len(self.comparisons),
                "agree": self.n_agree,
                "disagree": len(self.disagreements),
                "criterion": f"|beta_computed - beta_printed| <= {_HALF_ULP:g} (printed to "
                f"{paper.TABLE1_DECIMALS} decimals)",
            },
        }

    def to_csv(self) -> str:
        """CSV: k, n, beta, omega, status, paper_beta, difference, verdict."""
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["k", "n", "beta", "omega", "status", "paper_beta", "difference", "verdict"])
        cmp = {(c["k"], c["n"]): c for c in self.comparisons}
        for r in self.rows:
            k = _kstr(r.parameter["k"])
            for i, n in enumerate(r.n):
                c = cmp.get((k, int(n)), {})
                b = r.beta[i]
                w.writerow([k, int(n), "" if not np.isfinite(b) else repr(float(b)),
                            "" if not np.isfinite(b) else repr(float(b * b)), r.status[i],
                            c.get("paper_beta", ""), "" if c.get("difference") is None else c.get("difference", ""),
                            c.get("verdict", "")])
        return buf.getvalue()

    def __str__(self) -> str:
        count = max(len(r) for r in self.rows)
        head = f"{'k':>8} | " + " ".join(f"{'omega_a' + str(n):>13} " for n in range(1, count + 1))
        lines = ["Table 1: omega_alpha_n(k) = beta_n^2, shown as beta^2 (exact roots of Eq. 22)", head.rstrip(),
                 "-" * len(head.rstrip())]
        cmp = {(c["k"], c["n"]): c for c in self.comparisons}
        for r in self.rows:
            k = _kstr(r.parameter["k"])
            cells = []
            for i in range(len(r)):
                b = r.beta[i]
                cell = f"{b:.3f}^2" if np.isfinite(b) else "complex"
                c = cmp.get((k, i + 1))
                mark = "*" if c is not None and c["verdict"] != "agrees" else " "  # one column: cells align
                cells.append(f"{cell + mark:>14}")
            lines.append((f"{str(k):>8} | " + " ".join(cells)).rstrip())
        lines.append("")
        lines.append(f"printed entries: {len(self.comparisons)}, agree: {self.n_agree}, "
                     f"disagree (*): {len(self.disagreements)}")
        for c in self.disagreements:
            comp = "no real root" if c["computed_beta"] is None else f"{c['computed_beta']:.5f}"
            diff = "" if c["difference"] is None else f" (difference {c['difference']:+.4f})"
            lines.append(f"  k={c['k']}, n={c['n']}: paper {c['paper_beta']:.3f}, exact {comp}{diff}: {c['reason']}")
        return "\n".join(lines)


def _compare(row: RootSet, printed: list) -> list:
    k = _kstr(row.parameter["k"])
    out = []
    for i, pb in enumerate(printed):
        if i >= len(row):
            break
        st = row.status[i]
        b = row.beta[i]
        entry = {"k": k, "n": i + 1, "paper_beta": pb, "paper_omega": pb * pb}
        if st == "complex":
            nr = [e for e in row.not_real if e["n"] == i + 1][0]
            entry.update(computed_beta=None, computed_omega=None, difference=None, verdict="no real root",
                         reason=nr["reason"] + " (a truncated approximation can still show real roots here)")
        else:
            d = float(b - pb)
            ok = abs(d) <= _HALF_ULP + 1e-12
            entry.update(computed_beta=float(b), computed_omega=float(b * b), difference=d,
                         verdict="agrees" if ok else "disagrees",
                         reason="rounds to the printed digits" if ok else
                         f"exact root differs by {d:+.4f} "
                         f"({abs(d) / _HALF_ULP / 2:.0f} units of the last printed digit)")
        out.append(entry)
    return out


def table1(extra_k=(), count: int = 6) -> Table1:
    """Compute Table 1 (paper's k values plus ``extra_k``) with ``count`` columns.

    Examples
    --------
    >>> t = table1()
    >>> t.n_agree, len(t.comparisons)
    (66, 72)
    """
    count = check_count("count", count, maximum=100_000)
    ks = list(paper.TABLE1)
    extra = sorted({check_k(k, allow_minus_inf=True) for k in extra_k} - set(ks))
    rows = output_zero_roots_many(count, sorted(ks + extra))
    comparisons = []
    for r in rows:
        if r.parameter["k"] in paper.TABLE1:
            comparisons += _compare(r, paper.TABLE1[r.parameter["k"]])
    return Table1(rows, comparisons)
