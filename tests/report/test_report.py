"""`flexarm reproduce`: the report's content, its claims, failure isolation and safe writing."""

import base64
import csv
import io
import json
import math
import re
from html import unescape as html_unescape
from html.parser import HTMLParser

import pytest

from flexarm import PAPER_ARM, paper, static_solution
from flexarm.cli import main
from flexarm.report.claims import (
    AGREES,
    DISAGREES,
    DOES_NOT_HOLD,
    FINDING,
    HOLDS,
    NOT_APPLICABLE,
    VERDICTS,
    Claim,
    finding,
    numeric_claim,
    printed_decimals,
    qualitative_claim,
)
from flexarm.report.mathml import to_text
from flexarm.report.runner import MARKER, run_report, write_report
from flexarm.report.step import Context, Plot, StepList, StepResult, Table

CLAIM_KEYS = {"id", "statement", "equation_or_figure", "paper_value", "computed_value", "verdict", "evidence"}


def _run(*args):
    return main(["reproduce", *map(str, args)])


class _Page(HTMLParser):
    """Collects ids, internal links, images, claim rows (and Table 1 cells), scripts, external references, math."""

    def __init__(self):
        super().__init__()
        self.ids, self.links, self.imgs, self.claim_rows, self.scripts, self.external = set(), [], [], [], 0, []
        self.finding_rows, self.errata_rows, self.math, self.duplicate_ids = [], [], 0, []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            if a["id"] in self.ids:
                self.duplicate_ids.append(a["id"])
            self.ids.add(a["id"])
        if tag == "a" and a.get("href", "").startswith("#"):
            self.links.append(a["href"][1:])
        if tag == "img":
            self.imgs.append(a.get("src", ""))
        if "data-claim-id" in a:
            self.claim_rows.append(a["data-claim-id"])
        if "data-finding-id" in a:
            self.finding_rows.append(a["data-finding-id"])
        if "data-erratum-id" in a:
            self.errata_rows.append(a["data-erratum-id"])
        if tag == "math":
            self.math += 1
        if tag == "script":
            self.scripts += 1
        for key in ("src", "href"):
            if re.match(r"^\s*(https?:)?//", a.get(key, "") or ""):
                self.external.append(a[key])


def _parse(path):
    p = _Page()
    p.feed(path.read_text(encoding="utf-8"))
    return p


# ---------------------------------------------------------------------------
# the report's content
# ---------------------------------------------------------------------------


def _numbers(obj):
    if isinstance(obj, dict):
        for v in obj.values():
            yield from _numbers(v)
    elif isinstance(obj, list):
        for v in obj:
            yield from _numbers(v)
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        yield obj


def test_results_json_claims(quick_report):
    code, out, res = quick_report
    assert code == 0
    assert res["schema"] == "flexarm.reproduce/1"
    claims = res["claims"]
    ids = [c["id"] for c in claims]
    assert len(ids) == len(set(ids))
    for c in claims:
        assert CLAIM_KEYS <= set(c), c
        assert c["verdict"] in VERDICTS
        assert c["evidence"].get("summary"), c["id"]
        for key in ("paper_value", "computed_value", "difference"):
            if isinstance(c[key], float):
                assert math.isfinite(c[key]), c
    # every printed Table 1 entry is a claim; the row k = 0.592 is the only one that fails
    t1 = [c for c in claims if c["id"].startswith("table1.")]
    assert len(t1) == sum(len(v) for v in paper.TABLE1.values()) == 72
    bad = sorted(c["id"] for c in t1 if c["verdict"] != AGREES)
    assert bad == [f"table1.k=0.592.n={n}" for n in range(1, 7)]
    assert all(c["verdict"] == DISAGREES for c in t1 if c["id"] in bad)
    by = {c["id"]: c for c in claims}
    # the first breakaway: the exact double root is c_1 = 3.926602..., not 3.921
    b = by["breakaway.beta"]
    assert b["verdict"] == DISAGREES and b["computed_value"] == pytest.approx(3.926602312047919, rel=1e-14)
    assert b["difference"] == pytest.approx(b["computed_value"] - paper.FIRST_DOUBLE_ROOT["beta"])
    assert "5.6 units of the last printed digit" in b["evidence"]["summary"]
    assert by["breakaway.k"]["verdict"] == DISAGREES
    assert "truncated rather than rounded" in by["breakaway.k"]["evidence"]["summary"]
    assert by["breakaway.ordering"]["verdict"] == DOES_NOT_HOLD
    assert by["breakaway.none_below"]["verdict"] == DOES_NOT_HOLD  # (iii): k_3*, k_5*, ... < 0.592
    # the minimum-phase condition: exact bound 2 - sqrt 2, the printed 0.592 misclassifies (2 - sqrt 2, 0.592]
    mp = by["minphase.k_max"]
    assert mp["verdict"] == DISAGREES and mp["paper_value"] == paper.MINIMUM_PHASE_K_MAX
    assert mp["computed_value"] == pytest.approx(2 - math.sqrt(2), abs=1e-15)
    assert mp["difference"] == pytest.approx(2 - math.sqrt(2) - 0.592, abs=1e-15)
    assert mp["evidence"]["misclassified"]["interval"] == pytest.approx([2 - math.sqrt(2), 0.592])
    assert mp["evidence"]["paper_claim_holds"] is False
    assert "0.5857864376" in mp["evidence"]["summary"] and mp["evidence"]["figure"] == "minphase/zero_counts"
    assert by["minphase.arm_independent"]["verdict"] == HOLDS
    assert by["minphase.intervals_i"]["verdict"] == DOES_NOT_HOLD  # beta_3 < 5 pi/2 for k < -1288.49
    assert by["minphase.intervals_i"]["evidence"]["crossings"]["3"] == pytest.approx(-1288.4856, abs=1e-3)
    assert by["minphase.intervals_ii"]["verdict"] == DOES_NOT_HOLD  # beta_2 > 3 pi/2 for 1/2 < k < 0.50457
    assert by["minphase.intervals_ii"]["evidence"]["crossings"]["2"] == pytest.approx(0.5045731, abs=1e-7)
    # Fig. 2: the 6-pair frequencies reproduce the printed digits; the k's do not round to them
    for n, (s_p, k_p) in enumerate(paper.BREAKAWAYS_6PAIR, start=1):
        sc, kc = by[f"fig2.breakaway{n}.s_hat"], by[f"fig2.breakaway{n}.k"]
        assert sc["verdict"] == AGREES and sc["paper_value"] == s_p, sc
        assert kc["verdict"] == DISAGREES and kc["paper_value"] == k_p
        assert ("truncated rather than rounded" in kc["evidence"]["summary"]) == (n > 1), kc["evidence"]["summary"]
    assert by["fig2.breakaway1.k"]["computed_value"] == pytest.approx(0.5937175, abs=1e-7)
    assert "exact k_1* = 0.5927228 of Eq. (22) truncated" in by["fig2.breakaway1.k"]["evidence"]["summary"]
    assert by["fig2.eq21"]["verdict"] == DOES_NOT_HOLD
    # passivity: the printed k < 0.5 holds as a sufficient condition (the exact set is k <= 1/2)
    pa = by["passivity.k_sup"]
    assert pa["verdict"] == HOLDS and pa["paper_value"].endswith(str(paper.PASSIVE_K_SUP))
    assert "sufficient" in pa["computed_value"] and pa["evidence"]["exact_set"] == "-inf < k <= 1/2 (closed)"
    for cid in ("passivity.interlacing", "passivity.A0", "passivity.mp_not_passive"):
        assert by[cid]["verdict"] == HOLDS, by[cid]
    eq27 = by["passivity.eq27"]
    assert eq27["verdict"] == DOES_NOT_HOLD and eq27["paper_value"] == paper.EQ27
    conv = {c["k"]: c for c in eq27["evidence"]["convergence"]}
    assert conv[paper.K_SIM]["slope"] == pytest.approx(-4.0, abs=0.1)
    assert conv[paper.K_SIM]["rows"][-1]["max_rel_error_printed"] == pytest.approx(1.466, abs=0.01)
    # Table 1 revisited: the failing row against the 6-pair truncation (real roots where the exact ones are complex)
    for n in range(1, 7):
        ev = by[f"table1.k=0.592.n={n}"]["evidence"]
        assert ev["truncated_beta"] is not None and "6-pair truncation" in ev["summary"]
    assert by["table1.k=0.592.n=3"]["evidence"]["truncated_beta"] == pytest.approx(9.71174, abs=1e-5)
    # the closed loop: exact poles at k = 0.4, k_I = 7.533, exponentially stable iff k < 1/2
    st = by["closedloop.stable"]
    assert st["verdict"] == HOLDS and st["paper_value"] == paper.CLOSED_LOOP_STABLE
    cc = st["evidence"]["count_check"]
    assert cc["agree"] and cc["winding_number"] == cc["poles_counted"] == 29  # |s_hat| <= 2000
    sd = st["evidence"]["stability_degree"]
    assert sd["value"] == pytest.approx(0.9343625, abs=1e-6) and sd["attained"] and sd["limited_by"] == "mode 1"
    reg = {float(k): v["stability_degree"] for k, v in st["evidence"]["regimes"].items()}
    assert all(v > 0 for k, v in reg.items() if k < 0.5)
    assert abs(reg[0.5]) < 1e-12 and all(v < 0 for k, v in reg.items() if k > 0.5)
    assert "not at k = 1/2" in st["computed_value"] and "unstable for k > 1/2" in st["computed_value"]
    f4 = by["fig4.stable_for_all_ki"]
    assert f4["verdict"] == HOLDS and f4["paper_value"] == paper.STABLE_FOR_ALL_KI
    assert f4["evidence"]["figure"] == "fig4/root_locus"
    assert all(f4["evidence"]["truncated_stable"].values())
    cond = f4["evidence"]["conditions"]
    assert cond["0.4"]["min"] > 0 and cond["0.55"]["max"] < 0 and abs(cond["0.5"]["max"]) < 1e-12
    assert "Fails outside the passive set" in f4["computed_value"]
    # k_I = 7.533 is the 2-pair stability-degree optimum (7.532764); the exact optimum is 7.559176
    d = by["design.ki"]
    assert d["verdict"] == AGREES and d["paper_value"] == paper.K_I
    assert d["computed_value"] == pytest.approx(7.532764, abs=2e-6)
    assert d["evidence"]["exact_optimum"] == pytest.approx(7.559176, abs=2e-6) and d["evidence"]["matches"] == [2]
    assert 0 < d["evidence"]["relative_loss_at_paper_ki"] < 1e-4
    # the baseline (Eq. 16): infinitely many RHP zeros, and unstable for every k_I > 0
    z = by["baseline.rhp_zeros"]
    assert z["verdict"] == HOLDS and z["paper_value"] == paper.G_LAMBDA_TAU_RHP_ZEROS
    assert [c["rhp"] for c in z["evidence"]["counts"]] == [c["m"] for c in z["evidence"]["counts"]]
    u = by["baseline.unstable"]
    assert u["verdict"] == HOLDS and u["paper_value"] == paper.BASELINE_INSTABILITY
    assert u["evidence"]["critical_gain"] == 0.0 and u["evidence"]["residues_A_n"][0] < 0
    assert u["evidence"]["large_gain"]["real_rhp_poles"][0] == pytest.approx(11.19, abs=0.1)  # -> 2 a_1^2
    assert all(v == "-+-+-+-+" for v in u["evidence"]["residue_signs_by_epsilon"].values())
    # no certified claims without --certified
    assert not any(i.startswith("certified.") for i in by)
    # the final values of Sec. 3 hold for the paper's arm
    for n in ("lambda", "vxx0", "theta", "tau"):
        assert by[f"final.{n}"]["verdict"] == AGREES, by[f"final.{n}"]
        assert by[f"final.{n}"]["paper_value"] == paper.FINAL_VALUES[n]
    s = res["summary"]
    assert s["claims"] == len(claims) and sum(s["verdicts"].values()) == len(claims)
    assert s["errata"] == sum(c["verdict"] in (DISAGREES, DOES_NOT_HOLD) for c in claims)


