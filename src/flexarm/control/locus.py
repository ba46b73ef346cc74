"""The root locus of the integral force loop in the gain k_I (Fig. 4): exact poles and N-pair truncations.

:func:`gain_root_locus` lists, for each gain, the exact closed-loop poles in
``|s_hat| <= radius`` (:func:`flexarm.control.poles.closed_loop_poles`, with the
stability degree over all poles) beside the ``2N + 1`` eigenvalues of N-pair
truncations (Eq. 25, :func:`flexarm.control.plant.truncated_plant`). The branches end on
the zeros ``+-j w_an(k)`` of G_yu (and the integrator pole at -inf); for
k < 1/2 every pole stays in Re s < 0 for every k_I > 0 (docs/closedloop.md Sec. 5).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..display import TableDisplay, new_axes
from ..model.arm import PAPER_ARM, Arm
from ..model.roots import output_zero_roots
from ..ranges import PAIRS_RANGE, RADIUS_RANGE
from ..validation import InputError, check_k
from .plant import truncated_plant
from .poles import closed_loop_poles_many
from .regime import K_PASSIVE, check_ki

__all__ = ["GainRootLocus", "gain_root_locus", "output_zero_omega"]


@dataclass(frozen=True)
class GainRootLocus(TableDisplay):
    """Closed-loop poles against k_I (Fig. 4), exact and for N-pair truncations.

    Attributes
    ----------
    k : float
    ki : ndarray
        Gains (increasing).
    exact : list of ClosedLoopPoles
        One per gain (``|s_hat| <= radius``).
    truncated : dict
        ``{N: ndarray (len(ki), 2N+1)}`` closed-loop poles of the N-pair model.
    stability_degree : ndarray
        Exact stability degree per gain (all poles, with the high-mode tail).
    truncated_stability_degree : dict
        ``{N: ndarray}``.
    zeros : ndarray
        ``w_an = beta_n(k)^2`` (the branches end at ``+-j w_an``).
    """

    k: float
    ki: np.ndarray
    exact: list
    truncated: dict
    stability_degree: np.ndarray
    truncated_stability_degree: dict
    zeros: np.ndarray
    radius: float
    kind: str = "pairs"

    def _display_table(self):
        cols = ["k_I", "stability degree (exact)"] + [f"{n}-pair model" for n in self.truncated]
        rows = [[float(x), float(self.stability_degree[i]),
                 *(float(self.truncated_stability_degree[n][i]) for n in self.truncated)]
                for i, x in enumerate(self.ki)]
        return f"Root locus in k_I (Fig. 4), k = {self.k:g}: {self.verdict()}", cols, rows

    @property
    def stable_for_all(self) -> bool:
        """All computed poles in Re < 0 at every gain (exact)."""
        return bool(np.all(self.stability_degree > 0))

    def verdict(self) -> str:
        if self.k < K_PASSIVE:
            return (f"k = {self.k:g} < 1/2: every closed-loop pole is in Re s < 0 for every k_I > 0 and the loop is "
                    f"exponentially stable (stability degree > 0; here {np.min(self.stability_degree):.4g} to "
                    f"{np.max(self.stability_degree):.4g} over k_I in [{self.ki[0]:g}, {self.ki[-1]:g}]), but the "
                    "margin vanishes as k_I -> 0 (~ k_I (1 - 2k)) and as k_I -> inf (the first pair ends on j w_a1)")
        if self.k == K_PASSIVE:
            return "k = 1/2: the odd pinned modes stay on the imaginary axis for every k_I (stability degree 0)"
        return (f"k = {self.k:g} > 1/2: unstable for every k_I > 0 (odd high modes grow at rate -> k_I (2k - 1))")

    def to_dict(self) -> dict:
        return {
            "k": self.k, "ki": self.ki, "radius": self.radius, "verdict": self.verdict(),
            "stable_for_all": self.stable_for_all, "stability_degree": self.stability_degree,
            "exact": [{"ki": float(r.ki), "poles": [[float(p.real), float(p.imag)] for p in r.s_hat],
                       "mode": [int(m) for m in r.mode]} for r in self.exact],
            "truncated": {str(N): {"poles": [[[float(p.real), float(p.imag)] for p in row] for row in P],
                                   "stability_degree": self.truncated_stability_degree[N]}
                          for N, P in self.truncated.items()},
            "zeros_omega": self.zeros,
        }

    def __str__(self) -> str:
        lines = [f"Root locus in k_I (Fig. 4), k = {self.k:g}, |s_hat| <= {self.radius:g}: {self.verdict()}",
                 f"{'k_I':>10} {'exact SD':>12} " + " ".join(f"{str(N) + '-pair SD':>12}" for N in self.truncated)]
        for i, x in enumerate(self.ki):
            lines.append(f"{x:10.4g} {self.stability_degree[i]:12.6g} "
                         + " ".join(f"{self.truncated_stability_degree[N][i]:12.6g}" for N in self.truncated))
        return "\n".join(lines)

    def plot(self, ax=None, *, ylim=None):
        """Fig. 4: branches of the exact loop (lines) and of the truncations (dashed), upper half-plane."""
        fig, ax = new_axes(ax, figsize=(6, 6))
        modes = sorted({int(m) for r in self.exact for m in r.mode})
        for m in modes:
            pts = [r.s_hat[r.mode == m][0] for r in self.exact if np.any(r.mode == m)]
            pts = np.array(pts)
            ax.plot(pts.real, pts.imag, "-", color="k", lw=1.2, label="exact" if m == modes[0] else None)
        for j, (N, P) in enumerate(self.truncated.items()):
            up = P[P.imag >= 0]
            ax.plot(up.real, up.imag, ".", ms=2, color=f"C{j}", label=f"{N}-pair model")
        w = (np.arange(1, 40) * np.pi) ** 2
        w = w[w <= self.radius]
        ax.plot(0 * w, w, "x", color="C3", label="open-loop poles j n^2 pi^2")
        ax.plot([0], [0], "x", color="C3")
        z = self.zeros[self.zeros <= self.radius]
        ax.plot(0 * z, z, "o", mfc="none", color="C2", label="zeros j w_an(k)")
        ax.axvline(0, color="0.3", lw=0.6)
        ax.set_xlabel("Re s_hat (the integrator pole runs off to the left, ~ -k_I^2 (1-k)^2 / 2)")
        ax.set_ylabel("Im s_hat")
        cplx = np.concatenate([r.s_hat[r.s_hat.imag > 0] for r in self.exact])
        left = 1.3 * float(np.max(-cplx.real)) if cplx.size else 10.0
        ax.set_xlim(-max(left, 1.0), 0.1 * max(left, 1.0))
        if ylim is not None:
            ax.set_ylim(*ylim)
        ax.set_title(f"Fig. 4: closed-loop poles, k = {self.k:g}, k_I = {self.ki[0]:g} .. {self.ki[-1]:g}")
        ax.legend(fontsize="small", loc="upper left")
        return fig

    def figure(self):
        """Fig. 4 as a two-panel ``matplotlib.figure.Figure``: root locus and stability degree vs k_I.

        Built without pyplot (like :mod:`flexarm.report.figures`): nothing to close, safe headless and in threads.
        """
        from matplotlib.figure import Figure

        fig = Figure(figsize=(12, 5.5))
        a, b = fig.subplots(1, 2)
        self.plot(a)
        b.semilogx(self.ki, self.stability_degree, "-", color="k", label="exact (all poles)")
        for j, (N, v) in enumerate(self.truncated_stability_degree.items()):
            b.semilogx(self.ki, v, "--", color=f"C{j}", label=f"{N}-pair model")
        b.semilogx(self.ki, self.ki * (1 - 2 * self.k), ":", color="0.5", label="k_I (1 - 2k) (high-mode limit)")
        b.set_ylim(bottom=min(0.0, float(np.min(self.stability_degree))) * 1.1,
                   top=1.3 * float(np.max(self.stability_degree)))
        b.set_xlabel("k_I")
        b.set_ylabel("stability degree -max Re p (1/T)")
        b.legend(fontsize="small")
        b.set_title("stability degree")
        fig.set_layout_engine("tight")  # laid out when drawn (once)
        return fig


def gain_root_locus(k: float, ki_values=None, *, pairs=(1, 2, 6), radius: float = 400.0,
                    arm: Arm = PAPER_ARM) -> GainRootLocus:
    """Root locus of Eq. (29) in k_I (Fig. 4): exact poles and N-pair truncations.

    Parameters
    ----------
    k : float
        Output weight.
    ki_values : array_like, optional
        Gains (> 0); default 60 log-spaced values from 0.01 to 1000.
    pairs : sequence of int
        Truncation orders N of Eq. (25) to compare.
    radius : float
        Region of the exact poles listed.
    """
    k = check_k(k)
    if ki_values is None:
        ki_values = np.geomspace(0.01, 1000.0, 61)
    ki = np.sort(np.array([check_ki(x) for x in np.atleast_1d(ki_values)], dtype=float))
    if ki.size == 0:
        raise InputError("ki_values must not be empty")
    radius = RADIUS_RANGE.check("radius", radius)
    pairs = [PAIRS_RANGE.check("pairs", N) for N in pairs]
    exact = closed_loop_poles_many(k, ki, radius=radius, arm=arm)  # the gains continued one from the other
    sd = np.array([r.stability_degree.value for r in exact])
    trunc, tsd = {}, {}
    for N in pairs:
        tp = truncated_plant(k, N, arm=arm)
        P = np.array([tp.closed_loop_poles(x) for x in ki])
        trunc[N] = P
        tsd[N] = -np.max(P.real, axis=1)
    z = output_zero_omega(k, 60) if arm.uses_paper_model else _arm_zero_omega(arm, k, 60)
    return GainRootLocus(k, ki, exact, trunc, sd, tsd, z, radius)


def _arm_zero_omega(arm, k, count):
    """The real zeros of G_yu of a real arm (undamped) as ``w = beta^2`` (:func:`flexarm.analysis.arm_zeros`)."""
    from ..analysis.realarms import arm_zeros

    return arm_zeros(arm.replace(damping=0.0, contact_damping=0.0), k, count).omega


def output_zero_omega(k, count):
    """``w_an = beta_n(k)^2`` of the real zeros (NaN where a pair has left the axis)."""
    return output_zero_roots(count, k).omega
