r"""All closed-loop poles of the integral force loop in a disc, found completely, and the high modes.

:func:`closed_loop_poles` solves the integrator and the modes in
``|s_hat| <= radius`` (:func:`flexarm.control.continuation.mode_poles`), then checks
completeness with the argument principle: the winding number of the
characteristic function chi on ``|s_hat| = radius`` (:func:`count_zeros`) must
equal the number of poles found; if it does not, the recursive rectangle
search :func:`search_missing` (winding numbers + Newton) recovers the missing
ones, or :class:`flexarm.control.continuation.PoleCountError` is raised. Every pole
comes with its scaled residual and the result with the stability degree over
*all* poles (:func:`flexarm.control.stability.stability_degree`).

:func:`high_mode_study` lists the exact poles of modes 1..N of G_yu against
the asymptotic formula of :mod:`flexarm.control.highmodes`.

Units: ``s_hat = T s``, ``T = sqrt(rho l^4 / EI)``; the poles are given in
1/T and in physical units (:mod:`flexarm.control`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from ..analysis.contour import ContourError, circle, rectangle, winding_number
from ..display import TableDisplay, new_axes
from ..model.arm import PAPER_ARM, Arm
from ..ranges import RADIUS_RANGE
from ..validation import check_count
from .continuation import PoleCountError, characteristic, mode_poles, newton, relative_residual
from .highmodes import yu_asymptotic_decay, yu_mode_constants, yu_tail
from .plant import YuPlant, as_plant
from .regime import check_ki, k_regime
from .stability import StabilityDegree, stability_degree

__all__ = [
    "ClosedLoopPoles",
    "HighModeStudy",
    "closed_loop_poles",
    "closed_loop_poles_many",
    "count_zeros",
    "high_mode_study",
    "search_missing",
]


# ---------------------------------------------------------------------------
# counting and region search
# ---------------------------------------------------------------------------


def count_zeros(plant, ki, path, n0=256):
    """Argument-principle count of the zeros of chi inside the closed ``path``.

    ``path`` is a :class:`flexarm.analysis.contour.Winding`.
    """
    return winding_number(lambda z: characteristic(plant, z, ki, derivative=True)[:2], path, n0=n0,
                          with_derivative=True)


def search_missing(plant, ki, known, radius, depth=0, box=None, out=None):
    """Recursive rectangle search for roots of chi in the box not in ``known`` (full plane, both halves).

    ``box = (x0, x1, y0, y1)`` (default: the square around ``|s_hat| <= radius``);
    each box whose winding number exceeds the known roots inside is searched by
    Newton from its centre or split in four. Returns the list of roots found
    (``depth`` and ``out`` belong to the recursion).
    """
    if out is None:
        out = []
    if box is None:
        box = (-radius * 1.0000137, radius * 1.0000071, -radius * 1.0000093, radius * 1.0000113)
    x0, x1, y0, y1 = box
    try:
        w = count_zeros(plant, ki, rectangle(x0, x1, y0, y1))
    except ContourError:
        if depth > 14:
            return out
        dx = (x1 - x0) * 1.3e-3
        return search_missing(plant, ki, known, radius, depth + 1, (x0 - dx, x1 + dx, y0 - dx, y1 + dx), out)
    pts = np.concatenate([known, np.array(out, complex)]) if out else known
    inside = np.sum((pts.real > x0) & (pts.real < x1) & (pts.imag > y0) & (pts.imag < y1))
    missing = w.count - inside
    if missing <= 0 or depth > 14:
        return out
    size = max(x1 - x0, y1 - y0)
    if missing == 1 or size < 1e-6 * radius:
        c = np.array([0.5 * (x0 + x1) + 0.5j * (y0 + y1)])
        for start in (c, c + 0.25 * (x1 - x0), c + 0.25j * (y1 - y0)):
            r, conv = newton(plant, ki, start, maxiter=60)
            z = r[0]
            if conv[0] and x0 < z.real < x1 and y0 < z.imag < y1 and (pts.size == 0 or np.min(np.abs(pts - z)) >
                                                                     1e-9 * (1 + abs(z))):
                out.append(z)
                if missing == 1:
                    return out
                break
    xm = 0.5 * (x0 + x1) + (x1 - x0) * 0.0123
    ym = 0.5 * (y0 + y1) + (y1 - y0) * 0.0171
    for b in ((x0, xm, y0, ym), (xm, x1, y0, ym), (x0, xm, ym, y1), (xm, x1, ym, y1)):
        search_missing(plant, ki, known, radius, depth + 1, b, out)
    return out


# ---------------------------------------------------------------------------
# all poles in a disc
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class ClosedLoopPoles(TableDisplay):
    """Closed-loop poles in ``|s_hat| <= radius`` (Im >= 0, sorted by |Im|) and the stability degree.

    Attributes
    ----------
    s_hat : ndarray of complex
        Poles (dimensionless); the conjugates are poles too.
    mode : ndarray of int
        0 for the integrator pole, n for the pole that starts at open-loop
        pole n (at k_I = 0), -1 for a pole found only by the region search.
    residual : ndarray
        ``|chi| / (|s den| + k_I l |num|)`` at each pole (scaled form).
    ki, radius, T : float
    count_check : dict
        ``{"radius", "winding_number", "poles_counted", "agree", ...}``.
    stability_degree : StabilityDegree
    plant : str
    warnings : list of str
    """

    s_hat: np.ndarray
    mode: np.ndarray
    residual: np.ndarray
    ki: float
    radius: float
    T: float
    count_check: dict
    stability_degree: StabilityDegree
    plant: str
    k: float | None = None
    warnings: list = field(default_factory=list)
    info: dict = field(default_factory=dict)

    def _display_table(self):
        sd = self.stability_degree
        rows = [["integrator" if m == 0 else int(m), complex(p), float(p.imag / self.T), float(-p.real / self.T),
                 float(r)] for p, m, r in zip(self.s_hat, self.mode, self.residual, strict=True)]
        return (f"{self.plant}, k_I = {self.ki:g}: {len(self)} poles in |s_hat| <= {self.radius:g} (Im >= 0); "
                f"stability degree {sd.value:.6g} (1/T) = {sd.per_second:.5g} 1/s, limited by {sd.limited_by}",
                ["mode", "s_hat", "frequency [rad/s]", "decay [1/s]", "residual"], rows)

    @property
    def decay_rate(self) -> np.ndarray:
        """``-Re s_hat`` (1/T units)."""
        return -self.s_hat.real

    @property
    def frequency(self) -> np.ndarray:
        """``Im s_hat`` (1/T units)."""
        return self.s_hat.imag

    @property
    def damping(self) -> np.ndarray:
        """Damping ratio ``-Re p / |p|``."""
        return -self.s_hat.real / np.abs(self.s_hat)

    @property
    def s(self) -> np.ndarray:
        """Poles in physical units ``s = s_hat / T`` [1/s]."""
        return self.s_hat / self.T

    def __len__(self) -> int:
        return len(self.s_hat)

    def to_dict(self) -> dict:
        poles = []
        for p, m, r in zip(self.s_hat, self.mode, self.residual, strict=True):
            poles.append({
                "re": float(p.real), "im": float(p.imag), "s_hat": [float(p.real), float(p.imag)],
                "decay_rate": float(-p.real), "freq_rad_s": float(p.imag / self.T),
                "decay_rate_per_s": float(-p.real / self.T), "damping": float(-p.real / abs(p)),
                "mode": "integrator" if m == 0 else (int(m) if m > 0 else "search"), "residual": float(r),
            })
        return {
            "plant": self.plant, "k": self.k, "ki": self.ki, "radius": self.radius, "T": self.T,
            "units": "re, im, decay_rate in 1/T (s_hat = T s); freq_rad_s = im/T; decay_rate_per_s = -re/T",
            "poles": poles, "stability_degree": self.stability_degree.value,
            "stability_degree_per_s": self.stability_degree.per_second,
            "stability_degree_detail": self.stability_degree.to_dict(),
            "count_check": self.count_check, "max_residual": float(np.max(self.residual)) if len(self) else 0.0,
            "warnings": list(self.warnings),
        }

    def __str__(self) -> str:
        sd = self.stability_degree
        lines = [f"Closed-loop poles, {self.plant}, k_I = {self.ki:g}, |s_hat| <= {self.radius:g} "
                 f"({2 * np.sum(self.s_hat.imag > 0) + np.sum(self.s_hat.imag == 0)} poles; argument principle: "
                 f"{self.count_check['winding_number']}, {'agrees' if self.count_check['agree'] else 'DISAGREES'})",
                 f"{'mode':>10} {'Re s_hat':>14} {'Im s_hat':>14} {'freq rad/s':>12} {'decay 1/s':>12} "
                 f"{'damping':>9} {'residual':>9}"]
        for p, m, r in zip(self.s_hat, self.mode, self.residual, strict=True):
            ml = "integrator" if m == 0 else str(m)
            lines.append(f"{ml:>10} {p.real:14.8g} {p.imag:14.8g} {p.imag / self.T:12.6g} {-p.real / self.T:12.6g} "
                         f"{-p.real / abs(p):9.4g} {r:9.1e}")
        lines.append(f"stability degree {sd.value:.8g} (1/T) = {sd.per_second:.6g} 1/s, limited by {sd.limited_by}"
                     + ("" if sd.attained else " (a limit, not attained)"))
        lines += [f"Warning: {w}" for w in self.warnings]
        return "\n".join(lines)

    def plot(self, ax=None):
        """Pole map in the s_hat plane (both halves); returns the matplotlib Figure."""
        fig, ax = new_axes(ax)
        p = np.concatenate([self.s_hat, np.conj(self.s_hat[self.s_hat.imag > 0])])
        ax.plot(p.real, p.imag, "x", color="C3", label=f"closed loop, k_I = {self.ki:g}")
        ax.axvline(-self.stability_degree.value, color="0.5", ls=":", lw=1, label="-stability degree")
        ax.axvline(0, color="k", lw=0.6)
        ax.set_xlabel("Re s_hat")
        ax.set_ylabel("Im s_hat")
        ax.set_title(self.plant)
        ax.legend(fontsize="small")
        return fig


def _plant_warnings(plant) -> list:
    if isinstance(plant, YuPlant):
        msg = k_regime(plant.k)[2]
        return [msg] if msg else []
    return []


def closed_loop_poles(plant_or_k, ki: float, *, radius: float = 2000.0, arm: Arm = PAPER_ARM,
                      count_check: bool = True) -> ClosedLoopPoles:
    """All closed-loop poles of ``1 + (k_I l / s_hat) G(s_hat) = 0`` (Eq. 29) in ``|s_hat| <= radius``.

    Parameters
    ----------
    plant_or_k : float or plant
        The output weight k (then the plant is G_yu, Eq. 20) or any object of
        the plant protocol (:mod:`flexarm.control.plant`).
    ki : float
        Integral gain k_I > 0 (dimensionless; ``u(t) = (k_I l/T) int (y_d - y) dt``).
    radius : float
        Region ``|s_hat| <= radius`` (default 2000).
    arm : Arm
        Used when ``plant_or_k`` is k.
    count_check : bool
        Confirm completeness with the argument principle on ``|s_hat| = radius``.

    Returns
    -------
    ClosedLoopPoles

    Raises
    ------
    PoleCountError
        If the count on the boundary disagrees even after the region search.

    Examples
    --------
    >>> cl = closed_loop_poles(0.4, 7.533, radius=100)
    >>> len(cl), cl.count_check["agree"]
    (4, True)
    """
    plant = as_plant(plant_or_k, arm)
    ki = check_ki(ki)
    radius = RADIUS_RANGE.check("radius", radius)
    T = getattr(getattr(plant, "arm", arm), "T", arm.T)
    msgs = _plant_warnings(plant)
    nmax = plant.mode_count(radius * 1.05 + 4.0 * ki * plant.length * 2.0 + 50.0) + 2
    nmax = min(nmax, getattr(plant, "max_modes", nmax))
    poles, labels, info = mode_poles(plant, ki, nmax)
    keep_all = (poles, labels)
    sel = np.abs(poles) <= radius
    poles, labels = poles[sel], labels[sel]
    check = {"radius": radius}
    if count_check:
        r_used = radius
        w = None
        for attempt in range(4):
            try:
                # the distance-to-zero refinement keeps the count safe for poles close to the circle
                w = count_zeros(plant, ki, circle(0.0, r_used), n0=max(512, 8 * (2 * nmax + 1)))
                break
            except ContourError:
                r_used = radius * (1.0 + 1e-4 * (attempt + 1))
        if w is None:
            raise PoleCountError(f"the circle |s_hat| = {radius:g} passes through a closed-loop pole; "
                                 "change the radius slightly")
        if r_used != radius:
            sel = np.abs(keep_all[0]) <= r_used
            poles, labels = keep_all[0][sel], keep_all[1][sel]
        counted = int(2 * np.sum(poles.imag > 0) + np.sum(poles.imag == 0))
        found_extra = 0
        if w.count != counted:
            full = np.concatenate([poles, np.conj(poles[poles.imag > 0])])
            extra = np.array(search_missing(plant, ki, full, r_used), dtype=complex)
            extra = np.where(np.abs(extra.imag) < 1e-12 * np.abs(extra), extra.real + 0j, extra)  # snap reals first
            extra = extra[(extra.imag >= 0) & (np.abs(extra) <= r_used)]
            found_extra = int(extra.size)
            poles = np.concatenate([poles, extra])
            labels = np.concatenate([labels, -np.ones(extra.size, int)])
            counted = int(2 * np.sum(poles.imag > 0) + np.sum(poles.imag == 0))
        check = {"radius": float(r_used), "winding_number": int(w.count), "winding_raw": float(w.raw),
                 "poles_counted": counted, "agree": int(w.count) == counted, "contour_points": int(w.points),
                 "min_rel_abs": float(w.min_rel_abs), "found_by_search": found_extra}
        if not check["agree"]:
            raise PoleCountError(f"argument principle counts {w.count} closed-loop poles in |s_hat| <= {r_used:g} "
                                 f"but {counted} were found; try a slightly different radius or k_I")
    else:
        check.update(winding_number=None, poles_counted=int(2 * np.sum(poles.imag > 0) + np.sum(poles.imag == 0)),
                     agree=None)
    order = np.lexsort((poles.real, np.abs(poles.imag)))
    poles, labels = poles[order], labels[order]
    res = relative_residual(plant, poles, ki) if poles.size else np.zeros(0)
    sd = stability_degree(plant, ki, arm=arm, poles=keep_all)
    return ClosedLoopPoles(poles, labels, res, ki, radius, T, check, sd, plant.describe(),
                           getattr(plant, "k", None), msgs, info)


def closed_loop_poles_many(plant_or_k, ki_values, *, radius: float = 2000.0, arm: Arm = PAPER_ARM) -> list:
    """:func:`closed_loop_poles` at many gains of one plant: ``[closed_loop_poles(plant, ki) for ki in ki_values]``.

    For G_yu the gains are solved together (:func:`flexarm.control.batch.yu_stability_degrees`: each
    gain continued in k_I from its neighbour), with the same modes, the same argument-principle count
    on ``|s_hat| = radius`` and the same stability degree (poles to rounding); a gain whose count
    disagrees (or that the batch cannot finish) is solved alone by :func:`closed_loop_poles`. Other
    plants are solved gain by gain.
    """
    from .batch import yu_stability_degrees

    plant = as_plant(plant_or_k, arm)
    kis = [check_ki(x) for x in np.atleast_1d(ki_values)]
    radius = RADIUS_RANGE.check("radius", radius)
    if not isinstance(plant, YuPlant) or not kis:
        return [closed_loop_poles(plant, x, radius=radius, arm=arm) for x in kis]
    T = plant.arm.T
    l = plant.length
    nmax = np.array([plant.mode_count(radius * 1.05 + 4.0 * x * l * 2.0 + 50.0) + 2 for x in kis])
    b = yu_stability_degrees(np.full(len(kis), plant.k), np.array(kis), l, certify=False, n_first=nmax,
                             keep_roots=True)
    pt, lab, val = b.roots
    msgs = _plant_warnings(plant)
    out = []
    for i, ki in enumerate(kis):
        mine = (pt == i) & (lab <= nmax[i])
        if b.failed[i] or not np.any(mine):
            out.append(closed_loop_poles(plant, ki, radius=radius, arm=arm))
            continue
        o = np.argsort(lab[mine], kind="stable")  # the order of mode_poles: by label
        poles_all, labels_all = val[mine][o], lab[mine][o]
        r_used, w = radius, None
        for attempt in range(4):
            try:
                w = count_zeros(plant, ki, circle(0.0, r_used), n0=max(512, 8 * (2 * int(nmax[i]) + 1)))
                break
            except ContourError:
                r_used = radius * (1.0 + 1e-4 * (attempt + 1))
        sel = np.abs(poles_all) <= r_used
        poles, labels = poles_all[sel], labels_all[sel]
        counted = int(2 * np.sum(poles.imag > 0) + np.sum(poles.imag == 0))
        if w is None or w.count != counted:  # the region search of closed_loop_poles decides
            out.append(closed_loop_poles(plant, ki, radius=radius, arm=arm))
            continue
        check = {"radius": float(r_used), "winding_number": int(w.count), "winding_raw": float(w.raw),
                 "poles_counted": counted, "agree": True, "contour_points": int(w.points),
                 "min_rel_abs": float(w.min_rel_abs), "found_by_search": 0}
        order = np.lexsort((poles.real, np.abs(poles.imag)))
        poles, labels = poles[order], labels[order]
        res = relative_residual(plant, poles, ki) if poles.size else np.zeros(0)
        n = int(b.modes_computed[i])
        sd = StabilityDegree(float(b.value[i]), float(b.value[i]) / T, bool(b.attained[i]), b.limited_by(i), n,
                             yu_tail(plant.k, ki, n + 1))
        out.append(ClosedLoopPoles(poles, labels, res, ki, radius, T, check, sd, plant.describe(), plant.k, msgs,
                                   {"solved_with_neighbours": True}))
    return out


# ---------------------------------------------------------------------------
# high modes
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class HighModeStudy(TableDisplay):
    """Exact decay rates of modes 1..N against the asymptotic formula.

    Attributes
    ----------
    n : ndarray of int
    s_hat : ndarray of complex
        Exact closed-loop poles (Newton on chi to 1e-14).
    decay : ndarray
        ``-Re s_hat``.
    limit : ndarray
        ``k_I (1 - k + k(-1)^n)``: k_I (1 - 2k) odd, k_I even.
    asymptotic : ndarray
        Decay from the two-term formula (with the B^-3 term).
    k, ki : float
    """

    n: np.ndarray
    s_hat: np.ndarray
    decay: np.ndarray
    limit: np.ndarray
    asymptotic: np.ndarray
    k: float
    ki: float

    def _display_table(self):
        idx = sorted(set(range(min(6, len(self.n)))) | set(range(max(len(self.n) - 4, 0), len(self.n))))
        rows = [[int(self.n[i]), float(self.decay[i]), float(self.limit[i]), float(self.asymptotic[i])] for i in idx]
        return (f"High modes at k = {self.k:g}, k_I = {self.ki:g} (first and last of {len(self.n)}); approach "
                f"{self.approach}", ["n", "decay -Re s_hat", "limit", "asymptotic"], rows)

    @property
    def approach(self) -> dict:
        """Per parity: 'below' or 'above' (sign of decay - limit over the last 10 modes of that parity)."""
        out = {}
        for name, m in (("odd", self.n % 2 == 1), ("even", self.n % 2 == 0)):
            d = (self.decay - self.limit)[m][-10:]
            out[name] = "below" if np.all(d < 0) else ("above" if np.all(d > 0) else "mixed")
        return out

    def to_dict(self) -> dict:
        half = len(self.n) // 2
        return {"k": self.k, "ki": self.ki, "n": self.n, "decay": self.decay, "limit": self.limit,
                "asymptotic": self.asymptotic, "approach": self.approach,
                "max_asymptotic_error_last_half": float(np.max(np.abs(self.decay - self.asymptotic)[half:]))}

    def __str__(self) -> str:
        lim = self.ki * (1 - 2 * self.k)
        lines = [f"High-mode decay rates, k = {self.k:g}, k_I = {self.ki:g} (limits: odd {lim:.6g},"
                 f" even {self.ki:.6g}; approach {self.approach})", f"{'n':>6} {'decay':>16} {'limit-decay':>14} "
                 f"{'asym-exact':>12}"]
        idx = sorted(set(list(range(min(8, len(self.n)))) + list(range(max(0, len(self.n) - 4), len(self.n)))))
        for i in idx:
            lines.append(f"{self.n[i]:>6} {self.decay[i]:16.12g} {self.limit[i] - self.decay[i]:14.4e} "
                         f"{self.asymptotic[i] - self.decay[i]:12.2e}")
        return "\n".join(lines)

    def plot(self, ax=None):
        fig, ax = new_axes(ax)
        for name, m, c in (("odd", self.n % 2 == 1, "C0"), ("even", self.n % 2 == 0, "C1")):
            ax.plot(self.n[m], self.decay[m], ".", color=c, ms=3, label=f"{name} modes, exact")
            ax.plot(self.n[m], self.limit[m], "-", color=c, lw=0.8)
        ax.set_xscale("log")
        ax.set_xlabel("mode n")
        ax.set_ylabel("decay rate -Re s_hat")
        ax.set_title(f"k = {self.k:g}, k_I = {self.ki:g}: decay -> k_I(1-2k) (odd), k_I (even)")
        ax.legend(fontsize="small")
        return fig


def high_mode_study(k: float, ki: float, count: int = 500, *, arm: Arm = PAPER_ARM) -> HighModeStudy:
    """Exact closed-loop poles of modes 1..count of G_yu and their asymptotics."""
    count = check_count("count", count, maximum=1_000_000)
    plant = YuPlant(k, arm)
    ki = check_ki(ki)
    poles, labels, _ = mode_poles(plant, ki, count)
    m = labels > 0
    order = np.argsort(labels[m])
    n = labels[m][order]
    s = poles[m][order]
    c, _ = yu_mode_constants(n, plant.k)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        asym = yu_asymptotic_decay(n, plant.k, ki)
    return HighModeStudy(n, s, -s.real, ki * c, asym, plant.k, ki)
