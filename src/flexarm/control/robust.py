r"""Robustness model: the integral force loop under implementation errors, exactly.

The paper's loop (Eqs. 18-20, 28) assumes exact hub-inertia compensation
``tau = I_h theta_ddot + u``, exact force and shear sensors and no delay. This
module builds the plant from the input u with the main implementation errors
as an exact (infinite-dimensional) transfer function in the plant protocol of
:mod:`flexarm.control.plant`, so that :func:`flexarm.control.closed_loop_poles`
and :func:`flexarm.control.stability_degree` give its closed-loop poles and
stability degree over all modes (derivations in ``docs/robustness.md``):

* **Hub-inertia estimate error** ``tau = I_h_hat theta_ddot + u``: the hub
  equation (5) becomes ``dI theta_ddot = u + EI w_xx(0)``, ``dI = I_h - I_h_hat``
  (either sign), so the root moment is ``u - dI s^2 theta`` and, with
  ``theta/M = (l/(2 EI beta)) R/S`` (derivation Sec. 4),

  .. math:: G(\hat s) = \frac{\beta}{2l}\,\frac{N(\beta,k)}{S - (\Delta\varepsilon/2)\beta^3 R},
            \qquad \Delta\varepsilon = \frac{\Delta I}{\rho l^3},

  i.e. ``num = N/beta``, ``den = 2l (S/beta^2 + (d_eps/2) s_hat^2 R/beta^3)``.
  The poles are the roots of ``D_d = 2S - d_eps beta^3 R``: for ``dI > 0`` the
  force poles of Eq. (16) with ``eps = d_eps`` (in ``(c_{n-1}, n pi)``); for
  ``dI < 0`` one root in each ``(n pi, c_n)`` plus one real pair ``+-sigma``
  (a negative point inertia), ``sigma ~ (sqrt 2/|d_eps|)^(2/3)``.
* **Sensor gain errors** ``y = (k-1)[g_s EI v_xxx(0) + g_lambda lambda] + g_lambda lambda``:
  ``G = g G_yu(k')`` with the effective weight ``k' = k g_lambda / g`` and gain
  ``g = (1-k) g_s + k g_lambda`` (:func:`effective_weight`).
* **Loop delay** ``tau_d``: ``num`` times ``exp(-s_hat tau_d/T)``.
* **Structural damping** (optional, Kelvin-Voigt ``EI -> EI(1 + c d/dt)``):
  every formula above holds with ``beta^4 = -s_hat^2/(1 + c_hat s_hat)``,
  ``c_hat = c/T`` (the sensor forces and the root moment carry the same factor,
  which cancels): stiffness-proportional modal damping ``zeta_n = c_hat w_n/2``.
  It is given as ``damping = zeta_1 = c_hat pi^2/2``, the damping ratio of the
  first pinned-pinned mode.

High modes (first order in k_I, exact up to ``O(e^{-2 beta})``): with
``beta_n = n pi + eta_n`` the open-loop poles solve
``tan eta = x/(x-1)``, ``x = d_eps beta^3/2``, and with ``u = eta + pi/4``

.. math:: \text{decay}_n = k_I\,g\,\cos u\,\bigl[2(1-k')\sin u + \sqrt2\,(-1)^n k'\bigr]
          \;(\times\cos(\omega_n\hat\tau_d)) \;+\; \zeta_n\omega_n,

which is ``k_I (1 - k + k(-1)^n)`` at ``u = pi/4`` (the exact compensation of
:mod:`flexarm.control`). ``dI > 0`` drives u from ``pi/4`` towards
``-pi/2`` as n grows: every mode past the zero crossing (pole below the zero
of N, broken interlacing) grows; ``dI < 0`` drives u to ``pi/2``: the decay
tends to 0. See :class:`RobustPlant.tail`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from ..analysis.contour import ContourError, rectangle
from ..display import TableDisplay, new_axes
from ..model.arm import PAPER_ARM, Arm
from ..model.roots import clamped_pinned_values, newton_bracketed
from ..model.special import beta_from_shat, force_pole_function, terms
from ..model.transfer import reduced_derivatives
from ..validation import InputError, check_finite, check_k, check_nonnegative, check_positive
from .continuation import PoleCountError, characteristic, mode_poles, solve_modes
from .highmodes import TAIL_NMAX, TailBound, yu_asymptotic_pole, yu_tail
from .plant import YuPlant
from .poles import ClosedLoopPoles, closed_loop_poles, count_zeros, search_missing
from .regime import K_MINIMUM_PHASE, K_PASSIVE, check_ki
from .scalar import brent_minimum, brent_root
from .stability import StabilityDegree, stability_degree

__all__ = [
    "MAX_DAMPING",
    "MAX_KI_DELAY",
    "RobustPlant",
    "effective_weight",
    "perturbed_plant",
    "robust_poles",
    "robust_stability_degree",
    "asymptotic_decay",
    "damping_threshold",
    "inertia_mismatch_study",
    "InertiaStudy",
    "mismatch_asymptotics",
]

#: largest k_I g tau_d / T for which the stability degree with a delay is computed (0.44 verified; 0.88 fails)
MAX_KI_DELAY = 0.5
#: largest first-mode damping ratio accepted (structural damping of a metal link is 1e-4 .. 1e-2)
MAX_DAMPING = 0.05
_SQRT2 = math.sqrt(2.0)


def effective_weight(k: float, g_lambda: float = 1.0, g_shear: float = 1.0) -> tuple[float, float]:
    r"""Effective output weight ``k'`` and overall gain ``g`` under sensor gain errors.

    The measured output ``y = (k-1)[g_s EI v_xxx(0) + g_lambda lambda] + g_lambda lambda``
    is ``(beta/2l)[(1-k) g_s P + k g_lambda Q]/S = g G_yu(k')`` with
    ``g = (1-k) g_s + k g_lambda`` and ``k' = k g_lambda / g`` (derivation: Eq. 20
    with ``shear/u = -(beta/2l) P/S``, ``lambda/u = (beta/2l) Q/S``).

    Examples
    --------
    >>> k_eff, g = effective_weight(0.4, 1.1, 1.0)
    >>> round(k_eff, 6), round(g, 6)
    (0.423077, 1.04)
    """
    k = check_k(k)
    gl = check_positive("g_lambda", g_lambda)
    gs = check_positive("g_shear", g_shear)
    g = (1.0 - k) * gs + k * gl
    if g == 0.0:
        raise InputError(f"the effective sensor gain (1-k) g_shear + k g_lambda is 0 (k = {k:g}, "
                         f"g_lambda = {gl:g}, g_shear = {gs:g}): the loop is open")
    return k * gl / g, g


@dataclass(frozen=True)
class RobustPlant:
    r"""The plant from u with implementation errors, in the plant protocol of :mod:`flexarm.control.plant`.

    Parameters
    ----------
    k : float
        Designed output weight (Eq. 18), k < 1.
    arm : Arm
        The true arm.
    delta_inertia : float
        Residual hub inertia ``dI = I_h - I_h_hat`` [kg m^2], ``dI <= I_h``
        (``dI = I_h``: no acceleration feedback at all).
    g_lambda, g_shear : float
        Gains (> 0) of the contact-force and root-shear sensors (1 = exact).
    delay : float
        Loop delay tau_d [s] (>= 0) between the measured output and the input.
    damping : float
        Kelvin-Voigt damping as the damping ratio of the first pinned-pinned
        mode, ``zeta_1 = c pi^2/(2T)``, ``0 <= zeta_1 <= 0.05``.

    Mode labels: for ``dI < 0`` labels 1 and 2 are the real pair (``+sigma``
    side, ``-sigma`` side), label ``m + 2`` is the m-th oscillatory mode; else
    label m is the m-th oscillatory mode.
    """

    k: float
    arm: Arm = PAPER_ARM
    delta_inertia: float = 0.0
    g_lambda: float = 1.0
    g_shear: float = 1.0
    delay: float = 0.0
    damping: float = 0.0
    _cache: dict = field(default_factory=dict, compare=False, repr=False, hash=False)

    def __post_init__(self):
        if not isinstance(self.arm, Arm):
            raise InputError(f"arm must be a flexarm.Arm, got {type(self.arm).__name__}")
        if not (self.arm.rigid_contact and self.arm.tip_inertia == 0):
            raise InputError("RobustPlant models the paper's boundary (rigid contact, no tip rotary inertia); this arm "
                             f"has {self.arm.describe_tip()}: use flexarm.control.arm_plant")
        if self.arm.damping:  # the arm's structural damping (Arm.damping) is the damping of the plant
            if self.damping and self.damping != self.arm.damping:
                raise InputError(f"damping = {self.damping!r} differs from the arm's structural damping "
                                 f"{self.arm.damping!r}; give one of them")
            object.__setattr__(self, "damping", self.arm.damping)
        object.__setattr__(self, "k", check_k(self.k))
        dI = check_finite("delta_inertia", self.delta_inertia)
        if dI > self.arm.hub_inertia:
            raise InputError(f"delta_inertia = I_h - I_h_hat must be <= I_h = {self.arm.hub_inertia:g} kg m^2 "
                             f"(the estimate I_h_hat cannot be negative), got {self.delta_inertia!r}")
        object.__setattr__(self, "delta_inertia", dI)
        object.__setattr__(self, "delay", check_nonnegative("delay", self.delay, "s"))
        z = check_nonnegative("damping", self.damping, "damping ratio of mode 1")
        if z > MAX_DAMPING:
            raise InputError(f"damping (zeta_1) must be <= {MAX_DAMPING:g}, got {self.damping!r}")
        object.__setattr__(self, "damping", z)
        ke, g = effective_weight(self.k, self.g_lambda, self.g_shear)
        object.__setattr__(self, "g_lambda", float(self.g_lambda))
        object.__setattr__(self, "g_shear", float(self.g_shear))
        self._cache.update(k_eff=ke, gain=g)

    # -- derived ------------------------------------------------------------
    @property
    def length(self) -> float:
        return self.arm.length

    @property
    def k_eff(self) -> float:
        """Effective output weight ``k'`` (:func:`effective_weight`)."""
        return self._cache["k_eff"]

    @property
    def gain(self) -> float:
        """Overall sensor gain ``g``: ``G = g G_yu(k')`` without inertia error."""
        return self._cache["gain"]

    @property
    def delta_eps(self) -> float:
        """``d_eps = dI / (rho l^3)``."""
        return self.delta_inertia / (self.arm.rho * self.arm.length**3)

    @property
    def tau_hat(self) -> float:
        """Delay in units of T."""
        return self.delay / self.arm.T

    @property
    def c_hat(self) -> float:
        """Kelvin-Voigt coefficient c/T (``zeta_n = c_hat w_n / 2``)."""
        return 2.0 * self.damping / math.pi**2

    @property
    def n_real(self) -> int:
        """Number of labels taken by the real open-loop pole pair (2 for dI < 0, else 0)."""
        return 2 if self.delta_inertia < 0 else 0

    @property
    def omega_cut(self) -> float:
        """Highest undamped frequency treated as an oscillatory mode (inf without damping).

        With damping ``zeta_n <= 0.7`` (``w <= 1.4/c_hat``) and, with a delay as
        well, ``zeta_n w_n tau_hat <= 1``.
        """
        c = self.c_hat
        if c == 0:
            return math.inf
        w = 1.4 / c
        if self.tau_hat > 0:
            w = min(w, math.sqrt(2.0 / (c * self.tau_hat)))
        return w

    @property
    def max_modes(self) -> int:
        """Damped plants only: labels up to the oscillatory modes with ``w_n <= omega_cut``."""
        if not math.isfinite(self.omega_cut):
            return TAIL_NMAX + 10
        return self.n_real + self._count_omega(self.omega_cut)

    @property
    def is_nominal(self) -> bool:
        return (self.delta_inertia == 0 and self.g_lambda == 1 and self.g_shear == 1 and self.delay == 0
                and self.damping == 0)

    # -- open-loop poles ------------------------------------------------------
    def _omega(self, count: int) -> np.ndarray:
        """Undamped frequencies ``w_m = beta_m^2`` of the oscillatory modes 1..count (cached)."""
        have = self._cache.get("omega")
        if have is not None and have.size >= count:
            return have[:count]
        n = max(count, 64, 2 * (0 if have is None else have.size))
        w = _perturbed_frequencies(n, self.delta_eps)
        self._cache["omega"] = w
        return w[:count]

    def _count_omega(self, radius: float) -> int:
        if radius <= 0:
            return 0
        guess = int(math.sqrt(radius) / math.pi) + 3
        w = self._omega(guess)
        return int(np.sum(w <= radius))

    def real_pole(self) -> float:
        """``sigma > 0``: the real open-loop pole pair ``+-sigma`` of the undamped plant (dI < 0 only)."""
        if self.delta_inertia >= 0:
            raise InputError("the plant has a real pole pair only for delta_inertia < 0")
        if "sigma" not in self._cache:
            self._cache["sigma"] = _real_root(self.delta_eps)
        return self._cache["sigma"]

    def _damped(self, w):
        """Open-loop poles (Im >= 0) of the undamped oscillatory frequencies ``w`` with damping."""
        w = np.asarray(w, dtype=float)
        c = self.c_hat
        if c == 0:
            return 1j * w
        zeta = 0.5 * c * w
        with np.errstate(invalid="ignore"):
            out = w * (-zeta + 1j * np.sqrt(1.0 - zeta * zeta))
        return np.where(np.isfinite(w), out, 1j * np.inf)

    def _real_poles(self):
        sig = self.real_pole()
        c = self.c_hat
        if c == 0:
            return sig, -sig
        a = c * sig * sig  # roots of s^2 - c sig^2 s - sig^2 = 0
        r = math.sqrt(a * a + 4.0 * sig * sig)
        return 0.5 * (a + r), -2.0 * sig * sig / (a + r)

    def mode_count(self, radius: float) -> int:
        n = self.n_real + self._count_omega(min(radius, self.omega_cut))
        return min(n, self.max_modes)

    def poles(self, n):
        n = np.asarray(n, dtype=int)
        out = np.zeros(n.shape, complex)
        if n.size == 0:
            return out
        m = n - self.n_real
        osc = m >= 1
        if np.any(osc):
            mm = m[osc]
            top = int(np.max(mm))
            w = self._omega(top)[mm - 1]
            if math.isfinite(self.omega_cut):
                w = np.where(w <= self.omega_cut * 1.0000001, w, np.inf)
            out[osc] = self._damped(w)
        if self.n_real:
            p1, p2 = self._real_poles()
            out[n == 1] = p1
            out[n == 2] = p2
        return out

    def residues(self, n):
        """Residues of G at the open-loop poles: ``num / den'`` (exact)."""
        p = self.poles(n)
        out = np.full(p.shape, np.nan + 0j)
        ok = np.isfinite(p)
        if np.any(ok):
            num, _, _, dden = self.num_den(p[ok], derivative=True)
            out[ok] = num / dden
        return out

    def modal_residues(self, m) -> np.ndarray:
        """``A_m`` of ``G = A_0 + sum A_m s^2/(s^2 + w_m^2)`` (oscillatory modes; undamped, no delay).

        ``A_m = 2 r_m / p_m`` at ``p_m = j w_m``; to first order the closed-loop decay of mode m is
        ``k_I l A_m / 2``, so its sign is the sign of ``A_m`` (the pole-zero interlacing).
        """
        if self.damping or self.delay:
            raise InputError("modal_residues is defined for the undamped plant without delay")
        lab = np.asarray(m, dtype=int) + self.n_real
        return (2.0 * self.residues(lab) / self.poles(lab)).real

    # -- the transfer function ----------------------------------------------
    def num_den(self, shat, derivative: bool = False):
        r"""Scaled entire ``(num, den)`` of G (and d/d s_hat with ``derivative=True``).

        ``num = g N(beta, k')/beta [exp(-s tau)]``, ``den = 2l (S/beta^2 +
        (d_eps/2) s_e^2 R/beta^3)`` with ``beta = sqrt(-j s_e)`` and ``s_e =
        s_hat / sqrt(1 + c_hat s_hat)`` (``s_e = s_hat`` undamped); both times
        ``exp(-(|Re beta| + |Im beta|))`` and, with a delay, ``exp(min(0, Re s) tau)``.
        """
        s = np.asarray(shat, dtype=complex)
        c, tau = self.c_hat, self.tau_hat
        if c > 0:
            wsq = np.sqrt(1.0 + c * s)
            se = s / wsq
            dse = (1.0 + 0.5 * c * s) / wsq**3
        else:
            se, dse = s, 1.0
        beta = beta_from_shat(se)
        t = terms(beta)
        scale = np.exp(-t.log_scale)
        ke, g, de, l = self.k_eff, self.gain, self.delta_eps, self.length
        z2 = se * se
        num = g * (2.0 * scale + (1.0 - ke) * t.Pr2 + ke * t.Qr2)
        den = 2.0 * l * (t.Sr + 0.5 * de * z2 * t.Rr)
        if derivative:
            d = reduced_derivatives(se, beta, t, scale)
            dnum = g * ((1.0 - ke) * d["Pr"] + ke * d["Qr"]) * dse
            dden = 2.0 * l * (d["Sr"] + 0.5 * de * (2.0 * se * t.Rr + z2 * d["Rr"])) * dse
        if tau > 0:
            extra = np.exp(np.minimum(0.0, s.real) * tau)
            E = np.exp(-s * tau + np.minimum(0.0, s.real) * tau)  # |E| <= 1
            if derivative:
                dnum = (dnum - tau * num) * E
                dden = dden * extra
            num = num * E
            den = den * extra
        if not derivative:
            return num, den
        return num, den, dnum, dden

    def __call__(self, shat):
        """``G(s_hat)`` (1/m)."""
        num, den = self.num_den(shat)
        with np.errstate(divide="ignore", invalid="ignore"):
            return num / den

    # -- high modes -----------------------------------------------------------
    def mode_beta(self, m):
        """``beta_m`` of oscillatory mode m (undamped frequency ``w_m = beta_m^2``)."""
        m = np.asarray(m, dtype=int)
        return np.sqrt(self._omega(int(np.max(m)))[m - 1])

    @property
    def _sensor_only(self) -> bool:
        """Only sensor gain errors: G = g G_yu(k'), whose high modes flexarm.control.highmodes knows exactly."""
        return self.delta_inertia == 0 and self.delay == 0 and self.damping == 0

    def mode_guess(self, n, ki):
        """Closed-loop pole guess of label n (the two-term formula of G_yu when only sensor gains are off)."""
        if self._sensor_only:
            return yu_asymptotic_pole(n, self.k_eff, float(ki) * self.gain)
        p = self.poles(n)
        return p - float(ki) * self.length * self.residues(n) / p

    def _asym_parts(self, beta, sigma):
        """First-order decay per unit k_I (no delay, no damping) of the parity sigma = (-1)^m at beta."""
        x = 0.5 * self.delta_eps * beta**3
        u = np.arctan2(-x, 1.0 - x) + 0.25 * math.pi
        ke = self.k_eff
        return self.gain * np.cos(u) * (2.0 * (1.0 - ke) * np.sin(u) + _SQRT2 * sigma * ke)

    def _margin(self, ki, beta):
        """Relative margin ``(6 + 4 k_I g)/beta`` for the neglected O(1/beta) terms (inf where beta < 3 k_I g)."""
        Kg = float(ki) * self.gain
        with np.errstate(divide="ignore"):
            m = (6.0 + 4.0 * Kg) / beta
        return np.where(beta >= 3.0 * Kg, m, np.inf)

    def _profile(self, ki, beta):
        """Lower bound of the closed-loop decay of the oscillatory modes at beta (both parities, any phase)."""
        K = float(ki)
        beta = np.asarray(beta, dtype=float)
        m = self._margin(K, beta)
        w = beta * beta
        zeta = 0.5 * self.c_hat * w
        out = np.full(beta.shape, np.inf)
        for sig in (-1.0, 1.0):
            d = K * self._asym_parts(beta, sig)
            with np.errstate(invalid="ignore", over="ignore"):
                if self.tau_hat > 0:  # w e^{w tau} = -d e^{zeta w tau} e^{-j phi}: worst phase, principal branch
                    amp = np.abs(d) * (1.0 + m) * np.exp(zeta * w * self.tau_hat) / np.sqrt(1.0 - zeta**2)
                    v = -_lambertw_real(amp * self.tau_hat) / self.tau_hat
                else:
                    v = d - m * np.abs(d)
            v = np.where(np.isfinite(m), v, -np.inf) + zeta * w
            out = np.minimum(out, v)
        return out

    def _limit(self, ki) -> float:
        """Limit of the decay rates as n -> inf (undamped): 0 for dI != 0, else from k_I g c_n (with delay)."""
        if self.delta_inertia != 0:
            return 0.0
        K, ke, g = float(ki), self.k_eff, self.gain
        cs = [K * g * (1.0 - ke + ke * sg) for sg in (-1.0, 1.0)]
        if self.tau_hat == 0:
            return min(cs)
        return -max(float(_lambertw_real(abs(c) * self.tau_hat)) for c in cs) / self.tau_hat

    def _beyond_cut(self, ki) -> float:
        """Estimate of the decay above omega_cut: open-loop ``zeta w >= 0.98/c_hat`` (or ``1/tau_hat``) less
        a first-order shift ``3 k_I g`` (``1.03 k_I g / sqrt(1 - 0.7^2)`` rounded up)."""
        c = self.c_hat
        return min(0.98 / c, 1.0 / self.tau_hat if self.tau_hat > 0 else math.inf) - 3.0 * float(ki) * self.gain

    def _grid(self, beta_from):
        g = beta_from * np.geomspace(1.0, 1e7, 3000)
        if math.isfinite(self.omega_cut):
            g = g[g <= math.sqrt(self.omega_cut)]
        return g if g.size else np.array([beta_from])

    def tail(self, ki: float, n_from: int) -> TailBound:
        """Lower bound of the decay rates of all modes with label ``>= n_from`` (asymptotics; docs/robustness.md).

        Only sensor gain errors: the exact expansion of G_yu (:func:`flexarm.control.highmodes.yu_tail` with
        ``k'`` and ``k_I g``). Otherwise the first-order decay of the module docstring on the continuous
        range of beta beyond the tail's first mode, both parities, with the relative margin
        ``(6 + 4 k_I g)/beta`` (none below ``beta = 3 k_I g``); with a delay the worst phase of
        ``w e^{w tau} = -d e^{-j phi}`` (principal Lambert W), since ``w_n tau`` mod 2 pi comes close to
        every phase for infinitely many modes; damped plants add ``zeta w`` and bound the modes above
        ``omega_cut`` by the open-loop damping less the shift (an estimate).
        """
        K = check_ki(ki)
        n_from = int(n_from)
        if self._sensor_only:
            return yu_tail(self.k_eff, K * self.gain, n_from - self.n_real)
        m_from = max(n_from - self.n_real, 1)
        damped = math.isfinite(self.omega_cut)
        if damped and (n_from > self.max_modes or float(self._omega(m_from)[-1]) > self.omega_cut):
            b = self._beyond_cut(K)
            return TailBound(b, False, {"above omega_cut": b}, f"modes above omega_cut = {self.omega_cut:.4g}: "
                             f"open-loop damping zeta w >= {b:.4g} (estimate)")
        b0 = max(float(self.mode_beta(np.array([m_from]))[0]), (m_from - 0.75) * math.pi)
        prof = self._profile(K, self._grid(b0))
        L = float(np.min(prof))
        if damped:
            b = self._beyond_cut(K)
            if b < L:
                return TailBound(b, False, {"above omega_cut": b}, f"the modes above omega_cut = "
                                 f"{self.omega_cut:.4g} (open-loop damping >= {b:.4g}, estimate) bound the tail")
            return TailBound(L, True, {"asymptotic": L}, f"asymptotic lower bound beyond label {n_from}")
        lim = self._limit(K)
        if self.delta_inertia != 0:
            if L >= lim:
                return TailBound(lim, False, {"high-mode limit": lim}, "decay rates tend to 0 as n -> inf")
            return TailBound(L, True, {"asymptotic": L}, f"asymptotic lower bound beyond label {n_from}")
        # dI = 0 with a delay: the decay rates come arbitrarily close to lim (generic delay)
        mrel = float(self._margin(K, np.array([b0]))[0])
        if mrel <= 1e-3:
            return TailBound(lim, False, {"delay limit": lim}, f"with the delay the high-mode decay rates come "
                             f"arbitrarily close to {lim:.6g} (-W0(k_I g |c_n| tau)/tau; relative margin "
                             f"{mrel:.1e} beyond label {n_from})")
        return TailBound(min(L, lim), True, {"asymptotic": L}, f"asymptotic lower bound beyond label {n_from}")

    def tail_modes_needed(self, ki: float, best: float) -> int:
        """Label beyond which the tail bound exceeds ``best`` (or is close enough to its limit); capped."""
        K = float(ki)
        if self._sensor_only:
            return YuPlant(self.k_eff, self.arm).tail_modes_needed(K * self.gain, best)
        grid = self._grid(math.pi)
        prof = self._profile(K, grid)
        bad = np.flatnonzero(prof < best)
        if bad.size == 0:
            return self.n_real + 2
        # first reach twice the beta of the asymptotic minimum: the caller repeats with the improved best
        b = min(float(grid[bad[-1]]) * 1.01, 2.0 * float(grid[int(np.argmin(prof))]))
        if self.delta_inertia == 0 and self.tau_hat > 0 and self.c_hat == 0:
            b = min(float(grid[bad[-1]]) * 1.01, 1.01e3 * (6.0 + 4.0 * K * self.gain))
        m = int(math.ceil(b / math.pi)) + 2
        return int(min(self.n_real + m, TAIL_NMAX, self.max_modes))

    def describe(self) -> str:
        parts = [f"k = {self.k:g}"]
        if self.delta_inertia:
            parts.append(f"dI = {self.delta_inertia:.4g} kg m^2 (d_eps = {self.delta_eps:.4g})")
        if self.g_lambda != 1 or self.g_shear != 1:
            parts.append(f"g_lambda = {self.g_lambda:g}, g_shear = {self.g_shear:g} (k' = {self.k_eff:.6g}, "
                         f"g = {self.gain:.6g})")
        if self.delay:
            parts.append(f"delay = {self.delay:.4g} s ({self.tau_hat:.4g} T)")
        if self.damping:
            parts.append(f"zeta_1 = {self.damping:.4g} (Kelvin-Voigt)")
        return "perturbed G_yu: " + ", ".join(parts)

    # -- verdicts ---------------------------------------------------------------
    @property
    def minimum_phase(self) -> bool:
        """No zeros in Re s > 0: the zeros are those of ``N(beta, k')`` (``k' <= 2 - sqrt 2``, g > 0)."""
        return bool(self.gain > 0 and self.k_eff <= K_MINIMUM_PHASE)

    @property
    def passive(self) -> bool:
        """G/s_hat positive real: ``k' <= 1/2``, g > 0, no inertia error (its residues change sign or a
        real pole appears), no delay (not passive); damping keeps passivity (``s/(s^2 + 2 zeta w s + w^2)``
        is positive real).

        As in :func:`flexarm.analysis.passivity.passivity`, the edge ``k' = 1/2`` is passive (the odd residues
        vanish, the reduced function is positive real) but not exponentially stable: without damping
        the odd modes stay on the imaginary axis (stability degree 0).
        """
        return bool(self.gain > 0 and self.k_eff <= K_PASSIVE and self.delta_inertia == 0 and self.delay == 0)


