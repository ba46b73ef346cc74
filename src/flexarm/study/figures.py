r"""Figures of a study's result (a :class:`flexarm.study.result.SweepResult`); each returns a matplotlib Figure.

:func:`heatmap_figure` (a metric over two grid axes, worst case over the others, contour at 0),
:func:`stable_region_figure` (the stable region per value of a third axis), :func:`curve_figure`
(one grid axis) and :func:`histogram_figure` (Monte Carlo, with the failure probability and its
interval). They read the result's ``spec.axes`` and ``table`` only; matplotlib is imported inside.
"""

from __future__ import annotations

import numpy as np

from ..validation import InputError
from .params import canonical_name

__all__ = ["curve_figure", "heatmap_figure", "histogram_figure", "histogram_limits", "stable_region_figure"]


def _grid_matrix(axes, table: dict, x: str, y: str, metric: str, reduce: str = "min"):
    """``metric`` of ``table`` on the (y, x) grid of ``axes``; other axes reduced by min (worst case) or max."""
    x, y = canonical_name(x), canonical_name(y)
    names = [a.name for a in axes]
    if x not in names or y not in names or x == y:
        raise InputError(f"heat map axes must be two different grid axes of the study ({', '.join(names)}), "
                         f"got {x!r}, {y!r}")
    shape = tuple(len(a.values) for a in axes)
    full = np.full(int(np.prod(shape)), np.nan)
    full[table["point"].astype(int)] = np.asarray(table[metric], dtype=float)
    full = full.reshape(shape)
    ix, iy = names.index(x), names.index(y)
    others = tuple(i for i in range(len(names)) if i not in (ix, iy))
    if others:
        with np.errstate(all="ignore"):
            full = (np.nanmin if reduce == "min" else np.nanmax)(full, axis=others)
        keep = [i for i in range(len(names)) if i not in others]
        ix, iy = keep.index(ix), keep.index(iy)
    M = full if iy < ix else full.T  # rows: y, columns: x
    return np.asarray(axes[names.index(x)].values), np.asarray(axes[names.index(y)].values), M


def _scale(ax_obj, axis, values):
    v = np.asarray(values)
    if v.size > 2 and np.all(v > 0) and v.max() / v.min() > 50:
        (ax_obj.set_xscale if axis == "x" else ax_obj.set_yscale)("log")
    elif v.size > 2 and np.all(v < 0) and v.max() / v.min() < 1 / 50:
        (ax_obj.set_xscale if axis == "x" else ax_obj.set_yscale)("symlog", linthresh=float(np.min(np.abs(v))))


def _positions(res, name: str, values):
    """Plot positions of an axis: the values, or indices for an irregular list (labelled with the values)."""
    ax_ = [a for a in res.spec.axes if a.name == canonical_name(name)]
    v = np.asarray(values, dtype=float)
    if ax_ and ax_[0].spacing == "list" and v.size > 2:
        d = np.diff(v)
        if not (np.allclose(d, d[0], rtol=1e-6) or (np.all(v > 0) and np.allclose(np.diff(np.log(v)),
                                                                                  np.log(v[1] / v[0]), rtol=1e-6))):
            return np.arange(v.size, dtype=float), True
    return v, False


