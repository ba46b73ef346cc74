"""The report page: one self-contained ``index.html`` (no network resources, no JavaScript).

Sections: summary; claims table (one row per claim, each linking to its
evidence); results and evidence step by step (figures with captions,
numbers, tables); beyond the paper (the ``--robustness`` steps: findings that
are not claims of the paper, with their own table); errata (every claim that
does not hold, with its numbers, plot and the command to rerun); arm
parameters and software versions; step timings and failures. Figures are embedded as base64 PNG; the PNG/SVG files
and CSV tables next to it are linked relatively.
"""

from __future__ import annotations

import base64
import html
import json
import math
import re

from .claims import AGREES, DISAGREES, DOES_NOT_HOLD, FINDING, HOLDS, NOT_APPLICABLE
from ..fileio import json_ready
from .step import SECTION_BEYOND

__all__ = ["render_html", "slug"]

#: rows of a table shown in the page (the CSV has all)
MAX_TABLE_ROWS = 40
#: rows shown of a CSV-only table (a long time series, ``Table(..., in_json=False)``): a preview
MAX_SERIES_ROWS = 8

_VERDICT_CLASS = {AGREES: "ok", HOLDS: "ok", DISAGREES: "bad", DOES_NOT_HOLD: "bad", NOT_APPLICABLE: "na",
                  FINDING: "info"}

_CSS = """
:root { --ok: #1a7f37; --bad: #c62828; --na: #6e7781; --warn: #9a6700; --info: #0550ae; --line: #d0d7de;
        --soft: #f6f8fa; }
* { box-sizing: border-box; }
body { font: 15px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; color: #1f2328; margin: 0; }
header, main, footer { max-width: 1180px; margin: 0 auto; padding: 0 1.2rem; }
header { padding-top: 1.2rem; border-bottom: 1px solid var(--line); }
h1 { font-size: 1.55rem; margin: 0 0 .3rem; }
h2 { font-size: 1.3rem; margin-top: 2.2rem; border-bottom: 1px solid var(--line); padding-bottom: .2rem; }
h3 { font-size: 1.1rem; margin-top: 1.8rem; }
nav a { margin-right: 1rem; }
a { color: #0969da; }
code, pre { font: 13px/1.4 ui-monospace, SFMono-Regular, Menlo, Consolas, monospace; }
pre { background: var(--soft); border: 1px solid var(--line); padding: .5rem .7rem; overflow-x: auto;
      white-space: pre-wrap; }
table { border-collapse: collapse; margin: .6rem 0 1rem; font-size: 13.5px; }
.wide { overflow-x: auto; max-width: 100%; }
td.struct { overflow-wrap: anywhere; font-size: 12.5px; }
th, td { border: 1px solid var(--line); padding: .25rem .5rem; text-align: left; vertical-align: top; }
th { background: var(--soft); }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
table.claims { width: 100%; table-layout: fixed; }
table.claims td { overflow-wrap: anywhere; } table.claims td.num { white-space: normal; }
table.claims td.text { font-size: 12.5px; } table.claims .badge { white-space: normal; }
.badge { display: inline-block; padding: .05rem .45rem; border-radius: .7rem; font-size: 12.5px; font-weight: 600;
         white-space: nowrap; border: 1px solid currentColor; }
.badge.ok { color: var(--ok); } .badge.bad { color: var(--bad); } .badge.na { color: var(--na); }
.badge.info { color: var(--info); }
section#beyond { border-top: 3px double var(--info); margin-top: 2.5rem; }
.box.info { border-left-color: var(--info); }
.badge.failed { color: var(--bad); } .badge.skipped { color: var(--warn); } .badge.okstep { color: var(--ok); }
.box { border: 1px solid var(--line); border-left: 4px solid var(--na); padding: .5rem .8rem; margin: .8rem 0;
       background: #fff; }
.box.bad { border-left-color: var(--bad); } .box.warn { border-left-color: var(--warn); }
.box.ok { border-left-color: var(--ok); }
figure { margin: 1rem 0; } figure img { max-width: 100%; height: auto; border: 1px solid var(--line); }
figcaption { font-size: 13.5px; color: #424a53; max-width: 60rem; }
.claimid { font: 12px ui-monospace, monospace; color: #57606a; display: block; }
.evidence { border-top: 1px dashed var(--line); padding: .4rem 0; }
.erratum { border: 1px solid var(--line); border-left: 4px solid var(--bad); padding: .3rem .9rem .6rem;
           margin: 1rem 0; }
.muted { color: #57606a; }
details summary { cursor: pointer; }
footer { margin-top: 3rem; padding-bottom: 2rem; color: #57606a; font-size: 13px; }
@media print { nav { display: none; } .erratum, figure { break-inside: avoid; } }
"""


