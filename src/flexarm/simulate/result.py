"""The result of a closed-loop simulation: the signals as attributes, metrics, plot, dict and CSV export."""

from __future__ import annotations

import io
from dataclasses import dataclass, field

import numpy as np

from ..display import TableDisplay
from ..model.arm import Arm

__all__ = ["CSV_COLUMNS", "SIGNALS", "SimulationResult"]

#: time signals (key, unit, description); ``lambda`` is the attribute ``lam``
SIGNALS = (
    ("lambda", "N", "contact force"),
    ("y", "N", "output y = (k-1)[EI v_xxx(0) + lambda] + lambda (Eq. 18)"),
    ("y_d", "N", "reference"),
    ("u", "N m", "root bending moment EI v_xx(0,t) (plant input)"),
    ("tau", "N m", "joint torque tau = I_h theta_ddot + u (Eq. 19)"),
    ("theta", "rad", "joint angle"),
    ("shear", "N", "root shear EI v_xxx(0,t)"),
    ("theta_dot", "rad/s", "joint rate"),
    ("theta_ddot", "rad/s^2", "joint acceleration"),
    ("vxx0", "1/m", "root curvature v_xx(0,t)"),
)
#: CSV column order (then one column per deflection position, ``v(x=...)``)
CSV_COLUMNS = ("t",) + tuple(s[0] for s in SIGNALS)
_UNITS = {k: u for k, u, _ in SIGNALS} | {"t": "s"}


