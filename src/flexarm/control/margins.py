r"""The loop gain of the integral force loop on the imaginary axis: gain crossovers and margins.

The loop gain of Eq. (28) on the plant G_yu (Eq. 20) is

.. math:: L(\hat s) = \frac{k_I l}{\hat s} G_{yu}(\hat s),

exact (closed form) or with the N-pair product of Eq. (25). ``G_yu(j w)`` is real for every
``w`` (``G_yu/s_hat`` is lossless: poles ``+-j n^2 pi^2``, real residues), so ``L(j w) = j k_I l
X(w)`` with the reactance ``X(w) = -G_yu(j w)/w``: the Nyquist curve of the loop lies on the
imaginary axis. For ``k < 1/2`` ``G_yu/s_hat`` is positive real and Foster's reactance theorem
gives ``dX/dw > 0`` between its poles; with the interlacing ``0 < w_a1 < pi^2 < w_a2 < 4 pi^2 <
...`` this makes ``|L(j w)|`` strictly monotone on every interval between a zero ``w_an`` and a
pole ``n^2 pi^2``, so each such interval holds exactly one gain crossover ``|L| = 1`` (one more
in ``(0, w_a1)``, and for an N-pair model one after its last pole). :func:`loop_margins`
brackets every crossover that way and solves ``k_I l |G_yu(j w)| = w`` with Brent's method on
the exact curve -- no crossover is missed or found twice.

What follows (docs/closedloop.md Sec. 10):

* the phase of L at a crossover is -90 deg where ``X < 0`` (below a zero) and +90 deg where
  ``X > 0`` (above it): every crossover is 90 deg from -180 deg, a phase margin of 90 deg;
* L is never real and negative: no phase crossover, an infinite gain margin;
* ``|1 + L(j w)|^2 = 1 + |L|^2 >= 1``: the modulus margin ``min |1 + L|`` is 1 (reached at the
  zeros, where L = 0) and the sensitivity ``|S| = 1/|1 + L|`` never exceeds 1;
* a loop delay ``tau_d`` turns L by ``-w tau_d``; it reaches -1 first at the crossover where
  ``(phase + 180 deg)/w_c`` is smallest, ``pi/(2 w_c)`` for a -90 deg crossover and
  ``3 pi/(2 w_c)`` for a +90 deg one. The exact loop has a crossover near every pole
  ``n^2 pi^2`` (``|L| -> inf`` there), so its **delay margin is 0**: there is no positive delay
  the loop tolerates (the robustness study finds every delay destabilising). An N-pair model has
  2N + 1 crossovers and a positive delay margin, an artefact of the truncation.

Frequencies ``w`` are dimensionless (``s_hat = j w``, i.e. ``w T`` rad); delays are in units of
T, and in seconds in the ``*_s`` fields.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..display import TableDisplay, new_axes
from ..model.arm import PAPER_ARM, Arm
from ..model.roots import output_zero_roots
from ..model.transfer import G_yu
from ..validation import InputError, check_count, check_k
from .regime import K_PASSIVE, check_ki
from .scalar import brent_root

__all__ = ["LoopMargins", "frequency_grid", "loop_gain", "loop_margins"]

#: the largest N of an N-pair model, and of the poles below which the exact crossovers are found
_PAIRS_MAX = 200


def loop_gain(k: float, ki: float, *, arm: Arm = PAPER_ARM, pairs: int | None = None):
    """``L(s_hat) = k_I l G_yu(s_hat)/s_hat`` as a function of complex ``s_hat`` (exact, or the N-pair product)."""
    k = check_k(k)
    ki = check_ki(ki)
    G = G_yu(k, arm)
    gain = ki * arm.length
    if pairs is None:
        return lambda s: gain * G(np.asarray(s, dtype=complex)) / np.asarray(s, dtype=complex)
    pairs = check_count("pairs", pairs, maximum=_PAIRS_MAX)
    return lambda s: gain * G.product(np.asarray(s, dtype=complex), pairs) / np.asarray(s, dtype=complex)


@dataclass
class LoopMargins(TableDisplay):
    """Gain crossovers and margins of the loop gain ``k_I l G_yu/s_hat`` (exact or an N-pair model).

    Attributes
    ----------
    k, ki : float
        The output weight (Eq. 18) and the integral gain (Eq. 28).
    pairs : int or None
        None for the exact loop, else the N of the N-pair model (Eq. 25).
    crossover : ndarray
        Gain-crossover frequencies ``w_c`` (``|L(j w_c)| = 1``), increasing; for the exact loop
        the first ``len(crossover)`` of infinitely many.
    phase_deg : ndarray
        The phase of L at each crossover, -90 or +90 deg.
    delay_limit : ndarray
        The delay (units of T) that moves each crossover onto -1: ``(phase + 180 deg)/w_c``.
    phase_margin_deg : float
        180 deg + phase at the first crossover (90 deg).
    gain_margin : float
        ``inf``: L(j w) is never real and negative.
    modulus_margin : float
        ``min |1 + L(j w)|`` = 1 (at the zeros of G_yu), so ``max |S| = 1``.
    delay_margin : float
        The smallest delay (units of T) that destabilises the loop by the Nyquist argument: 0 for
        the exact loop (the delay limits of its crossovers tend to 0), the smallest delay limit
        for an N-pair model.
    residual : float
        Largest ``| |L(j w_c)| - 1 |`` at the crossovers found.
    real_part : float
        Largest ``|Re L(j w)| / |L(j w)|`` on the sampling grid (0 up to rounding: L is imaginary).
    T : float
        The time scale of the arm [s] (``*_s`` values are in seconds).
    """

    k: float
    ki: float
    pairs: int | None
    crossover: np.ndarray
    phase_deg: np.ndarray
    delay_limit: np.ndarray
    phase_margin_deg: float
    gain_margin: float
    modulus_margin: float
    delay_margin: float
    residual: float
    real_part: float
    T: float
    notes: list = field(default_factory=list)

    @property
    def label(self) -> str:
        return "exact loop" if self.pairs is None else f"{self.pairs}-pair model"

    @property
    def delay_margin_s(self) -> float:
        return self.delay_margin * self.T

    def to_dict(self) -> dict:
        return {"k": self.k, "ki": self.ki, "pairs": self.pairs, "crossover": self.crossover,
                "crossover_rad_s": self.crossover / self.T, "phase_deg": self.phase_deg,
                "delay_limit": self.delay_limit, "delay_limit_s": self.delay_limit * self.T,
                "phase_margin_deg": self.phase_margin_deg, "gain_margin": self.gain_margin,
                "modulus_margin": self.modulus_margin, "delay_margin": self.delay_margin,
                "delay_margin_s": self.delay_margin_s, "residual": self.residual, "real_part": self.real_part,
                "T": self.T, "notes": list(self.notes),
                "units": "w in 1/T (s_hat = j w), delays in T; *_rad_s in rad/s, *_s in s"}

    def table(self) -> tuple:
        """``(columns, rows)``: one row per crossover (shared by ``print``, Jupyter and the report)."""
        cols = ["crossover", "omega_c [1/T]", "omega_c [rad/s]", "phase of L [deg]", "delay limit [T]",
                "delay limit [ms]"]
        rows = [[i + 1, float(w), float(w / self.T), float(p), float(d), float(1e3 * d * self.T)]
                for i, (w, p, d) in enumerate(zip(self.crossover, self.phase_deg, self.delay_limit, strict=True))]
        return cols, rows

    def summary(self) -> str:
        dm = ("0 (the delay limits of the crossovers near the poles n^2 pi^2 tend to 0)" if self.pairs is None else
              f"{self.delay_margin:.6g} T = {1e3 * self.delay_margin_s:.4g} ms")
        return (f"{self.label}, k = {self.k:g}, k_I = {self.ki:g}: first gain crossover at omega_c = "
                f"{self.crossover[0]:.6g} (1/T) = {self.crossover[0] / self.T:.5g} rad/s, phase margin "
                f"{self.phase_margin_deg:.4g} deg, gain margin {format(self.gain_margin, 'g')}, modulus margin "
                f"{self.modulus_margin:.6g} (max |S| = {1 / self.modulus_margin:.6g}), delay margin {dm}")

    def __str__(self) -> str:
        cols, rows = self.table()
        lines = [self.summary(), "  ".join(f"{c:>16}" for c in cols)]
        lines += ["  ".join(f"{v:>16.6g}" if isinstance(v, float) else f"{v:>16}" for v in r) for r in rows]
        return "\n".join(lines + [f"note: {n}" for n in self.notes])

    def _display_table(self):
        return (self.summary(), *self.table())

    def plot(self, ax=None):
        """``|L(j w)|`` with the crossovers marked; returns the matplotlib Figure."""
        fig, ax = new_axes(ax)
        w = frequency_grid(self.k, float(self.crossover[-1]) * 1.2)
        L = loop_gain(self.k, self.ki, pairs=self.pairs)(1j * w)
        ax.loglog(w, np.abs(L), lw=1, label=rf"$|L(j\omega)|$, {self.label}")
        ax.loglog(self.crossover, np.ones_like(self.crossover), "o", ms=4, label="gain crossovers")
        ax.axhline(1.0, color="0.4", lw=0.6)
        ax.set_ylim(1e-3, 1e3)
        ax.set_xlabel(r"$\omega$ ($\hat s = j\omega$, units of $1/T$)")
        ax.set_ylabel(r"$|L(j\omega)|$")
        ax.legend(fontsize="small")
        return fig


def frequency_grid(k, w_max, *, points: int = 4000, per_interval: int = 60) -> np.ndarray:
    """A frequency grid that resolves every pole and zero below ``w_max``: ``points`` log-spaced from 0.01,
    ``per_interval`` more next to each pole and zero (for the zeros of G_yu at ``k``)."""
    n = max(int(math.sqrt(w_max) / math.pi) + 2, 2)
    poles = (np.arange(1, n + 1) * np.pi) ** 2
    crit = np.concatenate([poles, output_zero_roots(n, k=k).omega])
    t = np.geomspace(1e-6, 3e-2, per_interval // 2)
    near = (crit[:, None] * (1.0 + np.concatenate([-t, t])[None, :])).ravel()
    w = np.unique(np.concatenate([np.geomspace(1e-2, w_max, points), near]))
    return w[(w > 0) & (w <= w_max) & ~np.isin(w, poles)]


def loop_margins(k: float = 0.4, ki: float = 7.533, *, arm: Arm = PAPER_ARM, pairs: int | None = None,
                 poles: int = 10) -> LoopMargins:
    """Every gain crossover below the ``poles``-th pole and the margins of ``k_I l G_yu/s_hat``.

    Parameters
    ----------
    k : float
        Output weight, ``k < 1/2`` (the passive set, where each interval between a zero and a pole
        holds exactly one crossover; above it the loop is unstable anyway).
    ki : float
        Integral gain (> 0, dimensionless as in Eq. 28).
    pairs : int, optional
        Use the N-pair product of Eq. (25) (1 <= N <= 200) instead of the exact G_yu; then every one
        of its 2N + 1 crossovers is found.
    poles : int
        Exact loop only: find the crossovers below the ``poles``-th pole ``poles^2 pi^2``
        (``2 poles`` of them; 1 <= poles <= 200).

    Returns
    -------
    LoopMargins

    Examples
    --------
    >>> m = loop_margins(0.4, 7.533, poles=3)
    >>> len(m.crossover), m.phase_deg[:2].tolist(), m.gain_margin, round(m.modulus_margin, 12), m.delay_margin
    (6, [-90.0, 90.0], inf, 1.0, 0.0)
    """
    k = check_k(k)
    if not k < K_PASSIVE:
        raise InputError(f"k must be < 1/2 for the loop margins (the passive set; for k >= 1/2 the loop is not "
                         f"exponentially stable), got {k!r}")
    ki = check_ki(ki)
    G = G_yu(k, arm)
    gain = ki * arm.length
    if pairs is None:
        m = check_count("poles", poles, maximum=_PAIRS_MAX)
        p = (np.arange(1, m + 1) * np.pi) ** 2
        z = output_zero_roots(m, k=k).omega

        def value(w):
            return float(G(1j * w).real)
    else:
        m = check_count("pairs", pairs, maximum=_PAIRS_MAX)
        p = (np.arange(1, m + 1) * np.pi) ** 2
        zz = G.zero_z(m)  # beta_n^4: the factors 1 + s_hat^2/z_n of Eq. (25), real for k < 1/2
        if np.any(np.abs(np.imag(zz)) > 0):
            raise AssertionError(f"k = {k:g}: zeros of G_yu off the imaginary axis")
        zz = np.real(zz)
        z = np.sqrt(zz)
        g0 = G.dcgain()

        def value(w):  # the N-pair product on the axis, s_hat = j w (the same as G.product)
            return float(g0 * np.prod((1.0 - w * w / zz) / (1.0 - w * w / p**2)))

    def excess(w):  # k_I l |G(j w)| - w: negative at a zero, -> +inf at a pole, monotone in between
        return gain * abs(value(w)) - w

    ends = np.empty(2 * m + 1)
    ends[0] = 0.0
    ends[1::2] = z
    ends[2::2] = p
    roots = []
    for a, b in zip(ends[:-1], ends[1:], strict=True):
        width = b - a
        lo, hi = a + 1e-12 * width, b - 1e-9 * width  # inside: a zero or 0 at a, a pole at b (or the reverse)
        if excess(lo) * excess(hi) > 0:
            raise AssertionError(f"no sign change of k_I l |G| - w on ({a:.6g}, {b:.6g}): the interval between a "
                                 "zero and a pole must hold a crossover (is k < 1/2?)")
        roots.append(brent_root(excess, lo, hi, xtol=1e-14 * b, rtol=4 * np.finfo(float).eps, maxiter=200))
    if pairs is not None:  # after the last pole |L| falls from inf to 0 (G_N tends to a constant)
        lo = p[-1] * (1 + 1e-9)
        hi = 2.0 * p[-1]
        while excess(hi) > 0:
            hi *= 2.0
        roots.append(brent_root(excess, lo, hi, xtol=1e-14 * hi, rtol=4 * np.finfo(float).eps, maxiter=200))
    wc = np.array(roots)
    x = np.array([-value(w) / w for w in wc])  # the reactance X = -G/w: L = j k_I l X
    phase = np.where(x < 0, -90.0, 90.0)
    delay = np.radians(phase + 180.0) / wc
    residual = float(np.max(np.abs(gain * np.abs(x) - 1.0)))
    grid = frequency_grid(k, float(wc[-1]))
    if pairs is not None:
        grid = grid[~np.isin(grid, p)]
    Lg = loop_gain(k, ki, arm=arm, pairs=pairs)(1j * grid)
    real_part = float(np.max(np.abs(Lg.real) / np.abs(Lg)))
    notes = []
    if pairs is None:
        delay_margin = 0.0
        notes.append("the exact loop has a crossover between every zero and pole (|L| -> inf at s_hat = j n^2 pi^2); "
                     f"the delay limits fall like pi/(2 omega_c) ({delay[-2]:.3g} T at omega_c = {wc[-2]:.5g}): "
                     "the delay margin is 0")
    else:
        delay_margin = float(np.min(delay))
    with np.errstate(divide="ignore"):  # log 0 in the product form at its own zeros
        at_zeros = loop_gain(k, ki, arm=arm, pairs=pairs)(1j * z)  # L = 0 there: the closest approach to -1
    modulus = float(min(np.min(np.abs(1.0 + Lg)), np.min(np.abs(1.0 + at_zeros))))
    return LoopMargins(k, ki, pairs, wc, phase, delay, float(180.0 + phase[0]), math.inf, modulus, delay_margin,
                       residual, real_part, arm.T, notes)
