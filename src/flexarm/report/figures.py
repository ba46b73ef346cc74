"""Figures of the reproduction report, one function each, returning a matplotlib Figure.

Each function computes what it draws from the exact model (or takes a result
computed elsewhere) and returns a ``matplotlib.figure.Figure`` built without
pyplot, so it works headless and in threads. The report's steps
(:mod:`flexarm.report.steps`) and the example scripts (``examples/``) call the same
functions, so every figure of the report can be regenerated on its own.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from .. import paper
from ..model.special import terms_real
from .mathml import typeset

__all__ = [
    "NYQUIST_SIGMA",
    "baseline_figure",
    "bode_figure",
    "bode_frequencies",
    "breakaway_figure",
    "closed_loop_figure",
    "damping_threshold_figure",
    "design_figure",
    "fig5_convergence_figure",
    "fig5_figure",
    "fig6_figure",
    "fig6_input_step_figure",
    "fig6_input_step_runs",
    "eq27_convergence_figure",
    "inertia_mismatch_figure",
    "loop_figure",
    "montecarlo_figure",
    "nyquist_contour",
    "nyquist_figure",
    "output_zero_locus",
    "residues_figure",
    "robustness_heatmap_figure",
    "sensor_gain_figure",
    "static_shape_figure",
    "table1_figure",
    "typeset",
    "zero_count_figure",
]

#: where the k = -inf column of Table 1 is drawn on the symlog k axis
_K_MINUS_INF_AT = -1.0e4


def _typeset(func):
    """Decorator: the figure a function returns, :func:`typeset`."""
    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        return typeset(func(*args, **kwargs))

    return wrapper


def _new_figure(ncols=1, figsize=(7.0, 4.2)):
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.subplots(1, ncols)


def output_zero_locus(beta):
    """The exact locus of the zeros of G_yu: the k for which ``beta`` is a root of N(beta, k) = 0 (Eq. 22).

    Solving Eq. (22) for k gives ``k(beta) = -g / (1 - g)`` with ``g = P/Q``
    (``docs/derivation.md`` Sec. 7); plotting ``(k(beta), beta)`` draws every
    branch of Table 1 exactly, including the turning points at the double
    roots beta = c_j. Values with k >= 1 (outside the paper's range) are NaN.
    """
    beta = np.asarray(beta, dtype=float)
    t = terms_real(beta)
    g = t.P / t.Q
    with np.errstate(divide="ignore", invalid="ignore"):
        k = -g / (1.0 - g)
    return np.where(k < 1.0, k, np.nan)


@_typeset
def table1_figure(table=None, *, beta_max: float = 20.0, points: int = 20_000):
    """Table 1: the exact roots beta_n(k) of Eq. (22) against k, with the printed entries overlaid.

    Parameters
    ----------
    table : Table1, optional
        The result of :func:`flexarm.table1` (computed if omitted); its
        per-entry verdicts colour the printed points.
    beta_max : float
        Upper end of the beta axis.
    points : int
        Samples of the exact locus :func:`output_zero_locus`.

    Returns
    -------
    matplotlib.figure.Figure
        (a) all of Table 1 on a symlog k axis (the k = -inf column drawn at
        k = -1e4); (b), (c) zooms at the double roots c_1 and c_3, where the
        printed row k = 0.592 departs from the exact roots.
    """
    from ..model.roots import breakaway_values
    from ..model.tables import table1 as _table1

    t = _table1() if table is None else table
    beta = np.linspace(1e-3, beta_max, int(points))
    k = output_zero_locus(beta)
    c, g = breakaway_values(int(beta_max / math.pi) + 2)
    kj = np.concatenate([[-np.inf], -g[1:] / (1.0 - g[1:])])  # j = 0: c_0 = 0, g = 1, k = -inf
    odd = (np.arange(len(c)) % 2 == 1) & (c <= beta_max)
    verdict = {(cmp["k"], cmp["n"]): cmp["verdict"] for cmp in t.comparisons}

    from matplotlib.figure import Figure

    fig = Figure(figsize=(11.0, 5.0), layout="constrained")
    axd = fig.subplot_mosaic([["a", "b"], ["a", "c"]], width_ratios=[1.6, 1.0])
    ax, zb, zc = axd["a"], axd["b"], axd["c"]
    printed = {True: ([], []), False: ([], [])}  # the printed entries, by verdict "agrees"
    for key, betas in paper.TABLE1.items():
        kk = _K_MINUS_INF_AT if key == -math.inf else key
        label_key = "-inf" if key == -math.inf else key
        for n, b in enumerate(betas, start=1):
            xy = printed[verdict.get((label_key, n)) == "agrees"]
            xy[0].append(kk)
            xy[1].append(b)
    for a in (ax, zb, zc):
        a.plot(k, beta, color="0.15", lw=1.2, label="exact roots of Eq. (22)")
        a.plot(kj[odd], c[odd], "D", color="tab:purple", ms=5, label="double roots (k_j*, c_j)")
        for ok, (xs, ys) in printed.items():  # one marker line per verdict
            a.plot(xs, ys, "o" if ok else "x", ls="none", mfc="none", color="tab:green" if ok else "tab:red",
                   ms=6 if ok else 8, mew=1.5)
    ax.set_xscale("symlog", linthresh=1.0, linscale=2.0)
    ax.set_xlim(1.6 * _K_MINUS_INF_AT, 1.0)
    ax.set_ylim(0.0, beta_max)
    ax.set_xticks([_K_MINUS_INF_AT, -1000, -100, -10, -1, 0, 1])
    ax.set_xticklabels(["-inf", "-1000", "-100", "-10", "-1", "0", "1"])
    ax.set_xlabel("k (symlog; the -inf column at the left)")
    ax.set_ylabel("beta_n  (zeros at s_hat = +-j beta_n^2)")
    ax.set_title("(a) Table 1: exact roots and printed entries", fontsize=11)
    ax.plot([], [], "o", mfc="none", color="tab:green", label="printed, agrees")
    ax.plot([], [], "x", color="tab:red", label="printed, disagrees")
    ax.legend(loc="lower left", bbox_to_anchor=(0.12, 0.0), fontsize=8, framealpha=0.95)
    lim = 2 - math.sqrt(2)
    for a, (lo, hi), j in ((zb, (3.55, 4.3), 1), (zc, (9.85, 10.6), 3)):
        a.set_xlim(0.57, 0.598)
        a.set_ylim(lo, hi)
        a.axvline(lim, color="tab:purple", ls=":", lw=1)
        a.set_ylabel("beta_n")
        a.set_title(f"({'b' if j == 1 else 'c'}) zoom at the double root c_{j}, row k = 0.592", fontsize=10)
    zc.set_xlabel("k  (dotted: 2 - sqrt 2)")
    return fig


@_typeset
def breakaway_figure(count: int = 15):
    """The first breakaway (Sec. 2.2): the exact double root at c_1 and the sequence k_j*.

    Returns
    -------
    matplotlib.figure.Figure
        (a) the exact locus k(beta) near its first maximum: the double root
        is at beta = c_1 (the first clamped-pinned root), k = k_1*, with the
        printed point (3.921, 0.592) marked; (b) k_j* - (2 - sqrt 2) for odd
        j on a log scale, with its two-term asymptote: the breakaway values
        decrease towards 2 - sqrt 2.
    """
    from ..model.roots import breakaway_values

    c, g = breakaway_values(int(count))
    kj = np.concatenate([[-np.inf], -g[1:] / (1.0 - g[1:])])  # j = 0: c_0 = 0, g = 1, k = -inf
    pr = paper.FIRST_DOUBLE_ROOT
    fig, (ax, bx) = _new_figure(2, figsize=(11.0, 4.2))
    beta = np.linspace(3.55, 4.3, 2000)
    ax.plot(beta, output_zero_locus(beta), color="0.15", label="k(beta), exact locus of Eq. (22)")
    ax.plot(c[1], kj[1], "D", color="tab:purple", label=f"exact double root c_1 = {c[1]:.6f}, k_1* = {kj[1]:.7f}")
    ax.plot(pr["beta"], pr["k"], "x", color="tab:red", ms=9, mew=2,
            label=f"printed beta = {pr['beta']}, k = {pr['k']}")
    ax.axhline(pr["k"], color="tab:red", ls=":", lw=1)
    ax.set_ylim(0.575, 0.596)
    ax.set_xlabel("beta")
    ax.set_ylabel("k")
    ax.set_title("(a) the first double root of N(beta, k) = 0")
    ax.legend(fontsize=8, loc="lower center")
    j = np.arange(1, len(c), 2)
    lim = 2.0 - math.sqrt(2.0)
    d = kj[j] - lim
    show = d > 1e-13  # below this the difference is rounding noise of k_j*
    bx.semilogy(j[show], d[show], "o-", color="tab:purple", label="k_j* - (2 - sqrt 2), exact")
    bx.semilogy(j, 2 * (3 - 2 * math.sqrt(2)) * np.exp(-c[j]), "--", color="0.4", lw=1,
                label="asymptote 2(3 - 2 sqrt 2) exp(-c_j) (Eq. 23)")
    bx.axhline(pr["k"] - lim, color="tab:red", ls=":", label=f"printed k = {pr['k']} (minus 2 - sqrt 2)")
    bx.set_xlabel("j (odd): double root at beta = c_j")
    bx.set_ylabel("k_j* - (2 - sqrt 2)")
    bx.set_title("(b) later double roots occur at smaller k")
    bx.legend(fontsize=8)
    return fig


@_typeset
def static_shape_figure(solution):
    """The final (static) state of the link for a contact force lambda (Sec. 3, after Eq. 31).

    Parameters
    ----------
    solution : StaticSolution
        From :func:`flexarm.static_solution`.

    Returns
    -------
    matplotlib.figure.Figure
        Neutral axis w(x) = x theta - v(x) (Eq. 1), the rigid line x theta and
        the elastic deflection v(x), in millimetres.
    """
    arm = solution.arm
    x = np.linspace(0.0, arm.length, 400)
    fig, ax = _new_figure(1, figsize=(7.0, 3.8))
    ax.plot(x, 1e3 * solution.w(x), color="0.1", lw=2, label="w(x) = x theta - v(x) (neutral axis)")
    ax.plot(x, 1e3 * x * solution.theta, "--", color="tab:blue", label=f"x theta, theta = {solution.theta:.5g} rad")
    ax.plot(x, 1e3 * solution.v(x), ":", color="tab:orange", label="v(x), elastic deflection")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("[mm]")
    ax.set_title(f"Static state at lambda = {solution.lam:g} N ({arm.name})")
    ax.legend(fontsize=8)
    return fig


@_typeset
def zero_count_figure(counts, located):
    """The argument-principle check of the exact minimum-phase set (Sec. 2.2).

    Parameters
    ----------
    counts : dict
        ``label -> [ZeroCount, ...]`` (:func:`flexarm.analysis.minphase.count_rhp_zeros`
        for m = 1..M) for each k of the regime grid; rows with the same counts
        are drawn as one line.
    located : dict
        ``label -> complex array`` of right-half-plane zeros s_hat
        (:func:`flexarm.analysis.minphase.rhp_zeros`) drawn in panel (b).

    Returns
    -------
    matplotlib.figure.Figure
        (a) zeros in ``Re s_hat > 0, |s_hat| < c_2m^2`` counted by the argument
        principle on the sector (dots) and predicted by the axis analysis
        (crosses) against the radius; (b) where they are.
    """
    fig, (ax, bx) = _new_figure(2, figsize=(11.0, 4.4))
    groups: dict = {}
    for label, zc in counts.items():
        groups.setdefault(tuple(z.rhp_sector for z in zc), []).append((label, zc))
    for key, members in sorted(groups.items()):
        zc = members[0][1]
        r = [z.radius_shat for z in zc]
        labels = ", ".join(lab for lab, _ in members)
        (line,) = ax.plot(r, key, "o-", ms=5, lw=1.2, label=f"k = {labels}")
        ax.plot(r, [z.predicted for z in zc], "x", ms=9, color=line.get_color())
    ax.plot([], [], "x", color="0.3", label="predicted: 2 per pair that left the axis")
    ax.set_xlabel("radius |s_hat| = c_2m^2 of the counting region")
    ax.set_ylabel("zeros of G_yu with Re s_hat > 0")
    ax.set_title("(a) right-half-plane zeros, argument principle", fontsize=10)
    ax.legend(fontsize=7)
    for label, s in located.items():
        s = np.asarray(s, dtype=complex)
        bx.plot(s.real, s.imag, "o", ms=5, mfc="none", label=f"k = {label}")
    rmax = max((z.radius_shat for zc in counts.values() for z in zc), default=1.0)
    th = np.linspace(-0.5 * np.pi, 0.5 * np.pi, 200)
    bx.plot(rmax * np.cos(th), rmax * np.sin(th), ":", color="0.5", lw=1, label="largest counting radius")
    bx.axvline(0, color="k", lw=0.5)
    bx.set_xlim(-0.05 * rmax, 0.2 * rmax)
    bx.set_ylim(-1.05 * rmax, 1.05 * rmax)
    bx.set_xlabel("Re s_hat")
    bx.set_ylabel("Im s_hat")
    bx.set_title("(b) the zeros in Re s_hat > 0", fontsize=10)
    bx.legend(fontsize=7, loc="upper right")
    return fig


@_typeset
def residues_figure(results, eq27_k=None):
    """Residues of G_yu/s_hat (Eq. 26), scaled by l, for several k (Sec. 2.3).

    Parameters
    ----------
    results : list of PassivityResult
        From :func:`flexarm.analysis.passivity.passivity`; the arm's length scales
        ``A_i`` (``l A_i = 2(1 - k + k(-1)^i)`` does not depend on the arm).
    eq27_k : float, optional
        Also draw the 6-pair Eq. (27) residues (corrected prefactor) of the
        result with this k.

    Returns
    -------
    matplotlib.figure.Figure
        ``l A_i`` against i: negative odd residues for k > 1/2 (not passive).
    """
    fig, ax = _new_figure(1, figsize=(7.5, 4.2))
    n = len(results)
    for j, r in enumerate(results):
        length = 1.0 / r.A0  # A_0 = 1/l
        i = np.arange(1, len(r.residues) + 1)
        off = (j - (n - 1) / 2) * 0.08
        ax.plot(i + off, length * r.residues, "o", ms=5,
                label=f"k = {r.k:g} ({'passive' if r.passive else 'not passive'})")
        if eq27_k is not None and r.k == eq27_k:
            m = len(r.residues_eq27)
            ax.plot(i[:m] + off, length * r.residues_eq27, "x", ms=8, color="0.2",
                    label=f"Eq. (27), 6 pairs, k = {r.k:g}")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("i (pole at s_hat = +-j i^2 pi^2)")
    ax.set_ylabel("l A_i")
    ax.set_title("Residues of G_yu/s_hat: A_i = (2/l)(1 - k + k(-1)^i)", fontsize=10)
    ax.legend(fontsize=7, ncol=2)
    return fig


@_typeset
def eq27_convergence_figure(convergences):
    """The truncated residues of Eq. (27) against the exact ones, as the number of pairs N grows.

    Parameters
    ----------
    convergences : list of dict
        From :func:`flexarm.analysis.passivity.residue_convergence` (one per k).

    Returns
    -------
    matplotlib.figure.Figure
        Max relative error over i <= 6 against N (log-log): with the prefactor
        1/(i^4 pi^4) it falls like N^-4; with the printed 1/omega_ai^2 it
        stays O(1).
    """
    fig, ax = _new_figure(1, figsize=(7.5, 4.2))
    for conv in convergences:
        N = np.array([r["N"] for r in conv["rows"]], dtype=float)
        e = np.array([r["max_rel_error"] for r in conv["rows"]])
        ep = np.array([r["max_rel_error_printed"] for r in conv["rows"]])
        (line,) = ax.loglog(N, e, "o-",
                            label=f"k = {conv['k']:g}, prefactor 1/(i^4 pi^4) (slope {conv['slope']:.2f})")
        ax.loglog(N, ep, "s--", color=line.get_color(), mfc="none",
                  label=f"k = {conv['k']:g}, as printed (1/omega_ai^2)")
    if convergences:
        rows = convergences[0]["rows"]
        N = np.array([r["N"] for r in rows], dtype=float)
        ax.loglog(N, rows[0]["max_rel_error"] * (N / N[0]) ** -4.0, ":", color="0.5", label="N^-4")
    ax.set_xlabel("pole-zero pairs N in Eq. (27)")
    ax.set_ylabel("max_i<=6 |A_i^N - A_i| / max |A_i|")
    ax.set_title("Eq. (27) with exact zeros vs the exact residues", fontsize=10)
    ax.legend(fontsize=7)
    return fig


# ---------------------------------------------------------------------------
# the closed loop: exact poles, high modes, conditions, gain design, baseline
# ---------------------------------------------------------------------------


@_typeset
def closed_loop_figure(studies):
    """The high modes of the exact closed loop of Eq. (29): decay rates against the mode number.

    Parameters
    ----------
    studies : list of HighModeStudy
        From :func:`flexarm.control.poles.high_mode_study`; the first is the
        case of interest (e.g. the paper's k, k_I), the others (e.g. k = 1/2
        and k > 1/2) show what changes outside the passive set.

    Returns
    -------
    matplotlib.figure.Figure
        (a) the exact decay rates ``-Re s_hat_n`` against n with their limits
        ``k_I c_n``, ``c_n = 1 - k + k(-1)^n``: bounded away from 0 for k < 1/2,
        zero at k = 1/2 (odd n), negative above; (b) for the first study,
        ``limit - decay`` (positive: the limits are approached from below, so
        the infimum over all modes is attained) against the asymptotic
        formula ``K^3 c_n q_n/(24 B^2) - K^3 (1-k) c_n^2/(2 B^3)`` (lines), and
        the formula's error, falling like n^-4 (docs/closedloop.md Sec. 4).
    """
    fig, (bx, cx) = _new_figure(2, figsize=(12.0, 4.4))
    for j, st in enumerate(studies):
        for parity, m, mk in (("odd", st.n % 2 == 1, "."), ("even", st.n % 2 == 0, "+")):
            color = f"C{2 * j + (parity == 'even')}"
            bx.plot(st.n[m], st.decay[m], mk, ms=3, color=color, label=f"k = {st.k:g}, {parity} n")
            bx.plot(st.n[m], st.limit[m], "-", lw=0.8, color=color)
    bx.axhline(0, color="k", lw=0.6)
    bx.set_xscale("log")
    bx.set_xlabel("mode n")
    bx.set_ylabel("decay rate -Re s_hat_n (1/T)")
    st = studies[0]
    bx.set_title(f"(a) decay rates at k_I = {st.ki:g}; lines: limits k_I(1 - 2k) (odd), k_I (even)", fontsize=10)
    bx.legend(fontsize=7, ncol=2, loc="center right")
    for parity, m, mk, color in (("odd", st.n % 2 == 1, ".", "C0"), ("even", st.n % 2 == 0, "+", "C1")):
        gap = (st.limit - st.decay)[m]
        pos = gap > 0
        cx.loglog(st.n[m][pos], gap[pos], mk, ms=3, color=color, label=f"limit - decay, {parity} n (exact)")
        cx.loglog(st.n[m], (st.limit - st.asymptotic)[m], "-", lw=0.8, color=color,
                  label=f"asymptotic formula, {parity} n")
    err = np.abs(st.decay - st.asymptotic)
    show = err > 0
    cx.loglog(st.n[show], err[show], ".", ms=2, color="0.5", label="|formula - exact|")
    n0 = st.n.astype(float)
    i = min(len(n0) - 1, 20)
    if err[i] > 0:
        cx.loglog(n0[i:], err[i] * (n0[i:] / n0[i]) ** -4.0, ":", color="0.2", label="n^-4")
    cx.minorticks_off()
    cx.set_xlabel("mode n")
    cx.set_ylabel("(1/T)")
    cx.set_title(f"(b) k = {st.k:g}: the limits are approached from below", fontsize=10)
    cx.legend(fontsize=7, loc="lower left")
    return fig


@_typeset
def design_figure(design, zoom_ki, zoom):
    """The gain design at one k: the stability degree near its optimum, exact and truncated.

    Parameters
    ----------
    design : GainDesign
        From :func:`flexarm.control.design.design_ki` (its optima are marked).
    zoom_ki : array_like
        Gains around the optimum.
    zoom : dict
        ``label -> stability degrees at zoom_ki`` (e.g. ``"exact"``, ``"2-pair"``).

    Returns
    -------
    matplotlib.figure.Figure
        The curves with the exact optimum, the truncations' optima inside the
        range and the paper's k_I (the whole range of k_I is panel (b) of the
        Fig. 4 figure, :meth:`flexarm.control.locus.GainRootLocus.figure`).
    """
    fig, bx = _new_figure(1, figsize=(7.5, 4.4))
    x = np.asarray(zoom_ki, dtype=float)
    for j, (label, ys) in enumerate(zoom.items()):
        bx.plot(x, ys, "-" if label == "exact" else "--", color="k" if label == "exact" else f"C{j}",
                label=f"{label} loop" if label == "exact" else f"{label} model")
    ex = design.exact
    bx.plot([ex["ki"]], [ex["stability_degree"]], "o", color="k", label=f"exact optimum k_I = {ex['ki']:.4f}")
    for j, t in enumerate(design.truncated):
        if x[0] <= t["ki"] <= x[-1]:
            bx.plot([t["ki"]], [t["stability_degree"]], "D", color=f"C{j + 1}", ms=5,
                    label=f"{t['pairs']}-{'pair' if t['kind'] == 'pairs' else 'mode'} optimum k_I = {t['ki']:.4f}")
    bx.axvline(paper.K_I, color="C3", ls=":", label=f"paper k_I = {paper.K_I}")
    bx.set_xlabel("k_I")
    bx.set_ylabel("stability degree -max Re p (1/T)")
    bx.set_title(f"Stability degree near its optimum, k = {design.k:g}", fontsize=10)
    bx.legend(fontsize=7, loc="lower center")
    return fig


@_typeset
def baseline_figure(study, zeros):
    """Integral control of the contact force through the joint torque (Eq. 16): unstable for every gain.

    Parameters
    ----------
    study : BaselineStudy
        From :func:`flexarm.control.baseline.baseline_study`.
    zeros : array_like
        The right-half-plane zeros ``s_hat = 2 a_n^2`` of G_lambda_tau
        (:func:`flexarm.model.roots.force_zero_roots`).

    Returns
    -------
    matplotlib.figure.Figure
        The low part of the root locus in k_I: closed-loop poles for each gain
        (upper half-plane, colour = k_I; grey lines join the poles of one
        mode), with the first right-half-plane zero 2 a_1^2, on which a pole
        ends as k_I grows.
    """
    from matplotlib import colormaps

    fig, ax = _new_figure(1, figsize=(8.0, 4.6))
    cmap = colormaps["viridis"]
    n = len(study.results)
    modes = sorted({int(m) for r in study.results for m in r.mode if m >= 0})
    for m in modes:
        pts = np.array([r.s_hat[r.mode == m][0] for r in study.results if np.any(r.mode == m)])
        ax.plot(pts.real, pts.imag, "-", color="0.75", lw=0.8, zorder=1)
    for i, r in enumerate(study.results):
        ax.plot(r.s_hat.real, r.s_hat.imag, ".", ms=6, color=cmap(i / max(n - 1, 1)), zorder=2,
                label=f"k_I = {study.ki[i]:g}: max Re p = {study.max_re[i]:.3g}" if i in (0, n // 2, n - 1) else None)
    z = np.sort(np.asarray(zeros, dtype=float))
    lo, hi = int(np.min(study.unstable)), int(np.max(study.unstable))
    ax.plot(z[:1], [0.0], "o", mfc="none", color="C3", ms=8,
            label=f"zero s_hat = 2 a_1^2 = {z[0]:.4g} (next: " + ", ".join(f"{v:.4g}" for v in z[1:3]) + ", ...)")
    ax.axvline(0, color="k", lw=0.6)
    re = np.concatenate([r.s_hat.real for r in study.results])
    span = 1.25 * max(float(np.max(np.abs(re))), z[0])
    ax.set_xlim(-span, span)
    ax.set_ylim(-0.04 * z[1] * 2, 2.0 * z[1])
    ax.set_xlabel("Re s_hat")
    ax.set_ylabel("Im s_hat")
    count = f"{lo}" if lo == hi else f"{lo}-{hi}"
    ax.set_title(f"Direct force feedback, eps = {study.epsilon:.4g}: {count} poles in Re s > 0 "
                 f"(|s_hat| <= {study.radius:g}) for every k_I", fontsize=10)
    ax.legend(fontsize=7, loc="upper left")
    return fig
    ax.set_xlabel("pole-zero pairs N in Eq. (27)")
    ax.set_ylabel("max_i<=6 |A_i^N - A_i| / max |A_i|")
    ax.set_title("Eq. (27) with exact zeros vs the exact residues", fontsize=10)
    ax.legend(fontsize=7)
    return fig


# ---------------------------------------------------------------------------
# Sec. 3: the simulations (Figs. 5 and 6); the results come from flexarm.simulate


def _exp_label(v, _pos=None) -> str:
    return f"{v:.0e}"


def _panels_figure():
    from matplotlib.figure import Figure

    return Figure(figsize=(7.0, 8.0))


@_typeset
def fig5_figure(exact, products=None, *, label: str | None = None):
    """Fig. 5: (a) lambda and y_d, (b) tau and EI v_xx(0,t), (c) theta, with the paper's products overlaid.

    Parameters
    ----------
    exact : SimulationResult
        The exact (modal) response (:func:`flexarm.simulate.simulate`, scenario
        :func:`flexarm.simulate.scenarios.fig5`).
    products : dict, optional
        ``{N: SimulationResult}`` of the N-pair product engine (Eq. 25), drawn
        over panels (a)-(c).
    label : str, optional
        Legend label of the exact response.

    Returns
    -------
    matplotlib.figure.Figure
        Three panels sharing the time axis (no pyplot).
    """
    fig = _panels_figure()
    exact.plot(fig, label=label or f"exact (modal, N = {exact.resolution.get('modes', '?')})")
    styles = (":", "-.", (0, (5, 2)), (0, (1, 3)))
    for (n, p), style in zip(sorted((products or {}).items()), styles * 4, strict=False):
        for ax, sig in zip(fig.axes[:3], (p.lam, p.tau, p.theta), strict=True):
            ax.plot(p.t, sig, linestyle=style, lw=1, label=f"product, N = {n}")
    for ax in fig.axes[:3]:
        ax.legend(fontsize=8, loc="lower right")  # a fixed place: "best" is slow on long series
    fig.axes[0].axhline(0.0, color="k", lw=0.5)
    fig.suptitle(f"Fig. 5: contact-force regulation, k = {exact.k:g}, k_I = {exact.ki:g}, y_d = {exact.reference}",
                 fontsize=10)
    return fig


@_typeset
def fig5_convergence_figure(product_rel, product_step_rel, *, threshold: float, claimed_n: int):
    """How far the paper's N-pair products are from the exact Fig. 5 response ("hardly discernible since N >= 4").

    Parameters
    ----------
    product_rel, product_step_rel : dict
        ``{signal: {N: value}}``: max over t of |product_N - exact| and of
        |product_N - product_N+1|, relative to the signal's full scale.
    threshold : float
        The "hardly discernible" level (relative to full scale).
    claimed_n : int
        The N from which the paper calls the results hardly discernible.

    Returns
    -------
    matplotlib.figure.Figure
        One semi-log panel: solid lines against the exact response, dashed
        against N + 1 pairs, the threshold dotted.
    """
    from matplotlib.figure import Figure
    from matplotlib.ticker import FuncFormatter, LogLocator, NullLocator

    fig = Figure(figsize=(7.5, 4.2))
    ax = fig.subplots()
    for sig, rows in product_rel.items():
        n = sorted(rows)
        (line,) = ax.semilogy(n, [rows[i] for i in n], "o-", ms=4, label=f"{sig}: |product_N - exact|")
        st = product_step_rel.get(sig, {})
        m = sorted(st)
        ax.semilogy(m, [st[i] for i in m], "s--", ms=3, mfc="none", color=line.get_color(),
                    label=f"{sig}: |product_N - product_N+1|")
    ax.axhline(threshold, color="k", ls=":", label=f"{threshold:.0%} of full scale")
    ax.axvspan(claimed_n - 0.5, max(max(r) for r in product_rel.values()) + 0.5, color="0.93", zorder=0,
               label=f"N >= {claimed_n} (the paper: hardly discernible)")
    ax.yaxis.set_major_locator(LogLocator(numticks=8))
    ax.yaxis.set_minor_locator(NullLocator())
    ax.yaxis.set_major_formatter(FuncFormatter(_exp_label))  # plain text: mathtext is slow
    ax.set_xlabel("pole-zero pairs N (Eq. 25)")
    ax.set_ylabel("max over t, relative to full scale")
    ax.set_title("The paper's N-pair products against the exact Fig. 5 response", fontsize=10)
    ax.legend(fontsize=6, ncol=2, loc="lower left")
    fig.set_layout_engine("tight")  # laid out when drawn (once)
    return fig


@_typeset
def fig6_figure(result, reading: str, delta_theta: float, *, others=None, label: str | None = None):
    """Fig. 6: (a) lambda, (b) tau and EI v_xx(0,t), (c) theta after the joint-angle offset.

    Parameters
    ----------
    result : SimulationResult
        The response of :func:`flexarm.simulate.scenarios.fig6` for ``reading``.
    reading : str
        The reading of the offset (``"input-step"``, ``"bumpless"``, ``"smooth"``), for the titles.
    delta_theta : float
        The offset theta(0) - theta_ss [rad], for the title.
    others : dict, optional
        ``{reading: SimulationResult}`` of other readings: their theta(t) is drawn in
        panel (c) (the same theta(0), different responses).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = _panels_figure()
    result.plot(fig, label=label or f"{reading} reading, modal N = {result.resolution.get('modes', '?')}")
    fig.axes[0].axhline(0.0, color="k", lw=0.5)
    for name, r in (others or {}).items():
        fig.axes[2].plot(r.t, r.theta, lw=0.8, ls=":", label=f"theta, {name} reading")
    for ax in fig.axes[:3]:
        ax.legend(fontsize=8, loc="lower right")
    fig.suptitle(f"Fig. 6: theta(0) - theta_ss = {delta_theta:g} rad ({reading} reading); k = {result.k:g}, "
                 f"k_I = {result.ki:g}", fontsize=10)
    return fig