def heatmap_figure(res, x: str = "ki", y: str = "k", metric: str = "stability_degree", ax=None):
    """Heat map of ``metric`` over two grid axes (others: worst case), with the contour metric = 0; a Figure.

    The colour scale is centred on 0 (red: unstable, blue: stable) and clipped below at
    ``-5 max(metric)`` so that a few very unstable points do not wash out the map (the colour bar says so).
    """
    import matplotlib.pyplot as plt
    from matplotlib.colors import TwoSlopeNorm

    xs, ys, M = _grid_matrix(res.spec.axes, res.table, x, y, metric)
    px, cx = _positions(res, x, xs)
    py, cy = _positions(res, y, ys)
    if ax is None:
        fig, ax = plt.subplots(figsize=(7, 5))
    else:
        fig = ax.figure
    finite = M[np.isfinite(M)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (-1.0, 1.0)
    clip = lo < 0 < hi and lo < -5.0 * hi
    vmin = -5.0 * hi if clip else lo
    norm = TwoSlopeNorm(vcenter=0.0, vmin=min(vmin, -1e-12), vmax=max(hi, 1e-12)) if lo < 0 < hi else None
    pc = ax.pcolormesh(px, py, np.clip(M, vmin, None) if clip else M, shading="nearest",
                       cmap="RdBu" if norm else "viridis", norm=norm)
    label = f"{metric} (1/T)" if metric == "stability_degree" else metric
    fig.colorbar(pc, ax=ax, label=label + (f" (clipped below at {vmin:.3g}; min {lo:.3g})" if clip else ""),
                 extend="min" if clip else "neither")
    contour = px.size > 1 and py.size > 1 and lo < 0 < hi
    if contour:
        ax.contour(px, py, M, levels=[0.0], colors="k", linewidths=1.2)
    for axis, pos, cat, vals in (("x", px, cx, xs), ("y", py, cy, ys)):
        if cat:
            (ax.set_xticks if axis == "x" else ax.set_yticks)(pos)
            (ax.set_xticklabels if axis == "x" else ax.set_yticklabels)([f"{v:.3g}" for v in vals])
        else:
            _scale(ax, axis, vals)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    extra = [a.name for a in res.spec.axes if a.name not in (canonical_name(x), canonical_name(y))]
    ax.set_title(f"{metric} over ({y}, {x})" + (f", worst case over {', '.join(extra)}" if extra else "")
                 + ("; black: 0" if contour else ""), fontsize="medium")
    return fig


def stable_region_figure(res, x: str = "ki", y: str = "k", by: str = "inertia_error_ratio", ax=None):
    """Stable region (stability degree > 0) in the (x, y) plane, one contour per value of ``by``; a Figure."""
    import matplotlib.pyplot as plt

    by = canonical_name(by)
    names = [a.name for a in res.spec.axes]
    if by not in names:
        raise InputError(f"'by' must be a grid axis ({', '.join(names)}), got {by!r}")
    if ax is None:
        fig, ax = plt.subplots(figsize=(7, 5))
    else:
        fig = ax.figure
    axis = res.spec.axes[names.index(by)]
    sub_axes = tuple(a for a in res.spec.axes if a.name != by)
    for j, v in enumerate(axis.values):
        sel = res.table[by] == v
        sub = _reindex({k: c[sel] for k, c in res.table.items()}, sub_axes)
        xs, ys, M = _grid_matrix(sub_axes, sub, x, y, "stability_degree")
        col = f"C{j % 10}"
        if np.nanmax(M) > 0 and xs.size > 1 and ys.size > 1:
            ax.contourf(xs, ys, M, levels=[0.0, np.inf], colors=[col], alpha=0.12)
        if np.nanmax(M) > 0 > np.nanmin(M):
            ax.contour(xs, ys, M, levels=[0.0], colors=[col], linewidths=1.5)
        note = "" if np.nanmax(M) > 0 > np.nanmin(M) else (" (stable everywhere)" if np.nanmin(M) > 0
                                                            else " (nowhere stable)")
        ax.plot([], [], color=col, label=f"{by} = {v:.3g}{note}")
    _scale(ax, "x", np.asarray(sub_axes[[a.name for a in sub_axes].index(canonical_name(x))].values))
    _scale(ax, "y", np.asarray(sub_axes[[a.name for a in sub_axes].index(canonical_name(y))].values))
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.set_title(f"stable region (shaded; stability degree = 0 contours) by {by}")
    ax.legend(fontsize="small")
    return fig


def _reindex(table: dict, axes) -> dict:
    """Point indices of a sub-grid (``axes``) from the parameter values."""
    idx = np.zeros(len(table["point"]), dtype=np.int64)
    for a in axes:
        vals = np.asarray(a.values)
        pos = np.array([int(np.argmin(np.abs(vals - v))) for v in table[a.name]], dtype=np.int64)
        idx = idx * len(vals) + pos
    t = dict(table)
    t["point"] = idx
    return t


def curve_figure(res, metric: str = "stability_degree", ax=None):
    """``metric`` against the single grid axis; a Figure."""
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=(7, 4.5))
    else:
        fig = ax.figure
    if not res.spec.axes:
        ax.plot([0], [float(res.table[metric][0])], "o")
        return fig
    a = res.spec.axes[0]
    ax.plot(res.table[a.name], np.asarray(res.table[metric], float), ".-")
    ax.axhline(0.0, color="0.4", lw=0.8)
    _scale(ax, "x", a.values)
    ax.set_xlabel(a.name)
    ax.set_ylabel(metric)
    ax.set_title(res.spec.describe())
    return fig