def _lambertw_real(x):
    """Principal Lambert W of real ``x >= 0`` (vectorised)."""
    from scipy.special import lambertw

    x = np.asarray(x, dtype=float)
    out = np.real(lambertw(np.where(np.isfinite(x), x, 0.0), 0))
    return np.where(np.isfinite(x), out, np.inf)


@functools.lru_cache(maxsize=256)
def _perturbed_frequencies(count: int, deps: float) -> np.ndarray:
    """``w_m = beta_m^2``, beta_m the m-th positive root of ``D = 2S - d_eps beta^3 R`` (m = 1..count).

    Remembered (read-only) by ``(count, d_eps)``: plants that differ only in damping, delay or sensor gains
    (a damping threshold, a Monte Carlo over gains) share them."""
    m = np.arange(1, count + 1, dtype=float)
    if deps == 0:
        w = (m * np.pi) ** 2
        w.flags.writeable = False
        return w
    c = clamped_pinned_values(count)
    if deps > 0:
        lo = np.concatenate([[0.0], c[:-1]]) if count > 1 else np.array([0.0])
        hi = m * np.pi
        sign_lo = np.where(m == 1, 1.0, -((-1.0) ** m))
    else:
        lo, hi = m * np.pi, c
        sign_lo = -((-1.0) ** m)
    # start: tan(eta) = x/(x-1), x = d_eps beta^3 / 2, two fixed-point sweeps
    b = m * np.pi
    for _ in range(3):
        x = 0.5 * deps * b**3
        b = m * np.pi + np.arctan2(-x, 1.0 - x)
    b = np.clip(b, lo + 1e-12 * hi, hi - 1e-12 * hi)

    def fun(xv):
        D, dD = force_pole_function(xv, deps, derivative=True)
        return D, D / dD

    beta = newton_bracketed(fun, lo, hi, b, sign_lo)
    w = beta * beta
    w.flags.writeable = False
    return w


