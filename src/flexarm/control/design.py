r"""Gain design: the integral gain k_I that maximises the stability degree.

The stability degree ``sigma(k_I) = -sup Re p`` over all closed-loop poles
of Eq. (29) (:func:`flexarm.control.stability.stability_degree`) grows like
``k_I (1 - 2k)`` for small gains (every pole moves left by ``k_I l A_i/2``)
and falls to 0 for large ones (the first pair ends on the first zero
``j w_a1`` of G_yu), so it has an interior maximum. :func:`design_ki` finds it
by a bracketing scan followed by bounded Brent iterations, for the exact loop
and for N-pair (Eq. 25) or N-mode (Eq. 26) truncations, and reports what the
paper's ``k_I = 7.533`` (Sec. 3, k = 0.4) corresponds to.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import paper
from ..display import TableDisplay, new_axes
from ..model.arm import PAPER_ARM, Arm
from ..ranges import PAIRS_RANGE
from ..validation import InputError, check_k
from .plant import truncated_plant
from .regime import check_ki, k_regime
from .scalar import brent_minimum
from .stability import stability_degree, stability_degrees

__all__ = ["GainDesign", "design_ki", "sd_curve"]


def _optimise(fun, lo, hi, n_scan=41, scan=None):
    """Maximise ``fun`` on [lo, hi]: log-spaced scan (``scan(x)`` evaluates it at once, if given), then Brent in
    the bracket around the best point (``fun``)."""
    x = np.geomspace(lo, hi, n_scan)
    v = np.asarray(scan(x), dtype=float) if scan is not None else np.array([fun(xi) for xi in x])
    i = int(np.argmax(v))
    a, b = x[max(i - 1, 0)], x[min(i + 1, n_scan - 1)]
    xo, vo = brent_minimum(lambda t: -fun(t), a, b, xatol=1e-10 * b)
    vo = -vo
    if v[i] > vo:
        xo, vo = float(x[i]), float(v[i])
    return xo, vo, (x, v)


@dataclass(frozen=True)
class GainDesign(TableDisplay):
    """Result of :func:`design_ki`.

    Attributes
    ----------
    k : float
    exact : dict
        ``{"ki", "stability_degree", "per_second", "limited_by", "local_check"}``.
    truncated : list of dict
        One per truncation: ``{"pairs", "kind", "ki", "stability_degree",
        "exact_stability_degree_at_ki", "relative_ki_error"}``.
    paper : dict
        The paper's k_I (7.533) against these optima: which one reproduces it
        (to its printed 4 digits), the exact stability degree at 7.533 and the loss.
    curve : dict
        ``{"ki": [...], "exact": [...]}`` -- the scan, for plotting.
    """

    k: float
    exact: dict
    truncated: list
    paper: dict
    curve: dict
    T: float
    warnings: list = field(default_factory=list)

    def _display_table(self):
        e = self.exact
        rows = [["exact", e["ki"], e["stability_degree"], e["stability_degree"]]]
        rows += [[f"{t['pairs']}-{'pair' if t['kind'] == 'pairs' else 'mode'} model", t["ki"], t["stability_degree"],
                  t["exact_stability_degree_at_ki"]] for t in self.truncated]
        paper_ki = f"; paper k_I = {self.paper['ki']}: {self.paper['verdict']}" if self.paper else ""
        return (f"Integral-gain design at k = {self.k:g}{paper_ki}",
                ["model", "k_I*", "stability degree of the model", "exact stability degree at k_I*"], rows)

    def to_dict(self) -> dict:
        return {"k": self.k, "exact": self.exact, "truncated": self.truncated, "paper": self.paper,
                "units": "k_I dimensionless (u(t) = (k_I l/T) int (y_d - y) dt); stability degree in 1/T",
                "T": self.T, "warnings": list(self.warnings)}

    def __str__(self) -> str:
        e = self.exact
        lines = [f"Integral-gain design, k = {self.k:g} (maximise the stability degree -max Re p)",
                 f"  exact loop:        k_I* = {e['ki']:.6f}   stability degree {e['stability_degree']:.6f} "
                 f"(= {e['per_second']:.4g} 1/s), limited by {e['limited_by']}"]
        for t in self.truncated:
            lines.append(f"  {t['pairs']:>3}-{'pair' if t['kind'] == 'pairs' else 'mode'} model:     k_I* = "
                         f"{t['ki']:.6f}   stability degree {t['stability_degree']:.6f} (model), "
                         f"{t['exact_stability_degree_at_ki']:.6f} (exact loop at this k_I)")
        p = self.paper
        if p:
            lines.append(f"  paper k_I = {p['ki']}: {p['verdict']}")
        lines += [f"Warning: {w}" for w in self.warnings]
        return "\n".join(lines)

    def plot(self, ax=None):
        fig, ax = new_axes(ax)
        ax.plot(self.curve["ki"], self.curve["exact"], "-", color="k", label="exact")
        for name, ys in self.curve.get("truncated", {}).items():
            ax.plot(self.curve["ki"], ys, "--", lw=0.9, label=name)
        ax.plot([self.exact["ki"]], [self.exact["stability_degree"]], "o", color="k")
        if self.paper:
            ax.axvline(self.paper["ki"], color="C3", ls=":", label=f"paper k_I = {self.paper['ki']}")
        ax.set_xscale("log")
        ax.set_xlabel("k_I")
        ax.set_ylabel("stability degree (1/T)")
        ax.set_title(f"k = {self.k:g}")
        ax.legend(fontsize="small")
        return fig


def sd_curve(k, ki_values, *, pairs=None, kind="pairs", arm: Arm = PAPER_ARM) -> np.ndarray:
    """Stability degree at each k_I (exact -- all gains at once, :func:`~flexarm.control.stability.stability_degrees`
    -- or of the ``pairs``-truncation)."""
    kis = np.array([check_ki(x) for x in np.atleast_1d(ki_values)], dtype=float)
    if pairs is None:
        return stability_degrees(np.full(kis.size, check_k(k)), kis, arm=arm, certify=False).value
    plant = truncated_plant(k, pairs, kind=kind, arm=arm)
    return np.array([stability_degree(plant, x, arm=arm).value for x in kis])


def design_ki(k: float, *, pairs=(1, 2, 4, 6), kind: str = "pairs", ki_range=(0.1, 200.0),
              arm: Arm = PAPER_ARM) -> GainDesign:
    """The k_I maximising the stability degree, exact and for N-pair truncations.

    Parameters
    ----------
    k : float
        Output weight (Eq. 18), k < 1/2 for a passive loop.
    pairs : sequence of int
        Truncation orders N (N pairs of Eq. 25, or N modes of Eq. 26 with
        ``kind="modes"``).
    ki_range : (float, float)
        Search interval for k_I (> 0).

    Returns
    -------
    GainDesign
    """
    k = check_k(k)
    if kind not in ("pairs", "modes"):
        raise InputError(f"kind must be 'pairs' or 'modes', got {kind!r}")
    lo, hi = (check_ki(v) for v in ki_range)
    if not lo < hi:
        raise InputError(f"ki_range must be increasing, got {ki_range!r}")
    pairs = [PAIRS_RANGE.check("pairs", p) for p in pairs]
    _, passive, msg = k_regime(k)
    warns = [msg] if msg else []
    if k >= 0.5:
        raise InputError(f"k = {k:g} >= 1/2: {msg}; there is no stabilising k_I to design")

    def exact(x):
        return stability_degree(k, x, arm=arm).value

    def exact_scan(xs):  # the scan's gains together, each continued from its neighbour
        return stability_degrees(np.full(xs.size, k), xs, arm=arm, certify=False).value

    xo, vo, (xs, vs) = _optimise(exact, lo, hi, scan=exact_scan)
    sd_o = stability_degree(k, xo, arm=arm)
    lower = exact(xo * 0.99)
    upper = exact(xo * 1.01)
    ex = {"ki": xo, "stability_degree": vo, "per_second": vo / arm.T, "limited_by": sd_o.limited_by,
          "local_check": {"ki_minus_1pct": lower, "ki_plus_1pct": upper, "is_local_max": bool(lower < vo > upper)}}
    trunc = []
    curves = {}
    for N in pairs:
        tp = truncated_plant(k, N, kind=kind, arm=arm)

        def f(x, tp=tp):
            return stability_degree(tp, x, arm=arm).value

        xt, vt, (_, vts) = _optimise(f, lo, hi)
        trunc.append({"pairs": N, "kind": kind, "ki": xt, "stability_degree": vt,
                      "exact_stability_degree_at_ki": exact(xt), "relative_ki_error": (xt - xo) / xo})
        curves[f"{N}-{'pair' if kind == 'pairs' else 'mode'}"] = vts
    pap = {}
    if math.isclose(k, paper.K_SIM) and arm.is_paper_arm:
        pap = _paper_comparison(xo, vo, trunc, exact)
    return GainDesign(k, ex, trunc, pap, {"ki": xs, "exact": vs, "truncated": curves}, arm.T, warns)


def _paper_comparison(xo, vo, trunc, exact):
    kp = paper.K_I
    sd_p = exact(kp)
    digits = 3  # printed as 7.533
    match = [t for t in trunc if round(t["ki"], digits) == kp]
    if round(xo, digits) == kp:
        verdict = f"equals the exact optimum {xo:.6f} to its printed digits"
    elif match:
        t = match[0]
        kind = "pair" if t["kind"] == "pairs" else "mode"
        verdict = (f"reproduced (to its printed 3 decimals) by the {t['pairs']}-{kind}"
                   f" truncation's optimum {t['ki']:.6f}; the exact optimum is {xo:.6f} "
                   f"({100 * (xo - kp) / kp:+.2f}%), and the exact stability degree at 7.533 is {sd_p:.6f} vs "
                   f"{vo:.6f} at the optimum (loss {100 * (vo - sd_p) / vo:.4f}%)")
    else:
        tried = ", ".join(f"{t['pairs']}: {t['ki']:.4f}" for t in trunc)
        verdict = (f"not the optimum of the exact loop ({xo:.6f}) nor of the truncations tried "
                   f"({tried}); the exact stability degree at "
                   f"7.533 is {sd_p:.6f} vs {vo:.6f} at the optimum")
    return {"ki": kp, "stability_degree_exact": sd_p, "matches": [t["pairs"] for t in match],
            "exact_optimum_relative_difference": (xo - kp) / kp, "verdict": verdict}