def test_simulation_claims(quick_report):
    """Figs. 5 and 6 (steps fig5, fig6): the claims of Sec. 3 from the simulations, with their verdicts."""
    _, _, res = quick_report
    by = {c["id"]: c for c in res["claims"]}
    stat = static_solution(1.0)
    # the final values of Sec. 3 from the simulated response, next to the static ones (no duplicated ids)
    for n in ("lambda", "vxx0", "theta", "tau"):
        c = by[f"fig5.final.{n}"]
        assert c["verdict"] == AGREES and c["paper_value"] == paper.FINAL_VALUES[n], c
        assert c["evidence"]["static_claim"] == f"final.{n}" and f"final.{n}" in by
        expected = stat.lam if n == "lambda" else getattr(stat, n)
        assert c["computed_value"] == pytest.approx(expected, rel=1e-9)  # the limit, from the simulation
        assert c["evidence"]["t"] > 2.0 and c["step"] == "fig5"
    # "hardly discernible since N >= 4": holds for lambda, u, theta, not for the joint torque
    for sig, verdict in (("lambda", HOLDS), ("u", HOLDS), ("theta", HOLDS), ("tau", DOES_NOT_HOLD)):
        c = by[f"fig5.discernible.{sig}"]
        assert c["verdict"] == verdict, c
        ev = c["evidence"]
        worst = max(v for n, v in ev["product_vs_exact"].items() if int(n) >= paper.FIG5_DISCERNIBLE_N)
        assert (worst <= ev["threshold_relative"] * ev["full_scale"]) == (verdict == HOLDS)
        assert c["evidence"]["figure"] == "fig5/panels" and c["evidence"]["table"] == "products"
    tau = by["fig5.discernible.tau"]["evidence"]
    assert tau["product_vs_exact"]["4"] == pytest.approx(1.85e-2, rel=0.05)  # 2 % of 0.85 N m at N = 4
    assert by["fig5.discernible.lambda"]["evidence"]["product_vs_exact"]["4"] == pytest.approx(2.0e-3, rel=0.05)
    # quick response, high accuracy, internal stability: holds, with the metrics; but lambda undershoots below 0
    perf = by["fig5.performance"]
    assert perf["verdict"] == HOLDS
    ev = perf["evidence"]
    assert ev["stability_degree"] == pytest.approx(5.4364, abs=2e-3)
    assert ev["metrics"]["rise_time"] == pytest.approx(0.1535, abs=2e-3)
    assert ev["metrics"]["settling_time"] == pytest.approx(0.532, abs=5e-3)
    assert ev["metrics"]["overshoot_percent"] == pytest.approx(1.07, abs=0.02)
    assert ev["metrics"]["peak_torque"] == pytest.approx(0.8516, abs=1e-3)
    assert abs(ev["steady_state_error"]) < 1e-9 and ev["contact"]["lost"]
    contact = by["fig5.contact"]
    assert contact["verdict"] == DOES_NOT_HOLD
    assert contact["evidence"]["exact"]["min_lambda"] == pytest.approx(-0.0582, abs=1e-3)
    assert contact["evidence"]["exact"]["min_time"] == pytest.approx(0.0285, abs=1.5e-3)
    assert contact["evidence"]["product"]["lost"] and contact["evidence"]["fem"]["lost"]  # every engine
    fig5 = res["steps"]["fig5"]["numbers"]
    assert max(fig5["fem_minus_modal"]["lambda"], fig5["error_estimate"]["lambda"]["max_abs_change"]) < 1e-3
    # Fig. 6: rejection holds in every reading; contact is lost at t = 0; the offset is no I_h-weighted input
    rej = by["fig6.rejection"]
    assert rej["verdict"] == HOLDS and rej["paper_value"] == "disturbance rejected successfully"
    conv = rej["evidence"]["converging"]
    assert conv["input-step"]["lambda"] is False and conv["bumpless"]["lambda"] and conv["smooth"]["tau"]
    assert all(conv[r]["theta"] and conv[r]["u"] for r in ("input-step", "bumpless", "smooth"))
    mins = rej["evidence"]["input_step_min_lambda"]
    assert float(mins["256"]) < float(mins["64"]) < float(mins["16"]) < -10  # no limit as N grows
    for r, b in rej["evidence"]["return_to_steady_state"].items():
        assert b["theta"]["end"] < 1e-4 * abs(paper.FIG6_DELTA_THETA), r
    lam0 = 3 * PAPER_ARM.EI * (stat.theta + paper.FIG6_DELTA_THETA) / PAPER_ARM.length**2  # static shape's force
    fc = by["fig6.contact"]
    assert fc["verdict"] == DOES_NOT_HOLD
    assert fc["evidence"]["lambda_0_static"] == pytest.approx(lam0, rel=1e-12) and lam0 < 0
    assert fc["evidence"]["fem_lambda_0"] == pytest.approx(lam0, abs=1e-6)  # the FE engine, independently
    assert all(c["lost"] and c["first_time"] <= 1e-3 for c in fc["evidence"]["contact"].values())
    di = by["fig6.disturbance_input"]
    assert di["verdict"] == DOES_NOT_HOLD and di["paper_value"] == paper.FIG6_DISTURBANCE_RELATION
    assert di["evidence"]["max_difference_modal"] <= 1e-12 and di["evidence"]["max_difference_fem"] <= 1e-12
    assert di["evidence"]["tau_difference"] > 1.0  # tau = I_h theta_ddot + u does depend on I_h
    assert di["evidence"]["readings_difference"]["theta"] > 0.1  # the same Delta theta, different responses
    assert di["evidence"]["input_step_moment"] == pytest.approx(-3 * PAPER_ARM.EI * paper.FIG6_DELTA_THETA
                                                               / PAPER_ARM.length)
    new = [c for c in res["claims"] if c["step"] in ("fig5", "fig6")]
    assert len(new) == 13 and sum(c["verdict"] in (DISAGREES, DOES_NOT_HOLD) for c in new) == 4