def _real_root(deps: float) -> float:
    """``sigma > 0`` with ``S/beta^2 + (d_eps/2) sigma^2 R/beta^3 = 0`` at ``s_hat = sigma`` (d_eps < 0)."""
    a = abs(deps)

    def f(sig):
        t = terms(beta_from_shat(np.array([sig + 0j])))
        return float((t.Sr - 0.5 * a * sig * sig * t.Rr).real[0])

    s0 = (_SQRT2 / a) ** (2.0 / 3.0)
    lo, hi = 0.25 * s0, 4.0 * s0
    while f(lo) <= 0:
        lo *= 0.25
    while f(hi) >= 0:
        hi *= 4.0
    return brent_root(f, lo, hi, xtol=1e-15 * s0, rtol=1e-15, maxiter=200)


def perturbed_plant(k: float, *, arm: Arm = PAPER_ARM, delta_inertia: float | None = None,
                    inertia_error_ratio: float | None = None, g_lambda: float = 1.0, g_shear: float = 1.0,
                    delay: float = 0.0, damping: float = 0.0) -> RobustPlant:
    """A :class:`RobustPlant`; the inertia error as ``delta_inertia`` [kg m^2] or ``inertia_error_ratio = dI/I_h``."""
    if delta_inertia is not None and inertia_error_ratio is not None:
        raise InputError("give delta_inertia or inertia_error_ratio, not both")
    dI = 0.0
    if delta_inertia is not None:
        dI = check_finite("delta_inertia", delta_inertia)
    elif inertia_error_ratio is not None:
        r = check_finite("inertia_error_ratio", inertia_error_ratio)
        if r > 1:
            raise InputError(f"inertia_error_ratio = (I_h - I_h_hat)/I_h must be <= 1, got {inertia_error_ratio!r}")
        dI = r * arm.hub_inertia
    return RobustPlant(k, arm, dI, g_lambda, g_shear, delay, damping)


