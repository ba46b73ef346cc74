"""Report step ``certified`` (``--certified``): rigorous ball-arithmetic enclosures.

Registered by :mod:`flexarm.report.steps`; it reads the floating-point breakaways of
the ``breakaway`` step and holds them, the Table 1 roots and 2 - sqrt 2 against
python-flint (arb) enclosures.
"""

from __future__ import annotations

import numpy as np

from ... import paper
from ..claims import qualitative_claim
from ..step import StepResult, Table

__all__ = ["FLOAT_RTOL", "certified_step"]

#: stated error of the double-precision breakaways (c_j, k_j*, 2 - sqrt 2): 8 ulp relative
FLOAT_RTOL = 8 * float(np.finfo(float).eps)


def certified_step(ctx):
    """Enclosures of every Table 1 root, of c_j and k_j* (j = 1, 3, ...) and of 2 - sqrt 2; float results inside."""
    from ...analysis.certify import PREC, certified_summary
    from ...analysis.minphase import K_LIMIT

    count = 3 if ctx.quick else 5
    cert = certified_summary(count)
    floats = {b["j"]: b for b in ctx.result("breakaway").numbers["breakaways"]}
    kp = paper.MINIMUM_PHASE_K_MAX
    t1_rows, outside = [], []
    for e in cert["table1"]:
        enc = e.get("enclosure")
        if enc is None:  # certified absent: no real root
            ok = bool(e.get("certified_absent")) and e["status"] == "complex"
            t1_rows.append([e["k"], e["n"], e["status"], None, "no real root (certified)", None, None, ok])
        else:
            ok = bool(e.get("float_inside", e["status"] == "origin"))
            t1_rows.append([e["k"], e["n"], e["status"], e["float_beta"], enc["enclosure"], enc["rad"],
                            enc["digits"], ok])
        if not ok:
            outside.append(f"Table 1 k = {e['k']}, n = {e['n']}")
    br_rows = []
    for b in cert["breakaways"]:
        f = floats.get(b["j"])
        if f is None:
            raise AssertionError(f"the breakaway step has no float for j = {b['j']}")
        ok_c = abs(f["beta"] - b["c"]["mid"]) <= b["c"]["rad"] + FLOAT_RTOL * f["beta"]
        ok_k = abs(f["k"] - b["k"]["mid"]) <= b["k"]["rad"] + FLOAT_RTOL * f["k"]
        br_rows.append([b["j"], f["beta"], b["c"]["enclosure"], ok_c, f["k"], b["k"]["enclosure"], b["k"]["digits"],
                        ok_k])
        if not (ok_c and ok_k):
            outside.append(f"breakaway j = {b['j']}")
    lim = cert["k_limit"]
    if abs(K_LIMIT - lim["mid"]) > lim["rad"] + FLOAT_RTOL * K_LIMIT:
        outside.append("2 - sqrt 2")
    n_roots = sum(1 for e in cert["table1"] if e["status"] in ("simple", "double"))
    n_origin = sum(1 for e in cert["table1"] if e["status"] == "origin")
    n_absent = sum(1 for e in cert["table1"] if e.get("enclosure") is None)
    k1 = cert["k1"]
    min_digits = min(b["k"]["digits"] for b in cert["breakaways"])
    claims = [qualitative_claim(
        "certified.float_agrees", "the floating-point results of this report lie within their stated error of the "
        "rigorous enclosures", "flexarm self-check (certified enclosures)",
        "(a check of this report, not of the paper)",
        f"{'all' if not outside else 'not all'}: {n_roots} real Table 1 roots (and {n_origin} exact, beta = 0), "
        f"{len(br_rows)} c_j and k_j*, and 2 - sqrt 2 inside their enclosures; {n_absent} Table 1 entries certified to "
        "have no real root"
        + (f"; outside: {', '.join(outside)}" if outside else ""), not outside,
        evidence={"command": "flexarm minphase --certified --json",
                  "summary": f"arb ball arithmetic at {PREC} bits: each root by a certified sign change and a "
                             "derivative bound (uniqueness) shrunk by interval Newton; c_j from R = cosh c sin c - "
                             "cos c sinh c; k_j* = -g/(1 - g) at c_j in balls. Stated float errors: the root finder's "
                             f"residual bound for Table 1, {FLOAT_RTOL:.1e} relative for c_j, k_j* and 2 - sqrt 2",
                  "k1": k1["enclosure"], "k1_digits": k1["digits"]})]
    proved = cert["k3_below_0.592"] and cert["k1_above_0.592"] and all(
        e.get("certified_absent") for e in cert["table1"] if e["k"] == kp and e.get("enclosure") is None)
    if not proved:
        raise ArithmeticError(f"could not certify the breakaway order around k = {kp}")
    k3 = cert["breakaways"][1]["k"]["enclosure"]
    claims.append(qualitative_claim(
        "certified.k_printed_bound", f"G_yu is minimum phase at k = {kp}, the end of the printed range "
        "(no real positive double roots below it)", f"Sec. 2.2 (iii) and the condition k <= {kp}", "minimum phase",
        f"rigorously not: k_3* in {k3} < {kp} < k_1* in {k1['enclosure']}, and N(beta, {kp}) != 0 on [c_2, c_6] "
        f"(certified), so roots 3-6 are not real", False,
        evidence={"command": "flexarm minphase --certified --json",
                  "summary": "with the argument-principle count of the minphase step (2m zeros in |beta| < c_2m), the "
                             "zeros 3-6 lie off the imaginary axis: two of each conjugate pair in Re s_hat > 0. "
                             f"Also certified: k_1* > k_3* > ... > k_{2 * count - 1}* > 2 - sqrt 2 "
                             f"({'proved' if cert['decreasing_to_limit'] else 'NOT proved'})",
                  "decreasing_to_limit": cert["decreasing_to_limit"]}))
    summary = (f"Rigorous enclosures (arb, {PREC} bits): k_1* in {k1['enclosure']} ({k1['digits']} digits; at least "
               f"{min_digits} for every k_j*), 2 - sqrt 2 in {lim['enclosure']}; the order k_1* > k_3* > ... > "
               f"k_{2 * count - 1}* > 2 - sqrt 2 is {'proved' if cert['decreasing_to_limit'] else 'NOT proved'}; "
               f"{n_roots} real Table 1 roots enclosed with existence and uniqueness and {n_absent} entries proved to "
               "have no real root. Every floating-point value of the report lies within its stated error of its "
               "enclosure." if not outside else f"Some float results are outside their enclosures: {outside}.")
    return StepResult(
        summary=summary,
        numbers={"precision_bits": PREC, "k1": k1, "k_limit": lim, "decreasing_to_limit": cert["decreasing_to_limit"],
                 "k1_above_printed": cert["k1_above_0.592"], "k3_below_printed": cert["k3_below_0.592"],
                 "k_limit_below_printed": cert["k_limit_below_0.592"], "float_rtol": FLOAT_RTOL,
                 "table1_roots_enclosed": n_roots, "table1_origin_exact": n_origin,
                 "table1_entries_absent": n_absent, "outside": outside},
        tables={
            "table1_enclosures": Table(["k", "n", "status", "float beta", "enclosure", "radius", "digits",
                                        "float inside"], t1_rows,
                                       "Table 1: certified enclosures of the exact roots (k as the binary value of "
                                       "the printed decimal)"),
            "breakaway_enclosures": Table(["j", "float c_j", "enclosure c_j", "c_j inside", "float k_j*",
                                           "enclosure k_j*", "digits", "k_j* inside"], br_rows,
                                          "The breakaways: certified c_j and k_j* against this report's floats"),
        },
        claims=claims,
    )