def test_simulation_tables_and_figures(quick_report):
    _, out, res = quick_report
    f5, f6 = res["steps"]["fig5"], res["steps"]["fig6"]
    assert set(f5["figures"]) == {"panels"} and set(f6["figures"]) == {"panels", "input_step"}
    series = f5["tables"]["series"]
    assert "rows" not in series and series["shape"] == [f5["numbers"]["samples"], 11]  # CSV only
    rows = list(csv.reader(io.StringIO((out / series["csv"]).read_text())))
    assert rows[0][:4] == ["t [s]", "lambda [N]", "y [N]", "y_d [N]"]
    t = [float(r[0]) for r in rows[1:]]
    lam = [float(r[1]) for r in rows[1:]]
    assert t[0] == 0.0 and t[-1] == pytest.approx(2.0) and min(lam) == pytest.approx(-0.058, abs=2e-3)
    assert lam[-1] == pytest.approx(1.0, abs=1e-4)
    six = f6["tables"]["series"]
    cols = six["columns"]
    assert {f"lambda {r} [N]" for r in ("input-step", "bumpless", "smooth")} <= set(cols)
    assert [r[0] for r in f6["tables"]["readings"]["rows"]] == ["input-step", "bumpless", "smooth"]
    assert [r[0] for r in f6["tables"]["input_step_n"]["rows"]] == [16, 64, 256]
    prod = f5["tables"]["products"]
    assert [r[0] for r in prod["rows"]] == list(range(1, 9))


def test_results_json_numbers_tables_timings(quick_report):
    _, out, res = quick_report
    for x in _numbers({k: v for k, v in res.items() if k != "claims"}):
        assert math.isfinite(x)
    assert [t["step"] for t in res["timings"]] == list(res["steps"])
    for t in res["timings"]:
        if t["step"] == "certified":  # runs only with --certified
            assert t["status"] == "skipped" and res["steps"]["certified"]["note"] == "runs only with --certified"
        elif t["step"] in ROBUSTNESS_STEPS:  # runs only with --robustness
            assert t["status"] == "skipped" and res["steps"][t["step"]]["note"] == "runs only with --robustness"
        elif t["step"].startswith("realarms_"):  # runs only with --real-arms (tests/report/test_realarms_report.py)
            assert t["status"] == "skipped" and "--real-arms" in res["steps"][t["step"]]["note"]
        else:
            assert t["status"] == "ok" and 0 < t["seconds"] < 60, t
    assert res["total_seconds"] >= sum(t["seconds"] for t in res["timings"]) * 0.99
    for key in ("python", "numpy", "scipy", "matplotlib", "flexarm", "platform"):
        assert res["software"][key]
    assert res["arm"]["is_paper_arm"] and res["arm"]["epsilon"] == pytest.approx(0.01 / (0.307 * 0.85**3))
    assert res["certified"] == {"requested": False, "steps": ["certified"]}
    # every table: CSV written, same header and shape, and its rows in results.json
    for step in res["steps"].values():
        for tab in step.get("tables", {}).values():  # a skipped step has none
            rows = list(csv.reader(io.StringIO((out / tab["csv"]).read_text())))
            assert rows[0] == tab["columns"] and len(rows) - 1 == tab["shape"][0] > 0
            assert len(tab["rows"]) == tab["shape"][0] if "rows" in tab else tab["shape"][0] > 0  # CSV-only
    assert res["steps"]["breakaway"]["numbers"]["k_1"] == pytest.approx(0.5927228, abs=1e-7)
    assert res["steps"]["table1"]["numbers"] == {"entries": 72, "agree": 66, "disagree": 6,
                                                 "truncation_pairs": 6, "truncation_agree": 15}
    assert list(res["steps"]) == ["arm", "table1", "fig2", "breakaway", "minphase", "passivity", "frequency",
                                  "certified", "closedloop", "fig4", "design", "baseline", "fig5", "fig6",
                                  "final_values", "realarms_modes", "realarms_engine", "realarms_rigid",
                                  "realarms_compliant", "realarms_output", "realarms_arms", *ROBUSTNESS_STEPS]
    # the closed loop: poles in |s_hat| <= 2000 to 1e-10, modes 1..500 with --quick
    cl = res["steps"]["closedloop"]
    poles = cl["tables"]["poles"]
    assert poles["shape"] == [15, 8] and poles["rows"][0][0] == "integrator"
    assert max(r[-1] for r in poles["rows"]) <= 1e-10 and all(r[1] < 0 for r in poles["rows"])
    hm = cl["numbers"]["high_modes"]
    assert hm["count"] == 500 and hm["approach"] == {"odd": "below", "even": "below"}
    assert hm["limit_odd"] == pytest.approx(paper.K_I * (1 - 2 * paper.K_SIM), rel=1e-15)
    assert "rows" not in cl["tables"]["high_modes"] and cl["tables"]["high_modes"]["shape"][0] == 500
    gains = res["steps"]["fig4"]["tables"]["gains"]["rows"]
    assert len(gains) == 11 and all(r[1] > 0 and r[-1] for r in gains)  # --quick: 11 gains 0.01 .. 1000
    assert res["steps"]["baseline"]["numbers"]["unstable_poles"] == [8] * 9
    # the argument-principle counts agree with the axis analysis on the whole regime grid
    zc = res["steps"]["minphase"]["tables"]["zero_counts"]
    cols = zc["columns"]
    assert len({r[0] for r in zc["rows"]}) == 10 and all(r[cols.index("agree")] for r in zc["rows"])
    for r in zc["rows"]:
        assert r[cols.index("minimum phase")] == (r[1] <= 2 - math.sqrt(2))
    bk = res["steps"]["breakaway"]["numbers"]["breakaways"]
    assert [b["n"] for b in bk] == [1, 2, 3, 4, 5]  # --quick: 5 (the full run: 10)
    assert all(max(b["residual_N"], b["residual_dN"]) <= 1e-12 for b in bk)
    marker = json.loads((out / MARKER).read_text())
    written = sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file() and p.name != MARKER)
    assert marker["files"] == written