def robust_poles(plant: RobustPlant, ki: float, *, radius: float = 2000.0) -> ClosedLoopPoles:
    """Exact closed-loop poles in ``|s_hat| <= radius``.

    With damping the radius is limited to ``0.9/c_hat`` (and ``omega_cut``): G has an essential singularity
    at ``s_hat = -1/c_hat`` (where ``beta^4 = -s^2/(1 + c_hat s)`` has its pole), at which the closed-loop
    poles of the overdamped modes accumulate; the argument principle counts poles only in a disc without it.
    """
    ki = check_ki(ki)
    radius = check_positive("radius", radius)
    if math.isfinite(plant.omega_cut):
        radius = min(radius, 0.9 / plant.c_hat, plant.omega_cut)
    return closed_loop_poles(plant, ki, radius=radius, arm=plant.arm)


def robust_stability_degree(plant: RobustPlant, ki: float) -> StabilityDegree:
    """Stability degree over all closed-loop poles (exact modes + the asymptotic tail of :meth:`RobustPlant.tail`).

    With a delay, chi also has roots that come in from infinity (the retarded chain, ``Re s_hat ~
    -ln|s_hat| / (2 tau_hat)``), which no continuation starts from: their count in the box
    ``[-X, X_r] x [-Y, Y]`` (``X = 3 k_I g (1 + |k'|) + 10``, ``X_r = max(60, X)``, Y between two modes and
    above the height where the chain has left the box) is checked with the argument principle, missing roots
    are found by the rectangle search :func:`flexarm.control.poles.search_missing`, and when the continuation
    itself fails (a retarded root meets a tracked one) every root in the box is found by the search; when it
    fails for a mode above the box, the box is taken again over every mode whose shift is not small.
    """
    ki = check_ki(ki)
    if ki * plant.gain * plant.tau_hat > MAX_KI_DELAY:
        raise InputError(f"k_I g tau_d/T = {ki * plant.gain * plant.tau_hat:.3g} exceeds {MAX_KI_DELAY:g}: with so "
                         "large a delay the retarded roots mix with the modes beyond what the exact solver verifies "
                         f"(delay {plant.delay:g} s, k_I = {ki:g})")
    if plant.tau_hat == 0:
        try:
            sd = stability_degree(plant, ki, arm=plant.arm)
        except PoleCountError:  # e.g. damped, large k_I: the integrator root meets one born at -1/c_hat
            sd = _boxed_stability_degree(plant, ki)
    else:
        sd = _boxed_stability_degree(plant, ki)
    if sd.tail is not None and "above omega_cut" in sd.tail.limits and sd.value == sd.tail.infimum:
        sd = StabilityDegree(sd.value, sd.per_second, False, "estimate above omega_cut (a lower bound; the modes "
                             "computed exactly are all above it)", sd.modes_computed, sd.tail)
    return sd


