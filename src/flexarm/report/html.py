"""The report page: one self-contained ``index.html`` (no network resources, no JavaScript), from Jinja2 templates.

The page's structure is HTML in ``flexarm/report/templates/`` (``report.html.j2``, its macros in
``macros.html.j2`` and the style in ``report.css``, shipped as package data); this module only
passes data to it: :func:`page_data` turns a :class:`~flexarm.report.runner.Report` into plain dicts,
lists and strings, and the template lays them out, escaping everything (autoescape on). Its
filters are ``math`` (flexarm's ASCII notation as MathML, :mod:`flexarm.report.mathml`), ``text``
(the same in Unicode, for tooltips) and ``num`` (a number, short).

The page is data-driven: a part per section (``"paper"``, ``"beyond the paper"``), a group per
heading that steps name (``STEPS.add(..., group=...)``), in the order of their first step; each
group shows its claims (one line each, the evidence in ``<details>``; a step's
:class:`~flexarm.report.step.ClaimGrid` as a grid), then its steps (summary, figures, tables).
Then the errata (one line each, linking to their claim and figure), a glossary, the arm and the
software, the timings. Figures are embedded once, as base64 PNG; the PNG/SVG files and CSV tables
next to the page are linked relatively.
"""

from __future__ import annotations

import base64
import json
import math
import re
import struct

from ..display import format_value
from ..fileio import json_ready
from .claims import AGREES, DISAGREES, DOES_NOT_HOLD, FINDING, HOLDS, NOT_APPLICABLE
from .mathml import column_html, to_html, to_text
from .step import SECTION_BEYOND, SECTION_PAPER

__all__ = ["MAX_SERIES_ROWS", "MAX_TABLE_ROWS", "page_data", "render_html", "slug"]

#: rows of a table shown in the page (the CSV has all)
MAX_TABLE_ROWS = 40
#: rows shown of a CSV-only table (a long time series, ``Table(..., in_json=False)``): a preview
MAX_SERIES_ROWS = 8
#: a figure at least this wide (PNG pixels) takes the page's width; narrower ones go two per row
WIDE_FIGURE_PX = 1100

#: verdict -> (css class, the short label of a badge)
VERDICT_STYLE = {AGREES: ("ok", "agrees"), HOLDS: ("ok", "holds"), DISAGREES: ("bad", "disagrees"),
                 DOES_NOT_HOLD: ("bad", "does not hold"), NOT_APPLICABLE: ("na", "n/a"), FINDING: ("info", "finding")}
_PARTS = {SECTION_PAPER: "results", SECTION_BEYOND: "beyond"}

_ENV = None


def _environment():
    global _ENV
    if _ENV is None:
        import jinja2
        from markupsafe import Markup

        env = jinja2.Environment(loader=jinja2.PackageLoader("flexarm.report", "templates"), autoescape=True,
                                 undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True)
        env.filters["math"] = lambda text: Markup(to_html(text))
        env.filters["column"] = lambda text: Markup(column_html(text))
        env.filters["text"] = to_text
        env.filters["num"] = format_value
        _ENV = env
    return _ENV


def load_templates() -> None:
    """Compile the page's templates now (about 0.1 s), so that :func:`render_html` only renders them."""
    env = _environment()
    for name in env.list_templates(extensions=["j2"]):
        env.get_template(name)


def slug(text: str) -> str:
    """An HTML id fragment from a claim or step id (``table1.k=0.5.n=1`` -> ``table1-k-0_5-n-1``)."""
    s = text.replace("-inf", "minf").replace("-", "m").replace(".", "_").replace("=", "-")
    return re.sub(r"[^A-Za-z0-9_-]", "", s) or "x"


def _png_size(png: bytes) -> tuple:
    """(width, height) from a PNG's IHDR chunk."""
    if png[:8] != b"\x89PNG\r\n\x1a\n":
        return 0, 0
    return struct.unpack(">II", png[16:24])


def _printed(v, decimals=None) -> str:
    """A printed value with its printed decimals (else its repr: flexarm.paper stores values as printed)."""
    if isinstance(v, float) and math.isfinite(v):
        return f"{v:.{decimals}f}" if decimals is not None else repr(v)
    return format_value(v)


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _cell(v) -> dict:
    """A table cell: its text and whether it is a number (right-aligned) or text (wraps)."""
    if _is_number(v):
        return {"text": format_value(v), "num": True}
    if isinstance(v, (list, tuple, dict)) or hasattr(v, "tolist"):
        return {"text": json.dumps(json_ready(v)), "num": False}
    return {"text": format_value(v), "num": False}