def test_html_figures_claims_errata(quick_report):
    _, out, res = quick_report
    page = _parse(out / "index.html")
    html = (out / "index.html").read_text()
    figs = [f for s in res["steps"].values() for f in s.get("figures", {}).values()]
    assert len(figs) >= 3
    for f in figs:
        png = (out / f["png"]).read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n"
        assert f["svg"] is None  # --quick writes the PNG only
        assert f"data:image/png;base64,{base64.b64encode(png).decode()}" in page.imgs, f["png"]
        assert "fig-" + f["png"][len("figures/"):-len(".png")] in page.ids
        assert to_text(f["caption"])[:40] in html_unescape(html)  # in the alt text; the caption itself has MathML
    assert all(src.startswith("data:image/png;base64,") for src in page.imgs)
    assert not list((out / "figures").glob("*.svg")) and ">SVG</a>" not in html
    assert "figures as PNG in <code>figures/</code>" in html and "the figures as PNG only" in html
    assert len(page.imgs) == len(figs)  # each figure once: the errata link to it
    assert sorted(page.claim_rows) == sorted(c["id"] for c in res["claims"]) and not page.duplicate_ids
    assert page.errata_rows == [c["id"] for c in res["claims"] if c["verdict"] in (DISAGREES, DOES_NOT_HOLD)]
    assert page.scripts == 0 and page.external == []
    assert page.math > 100  # the notation as MathML
    for junk in ("is_paper_arm", "Arm(", "truncation_pairs</td", "certified steps: certified", "omega_alpha1("):
        assert junk not in html.split("<details class=\"table\"><summary>The step's numbers")[0], junk
    missing = [link for link in page.links if link not in page.ids]
    assert not missing, f"internal links without a target: {missing[:5]}"
    errata = [i for i in page.ids if i.startswith("erratum-")]
    assert len(errata) == res["summary"]["errata"] == 23
    for step, fig in (("fig2", "locus"), ("breakaway", "first_double_root"), ("minphase", "zero_counts"),
                      ("passivity", "residues"), ("passivity", "eq27_convergence"), ("closedloop", "high_modes"),
                      ("fig4", "root_locus"), ("design", "stability_degree"), ("baseline", "poles"),
                      ("fig5", "panels"), ("fig6", "panels"), ("fig6", "input_step")):
        assert fig in res["steps"][step]["figures"], (step, fig)
    for section in ("summary", "results", "beyond", "errata", "glossary", "environment", "timings"):
        assert section in page.ids
    # Table 1 is one grid of its 72 cells, coloured by verdict, not 72 rows
    cells = re.findall(r'<td class="(ok|bad)" id="claim-table1[^"]*" data-claim-id="(table1\.[^"]+)"', html)
    assert len(cells) == 72 and sum(c == "bad" for c, _ in cells) == 6
    # the groups by paper section, in order; every step in one of them
    groups = [g for g in re.findall(r'<section class="group" id="(group-[^"]+)"', html)]
    assert len(groups) == len({s["group"] for s in res["steps"].values()}) >= 6
    assert all(f'id="step-{n}"' in html for n, s in res["steps"].items() if s["status"] != "skipped"
               or s["section"] == "paper")
    assert "flexarm roots output-zeros --k 0.592 --count 6" in html  # the command to rerun an erratum


# ---------------------------------------------------------------------------
# beyond the paper: --robustness
# ---------------------------------------------------------------------------

ROBUSTNESS_STEPS = ["robustness", "robust_inertia", "robust_damping", "robust_sensor", "robust_montecarlo",
                    "realloop_sampled", "realloop_rate", "realloop_saturation", "realloop_preload",
                    "realloop_unilateral"]
ROBUSTNESS_FIGURES = {"robustness": ["nominal_heatmap"], "robust_inertia": ["growth"],
                      "robust_damping": ["stable_region", "thresholds"], "robust_sensor": ["stability_degree"],
                      "robust_montecarlo": ["samples"], "realloop_sampled": ["poles", "fig5"],
                      "realloop_rate": ["map"], "realloop_saturation": ["saturation"],
                      "realloop_preload": ["preload"], "realloop_unilateral": ["unilateral"]}


def test_robustness_steps_skipped_without_the_flag(quick_report):
    _, out, res = quick_report
    names = list(res["steps"])
    assert names[-len(ROBUSTNESS_STEPS):] == ROBUSTNESS_STEPS  # registered last
    for n in ROBUSTNESS_STEPS:
        st = res["steps"][n]
        assert st["status"] == "skipped" and st["note"] == "runs only with --robustness", n
        assert st["section"] == "beyond the paper" and "figures" not in st and "numbers" not in st
    assert all(s["section"] == "paper" for n, s in res["steps"].items()
               if n not in ROBUSTNESS_STEPS and not n.startswith("realarms_"))
    assert res["robustness"] == {"requested": False, "steps": ROBUSTNESS_STEPS}
    assert res["options"]["robustness"] is False
    assert res["findings"] == [] and res["summary"]["findings"] == 0
    assert set(ROBUSTNESS_STEPS) <= set(res["summary"]["steps_skipped"])
    assert not any(c["id"].startswith("robust") for c in res["claims"])
    assert not any(f.startswith(("tables/robust", "figures/robust")) for f in
                   json.loads((out / MARKER).read_text())["files"])
    html = (out / "index.html").read_text()
    assert "Beyond the paper: robustness" in html
    assert "runs only with --robustness" in html and "<code>flexarm reproduce --robustness</code>" in html