def _search_box(plant, ki, n_min=0):
    """(X, X_r, Y, N): the box of :func:`robust_stability_degree` and the last mode label inside it (at least
    ``n_min``)."""
    K = float(ki) * plant.gain
    X = 3.0 * K * (1.0 + abs(plant.k_eff)) + 10.0
    if plant.c_hat > 0:  # keep the essential singularity at -1/c_hat out of the box
        X = min(X, 0.5 / plant.c_hat)
    Xr = max(60.0, 3.0 * K * (1.0 + abs(plant.k_eff)) + 10.0)  # an odd mode grows at up to K |1 - 2k'|
    if plant.delta_inertia < 0:
        Xr = max(Xr, 4.0 * float(plant.poles(np.array([1]))[0].real))
    N = min(max(plant.mode_count(max(200.0, 4.0 * ki * ki)), plant.n_real + 2, n_min), plant.max_modes)
    for _ in range(12):
        m = N - plant.n_real
        w = plant._omega(m + 1)
        Y = 0.5 * (w[m - 1] + w[m])
        # where the retarded chain is at height Y: |exp(-s tau)| = |s den| / (k_I l |num|) at s = -X + jY
        s = np.array([-X + 1j * Y])
        num, den = plant.num_den(s)
        if plant.tau_hat == 0:
            break
        num0 = np.abs(num) * np.exp(-X * plant.tau_hat)  # undo the delay factor (|e^{-s tau}| = e^{X tau} here)
        chi0 = np.abs(characteristic(plant, s, 0.0))  # s den
        with np.errstate(divide="ignore"):
            re_chain = -math.log(float(chi0[0] / (float(ki) * plant.length * num0[0]))) / plant.tau_hat
        if plant.tau_hat == 0 or re_chain < -X or not math.isfinite(re_chain) or N >= plant.max_modes:
            break
        N = min(2 * N, plant.max_modes)
    return X, Xr, Y, N