def histogram_limits(values, *, tail: float = 0.005, bins: int = 40):
    """Robust bins for a histogram of ``values``: ``(edges, symlog_threshold or None, below, above)``.

    The range is the central ``1 - 2 tail`` of the values (a few extreme samples do not stretch it),
    widened to take in 0; ``below``/``above`` count the samples outside it (drawn in the end bars). When
    the values have both signs and span more than two decades, the bins are even on a symmetric-log
    axis whose linear part is the 10 % quantile of |value| (returned as the threshold).
    """
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return np.linspace(-1.0, 1.0, bins + 1), None, 0, 0
    lo, hi = (float(x) for x in np.quantile(v, [tail, 1.0 - tail]))
    lo, hi = min(lo, 0.0) if np.min(v) < 0 <= hi else lo, max(hi, 0.0) if lo <= 0 < np.max(v) else hi
    if hi <= lo:
        lo, hi = lo - 0.5 * max(abs(lo), 1.0), hi + 0.5 * max(abs(hi), 1.0)
    below, above = int(np.sum(v < lo)), int(np.sum(v > hi))
    nonzero = np.abs(v[v != 0])
    thr = float(np.quantile(nonzero, 0.1)) if nonzero.size else 1.0
    if lo < 0 < hi and max(-lo, hi) / max(thr, 1e-300) > 100:
        f = np.linspace(np.arcsinh(lo / thr), np.arcsinh(hi / thr), bins + 1)
        return thr * np.sinh(f), thr, below, above
    return np.linspace(lo, hi, bins + 1), None, below, above


def histogram_figure(res, metric: str = "stability_degree", ax=None, bins: int = 40):
    """Histogram of ``metric``, stable and unstable samples stacked, with the failure probability; a Figure.

    The axis covers the central 99 % of the samples (:func:`histogram_limits`; symmetric-log when they span
    decades, as the stability degree of unstable samples does), so one extreme sample cannot squeeze the
    others into a single bar; the samples beyond it are drawn in the end bars and counted in a note.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=(7, 4.5))
    else:
        fig = ax.figure
    v = np.asarray(res.table[metric], dtype=float)
    ok = np.isfinite(v)
    stable = np.asarray(res.table["stable"], dtype=bool)[ok]
    v = v[ok]
    edges, thr, below, above = histogram_limits(v, bins=bins)
    clipped = np.clip(v, edges[0], edges[-1])
    ax.hist([clipped[stable], clipped[~stable]], bins=edges, stacked=True, color=["C0", "C3"],
            label=[f"stable ({int(stable.sum())}, {100 * stable.mean():.1f} %)" if v.size else "stable",
                   f"not stable ({int((~stable).sum())}, {100 * (~stable).mean():.1f} %)" if v.size else "not stable"])
    if thr is not None:
        from matplotlib.ticker import FixedLocator

        ax.set_xscale("symlog", linthresh=thr)
        top = int(np.ceil(np.log10(max(abs(edges[0]), abs(edges[-1])))))
        decades = [10.0**e for e in range(int(np.ceil(np.log10(thr))), top + 1)]
        ticks = [-d for d in decades if -d >= edges[0]][::-1] + [0.0] + [d for d in decades if d <= edges[-1]]
        ax.xaxis.set_major_locator(FixedLocator(ticks))
    ax.axvline(0.0, color="k", lw=1.0, label="0: stability boundary")
    notes = []
    if below:
        notes.append(f"{below} below {edges[0]:.3g} (min {np.min(v):.3g}) in the first bar")
    if above:
        notes.append(f"{above} above {edges[-1]:.3g} (max {np.max(v):.3g}) in the last bar")
    if notes:
        ax.text(0.01, 0.98, "; ".join(notes), transform=ax.transAxes, va="top", fontsize="x-small", color="0.25")
    f = res.failure_probability()
    unit = " (1/T)" if metric == "stability_degree" else ""
    ax.set_xlabel(f"{metric}{unit}" + (f", symmetric log (linear within {thr:.2g})" if thr is not None else ""))
    ax.set_ylabel("samples")
    if f.get("n"):
        ax.set_title(f"{res.spec.describe()}\nP(unstable) = {f['probability']:.3g}, {100 * f['confidence']:.0f} % CI "
                     f"[{f['ci_low']:.3g}, {f['ci_high']:.3g}] (n = {f['n']})", fontsize="small")
    ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(0.0, 0.93) if notes else None)
    return fig