def test_robustness_section(quick_robustness_report):
    code, out, res = quick_robustness_report
    assert code == 0
    assert res["options"]["robustness"] is True and res["robustness"]["requested"] is True
    assert "--robustness" in res["command"]
    for n in ROBUSTNESS_STEPS:
        st = res["steps"][n]
        assert st["status"] == "ok", (n, st["error"])
        assert st["section"] == "beyond the paper"
        assert sorted(st["figures"]) == sorted(ROBUSTNESS_FIGURES[n])
        for f in st["figures"].values():
            assert (out / f["png"]).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f["svg"] is None
        for t in st["tables"].values():
            rows = list(csv.reader(io.StringIO((out / t["csv"]).read_text())))
            assert rows[0] == t["columns"] and len(rows) - 1 == t["shape"][0] > 0
    # findings: their own kind and list, never claims of the paper, never errata
    fids = [f["id"] for f in res["findings"]]
    assert fids == [i for n in ROBUSTNESS_STEPS for i in res["steps"][n]["findings"]]
    assert set(fids) == {"robustness.nominal_map", "robust_inertia.overestimate", "robust_inertia.underestimate",
                         "robust_damping.underestimate", "robust_damping.overestimate", "robust_damping.delay",
                         "robust_sensor.design_shift", "robust_montecarlo.failure_probability",
                         "realloop.undamped_unstable", "realloop.point_sampler", "realloop.damped_stable",
                         "realloop.lowest_rate", "realloop.saturation", "realloop.preload", "realloop.unilateral"}
    for f in res["findings"]:
        assert CLAIM_KEYS <= set(f) and f["verdict"] == FINDING and f["paper_value"] is None
        assert f["equation_or_figure"] == "beyond the paper" and f["evidence"]["summary"] and f["computed_value"]
    assert res["summary"]["findings"] == len(fids) and FINDING not in res["summary"]["verdicts"]
    assert not set(fids) & {c["id"] for c in res["claims"]}
    # the one paper claim they bear on: the globally stable closed loop, read for the implemented loop
    by = {c["id"]: c for c in res["claims"]}
    gs = by["robust_damping.globally_stable"]
    assert gs["paper_value"] == paper.CLOSED_LOOP_STABLE and gs["verdict"] == DOES_NOT_HOLD
    assert by["closedloop.stable"]["verdict"] == HOLDS  # the exactly compensated loop is stable
    assert res["steps"]["robust_damping"]["claims"] == ["robust_damping.globally_stable"]
    # the numbers behind the findings
    num = {n: res["steps"][n]["numbers"] for n in ROBUSTNESS_STEPS}
    assert num["robustness"]["executor"] == "serial" and num["robustness"]["nominal"]["stable_fraction"] == 1.0
    nominal = res["steps"]["robustness"]["tables"]["nominal"]["rows"]
    assert len(nominal) == 64 and all(r[2] > 0 for r in nominal)
    assert num["robustness"]["design_stability_degree"] == pytest.approx(0.934362507, abs=1e-8)
    inertia = num["robust_inertia"]
    assert len(inertia["delta_inertia"]) == 10 and all(v < 0 for v in inertia["stability_degree"])
    assert {math.copysign(1, d) for d in inertia["delta_inertia"]} == {-1.0, 1.0}
    assert inertia["growth_limit_dI_to_0"] == pytest.approx(1.02855 * paper.K_I, rel=1e-5)
    thr = num["robust_damping"]["thresholds"]
    pos = [r for r in thr["inertia"] if r["delta_inertia"] > 0 and r["zeta_1"] is not None]
    assert [r["zeta_1"] for r in pos] == sorted(r["zeta_1"] for r in pos)  # more error, more damping
    assert all(r["zeta_1"] is None for r in thr["inertia"] if r["delta_inertia"] < 0)
    assert all(r["stability_degree"] < 0 for r in num["robust_damping"]["undamped_delay"])
    assert num["robust_sensor"]["passive_ratio_bound"] == pytest.approx((1 - paper.K_SIM) / paper.K_SIM)
    gains = res["steps"]["robust_sensor"]["tables"]["gains"]
    i_k, i_sd = gains["columns"].index("k'"), gains["columns"].index("stability degree [1/T]")
    for r in gains["rows"]:
        if abs(r[i_k] - 0.5) > 1e-9:
            assert (r[i_sd] > 0) == (r[i_k] < 0.5), r
    fp = num["robust_montecarlo"]["failure_probability"]
    from flexarm.study.result import wilson_interval

    assert fp["n"] == 100 and (fp["probability"], fp["ci_low"], fp["ci_high"]) == pytest.approx(
        wilson_interval(fp["failures"], fp["n"]))
    bs = num["robust_montecarlo"]["by_sign"]
    assert bs["negative"]["failures"] == bs["negative"]["n"] > 0  # an over-estimated I_h always fails
    # the page: a separate section with its own findings table; the claims table has the paper's claims only
    page = _parse(out / "index.html")
    html = (out / "index.html").read_text()
    assert page.finding_rows == fids and sorted(page.claim_rows) == sorted(c["id"] for c in res["claims"])
    assert html.index('id="results"') < html.index('id="beyond"') < html.index('id="errata"')
    beyond = html[html.index('id="beyond"'):html.index('id="errata"')]
    for n in ROBUSTNESS_STEPS:
        assert f'id="step-{n}"' in beyond
        for name in res["steps"][n]["figures"]:
            assert f'id="fig-{n}-{name}"' in beyond
    assert "findings, not claims of the paper" in beyond
    assert "erratum-robust_damping_globally_stable" in page.ids
    missing = [link for link in page.links if link not in page.ids]
    assert not missing, missing[:5]


def test_robustness_light_hub_arm():
    """For a lighter hub than the paper's the residual inertias scale with I_h (they used to exceed it)."""
    from flexarm.model.arm import Arm
    from flexarm.report.steps import STEPS

    arm = Arm(0.307, 0.85, 5.425, 0.004, name="light hub")
    rep = run_report(arm, quick=True, robustness=True, progress=False,
                     steps=[STEPS.get(n) for n in ("robustness", "robust_inertia", "robust_damping")])
    assert [r.status for r in rep.records] == ["ok"] * 3, [r.error for r in rep.records]
    num = rep.records[1].result.numbers
    assert max(num["delta_inertia"]) == pytest.approx(arm.hub_inertia) and all(v < 0 for v in
                                                                               num["stability_degree"])
    thr = rep.records[2].result.numbers["thresholds"]["inertia"]
    assert [r["delta_inertia"] / arm.hub_inertia for r in thr] == pytest.approx([-1e-2, 1e-4, 1e-2, 0.1, 1.0])


# ---------------------------------------------------------------------------
# failure isolation, refusing foreign directories, atomic replacement
# ---------------------------------------------------------------------------


def test_failing_step_is_isolated(tmp_path, monkeypatch, capsys):
    from flexarm.report import steps

    def boom(ctx):
        raise RuntimeError("simulated failure in the breakaway step")

    # the steps before and after the failing one (the whole study is checked by the quick_report tests)
    small = StepList()
    for name in ("arm", "table1", "breakaway", "final_values"):
        st = steps.STEPS.get(name)
        small.add(st.name, st.title, needs=st.needs)(boom if name == "breakaway" else st.func)
    monkeypatch.setattr(steps, "STEPS", small)
    out = tmp_path / "report"
    code = _run("--out", out, "--quick")
    err = capsys.readouterr().err
    assert code == 1
    assert "FAILED" in err and "simulated failure" in err
    res = json.loads((out / "results.json").read_text())
    st = res["steps"]["breakaway"]
    assert st["status"] == "failed" and "RuntimeError: simulated failure" in st["error"]
    assert "boom" in st["traceback"]
    assert res["summary"]["steps_failed"] == ["breakaway"]
    ids = {c["id"] for c in res["claims"]}
    assert not any(i.startswith("breakaway.") for i in ids)
    assert sum(i.startswith("table1.") for i in ids) == 72  # before the failure
    assert {f"final.{n}" for n in ("lambda", "vxx0", "theta", "tau")} <= ids  # after it
    html = (out / "index.html").read_text()
    assert "RuntimeError: simulated failure in the breakaway step" in html
    assert "This step failed" in html
    assert len(_parse(out / "index.html").claim_rows) == len(res["claims"])


def test_refuses_foreign_directory(tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep me")
    before = sorted(p.name for p in tmp_path.iterdir())
    assert _run("--out", out, "--quick") == 2
    err = capsys.readouterr().err
    assert err.startswith("Error: ") and "not a flexarm report" in err and "Traceback" not in err
    assert (out / "notes.txt").read_text() == "keep me"
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    f = tmp_path / "file.txt"
    f.write_text("x")
    assert _run("--out", f) == 2
    assert "Error:" in capsys.readouterr().err and f.read_text() == "x"


def _tiny_steps(value=1.0, fail=False):
    steps = StepList()

    @steps.add("one", "One number")
    def one(ctx):
        fig, ax = ctx.figure()
        ax.plot([0, 1], [0, value])
        return StepResult(summary="s", numbers={"x": value},
                          tables={"t": Table(["a", "b"], [[1, value]], "a table")},
                          figures={"line": Plot(fig, "a line")},
                          claims=[numeric_claim("one.x", "x is 1", "Eq. (0)", 1.0, value,
                                                evidence={"figure": "line", "command": "true"})])

    @steps.add("two", "Fails on demand")
    def two(ctx):
        if fail:
            raise ValueError("two failed")
        return StepResult(numbers={"y": 2})

    return steps


def test_rerun_replaces_previous_report(tmp_path, monkeypatch):
    from flexarm.report import steps as steps_mod

    out = tmp_path / "report"
    monkeypatch.setattr(steps_mod, "STEPS", _tiny_steps(1.0))
    assert _run("--out", out) == 0
    first = json.loads((out / "results.json").read_text())
    assert first["steps"]["one"]["numbers"] == {"x": 1.0}
    monkeypatch.setattr(steps_mod, "STEPS", _tiny_steps(2.0))
    assert _run("--out", out) == 0  # over a previous report: allowed, replaced whole
    second = json.loads((out / "results.json").read_text())
    assert second["steps"]["one"]["numbers"] == {"x": 2.0}
    assert second["claims"][0]["verdict"] == DISAGREES
    # the full report writes each figure as PNG and SVG, and the page links both
    fig = second["steps"]["one"]["figures"]["line"]
    assert fig["svg"] == "figures/one-line.svg"
    assert (out / fig["svg"]).read_text().lstrip().startswith(("<?xml", "<svg"))
    page = (out / "index.html").read_text()
    assert f'<a href="{fig["svg"]}">SVG</a>' in page and "figures as PNG and SVG in <code>figures/</code>" in page
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]  # no staging or old copies left
    # a file the report did not write makes the directory foreign again
    (out / "figures" / "mine.txt").write_text("keep")
    assert _run("--out", out) == 2
    assert (out / "figures" / "mine.txt").read_text() == "keep"


