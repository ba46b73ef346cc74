r"""The small default robustness study for the ``reproduce --robustness`` report (beyond the paper).

:func:`robustness_study` runs, serially in a few seconds: the exact stability degree of the
nominal loop over a (k, k_I) grid, the hub-inertia mismatch study of :mod:`flexarm.control.robust`, a
(inertia_error_ratio, damping) grid at the paper's design, a Monte Carlo over sensor gains and the
inertia error, and the damping thresholds; :class:`RobustnessStudy` holds them with figures.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..display import TableDisplay
from ..model.arm import PAPER_ARM, Arm
from .figures import heatmap_figure, histogram_figure
from .result import SweepResult
from .runner import run_study
from .spec import make_spec

__all__ = ["RobustnessStudy", "robustness_study"]


@dataclass
class RobustnessStudy(TableDisplay):
    """The default robustness study: nominal (k, k_I) map, inertia mismatch, damping needed, Monte Carlo.

    Attributes
    ----------
    nominal : SweepResult
        Exact stability degree over a (k, k_I) grid (no implementation errors).
    inertia : flexarm.control.robust.InertiaStudy
        Exact closed loop for residual hub inertias of both signs (undamped).
    inertia_damping : SweepResult
        Grid over (inertia_error_ratio, damping) at the paper's design.
    montecarlo : SweepResult
        Sensor gains, inertia error and damping sampled at the paper's design.
    thresholds : dict
        Smallest damping zeta_1 making the loop stable, per dI and per delay.
    """

    nominal: SweepResult
    inertia: object
    inertia_damping: SweepResult
    montecarlo: SweepResult
    thresholds: dict
    k: float
    ki: float

    def _display_table(self):
        rows = [["hub-inertia error dI", f"{r['delta_inertia']:.3g} kg m^2", r["zeta_1"]]
                for r in self.thresholds["inertia"]]
        rows += [["loop delay", f"{r['delay']:.3g} s", r["zeta_1"]] for r in self.thresholds["delay"]]
        f = self.montecarlo.failure_probability()
        return (f"Robustness at k = {self.k:g}, k_I = {self.ki:g}: Monte-Carlo P(unstable) = {f['probability']:.3g}, "
                f"95 % CI [{f['ci_low']:.3g}, {f['ci_high']:.3g}]; the damping zeta_1 that makes the loop stable",
                ["implementation error", "size", "zeta_1 needed (None: no zeta_1 <= 0.05)"], rows)

    def to_dict(self) -> dict:
        return {"k": self.k, "ki": self.ki, "nominal": self.nominal.summary(points_limit=0),
                "inertia": self.inertia.to_dict(), "inertia_damping": self.inertia_damping.summary(points_limit=0),
                "montecarlo": self.montecarlo.summary(points_limit=0), "thresholds": self.thresholds}

    def __str__(self) -> str:
        f = self.montecarlo.failure_probability()
        lines = ["Robustness of the integral force loop (beyond the paper)", str(self.inertia),
                 "Damping (Kelvin-Voigt, zeta_1 of mode 1) that makes the loop exponentially stable:"]
        for row in self.thresholds["inertia"]:
            z = row["zeta_1"]
            lines.append(f"  dI = {row['delta_inertia']:9.3g} kg m^2: " + (f"zeta_1 >= {z:.3g}" if z is not None
                                                                          else "none <= 0.05 (real unstable pole)"
                                                                          if row["delta_inertia"] < 0
                                                                          else "none <= 0.05"))
        for row in self.thresholds["delay"]:
            lines.append(f"  delay = {row['delay']:.3g} s: zeta_1 >= {row['zeta_1']:.3g}")
        lines.append(f"Monte Carlo ({self.montecarlo.spec.describe()}): P(unstable) = {f['probability']:.3g}, "
                     f"95 % CI [{f['ci_low']:.3g}, {f['ci_high']:.3g}]")
        return "\n".join(lines)

    def figures(self) -> dict:
        """``{name: matplotlib Figure}``: nominal heat map, inertia growth, stable region, MC histogram."""
        import matplotlib.pyplot as plt

        figs = {"nominal_heatmap": heatmap_figure(self.nominal, "ki", "k")}
        fig, ax = plt.subplots(figsize=(7, 4.5))
        self.inertia.plot(ax)
        figs["inertia_growth"] = fig
        figs["inertia_damping"] = heatmap_figure(self.inertia_damping, "damping", "inertia_error_ratio")
        figs["montecarlo"] = histogram_figure(self.montecarlo)
        return figs

    def plot(self):
        """All four panels in one Figure."""
        import matplotlib.pyplot as plt

        fig, axs = plt.subplots(2, 2, figsize=(13, 9.5))
        heatmap_figure(self.nominal, "ki", "k", ax=axs[0, 0])
        self.inertia.plot(axs[0, 1])
        heatmap_figure(self.inertia_damping, "damping", "inertia_error_ratio", ax=axs[1, 0])
        histogram_figure(self.montecarlo, ax=axs[1, 1])
        fig.set_layout_engine("tight")  # laid out when drawn (once)
        return fig


def robustness_study(k: float = 0.4, ki: float = 7.533, *, arm: Arm = PAPER_ARM, executor: str = "serial",
                     samples: int = 200, seed: int = 1) -> RobustnessStudy:
    """The small default robustness study (a few seconds serially), for the ``reproduce --robustness`` report."""
    from ..control.robust import damping_threshold, inertia_mismatch_study

    nominal = run_study(make_spec(ranges={"k": "-0.5:0.45:8", "ki": "0.5:30:8:log"}, arm=arm), executor=executor)
    # the residual inertias are fractions of the arm's I_h (the values below are for the paper's I_h = 0.01 kg m^2):
    # absolute values would exceed the hub inertia of a lighter hub (dI <= I_h), and every step would be refused
    rel = arm.hub_inertia / PAPER_ARM.hub_inertia
    inertia = inertia_mismatch_study(k, ki, [v * rel for v in (-1e-2, -1e-3, -1e-4, -1e-6, 1e-8, 1e-6, 1e-5, 1e-4,
                                                               1e-3, 1e-2)], arm=arm)
    grid = make_spec(ranges={"inertia_error_ratio": "-0.01,-0.0001,0.0001,0.001,0.01,0.1",
                             "damping": "1e-6:0.05:7:log"}, fixed={"k": k, "ki": ki}, arm=arm)
    inertia_damping = run_study(grid, executor=executor)
    mc = make_spec(kind="montecarlo", samples=samples, seed=seed, fixed={"k": k, "ki": ki, "damping": 2e-3},
                   distributions={"inertia_error_ratio": "uniform:-0.02:0.02", "g_lambda": "lognormal:1:0.02",
                                  "g_shear": "lognormal:1:0.02"}, arm=arm)
    montecarlo = run_study(mc, executor=executor)
    thr = {"inertia": [], "delay": []}
    for dI in (-1e-4 * rel, 1e-6 * rel, 1e-4 * rel, 1e-3 * rel, 1e-2 * rel):
        r = damping_threshold(k, ki, arm=arm, delta_inertia=dI)
        thr["inertia"].append({"delta_inertia": dI, **r})
    for tau in (1e-4, 1e-3):
        r = damping_threshold(k, ki, arm=arm, delay=tau)
        thr["delay"].append({"delay": tau, **r})
    return RobustnessStudy(nominal, inertia, inertia_damping, montecarlo, thr, k, ki)