#: the longest text of one number in the page (a nested list or dict); results.json has all of it
MAX_NUMBER_CHARS = 300


def _number(v) -> dict:
    """One entry of a step's numbers: a scalar as text, a structure as JSON (cut at MAX_NUMBER_CHARS)."""
    if _is_number(v) or isinstance(v, (str, bool)) or v is None:
        return {"text": format_value(v, 12), "num": _is_number(v), "cut": False}
    text = json.dumps(json_ready(v))
    return {"text": text[:MAX_NUMBER_CHARS] + (" ..." if len(text) > MAX_NUMBER_CHARS else ""), "num": False,
            "cut": len(text) > MAX_NUMBER_CHARS}


class _Page:
    """Collects the page's data: anchors, figure numbers in page order, the claims by id."""

    def __init__(self, report):
        self.r = report
        self.slugs = {}
        used = set()
        for c in report.claims + report.findings:
            s, i = slug(c.id), 1
            while s in used:
                i += 1
                s = f"{slug(c.id)}-{i}"
            used.add(s)
            self.slugs[c.id] = s
        self.groups = self._groups()
        self.fig_no = {}
        for part in self.groups.values():
            for g in part:
                for rec in g["records"]:
                    for n in rec.images:
                        self.fig_no[f"{rec.name}/{n}"] = len(self.fig_no) + 1
        self.images = {f"{rec.name}/{n}": im for rec in report.records for n, im in rec.images.items()}
        self.in_grid = {cid for rec in report.records if rec.result is not None
                        for grid in rec.result.grids.values() for cid in grid.cells.values()}

    def _groups(self) -> dict:
        parts = {SECTION_PAPER: [], SECTION_BEYOND: []}
        for rec in self.r.records:
            groups = parts.setdefault(rec.section, [])
            for g in groups:
                if g["title"] == rec.group:
                    g["records"].append(rec)
                    break
            else:
                groups.append({"title": rec.group, "records": [rec]})
        return parts

    # -- pieces ---------------------------------------------------------------
    def verdict(self, v: str) -> dict:
        cls, short = VERDICT_STYLE.get(v, ("na", v))
        return {"verdict": v, "cls": cls, "short": short}

    def figure_ref(self, key) -> dict | None:
        if key not in self.fig_no:
            return None
        return {"anchor": "fig-" + key.replace("/", "-"), "number": self.fig_no[key]}

    def claim(self, c) -> dict:
        ev = c.evidence
        units = None if c.difference is None else abs(c.difference) * 10.0 ** (c.decimals or 0)
        computed_num = _is_number(c.computed_value)
        return {
            "id": c.id, "anchor": self.slugs[c.id], "statement": c.statement, "where": c.equation_or_figure,
            "printed": "" if c.is_finding else _printed(c.paper_value, c.decimals),
            "printed_num": _is_number(c.paper_value),
            "computed": format_value(c.computed_value, 8) if computed_num else str(c.computed_value),
            "computed_full": format_value(c.computed_value, 12) if computed_num else str(c.computed_value),
            "computed_num": computed_num,
            "verdict": self.verdict(c.verdict),
            "difference": None if c.difference is None else format_value(c.difference, 3),
            "uld": None if units is None else f"{units:.2g} u.l.d.",
            "tolerance": None if c.tolerance is None or c.difference is None else format_value(c.tolerance, 3),
            "summary": str(ev.get("summary", "")), "command": ev.get("command"),
            "figure": self.figure_ref(ev.get("figure")), "erratum": c.is_erratum, "finding": c.is_finding,
        }

    def grid(self, grid, claims: dict) -> dict:
        rows = []
        for r in grid.rows:
            cells = []
            for col in grid.cols:
                cid = grid.cells.get((r, col))
                c = claims.get(cid)
                if c is None:
                    cells.append(None)
                    continue
                d = self.claim(c)
                d["short"] = (f"{c.computed_value:.{(c.decimals or 0) + 1}f}" if _is_number(c.computed_value)
                              else "no real root")
                d["title"] = to_text(f"{c.statement}: printed {d['printed']}, computed "
                                     f"{d['computed_full']}" + (f", difference {d['difference']} ({d['uld']})"
                                                                if d["difference"] else "")
                                     + f"; {c.verdict}. {d['summary']}")
                cells.append(d)
            rows.append({"label": r, "cells": cells})
        return {"caption": grid.caption, "row_label": grid.row_label, "col_label": grid.col_label,
                "cols": list(grid.cols), "rows": rows, "count": len(grid.cells)}

    def table(self, rec, name, t) -> dict:
        shown = MAX_TABLE_ROWS if t.in_json else MAX_SERIES_ROWS
        return {"caption": t.caption or name, "csv": f"tables/{rec.name}-{name}.csv", "columns": t.columns,
                "rows": [[_cell(v) for v in r] for r in t.rows[:shown]], "shown": min(shown, len(t.rows)),
                "total": len(t.rows), "series": not t.in_json}

    def figure(self, key) -> dict:
        im = self.images[key]
        step, name = key.split("/")
        w, h = _png_size(im["png"])
        return {"anchor": f"fig-{step}-{name}", "number": self.fig_no[key], "caption": im["caption"],
                "data": base64.b64encode(im["png"]).decode("ascii"), "width": w, "height": h,
                "wide": w >= WIDE_FIGURE_PX, "png": f"figures/{step}-{name}.png",
                "svg": f"figures/{step}-{name}.svg" if "svg" in im else None}

    def step(self, rec, number: str) -> dict:
        res = rec.result
        out = {"name": rec.name, "anchor": "step-" + slug(rec.name), "number": number, "title": rec.title,
               "status": rec.status, "seconds": rec.seconds, "error": rec.error, "note": rec.note,
               "warnings": list(rec.warnings), "summary": "", "figures": [], "tables": [], "numbers": [],
               "side": False}
        if res is None:
            return out
        out["summary"] = res.summary
        out["figures"] = [self.figure(f"{rec.name}/{n}") for n in rec.images]
        # a step with one figure of half the page's width shows it beside its text
        out["side"] = len(out["figures"]) == 1 and not out["figures"][0]["wide"]
        out["tables"] = [self.table(rec, n, t) for n, t in res.tables.items()]
        out["numbers"] = [{"key": k, **_number(v)} for k, v in res.numbers.items()]
        return out

    def group(self, g, number: int, part: str) -> dict:
        recs = g["records"]
        claims, findings, grids = [], [], []
        for rec in recs:
            if rec.result is None:
                continue
            by_id = {c.id: c for c in rec.result.claims}
            grids += [self.grid(grid, by_id) for grid in rec.result.grids.values()]
            for c in rec.result.claims:
                if c.is_finding:
                    findings.append(self.claim(c))
                elif c.id not in self.in_grid:
                    claims.append(self.claim(c))
        ran = [r for r in recs if r.status != "skipped"]
        return {"title": g["title"], "anchor": "group-" + re.sub(r"[^a-z0-9]+", "-", g["title"].lower()).strip("-"),
                "number": number, "part": part, "claims": claims, "findings": findings, "grids": grids,
                "steps": [self.step(rec, f"{number}.{i}") for i, rec in enumerate(recs, 1)],
                "skipped": [{"name": r.name, "anchor": "step-" + slug(r.name), "note": r.note} for r in recs
                            if r.status == "skipped"],
                "all_skipped": not ran,
                "claim_count": len(claims) + sum(gr["count"] for gr in grids)}

    # -- the page -------------------------------------------------------------
    def data(self) -> dict:
        r = self.r
        s = r.summary()
        number = 1
        parts = []
        for section, groups in self.groups.items():
            if not groups:
                continue
            gs = []
            for g in groups:
                number += 1
                gs.append(self.group(g, number, section))
            parts.append({"id": _PARTS.get(section, slug(section)), "section": section, "groups": gs,
                          "ran": any(not g["all_skipped"] for g in gs)})
        errata = []
        for c in r.claims:
            if c.is_erratum:
                d = self.claim(c)
                errata.append(d)
        summary_errata = self._summary_errata(parts)
        rob = r.robustness_info()
        cert = r.certified_info()
        notes = []
        if not r.arm.is_paper_arm:
            notes.append({"cls": "warn", "text": "This study is for an arm other than the paper's: printed values "
                                                 "that depend on the arm are marked not applicable and are not "
                                                 "compared; dimensionless results are still compared."})
        if r.options.get("quick"):
            notes.append({"cls": "warn", "text": "Run with --quick: smaller grids and fewer modes (the same claims; "
                                                 "the figures as PNG only)."})
        if cert["steps"] and not cert["requested"]:
            notes.append({"cls": "", "text": "The interval-arithmetic step (" + ", ".join(cert["steps"])
                                             + ") was not run; add --certified."})
        elif cert["requested"] and cert["steps"]:
            notes.append({"cls": "ok", "text": "With --certified: the Table 1 roots, c_j, k_j* and 2 - sqrt 2 are "
                                               "also enclosed rigorously in interval arithmetic (step "
                                               + ", ".join(cert["steps"]) + ")."})
        elif cert.get("note"):
            notes.append({"cls": "", "text": cert["note"][0].upper() + cert["note"][1:] + "."})
        if rob["steps"] and not rob["requested"]:
            notes.append({"cls": "", "text": "The steps beyond the paper (robustness: " + ", ".join(rob["steps"])
                                             + ") were not run; add --robustness."})
        verdicts = [{**self.verdict(v), "count": n} for v, n in s["verdicts"].items() if n or v != NOT_APPLICABLE]
        return {
            "title": "Liu & Lin (2013), reproduced and audited",
            "paper": "Passivity-based integral control and stability analysis of a constrained single-link flexible "
                     "arm",
            "journal": "Trans. CSME 37(3), 2013",
            "flexarm": r.software.get("flexarm", ""), "created": r.created, "arm_name": r.arm.name,
            "command": r.command, "summary": s, "verdicts": verdicts, "notes": notes,
            "figure_formats": "PNG and SVG" if any("svg" in im for im in self.images.values()) else "PNG",
            "failed": [{"name": f.name, "anchor": "step-" + slug(f.name), "error": f.error} for f in r.failed],
            "skipped": [{"name": x.name, "anchor": "step-" + slug(x.name), "note": x.note} for x in r.records
                        if x.status == "skipped"],
            "parts": parts, "errata": errata, "summary_errata": summary_errata,
            "figures": [{"anchor": ref["anchor"], "number": ref["number"], "caption": self.images[k]["caption"]}
                        for k in self.fig_no for ref in [self.figure_ref(k)]],
            "glossary_number": number + 2, "errata_number": number + 1,
            "environment_number": number + 3, "timings_number": number + 4,
            "arm": self._arm(), "software": [[k, str(v)] for k, v in r.software.items()],
            "run": [["command", r.command], ["created (UTC)", r.created]]
                   + [[k, format_value(v)] for k, v in r.options.items() if k not in ("certified_steps",
                                                                                       "robustness_steps")],
            "timings": [{"name": x.name, "anchor": "step-" + slug(x.name), "title": x.title, "status": x.status,
                         "seconds": x.seconds, "warnings": len(x.warnings), "note": x.error or x.note or ""}
                        for x in r.records],
            "slowest": sorted(((x.seconds, x.name) for x in r.records), reverse=True)[:3],
            "total_seconds": r.seconds,
            "failures": [{"name": f.name, "anchor": "failure-" + slug(f.name), "error": f.error,
                          "traceback": f.traceback or ""} for f in r.failed],
            "findings_count": len(r.findings),
        }

    def _summary_errata(self, parts) -> list:
        """Errata by group for the summary: one line per claim, one per grid (its failing cells together)."""
        out = []
        for part in parts:
            for g in part["groups"]:
                items = [{"text": c["statement"], "anchor": "erratum-" + c["anchor"]} for c in g["claims"]
                         if c["erratum"]]
                for gr in g["grids"]:
                    bad = [cell for row in gr["rows"] for cell in row["cells"] if cell and cell["erratum"]]
                    if bad:
                        where = sorted({row["label"] for row in gr["rows"] for cell in row["cells"]
                                        if cell and cell["erratum"]})
                        items.insert(0, {"text": f"{gr['caption']}: {len(bad)} of {gr['count']} entries (row "
                                                 f"{gr['row_label']} = {', '.join(where)})",
                                         "anchor": "erratum-" + bad[0]["anchor"]})
                if items:
                    out.append({"title": g["title"], "anchor": g["anchor"], "items": items})
        return out

    def _arm(self) -> list:
        a = self.r.arm
        return [["name", a.name, ""], ["rho", format_value(a.rho), "kg/m"], ["length l", format_value(a.length), "m"],
                ["EI", format_value(a.EI), "N m^2"], ["hub inertia I_h", format_value(a.hub_inertia), "kg m^2"],
                ["epsilon = I_h/(rho l^3)", format_value(a.epsilon, 10), ""],
                ["T = sqrt(rho l^4/EI)", format_value(a.T, 10), "s"],
                ["the paper's arm", "yes" if a.is_paper_arm else "no", ""]]


def page_data(report) -> dict:
    """The data the page template lays out (plain dicts, lists and strings): see ``templates/report.html.j2``."""
    return _Page(report).data()


def render_html(report) -> str:
    """The whole page for a :class:`flexarm.report.Report`."""
    return _environment().get_template("report.html.j2").render(page=page_data(report))