def test_interrupted_write_keeps_previous_report(tmp_path, monkeypatch):
    from flexarm.report import html as htmlreport

    out = tmp_path / "report"
    write_report(run_report(steps=_tiny_steps(1.0), progress=False), out)
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    rep = run_report(steps=_tiny_steps(1.2), progress=False)

    def interrupted(report):
        raise KeyboardInterrupt

    monkeypatch.setattr(htmlreport, "render_html", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_report(rep, out)
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]


def test_long_series_preview_and_wide_tables():
    """A CSV-only time series shows a short preview; wide tables scroll in their own box; structured numbers wrap."""
    from flexarm.report.html import MAX_SERIES_ROWS, render_html

    steps = StepList()
    cols = {f"c{i}": [float(j * i) for j in range(100)] for i in range(12)}
    steps.add("s", "series")(lambda ctx: StepResult(
        numbers={"nested": {"a": [1, 2, 3]}, "x": 1.5},
        tables={"long": Table.from_columns(cols, "a long series", in_json=False),
                "short": Table(["a"], [[i] for i in range(30)], "thirty rows")}))
    html = render_html(run_report(steps=steps, progress=False))
    assert f"First {MAX_SERIES_ROWS} of 100 rows" in html and "First 40 of 30" not in html
    assert html.count('<div class="scroll"><table class="data">') == 4  # two tables, the numbers, the timings
    assert '<td class="text"><code>{&#34;a&#34;: [1, 2, 3]}</code>' in html
    assert '<td class="num"><code>1.5</code>' in html


def test_runner_isolates_and_validates():
    rep = run_report(steps=_tiny_steps(1.0, fail=True), progress=False)
    one, two = rep.records
    assert one.status == "ok" and one.result.numbers == {"x": 1.0} and set(one.images["line"]) >= {"png", "svg"}
    assert two.status == "failed" and two.error == "ValueError: two failed" and rep.failed == [two]
    assert [c.id for c in rep.claims] == ["one.x"] and rep.claims[0].step == "one"
    assert rep.claims[0].evidence["figure"] == "one/line"

    steps = StepList()
    steps.add("a", "claims c")(lambda ctx: StepResult(claims=[qualitative_claim("c", "s", "w", "p", "q", True)]))
    steps.add("b", "claims c again")(lambda ctx: StepResult(claims=[qualitative_claim("c", "s", "w", "p", "q", True)]))
    steps.add("c", "bad figure ref")(lambda ctx: StepResult(
        claims=[qualitative_claim("d", "s", "w", "p", "q", True, evidence={"figure": "nope"})]))
    steps.add("d", "NaN number")(lambda ctx: StepResult(numbers={"z": [1.0, float("nan")]}))
    steps.add("e", "not a StepResult")(lambda ctx: {"x": 1})
    steps.add("f", "uses b", needs=("b",))(lambda ctx: StepResult())
    steps.add("g", "certified only", certified=True)(lambda ctx: StepResult())
    steps.add("h", "full runs only", skip_quick=True)(lambda ctx: StepResult())
    steps.add("r", "beyond the paper", robustness=True)(lambda ctx: StepResult(
        claims=[finding("r.x", "s", "computed in words", evidence={"summary": "how"})]))
    steps.add("i", "reads a", needs=("a",))(lambda ctx: StepResult(numbers={"n": len(ctx.result("a").claims)}))
    recs = {r.name: r for r in run_report(steps=steps, quick=True, progress=False).records}
    assert recs["a"].status == "ok"
    assert recs["b"].status == "failed" and "claim id 'c' is already used by step 'a'" in recs["b"].error
    assert recs["c"].status == "failed" and "refers to figure 'nope'" in recs["c"].error
    assert recs["d"].status == "failed" and "z[1] is NaN" in recs["d"].error
    assert recs["e"].status == "failed" and "must return a StepResult" in recs["e"].error
    assert recs["f"].status == "failed" and "needs the result of step 'b', which is failed" in recs["f"].error
    assert recs["g"].status == "skipped" and recs["g"].note == "runs only with --certified"
    assert recs["h"].status == "skipped" and recs["h"].note == "not run with --quick"
    assert recs["r"].status == "skipped" and recs["r"].note == "runs only with --robustness"
    assert recs["r"].section == "beyond the paper" and recs["a"].section == "paper"
    rep = run_report(steps=[s for s in steps if s.name in ("a", "r")], robustness=True, progress=False)
    assert [r.status for r in rep.records] == ["ok", "ok"]
    assert [c.id for c in rep.claims] == ["c"] and [c.id for c in rep.findings] == ["r.x"]
    assert rep.summary()["findings"] == 1 and rep.to_json()["findings"][0]["verdict"] == FINDING
    assert recs["i"].status == "ok" and recs["i"].result.numbers == {"n": 1}
    with pytest.raises(ValueError, match="already registered"):
        steps.add("a", "again")
    with pytest.raises(ValueError, match="not registered before it"):
        steps.add("z", "needs later", needs=("later",))
    with pytest.raises(ValueError, match="must match"):
        steps.add("Bad Name", "x")


# ---------------------------------------------------------------------------
# another arm, --certified, --json
# ---------------------------------------------------------------------------