@dataclass(eq=False)
class SimulationResult(TableDisplay):
    """Closed-loop time response (SI units) with its metrics and the engine's error estimate.

    Attributes
    ----------
    t : ndarray (nt,)
        Times [s].
    lam, y, y_d, u, tau, theta, shear, theta_dot, theta_ddot, vxx0 : ndarray (nt,)
        Signals (see :data:`SIGNALS`); ``u = EI v_xx(0, t)``.
    v : ndarray (nt, nx) or None
        Deflection ``v(x, t)`` [m] at positions ``x`` [m].
    method : str
        "modal", "product" or "fem".
    arm : Arm
    k, ki : float
    resolution : dict
        ``{"modes": N}`` or ``{"elements": E}``.
    error_estimate : dict or None
        Per signal: ``max_abs_change`` when the resolution is doubled (modal,
        product) or halved (fem), ``relative`` (to the signal's largest magnitude),
        ``observed_order`` (from three resolutions) and ``converging``.
    metrics, contact, final, static : dict
    warnings : list of str
    info : dict
        Engine details (closed-loop stability degree, root checks, reading of Fig. 6, ...).
    extra : dict
        Further signals of an engine, by CSV name (the sampled controller's ``y_sample`` and
        ``u_integrator``); written after the standard columns.
    """

    t: np.ndarray
    lam: np.ndarray
    y: np.ndarray
    y_d: np.ndarray
    u: np.ndarray
    tau: np.ndarray
    theta: np.ndarray
    shear: np.ndarray
    theta_dot: np.ndarray
    theta_ddot: np.ndarray
    vxx0: np.ndarray
    method: str
    arm: Arm
    k: float
    ki: float
    resolution: dict
    reference: str = ""
    v: np.ndarray | None = None
    x: np.ndarray | None = None
    error_estimate: dict | None = None
    metrics: dict = field(default_factory=dict)
    contact: dict = field(default_factory=dict)
    final: dict = field(default_factory=dict)
    static: dict | None = None
    warnings: list = field(default_factory=list)
    info: dict = field(default_factory=dict)
    extra: dict = field(default_factory=dict)

    # -- access ---------------------------------------------------------------------------------
    def _display_table(self):
        est = self.error_estimate or {}
        rows = []
        for key, unit, _ in SIGNALS:
            if key == "y_d":
                continue
            s = self[key]
            e = est.get(key, {}).get("max_abs_change") if key in est else None
            rows.append([key, unit, float(s[-1]), (self.static or {}).get(key), float(s.min()), float(s.max()), e])
        head = self.summary(warnings=False).splitlines()[0]
        return head, ["signal", "unit", "final", "static", "min", "max", "est. error"], rows

    def __getitem__(self, key: str) -> np.ndarray:
        """Signals by their CSV name (``res["lambda"]``)."""
        if key == "lambda":
            return self.lam
        if key in CSV_COLUMNS:
            return getattr(self, key)
        if key == "v" and self.v is not None:
            return self.v
        if key in self.extra:
            return self.extra[key]
        raise KeyError(key)

    @property
    def contact_lost(self) -> bool:
        """True when lambda(t) < 0 at some sample (a real arm would leave the surface)."""
        return bool(self.contact.get("lost", False))

    def signals(self) -> dict:
        return {key: self[key] for key in CSV_COLUMNS}

    # -- export ---------------------------------------------------------------------------------
    def to_dict(self, samples: bool = False) -> dict:
        """JSON-ready summary; with ``samples=True`` also every signal."""
        d = {
            "method": self.method,
            "arm": self.arm.to_dict(),
            "k": self.k,
            "ki": self.ki,
            "resolution": dict(self.resolution),
            "reference": self.reference,
            "t_end": float(self.t[-1]),
            "samples": int(self.t.size),
            "final": dict(self.final),
            "static": None if self.static is None else dict(self.static),
            "metrics": dict(self.metrics),
            "contact": dict(self.contact),
            "error_estimate": None if self.error_estimate is None else dict(self.error_estimate),
            "warnings": list(self.warnings),
            "info": dict(self.info),
        }
        if samples:
            d["signals"] = {key: self[key] for key in CSV_COLUMNS}
            d["signals"].update(self.extra)
            if self.v is not None:
                d["signals"]["v"] = self.v
                d["x"] = self.x
        return d

    def csv_header(self) -> list[str]:
        cols = list(CSV_COLUMNS) + list(self.extra)
        if self.v is not None:
            cols += [f"v(x={xi:.6g})" for xi in self.x]
        return cols

    def to_csv(self) -> str:
        """CSV text: ``t, lambda, y, y_d, u, tau, theta, ...`` (SI units), then ``v(x=...)`` columns."""
        data = [self[key] for key in CSV_COLUMNS] + [self.extra[key] for key in self.extra]
        if self.v is not None:
            data += list(self.v.T)
        buf = io.StringIO()
        np.savetxt(buf, np.column_stack(data), delimiter=",", fmt="%.12g",
                   header=",".join(self.csv_header()), comments="")
        return buf.getvalue()

    def write_csv(self, path):
        """Write :meth:`to_csv` atomically."""
        from ..fileio import write_atomic

        return write_atomic(path, self.to_csv())

    # -- display --------------------------------------------------------------------------------
    def plot(self, fig=None, *, label: str | None = None):
        """The three panels of Figs. 5/6: (a) lambda and y_d, (b) tau and EI v_xx(0,t), (c) theta."""
        if fig is None:
            import matplotlib.pyplot as plt

            fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
        else:
            axes = fig.axes if len(fig.axes) >= 3 else fig.subplots(3, 1, sharex=True)
        lab = label or f"{self.method} ({self._res_text()})"
        a, b, c = axes[:3]
        a.plot(self.t, self.lam, label=f"lambda, {lab}")
        a.plot(self.t, self.y_d, "--", label="y_d")
        a.set_ylabel("contact force [N]")
        a.set_title("(a) lambda(t) and y_d(t)", fontsize=10)
        b.plot(self.t, self.tau, label=f"tau, {lab}")
        b.plot(self.t, self.u, "--", label="EI v_xx(0,t)")
        b.set_ylabel("[N m]")
        b.set_title("(b) tau(t) and EI v_xx(0,t)", fontsize=10)
        c.plot(self.t, self.theta, label=f"theta, {lab}")
        c.set_ylabel("joint angle [rad]")
        c.set_xlabel("t [s]")
        c.set_title("(c) theta(t)", fontsize=10)
        for ax in (a, b, c):
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=8, loc="best")
        fig.suptitle(f"k = {self.k:g}, k_I = {self.ki:g}; {self.reference}", fontsize=10)
        fig.set_layout_engine("tight")  # laid out when drawn (once)
        return fig

    def _res_text(self):
        return ", ".join(f"{k}={v}" for k, v in self.resolution.items())

    def __str__(self) -> str:
        return self.summary()

    def summary(self, warnings: bool = True) -> str:
        """The readable table of :meth:`__str__` (optionally without the warning lines)."""
        lines = [f"Simulation ({self.method}, {self._res_text()}): k = {self.k:g}, k_I = {self.ki:g}, "
                 f"t = 0..{self.t[-1]:g} s ({self.t.size} samples); y_d = {self.reference}"]
        est = self.error_estimate or {}
        lines.append(f"  {'signal':<11} {'final':>13} {'static':>13} {'min':>12} {'max':>12} {'est. error':>11}")
        for key, unit, _ in SIGNALS:
            if key == "y_d":
                continue
            s = self[key]
            st = (self.static or {}).get(key)
            e = est.get(key, {}).get("max_abs_change") if key in est else None
            conv = "" if key not in est or est[key].get("converging", True) else " (not converging)"
            lines.append(f"  {key:<11} {s[-1]:>13.6g} {('-' if st is None else f'{st:.6g}'):>13} {s.min():>12.4g} "
                         f"{s.max():>12.4g} {('-' if e is None else f'{e:.2e}'):>11}{conv}  [{unit}]")
        m = self.metrics
        if m:
            def f(key, unit=""):
                v = m.get(key)
                return "-" if v is None else f"{v:.4g}{unit}"
            lines.append(f"  lambda: rise time {f('rise_time', ' s')}, 2% settling {f('settling_time', ' s')}, "
                         f"overshoot {f('overshoot_percent', '%')}; peak |tau| {f('peak_torque', ' N m')}; "
                         f"steady-state error {f('steady_state_error', ' N')}")
        c = self.contact
        if c:
            lines.append("  contact: " + (f"LOST (lambda < 0 first at t = {c['first_time']:.4g} s, min "
                                          f"{c['min_lambda']:.4g} N)" if c["lost"] else
                                          f"kept (min lambda {c['min_lambda']:.4g} N)"))
        if c and "separations" in c:
            v = c.get("impact_velocities") or []
            lines.append(f"  unilateral contact: {c['separations']} separations, {c['time_separated']:.6g} s "
                         f"separated, largest gap {c['largest_gap']:.4g} m, largest impact velocity "
                         f"{(max(v) if v else 0.0):.4g} m/s")
        for w in self.warnings if warnings else []:
            lines.append(f"  warning: {w}")
        return "\n".join(lines)