def _box_count(plant, ki, box):
    """Argument-principle count of chi in the rectangle ``box = (x0, x1, y0, y1)``, with the
    distance-to-zero refinement (a root near an edge cannot hide inside one segment)."""
    return count_zeros(plant, ki, rectangle(*box), n0=1024)


class _AboveTheBox(PoleCountError):
    """The continuation of a mode above the search box failed (a retarded root met it)."""


def _boxed_stability_degree(plant, ki):
    try:
        return _boxed_once(plant, ki)
    except _AboveTheBox:
        # the continuation of a mode above the box met a retarded root: take every mode whose first-order shift
        # is not small against its spacing (those continued) into the box, where the count and the region
        # search cover them
        shift = float(ki) * plant.gain * max(abs(1.0 - 2.0 * plant.k_eff), 1.0)
        n_easy = plant.n_real + int(math.ceil(0.5 * (shift / (0.08 * math.pi**2) - 1.0))) + 2
        return _boxed_once(plant, ki, 2 * n_easy)


def _boxed_once(plant, ki, n_min=0):
    X, Xr, Y, N = _search_box(plant, ki, n_min)
    continued = True
    try:
        P, L, _ = mode_poles(plant, ki, N)
    except PoleCountError:  # a retarded root met a tracked one: find every root in the box by the search
        P, L = np.zeros(0, complex), np.zeros(0, int)
        continued = False
    full = np.concatenate([P, np.conj(P[P.imag > 0])])
    inbox = full[(full.real > -X) & (full.real < Xr) & (np.abs(full.imag) < Y)]
    for attempt in range(4):  # a box edge through a root: move it a little
        try:
            w = _box_count(plant, ki, (-X, Xr, -Y, Y))
            break
        except ContourError:
            X, Xr = X * (1.0 + 1.3e-3 * (attempt + 1)), Xr * (1.0 + 0.7e-3 * (attempt + 1))
    else:
        raise PoleCountError(f"the box [-{X:.4g}, {Xr:.4g}] x [-{Y:.4g}, {Y:.4g}] passes through closed-loop poles")
    extra = np.zeros(0, complex)
    if w.count != inbox.size:
        extra = np.array(search_missing(plant, ki, inbox, max(X, Y), box=(-X, Xr, -Y, Y)), dtype=complex)
        extra = extra[extra.imag >= -1e-12 * np.abs(extra)]
        found = inbox.size + 2 * int(np.sum(extra.imag > 1e-12 * np.abs(extra))) + int(np.sum(
            np.abs(extra.imag) <= 1e-12 * np.abs(extra)))  # with the conjugates of the roots searched
        if w.count != found:
            raise PoleCountError(f"{plant.describe()}, k_I = {ki:g} (k_I tau/T = {ki * plant.tau_hat:.3g}): the "
                                 f"argument principle counts {w.count} closed-loop poles in the box [-{X:.3g}, "
                                 f"{Xr:.3g}] x [-{Y:.4g}, {Y:.4g}] but {found} were found")
    # modes inside the box are covered (continued or searched); the tail loop of stability_degree goes on from N + 1
    cand = np.concatenate([P[P.imag >= 0], extra]) if P.size or extra.size else np.zeros(0, complex)
    if cand.size == 0:
        raise PoleCountError("no closed-loop pole found in the box")
    j = int(np.argmax(cand.real))
    lab = L[j] if j < P[P.imag >= 0].size and P.size else -1
    try:
        sd = stability_degree(plant, ki, arm=plant.arm, poles=(np.array([cand[j]]), np.array([N])))
    except PoleCountError as e:
        if n_min:
            raise
        raise _AboveTheBox(str(e)) from e
    who = sd.limited_by
    if who == f"mode {N}" and lab != N:
        where = f"{cand[j].real:.6g}{cand[j].imag:+.6g}j"
        who = ("integrator" if lab == 0 else f"mode {lab}") if lab >= 0 else \
            (f"retarded root {where}" if continued else f"root {where} (region search)")
    return StabilityDegree(sd.value, sd.per_second, sd.attained, who, sd.modes_computed, sd.tail)


