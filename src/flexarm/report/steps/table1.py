"""Report step ``table1`` (Sec. 2.2, Table 1): every printed entry against the exact root and the 6-pair truncation."""

from __future__ import annotations

import math

import numpy as np

from ... import paper
from ...model.tables import table1
from .. import figures
from ..claims import numeric_claim
from ..step import Plot, StepResult, Table

__all__ = ["table1_step"]


def _kstr(k):
    return "-inf" if k == -math.inf else f"{k:g}"


def table1_step(ctx):
    """Each of the 72 printed entries of Table 1 against the exact root of Eq. (22) and the 6-pair truncation."""
    from ...analysis.minphase import table1_revisited

    t = table1()
    rows_by_k = {r.parameter["k"]: r for r in t.rows}
    pairs = paper.FIG2_PAIRS
    trunc = {(e["k"], e["n"]): e for e in table1_revisited(pairs)}
    claims = []
    for cmp in t.comparisons:
        kval = -math.inf if cmp["k"] == "-inf" else cmp["k"]
        ks, n = _kstr(kval), cmp["n"]
        row = rows_by_k[kval]
        i = n - 1
        command = "flexarm table1" if cmp["computed_beta"] is not None else \
            f"flexarm roots output-zeros --k {ks} --count {len(paper.TABLE1[kval])}"
        ev = {"command": command, "figure": "roots_vs_k", "status": str(row.status[i])}
        absent = None
        if cmp["computed_beta"] is None:
            b = row.complex_beta[i]
            ev["complex_beta"] = [float(b.real), float(b.imag)]
            absent = (f"no real root: {cmp['reason'].split(' (')[0]}; the exact root is complex, "
                      f"beta = {b.real:.5f} {'+' if b.imag >= 0 else '-'} {abs(b.imag):.5f}j")
        tr = trunc[(cmp["k"], n)]
        ev["truncated_beta"] = tr["truncated_beta"]
        if cmp["verdict"] != "agrees":  # what the paper's 6-pair truncation (corrected Eq. 21) gives instead
            tb = "no real root" if tr["truncated_beta"] is None else f"beta = {tr['truncated_beta']:.5f}"
            ev["summary"] = (f"the {pairs}-pair truncation (corrected Eq. 21) gives {tb} here, which "
                             f"{'matches' if tr['truncated_matches_paper'] else 'does not match'} the printed value"
                             + ("" if tr["truncated_matches_paper"] else
                                ": the printed entry is neither the exact root nor the truncation's"))
        c = numeric_claim(
            f"table1.k={ks}.n={n}",
            f"omega_alpha{n}(k = {ks}) = {cmp['paper_beta']:.3f}^2: root {n} of Eq. (22)",
            "Table 1 (Eq. 22)", cmp["paper_beta"], cmp["computed_beta"],
            decimals=paper.TABLE1_DECIMALS, absent=absent, evidence=ev)
        # the verdict logic of flexarm.claims and of flexarm.tables must agree
        agrees = c.verdict == "agrees within printed precision"
        if agrees != (cmp["verdict"] == "agrees"):
            raise AssertionError(f"verdicts differ for {c.id}: claims {c.verdict!r}, table1 {cmp['verdict']!r}")
        claims.append(c)
    roots = []
    for r in t.rows:
        for i in range(len(r)):
            b = r.complex_beta[i]
            roots.append([_kstr(r.parameter["k"]), int(r.n[i]), None if not np.isfinite(r.beta[i]) else
                          float(r.beta[i]), None if not np.isfinite(r.omega[i]) else float(r.omega[i]),
                          str(r.status[i]), float(b.real), float(b.imag)])
    comparison = [[c["k"], c["n"], c["paper_beta"], c["computed_beta"], c["difference"], c["verdict"], c["reason"]]
                  for c in t.comparisons]
    nd = len(t.disagreements)
    truncation = [[e["k"], e["n"], e["paper_beta"], e["exact_beta"], e["truncated_beta"],
                   None if e["truncated_beta"] is None else e["truncated_beta"] - e["paper_beta"],
                   e["truncated_matches_paper"]] for e in trunc.values()]
    bad_tr = [e for e in trunc.values() if e["exact_verdict"] != "agrees"]
    n_tr = sum(e["truncated_matches_paper"] for e in trunc.values())
    summary = (f"{t.n_agree} of {len(t.comparisons)} printed entries agree with the exact roots of N(beta, k) = 0 "
               f"to the printed three decimals; {nd} disagree, all in the row k = 0.592: the exact equation has two "
               "simple roots near 3.927 there (not a double root: 0.592 < k_1* = 0.59272) and roots 3-6 have "
               "already merged and left the real axis (k_3* = 0.585799 < 0.592). The roots are dimensionless: they "
               f"do not depend on the arm. The paper's {pairs}-pair truncation (corrected Eq. 21) reproduces "
               f"{n_tr} of the 72 entries to three decimals; in the failing row it gives "
               + ", ".join("none" if e["truncated_beta"] is None else f"{e['truncated_beta']:.3f}" for e in bad_tr)
               + f" ({sum(e['truncated_matches_paper'] for e in bad_tr)} of {len(bad_tr)} match the printed digits): "
               "real roots where the exact ones are complex, since its pairs leave the axis only at larger k.")
    return StepResult(
        summary=summary,
        numbers={"entries": len(t.comparisons), "agree": t.n_agree, "disagree": nd, "truncation_pairs": pairs,
                 "truncation_agree": n_tr},
        tables={
            "comparison": Table(["k", "n", "paper_beta", "computed_beta", "difference", "verdict", "reason"],
                                comparison, "Every printed entry (beta to 3 decimals) against the exact root"),
            "roots": Table(["k", "n", "beta", "omega", "status", "beta_re", "beta_im"], roots,
                           "Exact roots beta_n(k) of Eq. (22), omega = beta^2; complex where roots have merged"),
            "truncation": Table(["k", "n", "paper_beta", "exact_beta", f"{pairs}-pair beta", f"{pairs}-pair - paper",
                                 f"{pairs}-pair rounds to paper"], truncation,
                                f"Table 1 revisited: every entry against the {pairs}-pair truncation (corrected "
                                "Eq. 21, exact a_n); exact_beta empty where the exact root is not real"),
        },
        figures={"roots_vs_k": Plot(figures.table1_figure(t, points=4000 if ctx.quick else 20_000),
                                    "Exact roots beta_n(k) of Eq. (22) (curve) with Table 1's printed entries "
                                    "(circles agree, crosses disagree) and the double roots at the clamped-pinned "
                                    "roots c_j (diamonds). (b), (c): at k = 0.592 roots 1, 2 are two simple roots, "
                                    "not a double one, and roots 3, 4 have merged and left the axis.")},
        claims=claims,
    )