def test_params_other_arm(tmp_path, capsys):
    p = tmp_path / "arm.toml"
    p.write_text('[arm]\nname = "test arm"\nrho = 0.5\nlength = 1.2\nEI = 9.0\nhub_inertia = 0.03\n')
    out = tmp_path / "report"
    assert _run("--out", out, "--params", p, "--quick", "--json") == 0
    summary = json.loads(capsys.readouterr().out)
    # final.vxx0/theta/tau, their simulated twins fig5.final.*, fig5.discernible.* (4), fig5.performance,
    # fig6.rejection: printed for the paper's arm
    assert summary["summary"]["verdicts"][NOT_APPLICABLE] == 12
    res = json.loads((out / "results.json").read_text())
    assert res["arm"]["name"] == "test arm" and not res["arm"]["is_paper_arm"]
    assert res["options"]["params"] == str(p)
    by = {c["id"]: c for c in res["claims"]}
    from flexarm import Arm

    arm = Arm(0.5, 1.2, 9.0, 0.03)
    for n, expected in (("vxx0", 1.2 / 9.0), ("theta", 1.2**2 / (3 * 9.0)), ("tau", 1.2)):
        c = by[f"final.{n}"]
        assert c["verdict"] == NOT_APPLICABLE and c["difference"] is None
        assert c["computed_value"] == pytest.approx(expected, rel=1e-14)
        assert c["computed_value"] == pytest.approx(getattr(static_solution(1.0, arm), n), rel=1e-14)
    assert by["final.lambda"]["verdict"] == AGREES  # lambda -> y_d for any arm
    # the simulations run on this arm: the computed limits are this arm's static solution
    for n, expected in (("vxx0", 1.2 / 9.0), ("theta", 1.2**2 / (3 * 9.0)), ("tau", 1.2)):
        c = by[f"fig5.final.{n}"]
        assert c["verdict"] == NOT_APPLICABLE and c["computed_value"] == pytest.approx(expected, rel=1e-9)
    assert by["fig5.final.lambda"]["verdict"] == AGREES
    assert by["fig5.discernible.tau"]["verdict"] == NOT_APPLICABLE
    assert "does not hold for tau" in by["fig5.discernible.tau"]["evidence"]["summary"]  # computed all the same
    # structural claims still apply: the hub inertia cancels, the offset pulls the tip off (theta_ss = 0.0533 rad)
    assert by["fig6.disturbance_input"]["verdict"] == DOES_NOT_HOLD
    assert by["fig6.contact"]["verdict"] == DOES_NOT_HOLD
    lam0 = 3 * 9.0 * (1.2**2 / 27.0 - 0.2) / 1.2**2
    assert by["fig6.contact"]["evidence"]["lambda_0_static"] == pytest.approx(lam0, rel=1e-12)
    assert by["fig5.contact"]["verdict"] in (HOLDS, DOES_NOT_HOLD)
    # Table 1 and the breakaways are dimensionless: still compared
    assert sum(c["verdict"] == AGREES for i, c in by.items() if i.startswith("table1.")) == 66
    assert by["breakaway.beta"]["verdict"] == DISAGREES
    # so are the minimum-phase and passivity verdicts; only the residues scale, with 1/l
    assert by["minphase.k_max"]["verdict"] == DISAGREES and by["passivity.k_sup"]["verdict"] == HOLDS
    assert by["passivity.A0"]["verdict"] == HOLDS and by["minphase.arm_independent"]["verdict"] == HOLDS
    assert by["passivity.eq27"]["verdict"] == DOES_NOT_HOLD
    # the closed loop does not depend on the arm (l cancels in chi), only its physical units do (through T);
    # the baseline is computed for this arm's epsilon
    for cid in ("closedloop.stable", "fig4.stable_for_all_ki", "baseline.rhp_zeros", "baseline.unstable"):
        assert by[cid]["verdict"] == HOLDS, by[cid]
    assert by["design.ki"]["verdict"] == AGREES
    cl = res["steps"]["closedloop"]["numbers"]
    assert cl["stability_degree"] == pytest.approx(0.9343625071, rel=1e-9)
    assert cl["stability_degree_per_s"] == pytest.approx(cl["stability_degree"] / arm.T, rel=1e-12)
    assert res["steps"]["baseline"]["numbers"]["epsilon"] == pytest.approx(0.03 / (0.5 * 1.2**3), rel=1e-14)
    by_k = {r["k"]: r for r in res["steps"]["passivity"]["numbers"]["by_k"]}
    assert by_k[0.4]["residues"][:3] == pytest.approx([1 / 1.2, 2 / 1.2 * (1 - 2 * 0.4), 2 / 1.2], rel=1e-12)
    assert "not applicable" in (out / "index.html").read_text()
    # an extreme arm (epsilon ~ 4e5): the final-value cross-check must still hold
    from flexarm.report.steps import STEPS

    extreme = Arm(0.03125, 0.0546875, 1.0, 2.0)
    (rec,) = run_report(extreme, steps=[STEPS.get("final_values")], progress=False).records
    assert rec.status == "ok", rec.error
    assert rec.result.numbers["theta_final"] == pytest.approx(extreme.length**2 / 3.0, rel=1e-14)


def test_numpy_numbers_are_rendered_and_checked():
    import numpy as np

    from flexarm.report.html import render_html

    steps = StepList()
    steps.add("a", "numpy numbers")(lambda ctx: StepResult(numbers={"v": np.array([1.0, 2.5]), "i": np.int64(3),
                                                                    "d": {"w": np.linspace(0, 1, 3)}}))
    steps.add("b", "NaN inside an array")(lambda ctx: StepResult(numbers={"z": np.array([1.0, np.nan])}))
    rep = run_report(steps=steps, progress=False)
    a, b = rep.records
    assert a.status == "ok" and b.status == "failed" and "z[1] is NaN" in b.error
    html = render_html(rep)  # numpy values in numbers used to crash the page with a TypeError
    assert "[1.0, 2.5]" in html and "[0.0, 0.5, 1.0]" in html


def test_certified_step():
    from flexarm.report.steps import STEPS

    steps = [STEPS.get("breakaway"), STEPS.get("certified")]
    rep = run_report(steps=steps, quick=True, certified=True, progress=False)
    bk, cert = rep.records
    assert bk.status == "ok" and cert.status == "ok", cert.error
    by = {c.id: c for c in rep.claims}
    assert by["certified.float_agrees"].verdict == HOLDS
    assert by["certified.k_printed_bound"].verdict == DOES_NOT_HOLD
    num = cert.result.numbers
    assert num["decreasing_to_limit"] and num["k1_above_printed"] and num["k3_below_printed"]
    assert num["k1"]["digits"] >= 12 and num["outside"] == []
    assert num["table1_roots_enclosed"] == 67 and num["table1_origin_exact"] == 1 and num["table1_entries_absent"] == 4
    k1 = bk.result.numbers["k_1"]
    assert abs(k1 - num["k1"]["mid"]) <= num["k1"]["rad"] + 8 * 2.3e-16 * k1
    rows = cert.result.tables["breakaway_enclosures"].rows
    assert [r[0] for r in rows] == [1, 3, 5] and all(r[3] and r[7] for r in rows)
    # without --certified the step is skipped, and so would be nothing else
    rec = run_report(steps=steps, quick=True, progress=False).records
    assert [r.status for r in rec] == ["ok", "skipped"]


def test_certified_flag_is_recorded(tmp_path, capsys, monkeypatch):
    from flexarm.report import steps as steps_mod

    monkeypatch.setattr(steps_mod, "STEPS", _tiny_steps(1.0))
    out = tmp_path / "r"
    assert _run("--out", out, "--certified", "--json") == 0
    cap = capsys.readouterr()
    assert "no certified (interval-arithmetic) step is available yet" in cap.err
    info = json.loads(cap.out)["certified"]
    assert info["requested"] is True and info["steps"] == []
    assert json.loads((out / "results.json").read_text())["options"]["certified"] is True


# ---------------------------------------------------------------------------
# verdict logic
# ---------------------------------------------------------------------------


def test_printed_decimals():
    assert [printed_decimals(v) for v in (0.157, 4.439e-2, 1.0, 15.372, 0.85, 285.327, 7.533, 1e-5, 120.0)] == \
        [3, 5, 0, 3, 2, 3, 3, 5, 0]


def test_numeric_claim_verdicts():
    def v(computed, printed=0.592, **kw):
        return numeric_claim("x", "s", "w", printed, computed, **kw)

    assert v(0.5924999).verdict == AGREES and v(0.5915001).verdict == AGREES
    c = v(0.5925001)
    assert c.verdict == DISAGREES and c.difference == pytest.approx(0.0005001) and c.tolerance == 0.0005
    assert "truncated rather than rounded" in c.evidence["summary"]
    assert "truncated" not in v(0.5914).evidence["summary"]
    assert v(0.59, decimals=2).verdict == AGREES
    na = v(0.7, applies=False)
    assert na.verdict == NOT_APPLICABLE and na.difference is None
    absent = v(None, absent="no real root")
    assert absent.verdict == DISAGREES and absent.computed_value == "no real root"
    with pytest.raises(ValueError, match="absent"):
        v(None)
    with pytest.raises(ValueError, match="finite"):
        v(float("nan"))
    assert qualitative_claim("q", "s", "w", "p", "c", True).verdict == HOLDS
    assert qualitative_claim("q", "s", "w", "p", "c", False).verdict == DOES_NOT_HOLD
    assert qualitative_claim("q", "s", "w", "p", "c", False, applies=False).verdict == NOT_APPLICABLE
    with pytest.raises(ValueError, match="verdict"):
        Claim("q", "s", "w", 1, 1, "maybe")
    f = finding("f", "s", "what was computed", evidence={"summary": "how"})
    assert f.verdict == FINDING and f.is_finding and not f.is_erratum and not f.holds and f.paper_value is None
    with pytest.raises(ValueError, match="summary"):
        finding("f", "s", "what", evidence={})
    with pytest.raises(ValueError, match="in words"):
        finding("f", "s", "", evidence={"summary": "how"})


def test_context_figure_needs_no_pyplot():
    fig, ax = Context.figure()
    ax.plot([0, 1])
    assert type(fig).__name__ == "Figure" and fig.canvas is not None