def asymptotic_decay(plant: RobustPlant, ki: float, m) -> np.ndarray:
    """Asymptotic closed-loop decay rate (1/T) of oscillatory mode(s) m of ``plant`` (high modes).

    First order in k_I with ``beta_m`` exact: ``D = k_I g cos u [2(1-k') sin u + sqrt2 (-1)^m k']``,
    shift ``-D (1 + j zeta/sqrt(1 - zeta^2))`` from the damped open-loop pole ``p``; with a delay the
    shift w solves ``w e^{w tau} = shift e^{-p tau}`` (principal Lambert W).
    """
    from scipy.special import lambertw

    m = np.asarray(m, dtype=int)
    b = plant.mode_beta(m)
    D = float(ki) * plant._asym_parts(b, (-1.0) ** m)
    w = b * b
    zeta = 0.5 * plant.c_hat * w
    shift = -D * (1.0 + 1j * zeta / np.sqrt(1.0 - zeta**2))
    p = plant._damped(w)
    if plant.tau_hat > 0:
        t = plant.tau_hat
        shift = lambertw(shift * np.exp(-p * t) * t, 0) / t
    return -(p + shift).real


# ---------------------------------------------------------------------------
# the hub-inertia mismatch: asymptotics and a study over dI
# ---------------------------------------------------------------------------


def mismatch_asymptotics(k: float) -> dict:
    r"""Limits of the hub-inertia mismatch for the undamped loop (first order, high modes; per unit k_I).

    With ``u = eta + pi/4`` the decay of mode n is ``k_I h_n(u)``,
    ``h_n(u) = cos u [2(1-k) sin u + sqrt2 (-1)^n k]``; ``dI > 0`` sweeps
    ``u`` from ``pi/4`` (``x = 0``) to ``-pi/2`` (``x -> inf``) as n grows,
    ``x = d_eps beta^3/2``. Returns per parity the crossing ``x_c`` (decay 0:
    the pole passes the zero of N), the most unstable ``x*`` and the growth
    ``max(-h)`` there, so that as ``dI -> 0+`` the growth rate tends to
    ``k_I max(-h)`` at ``beta* = (2 x*/d_eps)^(1/3)`` (``s_hat ~ j beta*^2 ~ dI^(-2/3)``).
    """
    k = check_k(k)
    out = {"k": k}
    for name, sig in (("odd", -1.0), ("even", 1.0)):
        def h(u, sig=sig):
            return math.cos(u) * (2.0 * (1.0 - k) * math.sin(u) + _SQRT2 * sig * k)

        arg = -sig * k / (_SQRT2 * (1.0 - k))
        uc = math.asin(arg) if abs(arg) <= 1 else None
        us, h_min = brent_minimum(h, -0.5 * math.pi, 0.25 * math.pi, xatol=1e-12)

        def x_of(u):
            t = math.tan(u - 0.25 * math.pi)
            return t / (t - 1.0)

        out[name] = {"x_crossing": (x_of(uc) if uc is not None and -0.5 * math.pi < uc < 0.25 * math.pi else None),
                     "x_most_unstable": x_of(us), "growth_per_ki": float(-h_min) if h_min < 0 else 0.0,
                     "u_most_unstable": us}
    out["growth_per_ki"] = max(out["odd"]["growth_per_ki"], out["even"]["growth_per_ki"])
    return out


