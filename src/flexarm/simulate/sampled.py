r"""The sampled-data loop in time: a digital integral controller (hold, sampler, delay, saturation, noise) on the arm.

:class:`SampledController` describes the controller a user builds: it reads ``y = k lambda + (k-1) shear``
from the force and shear sensors once per period (``"average"``: the mean over the period, ``"point"``:
the value just before the sample instant), adds seeded Gaussian noise per sensor, integrates
``u_k = u_{k-1} + kappa (c_b e_k + c_f e_{k-1})`` (backward or forward Euler, Tustin), limits the command
to ``|u| <= torque_limit`` with an anti-windup (conditional integration or back-calculation) and applies it
``delay`` seconds after the sample (zero-order hold). The hub-inertia compensation
``tau = I_h theta_ddot + u`` is exact, as in the paper; the limit acts on the commanded root moment ``u``
(the motor torque in steady state).

:func:`run_sampled` steps the loop period by period. The plant is a pluggable object (the protocol of
:class:`HoldPlant`): it is advanced over stretches of constant input, reports its outputs at given offsets
and their integrals, and takes an input jump; :class:`ModalHoldPlant` is the N-mode modal arm (with
Kelvin-Voigt damping), propagated exactly (:func:`flexarm.model.sampling.oscillator_maps`). A plant with
contact switching (a tip that leaves the surface) implements the same four methods and detects its events
inside :meth:`HoldPlant.segment`. :func:`loop_monodromy` gives the linear one-period map of the simulated
loop (its eigenvalues: the discrete poles of the N-mode model, computed by the time stepper itself).

Derivations: ``docs/sampled.md``.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from ..model.arm import Arm
from ..model.sampling import SampleHold, modal_damping, oscillator_maps
from ..validation import InputError, check_finite, check_nonnegative
from .modal import modal_plant

__all__ = [
    "ANTI_WINDUP",
    "INTEGRATORS",
    "HoldPlant",
    "ModalHoldPlant",
    "SampledController",
    "loop_monodromy",
    "run_sampled",
]

#: integrator discretisations: (c_b, c_f) in u_k = u_{k-1} + kappa (c_b e_k + c_f e_{k-1})
INTEGRATORS = {"backward": (1.0, 0.0), "forward": (0.0, 1.0), "tustin": (0.5, 0.5)}
#: anti-windup schemes of a limited command
ANTI_WINDUP = ("conditional", "back-calculation", "none")
#: at most this many samples per run (rate x t_end)
MAX_PERIODS = 500_000
#: at most modes x samples per run (bounds the time of the per-period loop)
MAX_WORK = 5.0e8


@dataclass(frozen=True)
class SampledController:
    """A digital implementation of the integral controller of Eq. (28).

    Parameters
    ----------
    rate : float
        Sample rate [Hz], ``0 < rate <= 1e7``.
    sampler : {"average", "point"}
        The mean of y over the last period (an integrating converter) or its value just before the sample.
    integrator : {"backward", "forward", "tustin"}
        ``u_k = u_{k-1} + kappa e_k`` / ``+ kappa e_{k-1}`` / ``+ kappa (e_k + e_{k-1})/2``,
        ``kappa = k_I l h/T``.
    delay : float
        Computation delay [s], ``>= 0`` (at most 1000 periods).
    torque_limit : float or None
        ``|u| <= torque_limit`` [N m], ``> 0``; None: no limit.
    anti_windup : {"conditional", "back-calculation", "none"}
        With a limit: skip an integration step that would drive the integrator further beyond the limit;
        or feed back ``(h/T_t)(sat(u_c) - u_c)``; or nothing (the integrator winds up).
    tracking_time : float or None
        ``T_t`` [s] of back-calculation, ``> 0``; default ``T/k_I`` (the integral loop's time constant).
    noise_lambda, noise_shear : float
        Standard deviations [N] of the force and shear sensor noise per sample, ``>= 0``.
    seed : int
        Seed of the noise (``numpy.random.default_rng``).
    """

    rate: float
    sampler: str = "average"
    integrator: str = "backward"
    delay: float = 0.0
    torque_limit: float | None = None
    anti_windup: str = "conditional"
    tracking_time: float | None = None
    noise_lambda: float = 0.0
    noise_shear: float = 0.0
    seed: int = 0

    def __post_init__(self):
        hold = SampleHold(self.rate, self.sampler, self.delay)   # checks rate, sampler, delay
        object.__setattr__(self, "rate", hold.rate)
        object.__setattr__(self, "delay", hold.delay)
        if self.integrator not in INTEGRATORS:
            raise InputError(f"integrator must be one of {', '.join(INTEGRATORS)}, got {self.integrator!r}")
        if self.torque_limit is not None:
            x = check_finite("torque_limit", self.torque_limit)
            if x <= 0:
                raise InputError(f"torque_limit must be > 0 N m, got {self.torque_limit!r}")
            object.__setattr__(self, "torque_limit", x)
        if self.anti_windup not in ANTI_WINDUP:
            raise InputError(f"anti_windup must be one of {', '.join(ANTI_WINDUP)}, got {self.anti_windup!r}")
        if self.tracking_time is not None:
            x = check_finite("tracking_time", self.tracking_time)
            if x <= 0:
                raise InputError(f"tracking_time must be > 0 s, got {self.tracking_time!r}")
            object.__setattr__(self, "tracking_time", x)
        object.__setattr__(self, "noise_lambda", check_nonnegative("noise_std (lambda)", self.noise_lambda, "N"))
        object.__setattr__(self, "noise_shear", check_nonnegative("noise_std (shear)", self.noise_shear, "N"))
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise InputError(f"seed must be an integer >= 0, got {self.seed!r}")

    @property
    def hold(self) -> SampleHold:
        return SampleHold(self.rate, self.sampler, self.delay)

    @property
    def linear(self) -> bool:
        """No limit and no noise: the loop is linear (superposition holds)."""
        return self.torque_limit is None and self.noise_lambda == 0 and self.noise_shear == 0

    def to_dict(self) -> dict:
        return {"rate": self.rate, "sampler": self.sampler, "integrator": self.integrator, "delay": self.delay,
                "torque_limit": self.torque_limit, "anti_windup": self.anti_windup,
                "tracking_time": self.tracking_time, "noise_std": [self.noise_lambda, self.noise_shear],
                "seed": int(self.seed)}


class HoldPlant:
    """The protocol of a plant driven by a held input (documentation; :class:`ModalHoldPlant` implements it).

    ``start(u0)``
        The state at rest under the constant input ``u0`` (a steady state; ``u0 = 0``: rest).
    ``jump(state, u_new)``
        The state just after the held input changes to ``u_new``.
    ``segment(state, dt, offsets)``
        Advance by ``dt`` (dimensionless) at constant input: returns ``(state_end, outputs, integrals)``,
        ``outputs`` a dict of arrays at the ``offsets`` in ``(0, dt]`` (left limits at ``dt``), ``integrals``
        a dict of ``int_0^dt`` of the measured signals (``lambda``, ``shear``). A plant that switches
        (contact and flight) detects its events here.
    ``outputs(state)``
        The outputs of a state (the initial sample).
    """


class ModalHoldPlant:
    r"""The N-mode modal arm under a held root moment, with optional Kelvin-Voigt damping.

    Forces (``o`` in lambda, y, shear): ``o = G_o(0) u + sum_m A^o_m zeta_m`` with ``zeta_m = u - eta_m`` a free
    oscillator ``zeta'' + a_m zeta' + b_m zeta = 0`` between input changes, jumping by ``(du, -a_m du)``.
    The joint angle: ``theta = D_theta u_f - sum_m A^theta_m (u - rho_m)``, ``rho_m`` the same oscillator with
    jump ``(du, 0)`` and ``u_f = u/(1 + c_hat s)`` (creep of the Kelvin-Voigt material, ``D_theta`` the
    N-mode model's value at infinity; ``docs/sampled.md`` Sec. 6); undamped, ``rho = zeta`` and ``u_f = u``.
    ``tau = I_h theta_ddot + u``.
    """

    def __init__(self, arm: Arm, k: float, N: int, damping: float = 0.0):
        self.arm, self.k, self.N = arm, float(k), int(N)
        self.damping = float(damping)
        ol = modal_plant(arm, k, N)
        self.omega = ol.omega
        self.a = modal_damping(self.omega, self.damping)
        self.b = self.omega**2
        self.c_hat = 2.0 * self.damping / math.pi**2
        self.keys = ("lambda", "y", "shear")
        self.dc = np.array([ol.dc[key] for key in self.keys])
        self.A = np.stack([ol.residues[key] for key in self.keys])       # (3, N)
        self.A_theta = ol.residues["theta"]
        self.D_theta = ol.feedthrough["theta"]
        self._maps = {}

    def maps(self, dt: float):
        """Phi, Psi (N, 2, 2) for one time step dt (cached: the loop uses at most three lengths)."""
        key = round(float(dt), 14)
        if key not in self._maps:
            if len(self._maps) > 256:
                self._maps.clear()
            self._maps[key] = oscillator_maps(self.a, self.b, dt)
        return self._maps[key]

    # -- the protocol ----------------------------------------------------------
    def start(self, u0: float) -> dict:
        Z = np.zeros((self.N, 2))
        return {"u": float(u0), "uf": float(u0), "Z": Z, "R": Z if self.c_hat == 0 else np.zeros((self.N, 2))}

    def jump(self, state: dict, u_new: float) -> dict:
        du = float(u_new) - state["u"]
        if du == 0.0:
            return state
        Z = state["Z"].copy()
        Z[:, 0] += du
        if self.c_hat > 0:
            Z[:, 1] -= self.a * du
            R = state["R"].copy()
            R[:, 0] += du
        else:   # undamped: the angle's oscillators are those of the forces
            R = Z
        return {"u": float(u_new), "uf": state["uf"] if self.c_hat > 0 else float(u_new), "Z": Z, "R": R}

    def _out(self, u, uf, Z, Zd, R, Rd, Rdd, du_f):
        """Outputs from the states (arrays over times in the trailing axis); ``du_f = (u - u_f)/c_hat``."""
        forces = self.dc[:, None] * u + self.A @ Z
        theta = self.D_theta * uf - self.A_theta @ (u - R)
        T = self.arm.T
        ddu_f = -du_f / self.c_hat if self.c_hat > 0 else 0.0 * du_f
        theta_dot = (self.D_theta * du_f + self.A_theta @ Rd) / T
        theta_ddot = (self.D_theta * ddu_f + self.A_theta @ Rdd) / T**2
        out = {key: forces[i] for i, key in enumerate(self.keys)}
        out.update(theta=theta, theta_dot=theta_dot, theta_ddot=theta_ddot,
                   tau=self.arm.hub_inertia * theta_ddot + u)
        return out

    def outputs(self, state: dict) -> dict:
        Z, R = state["Z"][:, :, None], state["R"][:, :, None]
        u = np.array([state["u"]])
        uf = np.array([state["uf"]])
        du_f = (u - uf) / self.c_hat if self.c_hat > 0 else np.zeros(1)
        Rdd = -self.a[:, None] * R[:, 1] - self.b[:, None] * R[:, 0]
        return self._out(u, uf, Z[:, 0], Z[:, 1], R[:, 0], R[:, 1], Rdd, du_f)

    @staticmethod
    def _apply(P, X):
        """``P @ x`` per mode for (N, 2, 2) maps and (N, 2) states."""
        out = np.empty_like(X)
        out[:, 0] = P[:, 0, 0] * X[:, 0] + P[:, 0, 1] * X[:, 1]
        out[:, 1] = P[:, 1, 0] * X[:, 0] + P[:, 1, 1] * X[:, 1]
        return out

    def segment(self, state: dict, dt: float, offsets=None):
        u, uf, Z, R = state["u"], state["uf"], state["Z"], state["R"]
        Phi, Psi = self.maps(dt)
        Zn = self._apply(Phi, Z)
        Rn = Zn if R is Z else self._apply(Phi, R)
        e = math.exp(-dt / self.c_hat) if self.c_hat > 0 else 0.0
        ufn = u + (uf - u) * e
        new = {"u": u, "uf": ufn, "Z": Zn, "R": Rn}
        # integrals of the measured forces over [0, dt]
        zint = Psi[:, 0, 0] * Z[:, 0] + Psi[:, 0, 1] * Z[:, 1]
        forces_int = self.dc * u * dt + self.A @ zint
        integrals = {key: float(forces_int[i]) for i, key in enumerate(self.keys)}
        outs = None
        if offsets is not None and len(offsets):
            tt = np.asarray(offsets, dtype=float)
            if tt.size == 1 and abs(tt[0] - dt) <= 1e-12 * dt:   # at the end of the stretch: the new state
                return new, self.outputs(new), integrals
            if tt.size <= 8:   # offsets repeat when the output grid and the sample grid are commensurate
                P = np.stack([self.maps(x)[0] for x in tt], axis=1)
            else:
                P, _ = oscillator_maps(self.a[:, None], self.b[:, None], tt[None, :])   # (N, nt, 2, 2)
            Zt = np.einsum("mtij,mj->mti", P, Z)
            Rt = np.einsum("mtij,mj->mti", P, R)
            if self.c_hat > 0:
                et = np.exp(-tt / self.c_hat)
                uft = u + (uf - u) * et
                du_f = (u - uft) / self.c_hat
            else:
                uft = np.full(tt.size, u)
                du_f = np.zeros(tt.size)
            Rdd = -self.a[:, None] * Rt[:, :, 1] - self.b[:, None] * Rt[:, :, 0]
            outs = self._out(np.full(tt.size, u), uft, Zt[:, :, 0], Zt[:, :, 1], Rt[:, :, 0], Rt[:, :, 1], Rdd,
                             du_f)
        return new, outs, integrals


def _ends(offset, tau):
    return abs(offset - tau) <= 1e-12 * tau


def _schedule(ctrl: SampledController, T: float):
    h = 1.0 / ctrl.rate
    q, f = ctrl.hold.delay_split
    return h / T, q, f


def run_sampled(plant, ctrl: SampledController, k: float, ki: float, t, reference, *, u0: float = 0.0,
                y0: float = 0.0, progress=None) -> dict:
    """Step the sampled loop over the output times ``t`` [s] (``t[0] = 0``).

    Parameters
    ----------
    plant : a :class:`HoldPlant` (e.g. :class:`ModalHoldPlant`)
    ctrl : SampledController
    k, ki : float
        Output weight and integral gain.
    t : ndarray
        Output times [s] (the signals are their left limits at a sample instant where u jumps).
    reference : Reference
        y_d(t) [N], sampled at the sample instants.
    u0, y0 : float
        Initial held input [N m] and output [N] (a steady state; 0: rest). The integrator starts at ``u0``.

    Returns
    -------
    dict of arrays: the plant's outputs, ``u``, ``y_d``, ``y_sample`` (the last sample the controller read, with
    noise), ``u_integrator`` (the integrator before the limit), and ``info`` (counts of limited samples).
    """
    arm = plant.arm
    T = arm.T
    t = np.asarray(t, dtype=float)
    tau, q, f = _schedule(ctrl, T)
    h = 1.0 / ctrl.rate
    K = int(math.ceil(t[-1] / h - 1e-9))
    cb, cf = INTEGRATORS[ctrl.integrator]
    kappa = ki * arm.length * tau
    L = ctrl.torque_limit
    Tt = ctrl.tracking_time if ctrl.tracking_time is not None else T / max(ki, 1e-300)
    rng = np.random.default_rng(int(ctrl.seed))
    noisy = ctrl.noise_lambda > 0 or ctrl.noise_shear > 0
    state = plant.start(u0)
    out0 = plant.outputs(state)
    keys = list(out0)
    res = {key: np.full(t.size, np.nan) for key in keys}
    for key in keys:
        res[key][0] = float(np.asarray(out0[key]).ravel()[0])
    res_u = np.empty(t.size)
    res_ys = np.empty(t.size)
    res_ui = np.empty(t.size)
    res_u[0] = u0
    # the integral of the forces over the period before t = 0 (a steady state held)
    lam_avg = float(out0["lambda"][0]) if np.ndim(out0["lambda"]) else float(out0["lambda"])
    sh_avg = float(out0["shear"][0]) if np.ndim(out0["shear"]) else float(out0["shear"])
    u_c = float(u0)
    u_sat = float(u0)
    e_prev = 0.0
    pending = deque([u0] * q)          # commands of samples k-q .. k-1 (applied q periods later)
    limited = 0
    yd_k = reference(np.arange(K + 1) * h)
    # the period of each output time: t_i in (t_k, t_{k+1}] (to rounding), offsets in (0, h]
    per = np.maximum(np.ceil(t / h - 1e-9) - 1, 0).astype(int)
    per[0] = -1
    off_all = np.clip(t - per * h, 0.0, h) / T
    idx = np.searchsorted(per, np.arange(K + 1), side="right")        # outputs of period k: [idx[k-1], idx[k])
    start = 1
    ys = float(y0)
    last_end = out0
    for kk in range(K + 1):
        # 1. the sample at t_k
        if ctrl.sampler == "point":
            o = last_end
            lam_s, sh_s = float(np.ravel(o["lambda"])[-1]), float(np.ravel(o["shear"])[-1])
        else:
            lam_s, sh_s = lam_avg, sh_avg
        if noisy:
            lam_s += ctrl.noise_lambda * rng.standard_normal()
            sh_s += ctrl.noise_shear * rng.standard_normal()
        ys = k * lam_s + (k - 1.0) * sh_s
        e = float(yd_k[kk]) - ys
        # 2. the integrator, the limit and the anti-windup
        inc = kappa * (cb * e + cf * e_prev)
        held_back = False
        if L is None or ctrl.anti_windup == "none":
            u_c += inc
        elif ctrl.anti_windup == "conditional":
            cand = u_c + inc
            held_back = abs(cand) > L and cand * inc > 0
            if not held_back:
                u_c = cand
        else:
            u_c += inc + (h / Tt) * (u_sat - u_c)
        e_prev = e
        u_cmd = u_c if L is None else min(max(u_c, -L), L)
        u_sat = u_cmd
        if L is not None and (u_cmd != u_c or held_back):
            limited += 1
        pending.append(u_cmd)
        u_apply = pending.popleft()     # the command of sample k - q
        if kk == K:
            break
        # 3. advance over [t_k, t_{k+1}] with the jump at f h
        stop = idx[kk]
        sel = slice(start, stop)
        offs = off_all[sel]
        lam_int = sh_int = 0.0
        pieces = [(0.0, f * tau), (f * tau, tau)] if f > 0 else [(0.0, tau)]
        if f == 0:
            state = plant.jump(state, u_apply)
        outs = []
        for j, (a0, a1) in enumerate(pieces):
            if j == 1:
                state = plant.jump(state, u_apply)
            edge = a1 * (1 + 1e-12)
            mask = (offs <= edge) if j == 0 and len(pieces) == 2 else (offs > a0 * (1 + 1e-12)) if j == 1 else \
                np.ones(offs.size, dtype=bool)
            state, o, ints = plant.segment(state, a1 - a0, np.maximum(offs[mask] - a0, 0.0) if np.any(mask) else None)
            lam_int += ints["lambda"]
            sh_int += ints["shear"]
            if o is not None:
                outs.append((np.flatnonzero(mask) + start, o, state["u"]))
        if ctrl.sampler == "point":
            last_end = outs[-1][1] if outs and outs[-1][0][-1] == stop - 1 and _ends(off_all[stop - 1], tau) \
                else plant.outputs(state)
        for rows, o, u_held in outs:
            for key in keys:
                res[key][rows] = o[key]
            res_u[rows] = u_held
            res_ys[rows] = ys
            res_ui[rows] = u_c
        lam_avg, sh_avg = lam_int / tau, sh_int / tau
        start = stop
        if progress is not None and kk % 2000 == 0:
            progress(kk / K)
    res_ys[0] = res_ys[1] if t.size > 1 else ys
    res_ui[0] = u0
    res["u"] = res_u
    res["y_d"] = reference(t)
    res["y_sample"] = res_ys
    res["u_integrator"] = res_ui
    res["t"] = t
    res["info"] = {"samples": K + 1, "limited_samples": limited}
    return res


def loop_monodromy(plant: ModalHoldPlant, ctrl: SampledController, k: float, ki: float) -> np.ndarray:
    """The linear one-period map of the simulated loop (no limit, no noise), built column by column.

    The state is ``(zeta (N, 2), u held, pending commands (q), u_c, e_prev, sample means)`` (theta's own states
    do not act on the loop and are left out);
    each column is one period of :func:`run_sampled`'s update applied to a unit state (reference 0). Its
    eigenvalues are the discrete closed-loop poles of the N-mode model as the time stepper computes them.
    """
    if not ctrl.linear:
        raise InputError("loop_monodromy needs a linear controller (no torque_limit, no noise)")
    T = plant.arm.T
    tau, q, f = _schedule(ctrl, T)
    cb, cf = INTEGRATORS[ctrl.integrator]
    kappa = ki * plant.arm.length * tau
    N = plant.N
    n = 2 * N + 1 + q + 4

    def unpack(x):
        Z = x[:2 * N].reshape(N, 2)
        u = x[2 * N]
        pend = list(x[2 * N + 1:2 * N + 1 + q])
        u_c, e_prev, lam_s, sh_s = x[2 * N + 1 + q:]
        # theta's states (rho, u_f) do not act on the loop: left out of the map
        return ({"u": float(u), "uf": float(u), "Z": Z.copy(), "R": np.zeros((N, 2))}, pend, u_c, e_prev, lam_s,
                sh_s)

    def pack(st, pend, u_c, e_prev, lam_s, sh_s):
        return np.concatenate([st["Z"].ravel(), [st["u"]], pend, [u_c, e_prev, lam_s, sh_s]])

    def step(x):
        st, pend, u_c, e_prev, lam_s, sh_s = unpack(x)
        if ctrl.sampler == "point":
            o = plant.outputs(st)
            lam_s, sh_s = float(np.ravel(o["lambda"])[0]), float(np.ravel(o["shear"])[0])
        ys = k * lam_s + (k - 1.0) * sh_s
        e = -ys
        u_c = u_c + kappa * (cb * e + cf * e_prev)
        pend = pend + [u_c]
        u_apply = pend.pop(0)
        lam_i = sh_i = 0.0
        if f == 0:
            st = plant.jump(st, u_apply)
            st, _, ints = plant.segment(st, tau)
            lam_i, sh_i = ints["lambda"], ints["shear"]
        else:
            st, _, ints = plant.segment(st, f * tau)
            lam_i, sh_i = ints["lambda"], ints["shear"]
            st = plant.jump(st, u_apply)
            st, _, ints = plant.segment(st, (1 - f) * tau)
            lam_i += ints["lambda"]
            sh_i += ints["shear"]
        return pack(st, pend, u_c, e, lam_i / tau, sh_i / tau)

    M = np.empty((n, n))
    for j in range(n):
        x = np.zeros(n)
        x[j] = 1.0
        M[:, j] = step(x)
    return M