@_typeset
def fig6_input_step_figure(runs=None, *, arm=None, modes=(16, 64, 256), t_end: float = 0.2, dt: float = 2e-4):
    """lambda(t) of the input-step reading of Fig. 6 for several N: it has no limit as N grows.

    Parameters
    ----------
    runs : dict, optional
        ``{N: SimulationResult}`` already computed; by default the input-step reading
        (:func:`flexarm.simulate.scenarios.fig6`) is simulated for each of
        ``modes`` on ``arm`` (default the paper's) over ``0..t_end`` at step ``dt``.

    Returns
    -------
    matplotlib.figure.Figure
        One line per N (and nothing else on the axes).
    """
    from matplotlib.figure import Figure

    if runs is None:
        runs = fig6_input_step_runs(arm=arm, modes=modes, t_end=t_end, dt=dt)
    fig = Figure(figsize=(7.0, 3.2))
    ax = fig.subplots()
    for n, r in sorted(runs.items(), reverse=True):  # the largest N first, so that the smaller ones stay visible
        ax.plot(r.t, r.lam, lw=0.8, label=f"N = {n} (min {r.lam.min():.0f} N)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("lambda [N]")
    ax.set_title("input-step reading: lambda(t) depends on N (no limit)", fontsize=10)
    ax.legend(fontsize=8, loc="upper right")
    fig.set_layout_engine("tight")  # laid out when drawn (once)
    return fig


def fig6_input_step_runs(*, arm=None, modes=(16, 64, 256), t_end: float = 0.2, dt: float = 2e-4) -> dict:
    """The input-step reading of Fig. 6 simulated with each of ``modes`` (no error estimate).

    Returns ``{N: SimulationResult}``.
    """
    from ..model.arm import PAPER_ARM
    from ..simulate import simulate
    from ..simulate.scenarios import fig6

    case = {**fig6("input-step"), "t_end": t_end}
    return {n: simulate(**case, arm=arm or PAPER_ARM, modes=n, estimate_error=False, dt=dt) for n in modes}


# ---------------------------------------------------------------------------
# beyond the paper: robustness (flexarm.control.robust, flexarm.study; ``reproduce --robustness``)
# ---------------------------------------------------------------------------


@_typeset
def robustness_heatmap_figure(result, x: str = "ki", y: str = "k", *, mark=None, title: str | None = None):
    """Heat map of the exact stability degree of a grid study, with its zero contour; a Figure without pyplot.

    Parameters
    ----------
    result : flexarm.study.result.SweepResult
        A grid study with the axes ``x`` and ``y`` (other axes: worst case).
    mark : (float, float), optional
        A point ``(x, y)`` to mark (e.g. the paper's design k_I = 7.533, k = 0.4).
    title : str, optional
        Replaces the default title of :func:`flexarm.study.figures.heatmap_figure`.
    """
    from ..study.figures import heatmap_figure

    fig, ax = _new_figure(figsize=(7.5, 4.8))
    heatmap_figure(result, x, y, ax=ax)
    for other in fig.axes:
        if other is not ax:  # the colour bar: its label names the clipping and can be long
            other.yaxis.label.set_fontsize(8)
    if mark is not None:
        ax.plot([mark[0]], [mark[1]], marker="*", ms=13, color="gold", mec="k", ls="none",
                label=f"paper's design ({x} = {mark[0]:g}, {y} = {mark[1]:g})")
        ax.legend(fontsize=8, loc="lower right")
    if title:
        ax.set_title(title, fontsize=10)
    return fig


@_typeset
def inertia_mismatch_figure(study):
    """Growth rate (and frequency) of the rightmost closed-loop pole against the residual hub inertia |dI|.

    ``study`` is a :class:`flexarm.control.robust.InertiaStudy` (undamped); drawn by its ``plot``.
    """
    fig, ax = _new_figure(figsize=(7.0, 4.5))
    study.plot(ax)
    return fig


@_typeset
def damping_threshold_figure(thresholds, hub_inertia: float):
    """The smallest Kelvin-Voigt damping zeta_1 that makes the loop stable, against dI/I_h and the delay.

    Parameters
    ----------
    thresholds : dict
        ``{"inertia": [{"delta_inertia", "zeta_1", ...}], "delay": [{"delay", "zeta_1", ...}]}`` as in
        :attr:`flexarm.study.robustness.RobustnessStudy.thresholds`
        (from :func:`flexarm.control.robust.damping_threshold`);
        ``zeta_1`` None: not stabilised by any zeta_1 <= 0.05 (drawn as a cross at the top of the axis).
    hub_inertia : float
        I_h of the arm [kg m^2], for the ratio dI/I_h.
    """
    from ..control.robust import MAX_DAMPING

    fig, (ax, bx) = _new_figure(2, figsize=(11.0, 4.2))
    rows = [r for r in thresholds["inertia"] if r["delta_inertia"] > 0]
    ok = [r for r in rows if r["zeta_1"] is not None]
    bad = [r for r in rows if r["zeta_1"] is None]
    ax.loglog([r["delta_inertia"] / hub_inertia for r in ok], [r["zeta_1"] for r in ok], "o-", color="C0",
              label="zeta_1 needed (bisection, rtol 1e-3)")
    if bad:
        ax.loglog([r["delta_inertia"] / hub_inertia for r in bad], [MAX_DAMPING] * len(bad), "x", color="C3", ms=9,
                  label=f"not stable for any zeta_1 <= {MAX_DAMPING:g}")
    ax.axhspan(1e-3, 1e-2, color="0.85", alpha=0.6, label="typical structural damping of a metal link")
    neg = [r for r in thresholds["inertia"] if r["delta_inertia"] < 0]
    if neg:
        ax.text(0.02, 0.97, "dI < 0 (over-estimated I_h): not stabilised by any damping\n(" + ", ".join(
            f"dI/I_h = {r['delta_inertia'] / hub_inertia:.3g}" for r in neg) + ")", transform=ax.transAxes,
            va="top", fontsize=8)
    ax.set_xlabel("dI / I_h = (I_h - I_h_hat) / I_h")
    ax.set_ylabel("zeta_1 (damping ratio of mode 1)")
    ax.set_title("(a) under-estimated hub inertia (dI > 0)", fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    d = thresholds["delay"]
    okd = [r for r in d if r["zeta_1"] is not None]
    bx.loglog([r["delay"] for r in okd], [r["zeta_1"] for r in okd], "s-", color="C1", label="zeta_1 needed")
    bx.axhspan(1e-3, 1e-2, color="0.85", alpha=0.6, label="typical structural damping of a metal link")
    bx.set_xlabel("loop delay tau_d [s]")
    bx.set_ylabel("zeta_1")
    bx.set_title("(b) loop delay (exact hub-inertia compensation)", fontsize=10)
    bx.legend(fontsize=8, loc="lower right")
    return fig


@_typeset
def sensor_gain_figure(curves, k: float):
    """The exact stability degree against the sensor-gain ratio g_lambda/g_shear, with the bounds in k'.

    Parameters
    ----------
    curves : dict
        ``{label: (ratio, stability_degree)}`` arrays (one curve per family, e.g. g_shear = 1 varying
        g_lambda, and g_lambda = 1 varying g_shear).
    k : float
        The designed output weight: the loop is that of G_yu(k') at the gain k_I g, ``k' = k g_lambda/g``,
        exponentially stable for every k_I iff ``k' < 1/2``, i.e. ``g_lambda/g_shear < (1 - k)/k`` (passive iff
        ``k' <= 1/2``; stability degree 0 at the edge), minimum phase iff ``k' <= 2 - sqrt 2``.
    """
    fig, ax = _new_figure(figsize=(7.0, 4.4))
    for j, (label, (r, sd)) in enumerate(curves.items()):
        ax.plot(r, sd, ".-" if j == 0 else "x--", ms=4, color=f"C{j}", label=label)
    k_mp = 2.0 - math.sqrt(2.0)
    r_pass = (1.0 - k) / k
    r_mp = k_mp * (1.0 - k) / (k * (1.0 - k_mp))
    ax.axhline(0.0, color="k", lw=0.6)
    ax.axvline(r_pass, color="C3", lw=1.0, ls=":", label=f"k' = 1/2: g_lambda/g_shear = (1-k)/k = {r_pass:.4g}")
    ax.axvline(r_mp, color="C4", lw=1.0, ls="-.", label=f"k' = 2 - sqrt 2 (minimum phase up to {r_mp:.4g})")
    ax.set_xlabel("g_lambda / g_shear (force-sensor gain / shear-sensor gain)")
    ax.set_ylabel("stability degree (1/T)")
    ax.set_title(f"sensor gain errors at k = {k:g}: G = g G_yu(k'), k' = k g_lambda/g", fontsize=10)
    ax.legend(fontsize=8)
    return fig


@_typeset
def montecarlo_figure(result, by: str = "inertia_error_ratio"):
    """A Monte-Carlo robustness study: (a) the stability degree of each sample against ``by``, (b) where they fail.

    ``result`` is a Monte-Carlo :class:`flexarm.study.result.SweepResult`. (a) uses a symmetric-log axis (an
    over-estimated hub inertia makes the stability degree very negative); (b) is the histogram of ``by`` for the
    stable and the unstable samples (stacked), titled with the failure probability (stability degree <= 0) and
    its 95 % Wilson interval.
    """
    fig, (ax, bx) = _new_figure(2, figsize=(11.0, 4.2))
    x = np.asarray(result.table[by], dtype=float)
    sd = np.asarray(result.table["stability_degree"], dtype=float)
    stable = sd > 0
    ax.plot(x[stable], sd[stable], ".", color="C0", ms=4, label=f"stable ({int(stable.sum())})")
    ax.plot(x[~stable], sd[~stable], "x", color="C3", ms=4, label=f"unstable ({int((~stable).sum())})")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel(by)
    ax.set_ylabel("stability degree (1/T), symlog")
    ax.set_title(f"(a) each sample against {by}", fontsize=10)
    ax.legend(fontsize=8)
    bins = np.linspace(float(np.min(x)), float(np.max(x)), 21) if x.size and np.ptp(x) > 0 else 10
    bx.hist([x[stable], x[~stable]], bins=bins, stacked=True, color=["C0", "C3"], label=["stable", "unstable"])
    f = result.failure_probability()
    bx.set_xlabel(by)
    bx.set_ylabel("samples")
    if f.get("n"):
        bx.set_title(f"(b) P(unstable) = {f['probability']:.3g} ({f['failures']}/{f['n']}), "
                     f"{100 * f['confidence']:.0f} % CI [{f['ci_low']:.3g}, {f['ci_high']:.3g}]", fontsize=10)
    bx.legend(fontsize=8)
    return fig


# ---------------------------------------------------------------------------
# the frequency domain (Sec. 2.3): Bode and Nyquist plots of the exact G_yu, the loop gain and its margins
# ---------------------------------------------------------------------------

#: the contour s_hat = sigma + j w of the Nyquist plots passes every pole on the imaginary axis at this distance
NYQUIST_SIGMA = 0.05


_SUPERSCRIPT = str.maketrans("-0123456789", "\u207b\u2070\u00b9\u00b2\u00b3\u2074\u2075\u2076\u2077\u2078\u2079")


def _log_label(v, _pos=None) -> str:
    """A log-axis tick label in plain text: 0.1, 1, 10, 100, then 10\u00b3 (module level: figures pickle)."""
    if v <= 0:
        return ""
    e = int(round(math.log10(v)))
    if abs(v / 10.0**e - 1.0) > 1e-9:
        return ""
    return f"{v:g}" if -1 <= e <= 2 else "10" + str(e).translate(_SUPERSCRIPT)


def _plain_label(v, _pos=None) -> str:
    return "0" if v == 0 else f"{v:g}".replace("-", "\u2212")


def _times(factor, x):
    return np.asarray(x) * factor


def _plain_log_ticks(ax, *axes: str) -> None:
    """Label log axes with plain text (10\u00b3, 0.1, 1, 10): matplotlib's default mathtext labels are slow to draw."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullLocator

    for name in axes:
        axis = ax.xaxis if name == "x" else ax.yaxis
        axis.set_major_locator(LogLocator(numticks=12))
        axis.set_major_formatter(FuncFormatter(_log_label))
        axis.set_minor_locator(NullLocator())


def _plain_symlog_ticks(axis, values) -> None:
    """Fixed ticks with plain-text labels on a symlog axis (no mathtext)."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator

    axis.set_major_locator(FixedLocator(values))
    axis.set_major_formatter(FuncFormatter(_plain_label))
    axis.set_minor_locator(NullLocator())


def _compress(z):
    """The plane into the unit disc, keeping the argument (and so the sign of Re): z / (1 + |z|)."""
    z = np.asarray(z, dtype=complex)
    return z / (1.0 + np.abs(z))


def nyquist_contour(w_max: float, sigma: float = NYQUIST_SIGMA, points: int = 900) -> np.ndarray:
    """``s_hat = sigma + j w``, ``0 <= w <= w_max``, dense where it passes the poles ``j n^2 pi^2`` (and 0)."""
    poles = (np.arange(0, int(math.sqrt(w_max) / math.pi) + 2) * np.pi) ** 2
    theta = np.linspace(-1.5, 1.5, 49)
    near = (poles[:, None] + sigma * np.tan(theta)[None, :]).ravel()  # a circle's worth of points at each pole
    w = np.unique(np.concatenate([np.linspace(0.0, w_max, points), near]))
    return sigma + 1j * w[(w >= 0.0) & (w <= w_max)]


def bode_frequencies(w_min: float = 0.3, w_max: float = 1500.0, points: int = 1500, k_values=()) -> np.ndarray:
    """A log grid of w (``s_hat = j w``) with extra points next to every pole and zero (and the zeros themselves)."""
    from ..model.roots import output_zero_roots

    n = int(math.sqrt(w_max) / math.pi) + 2
    crit = [(np.arange(1, n + 1) * np.pi) ** 2]
    for k in k_values:
        om = output_zero_roots(n, k=k).omega
        crit.append(om[np.isfinite(om)])
    crit = np.concatenate(crit)
    t = np.geomspace(1e-5, 2e-2, 8)
    near = (crit[:, None] * (1.0 + np.concatenate([-t, t]))[None, :]).ravel()
    w = np.unique(np.concatenate([np.geomspace(w_min, w_max, points), near]))
    return w[(w >= w_min) & (w <= w_max)]


@_typeset
def bode_figure(k_values, *, arm=None, k_design=None, pairs=(2, 6), w_max: float = 1500.0):
    """Bode plot of the exact G_yu(j w) for several k, with N-pair truncations (Eq. 25) at ``k_design``.

    Returns
    -------
    matplotlib.figure.Figure
        (a) ``|G_yu(j w)|`` in dB (re 1 1/m), infinite at the poles ``w = n^2 pi^2`` and zero at the zeros
        ``w_an(k)`` (which leave the axis in pairs for k > 2 - sqrt 2); (b) the phase, 0 or -180 deg:
        G_yu(j w) is real (drawn a few degrees apart per k to stay visible). Top axis: rad/s for ``arm``.
    """
    from ..model.arm import PAPER_ARM
    from ..model.transfer import G_yu

    arm = arm or PAPER_ARM
    w = bode_frequencies(w_max=w_max, k_values=k_values)
    fig, (ax, bx) = _new_figure(2, figsize=(12.0, 4.3))
    for j, k in enumerate(k_values):
        g = G_yu(k, arm)(1j * w).real
        with np.errstate(divide="ignore"):
            db = 20.0 * np.log10(np.abs(g))
        color = f"C{j}"
        ax.semilogx(w, db, color=color, lw=1.0, label=f"k = {k:g}")
        ph = np.where(g < 0, -180.0, 0.0)
        keep = np.concatenate([[True], ph[1:] != ph[:-1]])
        keep[-1] = True
        bx.semilogx(w[keep], ph[keep] - 4.0 * j, color=color, lw=1.2, drawstyle="steps-post", label=f"k = {k:g}")
    if k_design is not None:
        G = G_yu(k_design, arm)
        for i, n in enumerate(pairs):
            gn = G.product(1j * w, n).real
            with np.errstate(divide="ignore"):
                ax.semilogx(w, 20.0 * np.log10(np.abs(gn)), ls=(0, (4, 2)) if i == 0 else ":", color="0.25",
                            lw=1.0, label=f"k = {k_design:g}, {n}-pair model")
    for n in range(1, int(math.sqrt(w_max) / math.pi) + 1):
        for a in (ax, bx):
            a.axvline((n * math.pi) ** 2, color="0.85", lw=0.6, zorder=0)
    ax.set_ylim(-50.0, 50.0)
    ax.set_xlabel(r"$\omega$  ($\hat s = j\omega$; grey: poles $\omega = n^2\pi^2$)")
    ax.set_ylabel(r"$|G_{yu}(j\omega)|$ [dB re 1/m]")
    ax.set_title(r"(a) magnitude of the exact $G_{yu}$ and of truncations", fontsize=10)
    ax.legend(fontsize=7, loc="lower left", ncol=2)
    bx.set_ylim(-200.0, 20.0)
    bx.set_yticks([-180, -90, 0])
    bx.set_xlabel(r"$\omega$")
    bx.set_ylabel("phase [deg]")
    bx.set_title(r"(b) phase: $0$ or $-180°$ ($G_{yu}(j\omega)$ is real)", fontsize=10)
    bx.legend(fontsize=7, loc="center left")
    top = ax.secondary_xaxis("top", functions=(functools.partial(_times, 1.0 / arm.T),
                                              functools.partial(_times, arm.T)))
    top.set_xlabel("rad/s", fontsize=8)
    for a in (ax, bx, top):
        _plain_log_ticks(a, "x")
    return fig


@_typeset
def nyquist_figure(k_values, *, arm=None, sigma: float = NYQUIST_SIGMA, w_max: float = 360.0):
    """Nyquist plot of the exact G_yu/s_hat for several k: where it stays in the closed right half-plane.

    On the imaginary axis G_yu/s_hat is purely imaginary (lossless), so the curve is drawn on the
    contour ``s_hat = sigma + j w`` that passes each pole ``j n^2 pi^2`` on its right, as the Nyquist
    contour's indentations do: there G_yu/s_hat makes a circle of diameter ``A_n/(2 sigma)`` on the side of
    the sign of its residue A_n -- in Re > 0 for every pole when k <= 1/2 (positive real), in Re < 0 at the
    odd poles when k > 1/2.

    Returns
    -------
    matplotlib.figure.Figure
        (a) the curves in the compressed plane ``z/(1 + |z|)`` (the unit disc; the argument, so the side
        of the imaginary axis, is kept), w >= 0 solid and its mirror dotted; (b) ``Re G_yu/s_hat`` along the
        contour (symlog).
    """
    from ..model.arm import PAPER_ARM
    from ..model.transfer import G_yu

    arm = arm or PAPER_ARM
    s = nyquist_contour(w_max, sigma)
    fig, (ax, bx) = _new_figure(2, figsize=(12.0, 5.0))
    th = np.linspace(0, 2 * np.pi, 400)
    ax.plot(np.cos(th), np.sin(th), color="0.7", lw=0.6)
    ax.fill_between([0, 1.05], -1.05, 1.05, color="tab:green", alpha=0.06, lw=0)
    for j, k in enumerate(k_values):
        f = G_yu(k, arm)(s) / s
        c = _compress(f)
        color = f"C{j}"
        ax.plot(c.real, c.imag, color=color, lw=1.0 if k != 0.5 else 1.4, ls="-" if k != 0.5 else (0, (3, 2)),
                label=f"k = {k:g}", zorder=3 if k == 0.5 else 2)
        ax.plot(c.real, -c.imag, color=color, lw=0.6, ls=":")
        bx.plot(s.imag, f.real, color=color, lw=1.0, label=f"k = {k:g}: min {np.min(f.real):.3g}")
    ax.axvline(0, color="k", lw=0.6)
    ax.axhline(0, color="k", lw=0.4)
    ax.set_xlim(-1.05, 1.05)
    ax.set_ylim(-1.05, 1.05)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$\mathrm{Re}\,z/(1+|z|)$,  $z = G_{yu}(\hat s)/\hat s$")
    ax.set_ylabel(r"$\mathrm{Im}\,z/(1+|z|)$")
    ax.set_title(rf"(a) $G_{{yu}}/\hat s$ on $\hat s = {sigma:g} + j\omega$ (shaded: $\mathrm{{Re}} > 0$)", fontsize=10)
    ax.legend(fontsize=7, loc="lower left")
    bx.set_yscale("symlog", linthresh=1e-2)
    _plain_symlog_ticks(bx.yaxis, [-10, -1, -0.1, -0.01, 0, 0.01, 0.1, 1, 10, 100])
    bx.axhline(0, color="k", lw=0.6)
    for n in range(1, int(math.sqrt(w_max) / math.pi) + 1):
        bx.axvline((n * math.pi) ** 2, color="0.85", lw=0.6, zorder=0)
    bx.set_xlabel(r"$\omega$  (grey: poles $n^2\pi^2$)")
    bx.set_ylabel(r"$\mathrm{Re}\,G_{yu}(\hat s)/\hat s$ (symlog)")
    bx.set_title(r"(b) the real part along the contour: $\geq 0$ iff $k \leq 1/2$", fontsize=10)
    bx.legend(fontsize=7, loc="lower right")
    return fig


@_typeset
def loop_figure(exact, truncated=(), *, sigma: float = NYQUIST_SIGMA, delays=(), arm=None):
    """The loop gain ``L = k_I l G_yu/s_hat`` at one design point: Nyquist plot, |L| and its crossovers, delay limits.

    Parameters
    ----------
    exact : LoopMargins
        :func:`flexarm.control.margins.loop_margins` of the exact loop.
    truncated : sequence of LoopMargins
        The same for N-pair models (drawn dashed).
    delays : sequence of float
        Loop delays [s] to mark in panel (c).

    Returns
    -------
    matplotlib.figure.Figure
        (a) L on ``s_hat = sigma + j w`` in the compressed plane ``z/(1 + |z|)`` with the point -1 (at -1/2);
        (b) ``|L(j w)|``: the gain crossovers ``|L| = 1`` (dots: exact, found by root finding); (c) the delay
        that moves each crossover onto -1, ``(phase + 180 deg)/w_c``: it falls like ``pi/(2 w_c)`` for the
        exact loop (delay margin 0), while an N-pair model stops at its last crossover.
    """
    from ..control.margins import frequency_grid, loop_gain
    from ..model.arm import PAPER_ARM

    arm = arm or PAPER_ARM
    fig, (ax, bx, cx) = _new_figure(3, figsize=(13.0, 4.4))
    k, ki = exact.k, exact.ki
    s = nyquist_contour(360.0, sigma)
    th = np.linspace(0, 2 * np.pi, 400)
    ax.plot(np.cos(th), np.sin(th), color="0.7", lw=0.6)
    models = [exact, *truncated]
    styles = ["-", (0, (4, 2)), ":", "-."]
    for j, m in enumerate(models):
        c = _compress(loop_gain(k, ki, arm=arm, pairs=m.pairs)(s))
        ax.plot(c.real, c.imag, color="k" if j == 0 else f"C{j}", ls=styles[j % 4], lw=1.0, label=m.label)
        ax.plot(c.real, -c.imag, color="k" if j == 0 else f"C{j}", ls=":", lw=0.4)
    ax.plot([-0.5], [0.0], "+", color="tab:red", ms=10, mew=2, label="\u22121")
    ax.axvline(0, color="0.3", lw=0.5)
    ax.axhline(0, color="0.3", lw=0.5)
    ax.set_aspect("equal")
    ax.set_xlim(-1.05, 1.05)
    ax.set_ylim(-1.05, 1.05)
    ax.set_xlabel(r"$\mathrm{Re}\,L/(1+|L|)$")
    ax.set_ylabel(r"$\mathrm{Im}\,L/(1+|L|)$")
    ax.set_title(rf"(a) Nyquist, $\hat s = {sigma:g} + j\omega$", fontsize=10)
    ax.legend(fontsize=7, loc="lower left")
    w = frequency_grid(k, float(exact.crossover[-1]) * 1.1, points=1200, per_interval=16)
    for j, m in enumerate(models):
        L = loop_gain(k, ki, arm=arm, pairs=m.pairs)(1j * w)
        bx.loglog(w, np.abs(L), color="k" if j == 0 else f"C{j}", ls=styles[j % 4], lw=0.9, label=m.label)
    bx.loglog(exact.crossover, np.ones_like(exact.crossover), "o", color="tab:red", ms=3.5,
              label=f"crossovers |L| = 1 (exact, {len(exact.crossover)} shown)")
    bx.set_ylim(1e-3, 1e3)
    bx.set_xlabel(r"$\omega$  ($\hat s = j\omega$)")
    bx.set_ylabel(r"$|L(j\omega)|$")
    bx.set_title(rf"(b) $|L|$, $k = {k:g}$, $k_I = {ki:g}$; phase $\pm 90°$ at every crossover", fontsize=10)
    bx.legend(fontsize=7, loc="lower left")
    T = exact.T
    for ph, mk in ((-90.0, "o"), (90.0, "s")):
        sel = exact.phase_deg == ph
        cx.loglog(exact.crossover[sel], 1e3 * T * exact.delay_limit[sel], mk, color="k", ms=3.5, mfc="none",
                  label=f"exact, phase {ph:+.0f}\u00b0")
    cx.loglog(exact.crossover, 1e3 * T * (np.pi / 2) / exact.crossover, color="0.5", lw=0.7,
              label="\u03c0/(2\u03c9c)")
    for j, m in enumerate(truncated, start=1):
        i = int(np.argmin(m.delay_limit))
        cx.loglog([m.crossover[i]], [1e3 * m.delay_margin_s], "D", color=f"C{j}", ms=6,
                  label=f"{m.label}: delay margin {1e3 * m.delay_margin_s:.3g} ms")
    for d in delays:
        cx.axhline(1e3 * d, color="tab:red", ls=":", lw=0.8)
        cx.text(exact.crossover[0], 1e3 * d * 1.08, f"{1e3 * d:g} ms", fontsize=7, color="tab:red")
    cx.set_xlabel(r"crossover $\omega_c$")
    cx.set_ylabel("delay that reaches $-1$ [ms]")
    cx.set_title("(c) delay limits: the exact loop has no delay margin", fontsize=10)
    cx.legend(fontsize=7, loc="lower left")
    _plain_log_ticks(bx, "x", "y")
    _plain_log_ticks(cx, "x", "y")
    return fig
