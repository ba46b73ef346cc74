r"""The smallest preload that keeps the contact force >= 0 through a manoeuvre, from the exact minimum of lambda.

While the tip stays on the surface the loop is linear, so a manoeuvre started from the steady state of contact
force ``p`` with the reference ``y_d = p + r(t)`` has ``lambda(t) = p + lambda_r(t)``, ``lambda_r`` the response from
rest to ``r``. With ``m = -min_t lambda_r(t) > 0`` (Fig. 5: the non-minimum-phase undershoot),

* a **reference offset** ``p >= m`` keeps ``lambda >= 0`` (the final force becomes ``1 + p``);
* a **preload with the same final force** (start at ``p``, ``y_d = p + (1 - p) r(t)``): ``p >= m/(1 + m)``;
* a **pre-stress of the contact** (a force ``F_0`` that presses the tip onto the surface independently of the arm,
  e.g. a preloaded spring or a magnet, outside the loop): the surface force is ``F_0 + lambda(t)``, so ``F_0 >= m``;
  neither the manoeuvre, the controller nor the steady torque change (a reference offset asks the motor for
  ``(1 + m)`` times the steady torque).

:func:`contact_preload` finds ``min lambda_r`` exactly: the modal engine at N, 2N, 4N modes (lambda converges like
``N^-3``), the minimum located on a grid and refined by successive zooms (to ``1e-9 s``), the interval where
``lambda_r < 0`` by bisection of its sign changes, and the error bound from the change between the two finest
resolutions (docs/sampled.md Sec. 9). With a sampled controller the same holds for its linear loop (no torque limit,
no noise); lambda then also varies between samples, which the zoom resolves.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.arm import PAPER_ARM, Arm
from ..ranges import T_END_RANGE
from ..validation import InputError, check_count, check_finite

__all__ = ["Preload", "contact_preload"]


@dataclass(frozen=True)
class Preload:
    """Result of :func:`contact_preload` (forces in N, times in s).

    Attributes
    ----------
    min_lambda : float
        ``min lambda_r(t)`` of the manoeuvre from rest (finest resolution).
    min_time : float
    negative : tuple of (t0, t1)
        The intervals where ``lambda_r < 0``.
    error_bound : float
        ``|min(4N) - min(2N)|``: a bound of the truncation error of ``min_lambda`` (the error itself is about
        ``1/7`` of it for an ``N^-3`` convergence).
    offset, same_final, pre_stress : float
        The smallest reference offset, preload with the same final force, and contact pre-stress.
    table : list of dict
        ``min_lambda`` and ``min_time`` per resolution.
    """

    k: float
    ki: float
    reference: str
    min_lambda: float
    min_time: float
    negative: list
    error_bound: float
    offset: float
    same_final: float
    pre_stress: float
    table: list
    controller: dict | None = None
    damping: float = 0.0
    notes: list = field(default_factory=list)

    @property
    def needed(self) -> bool:
        return self.min_lambda < 0

    def to_dict(self) -> dict:
        return {"k": self.k, "ki": self.ki, "reference": self.reference, "min_lambda": self.min_lambda,
                "min_time": self.min_time, "negative_intervals": [list(x) for x in self.negative],
                "time_negative": float(sum(b - a for a, b in self.negative)), "error_bound": self.error_bound,
                "preload": {"reference_offset": self.offset, "same_final_force": self.same_final,
                            "contact_pre_stress": self.pre_stress},
                "table": self.table, "controller": self.controller, "damping": self.damping, "notes": self.notes,
                "units": "N, s"}

    def __str__(self) -> str:
        lines = [f"Contact preload: k = {self.k:g}, k_I = {self.ki:g}, y_d = {self.reference}"
                 + (f", sampled at {self.controller['rate']:g} Hz" if self.controller else "")]
        lines.append(f"  min lambda(t) = {self.min_lambda:.9f} N at t = {1e3 * self.min_time:.4f} ms "
                     f"(bound of the truncation error {self.error_bound:.1e} N)")
        for a, b in self.negative:
            lines.append(f"  lambda < 0 for {1e3 * a:.4f} .. {1e3 * b:.4f} ms ({1e3 * (b - a):.4f} ms)")
        if self.needed:
            lines.append(f"  smallest reference offset      p = {self.offset:.9f} N   (final force 1 + p)")
            lines.append(f"  smallest preload, same final   p = {self.same_final:.9f} N   (start at p, end at the "
                         "same force)")
            lines.append(f"  smallest contact pre-stress  F_0 = {self.pre_stress:.9f} N   (outside the loop; "
                         "manoeuvre and steady torque unchanged)")
        else:
            lines.append("  lambda(t) >= 0 throughout: no preload needed")
        for row in self.table:
            lines.append(f"    {row['resolution']:>10}: min {row['min_lambda']:.12f} N at "
                         f"{1e3 * row['min_time']:.6f} ms")
        lines += [f"  note: {n}" for n in self.notes]
        return "\n".join(lines)


def _lam(run, times):
    """lambda at ``times`` (increasing, >= 0): the runs start at t = 0."""
    times = np.asarray(times, dtype=float)
    if times.size and times[0] <= 0.0:
        out = run(np.concatenate([[0.0], times[1:]])) if times.size > 1 else run(np.array([0.0, 1e-9]))[:1]
        return out[:times.size]
    return run(np.concatenate([[0.0], times]))[1:]


def _zoom_min(run, t0, width, rounds=6, n=41, t_max=np.inf):
    """Refine the minimum of lambda near t0 in (0, t_max]: grids of n points narrowing by 8 per round."""
    best_t = t0
    for _ in range(rounds):
        lo = max(best_t - width, 1e-12)
        ts = np.linspace(lo, min(best_t + width, t_max), n)
        v = _lam(run, ts)
        i = int(np.argmin(v))
        best_t, best_v = float(ts[i]), float(v[i])
        width /= 8.0
    return best_t, best_v


def _zeros(run, a, b, fa, rounds=5, n=21):
    """Sign changes of lambda in the brackets [a_i, b_i] (lambda(a_i) = fa_i), all refined together."""
    a, b, fa = (np.asarray(x, dtype=float).copy() for x in (a, b, fa))
    for _ in range(rounds):
        ts = np.linspace(a, b, n, axis=1)            # (edges, n)
        uniq, inv = np.unique(ts.ravel(), return_inverse=True)
        vals = _lam(run, uniq)[inv].reshape(ts.shape)
        for i in range(ts.shape[0]):
            flip = np.flatnonzero((vals[i, 1:] < 0) != (vals[i, :-1] < 0))
            if flip.size:
                j = flip[0]
                a[i], b[i] = ts[i, j], ts[i, j + 1]
    return 0.5 * (a + b)


def contact_preload(k: float = 0.4, ki: float = 7.533, t_end: float = 2.0, *, arm: Arm = PAPER_ARM, reference=None,
                    modes: int = 256, controller=None, damping: float | None = None, dt: float = 5e-5) -> Preload:
    """The exact minimum of lambda(t) of a manoeuvre from rest and the smallest preload that keeps lambda >= 0.

    Parameters
    ----------
    k, ki, t_end, arm, reference :
        As :func:`flexarm.simulate.simulate` (default: Fig. 5, Eq. 31).
    modes : int
        N: the minimum is computed with N, 2N and 4N modes.
    controller, damping :
        A linear :class:`~flexarm.simulate.SampledController` (no torque limit, no noise) and its plant's
        damping (default: the arm's structural damping).
    dt : float
        Step [s] of the grid on which the minimum and the sign changes are first located.
    """
    from . import MAX_SAMPLES, simulate, time_grid

    N = check_count("modes", modes, maximum=2500)
    dt = check_finite("dt", dt)
    t_end = T_END_RANGE.check("t_end", t_end)
    if 0 < t_end < dt:
        raise InputError(f"t_end = {t_end:g} s is shorter than the {dt:g} s grid that locates the minimum; lengthen "
                         "t_end (or give a smaller dt)", "t_end")
    if dt > 0 and t_end / dt + 1 > MAX_SAMPLES:  # the grid's length is set by t_end here (dt is the locating step)
        raise InputError(f"t_end = {t_end:g} s gives {t_end / dt:.3g} samples of the {dt:g} s grid that locates the "
                         f"minimum, more than {MAX_SAMPLES}; shorten t_end to at most {(MAX_SAMPLES - 1) * dt:.7g} s",
                         "t_end")
    if damping is None:
        damping = arm.damping
    if controller is not None and not controller.linear:
        raise InputError("the preload follows from superposition: the controller must be linear (no torque_limit, "
                         "no noise)")
    grid = time_grid(t_end, dt)
    ref = reference if reference is not None else "1 - exp(-10*t)"

    def runner(n):
        def run(t):
            kw = {"controller": controller, "damping": damping} if controller is not None else {}
            return simulate(k, ki, float(t[-1]), arm=arm, reference=ref, modes=n, t=t, estimate_error=False,
                            **kw).lam
        return run

    table = []
    result = None
    for n in (N, 2 * N, 4 * N):
        run = runner(n)
        lam = run(grid)
        j = int(np.argmin(lam))
        width = 2 * dt if controller is None else min(2 * dt, 1.0 / controller.rate)
        t_min, v_min = _zoom_min(run, float(grid[j]), width, rounds=5, t_max=float(grid[-1]))
        table.append({"resolution": f"{n} modes", "modes": n, "min_lambda": v_min, "min_time": t_min})
        if result is None:
            result = (run, lam)
        elif len(table) == 2:
            change = np.abs(lam - result[1])      # N -> 2N on the grid: the resolution of lambda's sign
    v_min, t_min = table[-1]["min_lambda"], table[-1]["min_time"]
    bound = abs(table[2]["min_lambda"] - table[1]["min_lambda"])
    # the intervals where lambda < 0 (sign changes on the grid, refined together), at N modes
    run, lam = result
    s = lam < 0
    edges = np.flatnonzero(s[1:] != s[:-1])
    tz = _zeros(run, grid[edges], grid[edges + 1], lam[edges]) if edges.size else np.zeros(0)
    spans = []
    start = None
    for i, z in zip(edges, tz, strict=True):
        if not s[i]:
            start = (float(z), i + 1)
        else:
            spans.append((start if start is not None else (0.0, 0), (float(z), i)))
            start = None
    if start is not None:
        spans.append((start, (float(grid[-1]), grid.size - 1)))
    # keep the intervals whose depth exceeds ten times the change N -> 2N there (the others are not resolved)
    neg, unresolved = [], 0
    for (a, ia), (b, ib) in spans:
        sl = slice(ia, ib + 1)
        depth = -float(np.min(lam[sl])) if ib >= ia else 0.0
        if depth > 10 * float(np.max(change[max(ia - 1, 0):ib + 2])):
            neg.append((a, b))
        else:
            unresolved += 1
    m = -v_min
    notes = []
    if unresolved:
        notes.append(f"{unresolved} sign change interval(s) shallower than 10 times the change N -> 2N left out "
                     "(not resolved)")
    if controller is not None:
        notes.append("sampled loop: lambda between samples included (the zoom resolves the ringing after each jump)")
    if damping == 0.0 and controller is not None:
        notes.append("undamped sampled loop: unstable; the minimum is that of this finite horizon")
    desc = str(ref)
    return Preload(float(k), float(ki), desc, v_min, t_min, neg, bound, max(m, 0.0),
                   max(m, 0.0) / (1 + max(m, 0.0)), max(m, 0.0), table,
                   None if controller is None else controller.to_dict(), float(damping), notes)