def test_render_draws_each_format_once_with_savefigs_bytes():
    """The direct canvas draws give the bytes of ``savefig`` (layout by the PNG's draw, reused by the SVG)."""
    from matplotlib.figure import Figure

    from flexarm.report.runner import _render

    def make():
        fig = Figure(figsize=(4, 3), layout="constrained")
        ax = fig.subplots(1, 2)
        ax[0].semilogy([1, 2, 3], [1e-3, 1, 1e3], label="$k_{I}$")
        ax[0].set_title("Re $\\hat{s}$")
        ax[0].legend()
        ax[1].imshow([[0, 1], [1, 0]])
        return fig

    fig = make()
    draws = []
    fig.draw = lambda r, _d=fig.draw: (draws.append(type(r).__name__), _d(r))[1]
    got = _render(fig)
    assert len(draws) == 2  # one per format
    ref = _savefig_bytes(make())
    _same_png(got["png"], ref["png"])
    assert got["svg"] == ref["svg"]
    assert _render(make(), ("png",)).keys() == {"png"}  # --quick: the PNG only, the same pixels
    _same_png(_render(make(), ("png",))["png"], ref["png"])


def _same_png(got: bytes, ref: bytes):
    """The same image: pixels, mode and resolution (the files differ: flexarm's encoder filters no row)."""
    import io

    import numpy as np
    from PIL import Image

    a, b = Image.open(io.BytesIO(got)), Image.open(io.BytesIO(ref))
    assert (a.mode, a.size, a.info.get("dpi")) == (b.mode, b.size, b.info.get("dpi"))
    assert np.array_equal(np.asarray(a), np.asarray(b))


def _savefig_bytes(fig):
    import io

    import matplotlib

    from flexarm.report.runner import DPI, PNG_OPTIONS

    out = {}
    with matplotlib.rc_context({"svg.hashsalt": "flexarm"}):
        for fmt, extra in (("png", {"metadata": {"Software": None}, "pil_kwargs": PNG_OPTIONS}),
                           ("svg", {"metadata": {"Date": None}})):
            buf = io.BytesIO()
            fig.savefig(buf, format=fmt, dpi=DPI, **extra)
            out[fmt] = buf.getvalue()
            fig.set_layout_engine("none")
    return out


@pytest.mark.parametrize("case", ["offset", "secondary", "twin", "top", "hidden", "topmarks"])
def test_render_places_titles_as_matplotlib_does(case):
    """Titles fixed at the top of their axes where nothing can move them; where something can (a y offset
    text, a secondary or twin axis, top ticks or tick labels), matplotlib places them: the pixels of ``savefig``
    in each case."""
    import numpy as np
    from matplotlib.figure import Figure

    from flexarm.report.runner import _fix_titles, _render

    def make():
        fig = Figure(figsize=(5, 3), layout="constrained")
        a, b = fig.subplots(1, 2)
        x = np.linspace(0.0, 1.0, 20)
        a.plot(x, 1e5 + 1e-3 * x if case == "offset" else x)
        a.set_title("a title, left", loc="left")
        b.plot(x, x**2)
        b.set_title("b: nothing above it")
        if case == "secondary":
            a.secondary_xaxis("top", functions=(lambda v: 2 * v, lambda v: v / 2)).set_xlabel("top")
        elif case == "twin":
            a.twiny().plot(x, x)
        elif case == "top":
            a.xaxis.tick_top()
        elif case == "hidden":  # an upper axes of a shared x: its tick labels off, nothing at the top
            a.tick_params(axis="x", labelbottom=False)
        elif case == "topmarks":  # the same with tick marks and labels at the top: the title moves up
            a.tick_params(axis="x", labelbottom=False, top=True, labeltop=True)
        return fig

    # the offset is only known after a draw
    assert len(_fix_titles(make())) == (2 if case in ("offset", "hidden") else 1)
    if case != "offset":
        got, ref = _render(make()), _savefig_bytes(make())
        _same_png(got["png"], ref["png"])
        assert got["svg"] == ref["svg"]
        return
    # an offset text under a fixed title: drawn again with matplotlib's placement, the title above the offset
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = make()
    draws = []
    fig.draw = lambda r, _d=fig.draw: (draws.append(type(r).__name__), _d(r))[1]
    _render(fig)
    assert draws[:2] == ["RendererAgg", "RendererAgg"] and len(draws) == 3  # PNG, PNG again, SVG
    ax = fig.axes[0]
    r = FigureCanvasAgg(fig).get_renderer()
    assert ax.yaxis.offsetText.get_text()
    assert ax._left_title.get_window_extent(r).y0 >= ax.yaxis.offsetText.get_window_extent(r).y1 - 1e-9


def test_renderer_parallel_matches_serial_and_failures_fail_the_step():
    from matplotlib.figure import Figure

    from flexarm.report.runner import _collect_images, _render, _Renderer
    from flexarm.report.step import StepRecord

    fig = Figure(figsize=(3, 2))
    fig.subplots().plot([0, 1, 4], [1, 0, 2])
    serial = _render(fig)
    r = _Renderer(parallel=True)
    try:
        par = r.submit(fig).result()
        assert par["png"] == serial["png"] and par["svg"] == serial["svg"]
        # a figure that cannot be drawn: the step that owns it is marked failed with the reason
        bad = Figure()
        bad.subplots().plot([0, 1], [0, 1])
        bad.savefig = None  # noqa: B010 -- not callable: drawing fails in whichever process draws it
        rec = StepRecord("x", "x")
        rec.status, rec.images = "ok", {"f": {"future": _Renderer(parallel=False).submit(bad), "caption": ""}}
        _collect_images(rec)
        assert rec.status == "failed" and "rendering figure 'f' failed" in rec.error and rec.images == {}
    finally:
        r.close()


def test_fix_titles_leaves_titles_to_matplotlib_without_its_attributes():
    from matplotlib.figure import Figure

    from flexarm.report.runner import _fix_titles

    fig = Figure()
    ax = fig.subplots()
    ax.set_title("t")
    fig._align_label_groups = {}  # a matplotlib that keeps these elsewhere
    assert _fix_titles(fig) == [] and ax._autotitlepos


def test_matplotlib_imported_without_set_docs_draws_the_same_bytes():
    """The report command imports matplotlib with the ``set`` docstrings left without property lists, nothing else."""
    import subprocess
    import sys

    code = """
import io, sys
from flexarm.report.runner import import_matplotlib_without_set_docs as imp
patch = sys.argv[1] == "1"
if patch:
    assert imp() is True
import matplotlib.artist, matplotlib.lines
from matplotlib.figure import Figure
assert imp() is False  # matplotlib is imported now: nothing is done
assert matplotlib.artist.kwdoc(matplotlib.lines.Line2D).startswith("Properties:")  # the function is restored
doc = matplotlib.lines.Line2D.set.__doc__
assert ("    linewidth: float" in doc) is (not patch), doc[-300:]
fig = Figure(figsize=(3, 2), layout="constrained")
ax = fig.add_subplot()
ax.plot([1, 2, 3], [1, 4, 9], label=r"$\\hat{s}^2$")
ax.set_yscale("log")
ax.legend()
ax.set_title("a title")
buf = io.BytesIO()
fig.savefig(buf, format="png", dpi=60)
sys.stdout.buffer.write(buf.getvalue())
"""
    out = [subprocess.run([sys.executable, "-c", code, flag], capture_output=True, check=True).stdout
           for flag in ("1", "0")]
    assert out[0][:8] == b"\x89PNG\r\n\x1a\n"
    assert out[0] == out[1]


def test_report_process_tunes_the_collector_and_gives_it_back():
    import gc

    from flexarm.report.runner import REPORT_GC_THRESHOLDS, report_process

    before, frozen = gc.get_threshold(), gc.get_freeze_count()
    with report_process():
        assert gc.get_threshold() == REPORT_GC_THRESHOLDS
        assert gc.get_freeze_count() > frozen  # the objects made before it are out of the collector's passes
    assert gc.get_threshold() == before and gc.get_freeze_count() == 0
    with pytest.raises(ZeroDivisionError), report_process():
        1 / 0  # noqa: B018 -- a failing report gives the collector back too
    assert gc.get_threshold() == before
