r"""The result of a study: :class:`SweepResult` (the table, summary, failure probability, figures).

The table holds one row per computed point: ``point, chunk``, the parameters
(:data:`~flexarm.study.params.COLUMNS`) and the metrics (:data:`~flexarm.study.metrics.BASE_METRICS`
and the extra ones). The failure probability of a Monte-Carlo study (failure: stability degree <= 0)
comes with its Wilson score interval (:func:`wilson_interval`). Results are made by
:func:`flexarm.study.runner.run_study` and read back by :func:`flexarm.study.store.load_result`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..display import TableDisplay
from ..fileio import save_figure
from ..validation import InputError, check_count
from .figures import curve_figure, heatmap_figure, histogram_figure, stable_region_figure
from .metrics import ERROR_COLUMN, METRICS
from .params import COLUMNS, canonical_name
from .spec import StudySpec

__all__ = ["SweepResult", "wilson_interval"]


def wilson_interval(failures: int, n: int, confidence: float = 0.95) -> tuple[float, float, float]:
    """``(p, lo, hi)``: failure fraction and its Wilson score interval."""
    from scipy.stats import norm

    n = check_count("n", n)
    if not 0 <= failures <= n:
        raise InputError(f"failures must be in [0, n = {n}], got {failures!r}")
    z = float(norm.ppf(0.5 + confidence / 2.0))
    p = failures / n
    d = 1.0 + z * z / n
    c = (p + z * z / (2 * n)) / d
    w = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    lo = 0.0 if failures == 0 else max(0.0, c - w)  # exact ends (no rounding residue)
    hi = 1.0 if failures == n else min(1.0, c + w)
    return p, lo, hi


@dataclass
class SweepResult(TableDisplay):
    """A finished (or partial) study.

    Attributes
    ----------
    spec : StudySpec
    table : dict
        Columns ``point, chunk``, the parameters (:data:`~flexarm.study.params.COLUMNS`) and
        the metrics (:data:`~flexarm.study.metrics.BASE_METRICS` + extra), one row per computed point.
    failures : list of str
        Failed chunks (message names the failing point).
    out : Path or None
    info : dict
        Executor, timing (``elapsed_s``, ``points_per_s``), resumed chunks.
    spec_hash : str
    """

    spec: StudySpec
    table: dict
    failures: list
    out: Path | None
    info: dict
    spec_hash: str

    def _display_table(self):
        pts = self.points(limit=30)
        cols = list(pts[0]) if pts else ["point"]
        return str(self).splitlines()[0], cols, [[p[c] for c in cols] for p in pts]

    def __len__(self) -> int:
        return len(self.table["point"])

    @property
    def complete(self) -> bool:
        return not self.failures and len(self) == self.spec.n_points

    @property
    def failed_mask(self) -> np.ndarray:
        """True for the computed points whose evaluation failed (their reason is in the ``error`` column)."""
        err = self.table.get(ERROR_COLUMN)
        if err is None or len(err) == 0:
            return np.zeros(len(self), dtype=bool)
        return np.array([bool(e) for e in err], dtype=bool)

    @property
    def failed_points(self) -> list:
        """``[{"point", "error"}]`` for every point whose evaluation failed."""
        m = self.failed_mask
        return [{"point": int(p), "error": str(e)} for p, e in zip(self.table["point"][m], self.table[ERROR_COLUMN][m],
                                                                    strict=True)]

    def column(self, name) -> np.ndarray:
        if name not in self.table:
            name = canonical_name(name)
        return self.table[name]

    def failure_probability(self, confidence: float = 0.95) -> dict:
        """Fraction of points that are not stable, with the Wilson interval (Monte-Carlo estimate).

        Points whose evaluation failed are left out (``n`` counts the evaluated ones).
        """
        ok = ~self.failed_mask
        n = int(np.sum(ok))
        if n == 0:
            return {"n": 0}
        f = int(np.sum(~self.table["stable"].astype(bool)[ok]))
        p, lo, hi = wilson_interval(f, n, confidence)
        return {"n": n, "failures": f, "probability": p, "ci_low": lo, "ci_high": hi, "confidence": confidence,
                "method": "Wilson score interval", "failure": "stability degree <= 0 (not exponentially stable)"}

    def points(self, limit: int | None = None) -> list:
        """Rows as dicts with k, ki, the varied/fixed parameters and the main metrics (as ``flexarm closedloop``)."""
        names = ["k", "ki"] + [p for p in self.spec.varied + tuple(self.spec.fixed) if p not in ("k", "ki")]
        names = list(dict.fromkeys(names))
        mets = ["minimum_phase", "passive", "stability_degree", "stability_degree_per_s", "stable", "limited_by"]
        mets += [c for m in self.spec.metrics for c in METRICS[m].columns]
        n = len(self) if limit is None else min(limit, len(self))
        failed = self.failed_mask
        out = []
        for i in range(n):
            row = {"point": int(self.table["point"][i])}
            for k in names + mets:
                v = self.table[k][i]
                row[k] = v.item() if hasattr(v, "item") else v
            if failed[i]:
                row[ERROR_COLUMN] = str(self.table[ERROR_COLUMN][i])
            out.append(row)
        return out

    def _not_passive(self) -> dict:
        """Why points are not passive: G/s_hat is positive real only for k' <= 1/2 with no inertia error or delay."""
        t = self.table
        notp = ~np.asarray(t["passive"], dtype=bool)

        def count(col, test):
            return int(np.sum(notp & test(np.asarray(t[col], dtype=float)))) if col in t else 0

        return {"points": int(np.sum(notp)), "inertia_error": count("delta_inertia", lambda x: x != 0),
                "delay": count("delay", lambda x: x != 0), "k_eff_above_half": count("k_eff", lambda x: x > 0.5)}

    def summary(self, points_limit: int = 200) -> dict:
        ok = ~self.failed_mask
        sd = np.asarray(self.table["stability_degree"], dtype=float)[ok]
        fp = self.failed_points
        d = {"study": self.spec.describe(), "spec_hash": self.spec_hash, "kind": self.spec.kind,
             "n_points": self.spec.n_points, "n_done": len(self), "n_chunks": self.spec.n_chunks,
             "complete": self.complete, "failures": list(self.failures), "n_failed_points": len(fp),
             "failed_points": fp[:20], "info": dict(self.info),
             "units": "stability_degree in 1/T (s_hat = T s), stability_degree_per_s in 1/s",
             "parameters": {p: {"min": float(np.min(self.table[p])), "max": float(np.max(self.table[p]))}
                            for p in self.spec.varied} if len(self) else {},
             "fixed": dict(self.spec.fixed)}
        if sd.size:
            stable = self.table["stable"].astype(bool)[ok]
            d["metrics"] = {
                "evaluated": int(sd.size),
                "stable_fraction": float(np.mean(stable)),
                "minimum_phase_fraction": float(np.mean(self.table["minimum_phase"].astype(bool)[ok])),
                "passive_fraction": float(np.mean(self.table["passive"].astype(bool)[ok])),
                "not_passive": self._not_passive(),
                "stability_degree": {"min": float(np.min(sd)), "max": float(np.max(sd)), "mean": float(np.mean(sd)),
                                     "quantiles": {q: float(np.quantile(sd, float(q))) for q in
                                                   ("0.01", "0.05", "0.5", "0.95", "0.99")}},
            }
            i = int(np.flatnonzero(ok)[int(np.argmax(sd))])
            d["best"] = self.points()[i] if len(self) <= points_limit else {
                k: (self.table[k][i].item() if hasattr(self.table[k][i], "item") else self.table[k][i])
                for k in ("point",) + COLUMNS + ("stability_degree",)}
            if self.spec.kind == "montecarlo":
                d["failure_probability"] = self.failure_probability()
        if len(self) <= points_limit:
            d["points"] = self.points()
        return d

    def to_dict(self) -> dict:
        d = self.summary(points_limit=10**9)
        d["spec"] = self.spec.to_dict()
        return d

    def __str__(self) -> str:
        s = self.summary(points_limit=0)
        lines = [f"Sweep: {s['study']} ({s['n_done']}/{s['n_points']} points, {s['n_chunks']} chunks, "
                 f"spec {self.spec_hash})"]
        if self.info.get("points_per_s"):
            lines.append(f"  {self.info['executor']}: {self.info['points_computed']} points in "
                         f"{self.info['elapsed_s']:.2f} s ({self.info['points_per_s']:.1f} points/s)")
        if "metrics" in s:
            m = s["metrics"]
            sd = m["stability_degree"]
            lines.append(f"  stable {100 * m['stable_fraction']:.1f} %, minimum phase "
                         f"{100 * m['minimum_phase_fraction']:.1f} %, passive {100 * m['passive_fraction']:.1f} %")
            npv = m["not_passive"]
            if npv["points"]:
                why = ", ".join(f"{n} {what}" for n, what in ((npv["inertia_error"], "with a hub-inertia error"),
                                                              (npv["delay"], "with a delay"),
                                                              (npv["k_eff_above_half"], "with k' > 1/2")) if n)
                lines.append(f"  not passive: {npv['points']} points ({why}): G/s_hat is positive real only for "
                             "k' = k g_lambda/g <= 1/2 with no hub-inertia error and no delay; damping keeps "
                             "passivity")
            lines.append(f"  stability degree (1/T): min {sd['min']:.6g}, median {sd['quantiles']['0.5']:.6g}, "
                         f"max {sd['max']:.6g}")
            b = s["best"]
            lines.append("  best point: " + ", ".join(f"{k}={b[k]:.6g}" for k in b
                                                      if k in COLUMNS and k in ("k", "ki") + self.spec.varied)
                         + f" -> {b['stability_degree']:.6g}")
        if "failure_probability" in s:
            f = s["failure_probability"]
            lines.append(f"  failure probability {f['probability']:.4g} ({f['failures']}/{f['n']}), "
                         f"{100 * f['confidence']:.0f} % CI [{f['ci_low']:.4g}, {f['ci_high']:.4g}] ({f['method']})")
        for e in self.failures[:5]:
            lines.append(f"  FAILED: {e}")
        fp = self.failed_points
        if fp:
            lines.append(f"  {len(fp)} of {len(self)} points failed (NaN metrics; the reason is in the 'error' "
                         f"column): {fp[0]['error']}" + (" ..." if len(fp) > 1 else ""))
        return "\n".join(lines)

    # -- figures ---------------------------------------------------------------
    def plot(self, ax=None):
        """The natural figure: heat map (grid, >= 2 axes), curve (1 axis) or histogram (Monte Carlo)."""
        if self.spec.kind == "montecarlo":
            return histogram_figure(self, ax=ax)
        if len(self.spec.axes) >= 2:
            return heatmap_figure(self, self.spec.axes[1].name, self.spec.axes[0].name, ax=ax)
        return curve_figure(self, ax=ax)

    def save_figures(self, folder) -> list:
        """Write the study's figures (png) into ``folder``; returns the paths."""
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        folder = Path(folder)
        paths = []
        if len(self) == 0:
            return paths
        figs = {"overview": self.plot()}
        inertia = [a.name for a in self.spec.axes if a.name in ("delta_inertia", "inertia_error_ratio", "damping",
                                                                 "delay")]
        if len(self.spec.axes) >= 3 and inertia:
            by = inertia[0]
            xy = [a.name for a in self.spec.axes if a.name != by][:2]
            figs["stable_region"] = stable_region_figure(self, xy[1], xy[0], by)
        for name, fig in figs.items():
            paths.append(save_figure(fig, folder / f"{name}.png"))
            plt.close(fig)
        return paths