def _e(x) -> str:
    return html.escape(str(x), quote=True)


def slug(text: str) -> str:
    """An HTML id fragment from a claim or step id (``table1.k=0.5.n=1`` -> ``table1-k-0_5-n-1``)."""
    s = text.replace("-inf", "minf").replace("-", "m").replace(".", "_").replace("=", "-")
    return re.sub(r"[^A-Za-z0-9_-]", "", s) or "x"


def _fmt(v, digits: int = 8) -> str:
    if v is None:
        return "&ndash;"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return _e(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "NaN"
        if math.isinf(v):
            return "&minus;&infin;" if v < 0 else "&infin;"
        if v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e7):
            return _e(f"{v:.{digits - 1}e}")
        return _e(f"{v:.{digits}g}")
    if isinstance(v, (list, tuple, dict)) or hasattr(v, "tolist"):  # numpy arrays/scalars as in results.json
        return f"<code>{_e(json.dumps(json_ready(v)))}</code>"
    return _e(v)


def _printed(v, decimals=None) -> str:
    """A printed value with its printed decimals (else its repr: flexarm.paper stores values as printed)."""
    if isinstance(v, float) and math.isfinite(v):
        return _e(f"{v:.{decimals}f}" if decimals is not None else repr(v))
    return _fmt(v)


def _sentence(text: str) -> str:
    text = str(text).strip()
    return text if not text or text.endswith((".", "!", "?", ")")) else text + "."


def _badge(verdict: str) -> str:
    return f'<span class="badge {_VERDICT_CLASS.get(verdict, "na")}">{_e(verdict)}</span>'


def _step_badge(status: str) -> str:
    cls = {"ok": "okstep", "failed": "failed", "skipped": "skipped"}.get(status, "na")
    return f'<span class="badge {cls}">{_e(status)}</span>'


def _diff(c) -> str:
    if c.difference is None:
        return "&ndash;"
    units = abs(c.difference) * 10.0 ** (c.decimals or 0)
    return f"{_fmt(c.difference, 3)}<br><span class='muted'>{units:.3g} u.l.d.</span>"


def _img(im: dict, alt: str) -> str:
    data = base64.b64encode(im["png"]).decode("ascii")
    return f'<img src="data:image/png;base64,{data}" alt="{_e(alt)}">'


def _num_class(v) -> str:
    """A number is right-aligned on one line; a structure (dict, list, text) wraps."""
    return "num" if isinstance(v, (int, float)) and not isinstance(v, bool) else "struct"