@dataclass(frozen=True)
class InertiaStudy(TableDisplay):
    """Closed loop under a residual hub inertia dI (either sign), exact, for several dI.

    Attributes
    ----------
    k, ki : float
    delta_inertia : ndarray
        dI [kg m^2].
    stability_degree : ndarray
        Exact, over all modes (1/T); negative: unstable.
    rightmost : ndarray of complex
        The pole that limits the stability degree (s_hat).
    limited_by : list of str
    first_unstable : ndarray of complex
        The lowest-frequency pole in Re s > 0 (s_hat) among the oscillatory
        modes (NaN if none), for dI > 0.
    first_unstable_mode : ndarray of int
        Its mode number (0 if none).
    open_loop_real_pole : ndarray
        sigma of the plant's real pole pair (dI < 0), else NaN.
    predicted_beta : ndarray
        ``(2 x*/d_eps)^(1/3)`` (dI > 0): where the asymptotics put the most unstable mode.
    asymptotics : dict
        :func:`mismatch_asymptotics`.
    T : float
    """

    k: float
    ki: float
    delta_inertia: np.ndarray
    stability_degree: np.ndarray
    rightmost: np.ndarray
    limited_by: list
    first_unstable: np.ndarray
    first_unstable_mode: np.ndarray
    open_loop_real_pole: np.ndarray
    predicted_beta: np.ndarray
    asymptotics: dict
    T: float

    def _display_table(self):
        rows = [[float(d), float(s), float(-s / self.T), complex(p), lab]
                for d, s, p, lab in zip(self.delta_inertia, self.stability_degree, self.rightmost, self.limited_by,
                                        strict=True)]
        return (f"Residual hub inertia dI = I_h - I_h_hat, k = {self.k:g}, k_I = {self.ki:g} (undamped)",
                ["dI [kg m^2]", "stability degree [1/T]", "growth [1/s]", "rightmost pole s_hat", "limited by"], rows)

    def to_dict(self) -> dict:
        return {"k": self.k, "ki": self.ki, "delta_inertia": self.delta_inertia,
                "stability_degree": self.stability_degree, "stability_degree_per_s": self.stability_degree / self.T,
                "rightmost": self.rightmost, "limited_by": list(self.limited_by),
                "first_unstable": self.first_unstable, "first_unstable_mode": self.first_unstable_mode,
                "open_loop_real_pole": self.open_loop_real_pole, "predicted_beta": self.predicted_beta,
                "asymptotics": self.asymptotics, "T": self.T,
                "units": "s_hat, stability degree in 1/T; *_per_s in 1/s"}

    def __str__(self) -> str:
        a = self.asymptotics
        lines = [f"Residual hub inertia, k = {self.k:g}, k_I = {self.ki:g}: every dI != 0 is unstable (undamped). "
                 f"Limit growth as dI -> 0+: {a['growth_per_ki'] * self.ki:.6g} (1/T) = "
                 f"{a['growth_per_ki'] * self.ki / self.T:.5g} 1/s",
                 f"{'dI kg m^2':>11} {'SD (1/T)':>11} {'growth 1/s':>11} {'rightmost s_hat':>26} {'limited by':>12} "
                 f"{'1st unstable':>12}"]
        for i, d in enumerate(self.delta_inertia):
            p = self.rightmost[i]
            fu = f"mode {self.first_unstable_mode[i]}" if self.first_unstable_mode[i] else "-"
            lines.append(f"{d:11.3g} {self.stability_degree[i]:11.6g} {-self.stability_degree[i] / self.T:11.5g} "
                         f"{p.real:12.6g}{p.imag:+13.6g}j {self.limited_by[i]:>12} {fu:>12}")
        return "\n".join(lines)

    def plot(self, ax=None):
        """Growth rate and frequency of the rightmost pole against |dI| (log-log); returns the matplotlib Figure."""
        fig, ax = new_axes(ax, figsize=(7, 4.5))
        d = self.delta_inertia
        for sgn, mk, lab in ((1, "o", "dI > 0"), (-1, "s", "dI < 0")):
            m = np.sign(d) == sgn
            if np.any(m):
                ax.loglog(np.abs(d[m]), -self.stability_degree[m] / self.T, mk + "-", label=f"growth rate, {lab}")
        m = d > 0
        if np.any(m):
            ax.loglog(d[m], np.abs(self.rightmost[m].imag) / self.T, "^:", label="frequency of it (rad/s), dI > 0")
            ax.axhline(self.asymptotics["growth_per_ki"] * self.ki / self.T, color="0.5", lw=0.8, ls="--",
                       label="growth limit dI -> 0+")
        ax.set_xlabel("|dI| = |I_h - I_h_hat| (kg m^2)")
        ax.set_ylabel("1/s")
        ax.set_title(f"residual hub inertia, k = {self.k:g}, k_I = {self.ki:g} (undamped)")
        ax.legend(fontsize="small")
        return fig


def inertia_mismatch_study(k: float = 0.4, ki: float = 7.533, delta_values=None, *, arm: Arm = PAPER_ARM,
                           damping: float = 0.0) -> InertiaStudy:
    """Exact stability degree and unstable modes for residual hub inertias ``delta_values`` [kg m^2]."""
    if delta_values is None:
        delta_values = [-1e-2, -1e-3, -1e-4, -1e-6, 1e-8, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2]
    ki = check_ki(ki)
    ds = np.array([check_finite("delta_inertia", v) for v in np.atleast_1d(delta_values)], dtype=float)
    if np.any(ds == 0):
        raise InputError("delta_values must be nonzero (dI = 0 is the nominal loop of flexarm.control)")
    sd, right, lim, fu, fum, sig, pb = [], [], [], [], [], [], []
    asym = mismatch_asymptotics(k)
    for dI in ds:
        p = RobustPlant(k, arm, float(dI), damping=damping)
        s = robust_stability_degree(p, ki)
        sd.append(s.value)
        lim.append(s.limited_by)
        lab = int(s.limited_by.split()[-1]) if s.limited_by.startswith("mode") else None
        if lab is not None:
            right.append(solve_modes(p, ki, np.array([lab]))[0][0] if lab > 0 else np.nan)
        else:
            right.append(np.nan + 0j)
        top = max(lab or 1, 8) - p.n_real
        m = np.arange(1, max(top, 1) + 1)
        poles = solve_modes(p, ki, m + p.n_real)[0]
        un = np.flatnonzero(poles.real > 0)
        fu.append(poles[un[0]] if un.size else np.nan + 0j)
        fum.append(int(m[un[0]]) if un.size else 0)
        sig.append(p.real_pole() if dI < 0 else np.nan)
        pb.append((2.0 * asym["odd"]["x_most_unstable"] / p.delta_eps) ** (1.0 / 3.0) if dI > 0 else np.nan)
    return InertiaStudy(check_k(k), ki, ds, np.array(sd), np.array(right, complex), lim, np.array(fu, complex),
                        np.array(fum), np.array(sig), np.array(pb), asym, arm.T)


def damping_threshold(k: float = 0.4, ki: float = 7.533, *, arm: Arm = PAPER_ARM, delta_inertia: float = 0.0,
                      delay: float = 0.0, g_lambda: float = 1.0, g_shear: float = 1.0, rtol: float = 1e-3) -> dict:
    """Smallest Kelvin-Voigt damping ``zeta_1`` that makes the loop exponentially stable (bisection in log zeta).

    Returns ``{"zeta_1", "stability_degree_at", "bracket", "stable_undamped"}``;
    ``zeta_1`` is None when even ``MAX_DAMPING`` does not stabilise (e.g. dI < 0: a real unstable pole).
    """
    def sd(z):
        return robust_stability_degree(RobustPlant(k, arm, delta_inertia, g_lambda, g_shear, delay, z), ki).value

    s0 = sd(0.0)
    if s0 > 0:
        return {"zeta_1": 0.0, "stability_degree_at": s0, "bracket": (0.0, 0.0), "stable_undamped": True}
    hi = MAX_DAMPING
    full = robust_stability_degree(RobustPlant(k, arm, delta_inertia, g_lambda, g_shear, delay, hi), ki)
    if full.value <= 0:
        why = ("undetermined: at zeta_1 = 0.05 only the estimate above omega_cut is negative"
               if full.limited_by.startswith("estimate") else f"unstable even at zeta_1 = {hi:g} ({full.limited_by})")
        return {"zeta_1": None, "stability_degree_at": full.value, "bracket": (hi, math.inf),
                "stable_undamped": False, "reason": why}
    lo = 1e-10
    if sd(lo) > 0:
        return {"zeta_1": lo, "stability_degree_at": sd(lo), "bracket": (0.0, lo), "stable_undamped": False}
    while hi / lo > 1.0 + rtol:
        mid = math.sqrt(lo * hi)
        if sd(mid) > 0:
            hi = mid
        else:
            lo = mid
    return {"zeta_1": hi, "stability_degree_at": sd(hi), "bracket": (lo, hi), "stable_undamped": False}
