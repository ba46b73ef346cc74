r"""Baseline: integral control of the measured contact force through the joint torque.

The naive design the paper's output redefinition replaces: ``u = tau``,
``y = lambda``, ``tau = (k_I l / s_hat)(lambda_d - lambda)`` on the plant of
Eq. (16),

.. math:: G_{\lambda\tau}(\hat s) = \frac{\beta}{l}\frac{Q}{2S - \varepsilon\beta^3 R}
          = \frac{1}{l}\prod_n \frac{1 - \hat s^2/\omega_{2n}^2}{1 + \hat s^2/\omega_{\theta n}^2},

which depends on epsilon and has the real zeros ``s_hat = +-2 a_n^2``
(right half-plane for +). Its closed-loop poles are the zeros of the entire
``chi = s_hat l (2S/beta^2 + eps s_hat^2 R/beta^3) + k_I l Q/beta`` (plant
protocol of :mod:`flexarm.control.plant`).

Findings (``docs/closedloop.md``): on the imaginary axis ``G_lambda_tau(j w)`` is
real (a function of ``s_hat^2`` with real coefficients), so the loop function
``k_I l G / (j w)`` is purely imaginary and ``1 + L`` never vanishes there: no
pole crosses the imaginary axis at any finite frequency for any k_I > 0.
Instead the residues ``A_n`` of G_lambda_tau alternate in sign (A_1 < 0), so the
modes with ``A_n < 0`` leave the axis *to the right* as soon as k_I > 0
(first order ``s = j w_theta_n - k_I l A_n / 2``): the critical gain is 0 --
the loop is unstable for every positive gain.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..display import TableDisplay, new_axes
from ..model.arm import PAPER_ARM, Arm
from ..model.roots import force_pole_roots, force_zero_roots
from ..model.transfer import G_lambda_tau
from ..validation import InputError
from .poles import ClosedLoopPoles, closed_loop_poles
from .regime import check_ki

__all__ = ["BaselineStudy", "LambdaTauPlant", "baseline_poles", "baseline_study"]


@dataclass(frozen=True)
class LambdaTauPlant:
    """G_lambda_tau (Eq. 16) in the plant protocol of :mod:`flexarm.control.plant`."""

    arm: Arm = PAPER_ARM

    @property
    def length(self) -> float:
        return self.arm.length

    @property
    def tf(self):
        return G_lambda_tau(self.arm)

    def num_den(self, shat, derivative: bool = False):
        return self.tf.num_den(shat, derivative=derivative)

    def _omega(self, count):
        return force_pole_roots(count, self.arm.epsilon).omega

    def mode_count(self, radius: float) -> int:
        guess = int(math.sqrt(max(radius, 0.0)) / math.pi) + 3
        return int(np.sum(self._omega(guess) <= radius))

    def poles(self, n):
        n = np.asarray(n, dtype=int)
        return 1j * self._omega(int(np.max(n)))[n - 1] if n.size else np.zeros(0, complex)

    def residues(self, n):
        """Residues ``A_n j w_n / 2`` at ``j w_theta_n``, ``A_n = 4 Q(beta_n) / (l D'(beta_n))``."""
        n = np.asarray(n, dtype=int)
        if n.size == 0:
            return np.zeros(0, complex)
        m = self.tf.modal(int(np.max(n)))
        return m.A[n - 1] * 1j * m.omega[n - 1] / 2.0

    def describe(self) -> str:
        return f"G_lambda_tau (Eq. 16), eps = {self.arm.epsilon:.6g}"


def baseline_poles(ki: float, *, radius: float = 2000.0, arm: Arm = PAPER_ARM) -> ClosedLoopPoles:
    """Exact closed-loop poles of the direct force loop ``tau = (k_I l/s)(lambda_d - lambda)``."""
    return closed_loop_poles(LambdaTauPlant(arm), check_ki(ki), radius=radius, arm=arm)


@dataclass(frozen=True)
class BaselineStudy(TableDisplay):
    """Closed-loop poles of the direct force loop for a range of gains.

    Attributes
    ----------
    ki : ndarray
    results : list of ClosedLoopPoles
    max_re : ndarray
        Largest real part of the poles in the region, per gain.
    unstable : ndarray of int
        Number of poles (counting conjugates) with Re > 0 in the region.
    residues : ndarray
        ``A_n`` of G_lambda_tau for the first modes (their signs decide the direction).
    first_order_growth : ndarray
        ``-l A_n / 2``: d Re p_n / d k_I at k_I = 0 for each mode.
    critical_gain : float
        0.0: unstable for every k_I > 0 (see module docstring).
    imaginary_axis_crossings : int
        Always 0 (``L(j w)`` is purely imaginary).
    """

    ki: np.ndarray
    results: list
    max_re: np.ndarray
    unstable: np.ndarray
    residues: np.ndarray
    first_order_growth: np.ndarray
    critical_gain: float
    radius: float
    epsilon: float
    T: float
    notes: list = field(default_factory=list)

    def _display_table(self):
        rows = [[float(k), float(m), int(u)] for k, m, u in zip(self.ki, self.max_re, self.unstable, strict=True)]
        return (f"Direct force feedback through G_lambda_tau (Eq. 16), eps = {self.epsilon:.6g}: critical gain "
                f"{self.critical_gain:g}", ["k_I", "max Re p [1/T]", "poles in Re s > 0"], rows)

    def to_dict(self) -> dict:
        return {
            "plant": "G_lambda_tau (Eq. 16)", "epsilon": self.epsilon, "radius": self.radius,
            "critical_gain": self.critical_gain, "imaginary_axis_crossings": 0,
            "residues_A_n": self.residues, "first_order_growth_dRe_dki": self.first_order_growth,
            "gains": [{"ki": float(k), "max_re": float(m), "unstable_poles": int(u),
                       "max_re_per_s": float(m / self.T),
                       "poles": [{"re": float(p.real), "im": float(p.imag), "mode": int(md)}
                                 for p, md in zip(r.s_hat, r.mode, strict=True)],
                       "count_check": r.count_check}
                      for k, m, u, r in zip(self.ki, self.max_re, self.unstable, self.results, strict=True)],
            "notes": self.notes,
        }

    def __str__(self) -> str:
        lines = [f"Baseline: tau = (k_I l/s)(lambda_d - lambda) on G_lambda_tau (Eq. 16), eps = {self.epsilon:.6g}",
                 "  residues A_n of G_lambda_tau: " + ", ".join(f"{a:+.4g}" for a in self.residues[:6]) + ", ...",
                 f"  critical gain: {self.critical_gain:g} (unstable for every k_I > 0)",
                 f"{'k_I':>10} {'max Re p':>12} {'RHP poles':>10}"]
        for k, m, u in zip(self.ki, self.max_re, self.unstable, strict=True):
            lines.append(f"{k:10.4g} {m:12.6g} {u:10d}")
        lines += [f"  {n}" for n in self.notes]
        return "\n".join(lines)

    def plot(self, ax=None):
        """Closed-loop poles for each gain in the s_hat plane (upper half); returns the matplotlib Figure."""
        import matplotlib.pyplot as plt

        fig, ax = new_axes(ax)
        cmap = plt.get_cmap("viridis")
        for i, r in enumerate(self.results):
            c = cmap(i / max(len(self.results) - 1, 1))
            ax.plot(r.s_hat.real, r.s_hat.imag, ".", color=c, ms=4,
                    label=f"k_I = {self.ki[i]:g}" if i in (0, len(self.results) - 1) else None)
        z = force_zero_roots(3).omega  # 2 a_n^2, tan a + tanh a = 0
        ax.plot(z, 0 * z, "o", mfc="none", color="C3", label="RHP zeros 2 a_n^2")
        ax.axvline(0, color="k", lw=0.6)
        ax.set_xlabel("Re s_hat")
        ax.set_ylabel("Im s_hat")
        ax.set_title("Direct force feedback (Eq. 16): poles vs k_I")
        ax.legend(fontsize="small")
        return fig


def baseline_study(ki_values=None, *, radius: float = 500.0, arm: Arm = PAPER_ARM) -> BaselineStudy:
    """Closed-loop poles of the direct force loop for a range of gains."""
    if ki_values is None:
        ki_values = np.geomspace(0.01, 100.0, 17)
    ki = np.array([check_ki(x) for x in np.atleast_1d(ki_values)], dtype=float)
    if ki.size == 0:
        raise InputError("ki_values must not be empty")
    plant = LambdaTauPlant(arm)
    res = [closed_loop_poles(plant, x, radius=radius, arm=arm) for x in ki]
    # the largest real part in the disc (without poles in it, that of all poles: minus the stability degree)
    max_re = np.array([np.max(r.s_hat.real) if len(r) else -r.stability_degree.value for r in res])
    unstable = np.array([int(2 * np.sum((r.s_hat.real > 0) & (r.s_hat.imag > 0)) + np.sum((r.s_hat.real > 0)
                                                                                          & (r.s_hat.imag == 0)))
                         for r in res])
    m = plant.tf.modal(12)
    growth = -arm.length * m.A / 2.0
    notes = ["G_lambda_tau(j w) is real, so 1 + (k_I l/(j w)) G(j w) != 0: no imaginary-axis crossing at any "
             "finite frequency; the modes with A_n < 0 (n odd) enter Re s > 0 at k_I = 0+ "
             "(first order Re p_n = -k_I l A_n / 2)"]
    return BaselineStudy(ki, res, max_re, unstable, m.A, growth, 0.0, radius, arm.epsilon, arm.T, notes)