def _table_html(t, csv_path: str) -> str:
    head = "".join(f"<th>{_e(c)}</th>" for c in t.columns)
    body = []
    shown = MAX_TABLE_ROWS if t.in_json else MAX_SERIES_ROWS
    for r in t.rows[:shown]:
        cells = []
        for v in r:
            num = isinstance(v, (int, float)) and not isinstance(v, bool)
            cells.append(f"<td class='num'>{_fmt(v)}</td>" if num else f"<td>{_fmt(v)}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    more = ""
    if len(t.rows) > shown:
        more = f"<p class='muted'>First {shown} of {len(t.rows)} rows; all in <a href='{_e(csv_path)}'>" \
               f"{_e(csv_path)}</a>.</p>"
    cap = f"<p><strong>{_e(t.caption)}</strong> <a href='{_e(csv_path)}'>CSV</a></p>" if t.caption else \
        f"<p><a href='{_e(csv_path)}'>CSV</a></p>"
    return (f"{cap}<div class='wide'><table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"
            f"</div>{more}")


class _Page:
    def __init__(self, report):
        self.r = report
        self.claims = report.claims
        self.findings = report.findings
        self.slugs = {}
        used = set()
        for c in self.claims + self.findings:
            s, i = slug(c.id), 1
            while s in used:
                i += 1
                s = f"{slug(c.id)}-{i}"
            used.add(s)
            self.slugs[c.id] = s
        self.fig_no = {}
        for rec in report.records:
            for n in rec.images:
                self.fig_no[f"{rec.name}/{n}"] = len(self.fig_no) + 1
        self.images = {f"{rec.name}/{n}": im for rec in report.records for n, im in rec.images.items()}

    # -- sections -------------------------------------------------------------
    def header(self) -> str:
        r = self.r
        return f"""<header>
<h1>Liu &amp; Lin (2013), reproduced and audited</h1>
<p class="muted">&ldquo;Passivity-based integral control and stability analysis of a constrained single-link flexible
arm&rdquo;, Trans. CSME 37(3), 2013 &mdash; computed from the exact (infinite-dimensional) model by flexarm
{_e(r.software.get('flexarm', ''))} on {_e(r.created)} for the arm <strong>{_e(r.arm.name)}</strong>.</p>
<nav><a href="#summary">Summary</a><a href="#claims">Claims</a><a href="#results">Results</a>
<a href="#beyond">Beyond the paper</a><a href="#errata">Errata</a><a href="#environment">Arm &amp; software</a>
<a href="#timings">Timings</a></nav>
</header>"""

    def summary(self) -> str:
        r = self.r
        s = r.summary()
        v = s["verdicts"]
        parts = [f"{_badge(k)} {n}" for k, n in v.items() if n]
        out = ["<section id='summary'><h2>1. Summary</h2>"]
        out.append(f"<p>{s['claims']} claims of the paper were checked: {' &nbsp; '.join(parts) or 'none'}.</p>")
        out.append(f"<p>{s['steps']} steps, {s['steps_ok']} ok, {len(s['steps_failed'])} failed, "
                   f"{len(s['steps_skipped'])} skipped; total {s['seconds']:.2f} s. Rerun with "
                   f"<code>{_e(r.command)}</code>.</p>")
        if r.failed:
            items = "".join(f"<li><a href='#step-{slug(f.name)}'>{_e(f.name)}</a>: <code>{_e(f.error)}</code></li>"
                            for f in r.failed)
            out.append(f"<div class='box bad'><strong>Failed steps</strong> (their claims are missing from this "
                       f"report; the other steps' results are complete):<ul>{items}</ul></div>")
        if not r.arm.is_paper_arm:
            out.append("<div class='box warn'>This study is for an arm other than the paper's: printed values that "
                       "depend on the arm are marked <em>not applicable</em> and are not compared.</div>")
        if r.options.get("quick"):
            out.append("<div class='box warn'>Run with <code>--quick</code>: smaller grids and fewer modes "
                       "(the same claims and outputs).</div>")
        rob = r.robustness_info()
        if rob["requested"]:
            out.append(f"<div class='box info'><a href='#beyond'>Beyond the paper: robustness</a> &mdash; "
                       f"{len(self.findings)} findings (results of the exact model under implementation errors, not "
                       "claims of the paper: they have no verdict and are listed apart), plus the paper claims they "
                       "bear on, which are in the claims table.</div>")
        elif rob["steps"]:
            out.append("<div class='box'>The steps beyond the paper (robustness: "
                       f"{_e(', '.join(rob['steps']))}) were not run; add <code>--robustness</code>.</div>")
        cert = r.certified_info()
        if cert["requested"] or not cert["steps"]:
            note = cert.get("note") or f"certified steps: {', '.join(cert['steps'])}"
            out.append(f"<div class='box'>Certified results: {_e(note)}.</div>")
        errata = [c for c in self.claims if c.is_erratum]
        if errata:
            items = "".join(f"<li><a href='#erratum-{self.slugs[c.id]}'>{_e(c.statement)}</a> "
                            f"<span class='muted'>({_e(c.equation_or_figure)})</span></li>" for c in errata)
            out.append(f"<div class='box bad'><strong>{len(errata)} claims do not hold</strong> (see "
                       f"<a href='#errata'>Errata</a>):<ul>{items}</ul></div>")
        out.append("<p class='muted'>How to read the verdicts: <em>agrees within printed precision</em> &mdash; the "
                   "computed value rounds to the printed digits (|difference| &le; half a unit of the last printed "
                   "digit, u.l.d.); <em>disagrees</em> &mdash; it does not, or the exact model has no such value; "
                   "<em>holds</em> / <em>does not hold</em> &mdash; a qualitative claim, with its evidence; "
                   "<em>not applicable</em> &mdash; a printed value for the paper's arm, not compared for another "
                   "arm" + ("; <em>finding</em> (beyond the paper only) &mdash; a result of the exact model that is "
                            "not a claim of the paper: no printed value, no verdict" if self.findings else "")
                   + ".</p>")
        if self.fig_no:
            items = "".join(f"<li><a href='#fig-{slug(k.replace('/', '-'))}'>Figure {n}</a>: "
                            f"{_e(self.images[k]['caption'])}</li>" for k, n in self.fig_no.items())
            out.append(f"<details><summary>Figures ({len(self.fig_no)})</summary><ol class='muted'>{items}</ol>"
                       "</details>")
        out.append("</section>")
        return "\n".join(out)

    def claims_table(self) -> str:
        rows = []
        for i, c in enumerate(self.claims, 1):
            sl = self.slugs[c.id]
            if isinstance(c.computed_value, str):
                comp = f"<td class='text'>{_e(c.computed_value)}</td>"
            else:
                comp = f"<td class='num'>{_fmt(c.computed_value)}</td>"
            rows.append(
                f"<tr class='claim' id='claim-{sl}' data-claim-id='{_e(c.id)}'><td class='num'>{i}</td>"
                f"<td><span class='claimid'>{_e(c.id)} &middot; {_e(c.equation_or_figure)}</span>{_e(c.statement)}</td>"
                f"<td class='{'text' if isinstance(c.paper_value, str) else 'num'}'>"
                f"{_printed(c.paper_value, c.decimals)}</td>{comp}<td>{_badge(c.verdict)}</td>"
                f"<td class='num'>{_diff(c)}</td>"
                f"<td><a href='#evidence-{sl}'>evidence</a></td></tr>")
        return ("<section id='claims'><h2>2. Claims</h2>"
                "<p>Every claim of the paper that this report checks, in the order of the study. The difference is "
                "computed &minus; printed, with its size in units of the last printed digit (u.l.d.).</p>"
                "<table class='claims'><colgroup><col style='width:3.5%'><col style='width:37%'><col style='width:8%'>"
                "<col style='width:19%'><col style='width:13%'><col style='width:11%'><col style='width:8.5%'>"
                "</colgroup><thead><tr><th>#</th><th>claim (id &middot; where)</th><th>printed</th>"
                "<th>computed</th><th>verdict</th><th>difference</th><th></th></tr></thead><tbody>"
                + "\n".join(rows) + "</tbody></table></section>")

    def figure(self, key: str, anchor: bool = True) -> str:
        im = self.images[key]
        n = self.fig_no[key]
        step, name = key.split("/")
        fid = f" id='fig-{slug(step + '-' + name)}'" if anchor else ""
        return (f"<figure{fid}>{_img(im, f'Figure {n}: ' + im['caption'])}<figcaption><strong>Figure {n}.</strong> "
                f"{_e(im['caption'])} <a href='figures/{_e(step)}-{_e(name)}.png'>PNG</a> "
                f"<a href='figures/{_e(step)}-{_e(name)}.svg'>SVG</a></figcaption></figure>")

    def results(self) -> str:
        out = ["<section id='results'><h2>3. Results and evidence</h2>"]
        for i, rec in enumerate((r for r in self.r.records if r.section != SECTION_BEYOND), 1):
            out.append(self.step_section(rec, f"3.{i}"))
        out.append("</section>")
        return "\n".join(out)

    def beyond(self) -> str:
        recs = [r for r in self.r.records if r.section == SECTION_BEYOND]
        out = ["<section id='beyond'><h2>4. Beyond the paper: robustness</h2>"]
        if not recs:
            out.append("<p class='muted'>This study has no steps beyond the paper.</p></section>")
            return "\n".join(out)
        if all(r.status == "skipped" for r in recs):
            names = ", ".join(f"<code id='step-{slug(r.name)}'>{_e(r.name)}</code>" for r in recs)
            out.append(f"<div class='box'>Not run: the steps {names} run only with "
                       "<code>flexarm reproduce --robustness</code> (the exact closed loop under a hub-inertia "
                       "estimate error, a loop delay, structural damping and sensor gain errors; a Monte-Carlo "
                       "failure probability).</div></section>")
            return "\n".join(out)
        out.append("<p>What the paper does not study: the exact closed loop of Eq. (28) under the implementation "
                   "errors a real controller has &mdash; an estimate I&#770;<sub>h</sub> &ne; I<sub>h</sub> in the "
                   "acceleration feedback &tau; = I&#770;<sub>h</sub> &theta;&#776; + u, a loop delay, force and "
                   "shear sensor gain errors &mdash; with and without structural (Kelvin&ndash;Voigt) damping, "
                   "computed over all modes (<code>flexarm.control.robust</code>, <code>flexarm.study</code>; "
                   "derivations in "
                   "docs/robustness.md). These are <strong>findings, not claims of the paper</strong>: they have no "
                   "printed value and no verdict. Where one bears on a claim of the paper, that claim is in the "
                   "<a href='#claims'>claims table</a> with its verdict.</p>")
        if self.findings:
            rows = []
            for i, c in enumerate(self.findings, 1):
                sl = self.slugs[c.id]
                rows.append(f"<tr class='finding' id='finding-{sl}' data-finding-id='{_e(c.id)}'>"
                            f"<td class='num'>{i}</td><td><span class='claimid'>{_e(c.id)}</span>{_e(c.statement)}"
                            f"</td><td class='text'>{_e(c.computed_value)}</td>"
                            f"<td><a href='#evidence-{sl}'>evidence</a></td></tr>")
            out.append("<table class='claims findings'><colgroup><col style='width:3.5%'><col style='width:30%'>"
                       "<col style='width:58%'><col style='width:8.5%'></colgroup><thead><tr><th>#</th>"
                       "<th>finding (id)</th><th>result</th><th></th></tr></thead><tbody>" + "\n".join(rows)
                       + "</tbody></table>")
        for i, rec in enumerate(recs, 1):
            out.append(self.step_section(rec, f"4.{i}"))
        out.append("</section>")
        return "\n".join(out)

    def step_section(self, rec, number: str) -> str:
        out = []
        out.append(f"<section class='step' id='step-{slug(rec.name)}'><h3>{number} {_e(rec.title)}</h3>")
        out.append(f"<p class='muted'>step <code>{_e(rec.name)}</code> {_step_badge(rec.status)} "
                   f"{rec.seconds:.2f} s</p>")
        if rec.status == "failed":
            out.append(f"<div class='box bad'><strong>This step failed</strong>: <code>{_e(rec.error)}</code>. "
                       f"Its results and claims are missing; see <a href='#timings'>the traceback</a>.</div>")
        elif rec.status == "skipped":
            out.append(f"<div class='box warn'>Skipped: {_e(rec.note)}.</div>")
        res = rec.result
        if res is None:
            out.append("</section>")
            return "\n".join(out)
        if res.summary:
            out.append(f"<p>{_e(res.summary)}</p>")
        for n in rec.images:
            out.append(self.figure(f"{rec.name}/{n}"))
        if res.numbers:
            cells = "".join(f"<tr><td><code>{_e(k)}</code></td><td class='{_num_class(v)}'>{_fmt(v, 12)}</td>"
                            "</tr>" for k, v in res.numbers.items())
            out.append(f"<details><summary>Numbers ({len(res.numbers)})</summary><table><tbody>{cells}"
                       "</tbody></table></details>")
        for n, t in res.tables.items():
            out.append(_table_html(t, f"tables/{rec.name}-{n}.csv"))
        claims = [c for c in res.claims if not c.is_finding]
        findings = [c for c in res.claims if c.is_finding]
        if findings:
            out.append(f"<h4>Findings of this step ({len(findings)})</h4>")
            for c in findings:
                out.append(self.evidence(c))
        if claims:
            out.append(f"<h4>Claims of the paper checked in this step ({len(claims)})</h4>")
            for c in claims:
                out.append(self.evidence(c))
        if rec.warnings:
            items = "".join(f"<li><code>{_e(w)}</code></li>" for w in rec.warnings)
            out.append(f"<div class='box warn'>Warnings raised in this step:<ul>{items}</ul></div>")
        out.append("</section>")
        return "\n".join(out)

    def evidence(self, c) -> str:
        sl = self.slugs[c.id]
        ev = c.evidence
        fig = ev.get("figure")
        figref = f" See <a href='#fig-{slug(fig.replace('/', '-'))}'>Figure {self.fig_no[fig]}</a>." \
            if fig in self.fig_no else ""
        cmd = f"<br><span class='muted'>rerun:</span> <code>{_e(ev['command'])}</code>" if ev.get("command") else ""
        err = f" <a href='#erratum-{sl}'>erratum</a>" if c.is_erratum else ""
        row = f"finding-{sl}" if c.is_finding else f"claim-{sl}"
        result = f"<br>{_e(_sentence(c.computed_value))}" if c.is_finding else ""
        return (f"<div class='evidence' id='evidence-{sl}'>{_badge(c.verdict)} <strong>{_e(c.statement)}</strong> "
                f"<span class='muted'>({_e(c.equation_or_figure)}; <a href='#{row}'>{_e(c.id)}</a>{err})"
                f"</span>{result}<br>{_e(_sentence(ev.get('summary', '')))}{figref}{cmd}</div>")

    def errata(self) -> str:
        errata = [c for c in self.claims if c.is_erratum]
        out = ["<section id='errata'><h2>5. Errata</h2>"]
        if not errata:
            out.append("<p>Every checked claim holds.</p></section>")
            return "\n".join(out)
        out.append(f"<p>{len(errata)} claims of the paper do not hold against the exact model. Each entry gives the "
                   "printed and the computed value, the evidence and the command that shows it.</p>")
        shown = set()
        for c in errata:
            sl = self.slugs[c.id]
            comp = _e(c.computed_value) if isinstance(c.computed_value, str) else _fmt(c.computed_value, 10)
            out.append(f"<article class='erratum' id='erratum-{sl}'><h3>{_e(c.statement)}</h3>"
                       f"<p class='muted'>{_e(c.equation_or_figure)} &middot; <code>{_e(c.id)}</code> &middot; "
                       f"<a href='#claim-{sl}'>claims table</a> &middot; <a href='#evidence-{sl}'>evidence</a></p>"
                       f"<table><tbody><tr><th>printed</th><td>{_printed(c.paper_value, c.decimals)}</td></tr>"
                       f"<tr><th>computed</th><td>{comp}</td></tr>"
                       f"<tr><th>difference</th><td>{_diff(c)}</td></tr>"
                       f"<tr><th>verdict</th><td>{_badge(c.verdict)}</td></tr></tbody></table>"
                       f"<p>{_e(_sentence(c.evidence.get('summary', '')))}</p>")
            if c.evidence.get("command"):
                out.append(f"<p>Rerun:</p><pre><code>{_e(c.evidence['command'])}</code></pre>")
            fig = c.evidence.get("figure")
            if fig in self.images:
                if fig in shown:
                    out.append(f"<p>Plot: <a href='#fig-{slug(fig.replace('/', '-'))}'>Figure {self.fig_no[fig]}"
                               "</a> (shown above).</p>")
                else:
                    out.append(self.figure(fig, anchor=False))
                    shown.add(fig)
            out.append("</article>")
        out.append("</section>")
        return "\n".join(out)

    def environment(self) -> str:
        r = self.r
        a = r.arm
        arm_rows = [("name", a.name, ""), ("rho", a.rho, "kg/m"), ("length l", a.length, "m"), ("EI", a.EI, "N m^2"),
                    ("hub inertia I_h", a.hub_inertia, "kg m^2"), ("epsilon = I_h/(rho l^3)", a.epsilon, "-"),
                    ("T = sqrt(rho l^4/EI)", a.T, "s"), ("the paper's arm", a.is_paper_arm, "")]
        arm_html = "".join(f"<tr><th>{_e(k)}</th><td class='num'>{_fmt(v, 10)}</td><td>{_e(u)}</td></tr>"
                           for k, v, u in arm_rows)
        sw = "".join(f"<tr><th>{_e(k)}</th><td>{_e(v)}</td></tr>" for k, v in r.software.items())
        opts = "".join(f"<tr><th>{_e(k)}</th><td>{_fmt(v)}</td></tr>" for k, v in r.options.items()
                       if k not in ("certified_steps", "robustness_steps"))
        return (f"<section id='environment'><h2>6. Arm parameters and software</h2><div style='display:flex;"
                f"gap:2rem;flex-wrap:wrap'><div><h3>Arm</h3><table><tbody>{arm_html}</tbody></table></div>"
                f"<div><h3>Software</h3><table><tbody>{sw}</tbody></table></div>"
                f"<div><h3>Run</h3><table><tbody><tr><th>command</th><td><code>{_e(r.command)}</code></td></tr>"
                f"<tr><th>created (UTC)</th><td>{_e(r.created)}</td></tr>{opts}</tbody></table></div></div>"
                "</section>")

    def timings(self) -> str:
        rows = []
        for rec in self.r.records:
            note = _e(rec.error or rec.note or "")
            nw = f"{len(rec.warnings)}" if rec.warnings else ""
            rows.append(f"<tr><td><a href='#step-{slug(rec.name)}'>{_e(rec.name)}</a></td><td>{_e(rec.title)}</td>"
                        f"<td>{_step_badge(rec.status)}</td><td class='num'>{rec.seconds:.3f}</td>"
                        f"<td class='num'>{nw}</td><td>{note}</td></tr>")
        out = [f"<section id='timings'><h2>7. Steps: timings and failures</h2><table><thead><tr><th>step</th>"
               f"<th>title</th><th>status</th><th>seconds</th><th>warnings</th><th>error / note</th></tr></thead>"
               f"<tbody>{''.join(rows)}</tbody><tfoot><tr><th colspan='3'>total</th>"
               f"<td class='num'>{self.r.seconds:.3f}</td><td colspan='2'></td></tr></tfoot></table>"]
        for rec in self.r.failed:
            out.append(f"<div class='box bad' id='failure-{slug(rec.name)}'><strong>{_e(rec.name)} failed</strong>: "
                       f"<code>{_e(rec.error)}</code><details><summary>traceback</summary><pre>"
                       f"{_e(rec.traceback or '')}</pre></details></div>")
        out.append("</section>")
        return "\n".join(out)


def render_html(report) -> str:
    """The whole page for a :class:`flexarm.report.Report`."""
    p = _Page(report)
    body = "\n".join([p.header(), "<main>", p.summary(), p.claims_table(), p.results(), p.beyond(), p.errata(),
                      p.environment(), p.timings(), "</main>"])
    return (f"<!DOCTYPE html>\n<html lang='en'>\n<head>\n<meta charset='utf-8'>\n"
            f"<meta name='viewport' content='width=device-width, initial-scale=1'>\n"
            f"<title>flexarm report: Liu &amp; Lin (2013) reproduced ({_e(report.arm.name)})</title>\n"
            f"<link rel='icon' href='data:,'>\n<style>{_CSS}</style>\n</head>\n<body>\n{body}\n"
            f"<footer>Generated by <code>{_e(report.command)}</code> (flexarm "
            f"{_e(report.software.get('flexarm', ''))}). Machine-readable: <a href='results.json'>results.json</a>."
            f"</footer>\n</body>\n</html>\n")
