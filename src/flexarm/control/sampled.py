r"""The sampled-data integral force loop, exactly: discrete poles, spectral radius, lowest stable rate, gain design.

A digital implementation of Eq. (28) reads y once per period ``h`` (the instantaneous value, or its
average over the period), computes ``u_k = u_{k-1} + kappa (c_b e_k + c_f e_{k-1})`` with
``kappa = k_I l h/T`` (backward Euler ``(1, 0)``, forward Euler ``(0, 1)``, Tustin ``(1/2, 1/2)``) and
holds u from ``t_k + delay`` on (zero-order hold). The hub-inertia compensation ``tau = I_h theta_ddot + u``
is taken as exact, as in the paper (``docs/sampled.md`` Sec. 1).

Mode by mode the hold is exact: with ``zeta_m = u - eta_m`` each mode is a free damped oscillator between
input changes (:mod:`flexarm.model.sampling`), so with ``delay = (q + f) h``

.. math::

    P_d(z) = \mathrm{DC}(z) + (1 - z^{-1}) z^{-q} \sum_m z^{-\sigma}
             \Bigl[\frac{\alpha_m z + \beta_m}{z^2 - \operatorname{tr}\Phi_m z + e^{-a_m \hat h}} + d_m\Bigr],

and the closed-loop poles are the zeros of ``chi(z) = (z - 1) + kappa (c_b z + c_f) P_d(z)`` (plus the
modes the loop does not see). :func:`sampled_poles` finds them (eigenvalues of a truncation, each polished by
Newton's method on the full chi), certifies that none is missing outside the unit circle and outside the
spectral radius (argument principle on ``|z| = r`` with a bound for the modes beyond those summed, Rouche), and
reports the spectral radius ``rho`` and the discrete stability degree ``-ln(rho)/h``.

Two facts shape what can be computed (derived in ``docs/sampled.md`` Sec. 2-4):

* **point sampling of the undamped arm is not defined**: the coefficients ``alpha_m, beta_m`` of the
  instantaneous samples do not decay (the step response of y to a held u is a divergent series,
  ``sum_m A_m cos(omega_m t)``); with the average sampler they decay like ``1/(omega_m h)``, with damping
  like ``e^{-a_m h}``;
* **every sampled loop on the undamped arm is unstable**: to first order a high mode's discrete pole moves
  by the continuous-time shift times the sampler's response at the mode's true frequency, times the loop's
  sensitivity at its aliased frequency; its real part is odd in the aliased frequency, and the aliased
  frequencies ``omega_m h mod 2 pi`` fall on both sides of 0 for infinitely many modes, so infinitely many
  modes leave the unit circle, at rates that do not vanish as the rate grows. Structural damping
  (``damping = zeta_1``, Kelvin-Voigt, as :class:`flexarm.control.robust.RobustPlant`) moves the modes near and
  above the Nyquist frequency far inside, and then the count is certified.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..analysis.contour import ContourError, circle, winding_number
from ..model.arm import PAPER_ARM, Arm
from ..model.sampling import SampleHold, jump_response, modal_damping, oscillator_maps
from ..model.transfer import G_yu
from ..validation import InputError, check_finite, check_k
from .regime import check_ki, k_regime

__all__ = [
    "INTEGRATORS",
    "DiscretePlant",
    "SampledDesign",
    "SampledPoles",
    "StableRate",
    "check_damping",
    "damping_needed",
    "design_ki_sampled",
    "lowest_stable_rate",
    "sampled_poles",
    "sampled_spectral_radius",
]

#: the integrator discretisations: (c_b, c_f) in u_k = u_{k-1} + kappa (c_b e_k + c_f e_{k-1})
INTEGRATORS = {"backward": (1.0, 0.0), "forward": (0.0, 1.0), "tustin": (0.5, 0.5)}
#: the largest first-mode damping ratio accepted (as flexarm.control.robust.MAX_DAMPING)
MAX_DAMPING = 0.05
#: modes in the truncated matrix whose eigenvalues start the root search (at most)
MATRIX_MODES = 400
#: modes summed in chi for an undamped plant (the average sampler's terms decay like 1/m^2)
UNDAMPED_MODES = 4000
#: the largest number of modes the tail bound is summed over explicitly
BOUND_MODES = 200_000
_BLOCK = 2_000_000  # z points x modes per evaluation block


def check_damping(value) -> float:
    """The Kelvin-Voigt damping ratio of the first pinned-pinned mode: ``0 <= zeta_1 <= 0.05``."""
    z = check_finite("damping", value)
    if z < 0:
        raise InputError(f"damping (zeta_1) must be >= 0, got {value!r}")
    if z > MAX_DAMPING:
        raise InputError(f"damping (zeta_1) must be <= {MAX_DAMPING:g}, got {value!r}")
    return z


def _check_integrator(name):
    if name not in INTEGRATORS:
        raise InputError(f"integrator must be one of {', '.join(INTEGRATORS)}, got {name!r}")
    return name


def _mode_coefficients(A, omega, damping, tau, f, sigma) -> dict:
    """The coefficients of P_d(z) for modes with residues A and frequencies omega (docs/sampled.md Sec. 3)."""
    a = modal_damping(omega, damping)
    b = omega * omega
    Phi, Psi = oscillator_maps(a, b, tau)
    z0, z1, zi = jump_response(a, b, (1.0 - f) * tau)
    h = np.stack([z0, z1], axis=-1)          # (zeta, zeta') at t_{k+1}^- after a unit jump at t_k + f h
    if sigma == 0:
        c = np.stack([A, np.zeros_like(A)], axis=-1)
        d = np.zeros_like(A)
    else:
        c = (A / tau)[:, None] * Psi[:, 0, :]
        d = (A / tau) * zi
    alpha = np.einsum("mi,mi->m", c, h)
    beta = (c[:, 0] * (Phi[:, 0, 1] * h[:, 1] - Phi[:, 1, 1] * h[:, 0])
            + c[:, 1] * (Phi[:, 1, 0] * h[:, 0] - Phi[:, 0, 0] * h[:, 1]))
    tr = Phi[:, 0, 0] + Phi[:, 1, 1]
    det = np.exp(-a * tau)
    mu = np.sqrt((0.25 * a * a - b).astype(complex))
    l2 = -0.5 * a - mu
    l1 = b / l2
    E = np.stack([np.exp(l1 * tau), np.exp(l2 * tau)], axis=-1)
    return {"A": np.asarray(A, dtype=float), "alpha": alpha, "beta": beta, "d": d, "tr": tr, "det": det, "E": E}


def _bounds(co, r, sigma) -> np.ndarray:
    """``max_{|z|=r} |G_m(z)| <= r^-sigma [(|alpha| r + |beta|)/((r - |E1|)(r - |E2|)) + |d|]`` (inf: pole outside)."""
    Em = np.abs(co["E"])
    gap = (r - Em[:, 0]) * (r - Em[:, 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        b = r ** (-sigma) * ((np.abs(co["alpha"]) * r + np.abs(co["beta"])) / gap + np.abs(co["d"]))
    b[(Em[:, 0] >= r) | (Em[:, 1] >= r)] = np.inf
    return b


class DiscretePlant:
    r"""The plant G_yu under a sample and hold, mode by mode (the coefficients of :math:`P_d(z)`).

    Parameters
    ----------
    k : float
        Output weight of Eq. (18).
    hold : SampleHold
        Rate, sampler and computation delay.
    damping : float
        Kelvin-Voigt ``zeta_1`` (0 = the paper's undamped arm).
    arm : Arm

    Notes
    -----
    Mode coefficients are computed on demand in blocks and cached: ``coefficients(m0, m1)`` gives, for the
    modes ``m0+1 .. m1``, ``A`` (residue of G_yu), ``alpha, beta, d`` (numerator and direct term), ``tr``
    (trace of Phi), ``det`` (``e^{-a h}``) and ``E`` (the two roots of the denominator, i.e. the mode's
    discrete open-loop poles ``e^{lambda h}``).
    """

    def __init__(self, k: float, hold: SampleHold, damping: float | None = None, arm: Arm = PAPER_ARM):
        self.k = check_k(k)
        if not isinstance(hold, SampleHold):
            raise InputError(f"hold must be a flexarm.model.sampling.SampleHold, got {type(hold).__name__}")
        self.hold = hold
        # the structural damping is the arm's (Arm.damping) unless given here; the modes are those of the paper's
        # boundary (rigid contact, no tip rotary inertia: the closed forms), damped by it
        if not arm.replace(damping=0.0).uses_paper_model:
            raise InputError("the sampled loop is computed on the paper's boundary (rigid contact, no tip rotary "
                             f"inertia); this arm has {arm.describe_tip()}", "arm")
        if damping is None:
            damping = arm.damping
        elif arm.damping and damping != arm.damping:
            raise InputError(f"damping = {damping!r} differs from the arm's structural damping {arm.damping:g}; give "
                             "one", "damping")
        self.damping = check_damping(damping)
        arm = arm.replace(damping=0.0)
        self.arm = arm
        if hold.sampler == "point" and self.damping == 0.0:
            raise InputError("point sampling of the undamped arm is not defined: the samples of y under a held u "
                             "are divergent series (docs/sampled.md Sec. 2); give damping > 0 or use the "
                             "'average' sampler")
        self.tau = hold.period_hat(arm.T)
        self.q, self.f = hold.delay_split
        self.sigma = 1 if hold.sampler == "average" else 0
        self.A0 = float(G_yu(self.k, arm).dcgain())
        self._n = 0
        self._cache = {key: np.zeros(0) for key in ("A", "alpha", "beta", "d", "tr", "det")}
        self._cache["E"] = np.zeros((0, 2), dtype=complex)

    @property
    def length(self) -> float:
        return self.arm.length

    @property
    def undamped(self) -> bool:
        return self.damping == 0.0

    def modal_terms(self, m):
        """Residues ``A_m`` and frequencies ``omega_m`` of G_yu for the (1-based) modes ``m`` (any values).

        The closed forms of :meth:`flexarm.model.transfer.ExactTF.modal`: ``A_m = (2/l)(1 - k + k(-1)^m)``,
        ``omega_m = m^2 pi^2``. Another plant with a modal expansion plugs in here.
        """
        m = np.asarray(m, dtype=float)
        return (2.0 / self.length) * (1.0 - self.k + self.k * (-1.0) ** m), (m * np.pi) ** 2

    def _compute(self, m0: int, m1: int) -> dict:
        A, omega = self.modal_terms(np.arange(m0 + 1, m1 + 1))
        return _mode_coefficients(A, omega, self.damping, self.tau, self.f, self.sigma)

    def coefficients(self, m0: int, m1: int) -> dict:
        """The coefficients of modes ``m0+1 .. m1`` (0-based slice ``[m0, m1)``)."""
        if m1 > self._n:
            new = self._compute(self._n, max(m1, 2 * self._n, 64))
            for key, v in new.items():
                self._cache[key] = np.concatenate([self._cache[key], v])
            self._n = self._cache["A"].size
        return {key: v[m0:m1] for key, v in self._cache.items()}

    # -- the transfer function ----------------------------------------------
    def dc(self, z):
        """``DC(z)`` and its derivative: the constant G_yu(0) u held and sampled."""
        q, f, A0 = self.q, self.f, self.A0
        if self.sigma == 0:
            return A0 * z ** (-q - 1), -(q + 1) * A0 * z ** (-q - 2)
        v = A0 * (f * z ** (-q - 2) + (1 - f) * z ** (-q - 1))
        dv = A0 * (-(q + 2) * f * z ** (-q - 3) - (q + 1) * (1 - f) * z ** (-q - 2))
        return v, dv

    def weight(self, z):
        """``w(z) = (1 - z^-1) z^-q`` (the held input's jumps, delayed) and its derivative."""
        q = self.q
        return z ** (-q) - z ** (-q - 1), -q * z ** (-q - 1) + (q + 1) * z ** (-q - 2)

    def mode_sum(self, z, M: int, *, skip=None):
        """``S(z) = sum_{m <= M} G_m(z)`` and ``S'(z)`` (``skip``: per-z 0-based mode left out, or None)."""
        z = np.asarray(z, dtype=complex)
        shape = z.shape
        zf = z.ravel()
        S = np.zeros(zf.size, dtype=complex)
        dS = np.zeros(zf.size, dtype=complex)
        sk = None if skip is None else np.broadcast_to(np.asarray(skip), shape).ravel()
        split = 0 if sk is None else min(M, int(sk.max()) + 1)
        for lo, hi, masked in ((0, split, True), (split, M, False)):
            if hi <= lo:
                continue
            co = self.coefficients(lo, hi)
            rows = max(1, _BLOCK // (hi - lo))
            for i in range(0, zf.size, rows):
                zz = zf[i:i + rows, None]
                num = co["alpha"] * zz + co["beta"]
                den = zz * zz - co["tr"] * zz + co["det"]
                with np.errstate(divide="ignore", invalid="ignore"):   # a skipped mode's own pole
                    r = num / den
                    dr = (co["alpha"] * den - num * (2 * zz - co["tr"])) / (den * den)
                    zs = zz ** (-self.sigma)
                    term = zs * (r + co["d"])
                    dterm = zs * dr - self.sigma * zz ** (-self.sigma - 1) * (r + co["d"])
                if masked:
                    mask = np.arange(lo, hi)[None, :] == sk[i:i + rows, None]
                    term = np.where(mask, 0.0, term)
                    dterm = np.where(mask, 0.0, dterm)
                S[i:i + rows] += term.sum(axis=1)
                dS[i:i + rows] += dterm.sum(axis=1)
        return S.reshape(shape), dS.reshape(shape)

    def mode_term(self, z, n):
        """``Delta_n G_n`` as ``(z^-sigma N_n, its derivative, z^-sigma d_n, its derivative)`` (mode n, 0-based)."""
        co = self.coefficients(0, int(np.max(n)) + 1)
        al, be, dd = co["alpha"][n], co["beta"][n], co["d"][n]
        zs = z ** (-self.sigma)
        dzs = -self.sigma * z ** (-self.sigma - 1)
        N = al * z + be
        return zs * N, dzs * N + zs * al, zs * dd, dzs * dd

    def mode_denominator(self, z, n):
        co = self.coefficients(0, int(np.max(n)) + 1)
        return z * z - co["tr"][n] * z + co["det"][n], 2 * z - co["tr"][n]

    # -- the tail bound ------------------------------------------------------
    def mode_bounds(self, r: float, m0: int, m1: int) -> np.ndarray:
        r"""Per-mode bound ``max_{|z| = r} |G_m(z)|`` for modes ``m0+1 .. m1`` (inf where a pole is not inside r)."""
        return _bounds(self.coefficients(m0, m1), r, self.sigma)

    @property
    def accumulation(self) -> float:
        """``e^{-h/c_hat}``: where the slow discrete poles of the overdamped high modes accumulate (0 undamped)."""
        if self.undamped:
            return 0.0
        c_hat = 2.0 * self.damping / math.pi**2
        return math.exp(-self.tau / c_hat)

    def tail_bound(self, r: float, M: int) -> tuple[float, str]:
        r"""Bound of ``sum_{m > M} max_{|z|=r} |G_m(z)|``: explicit to :data:`BOUND_MODES`, then an envelope.

        Returns ``(bound, note)``. For a damped plant the modes far above the overdamped limit have
        coefficients that decay like ``1/omega_m^2`` (their slow discrete pole tends to ``e^{-h/c_hat}``,
        with residue ``~ A_m/(c_hat omega_m)^2``), so beyond the last explicit mode the bound is
        ``B_M' M'/3`` (``B_m m^4`` non-increasing, checked on the last tenth of the explicit modes). For an
        undamped plant every discrete pole is on the unit circle: ``inf``.
        """
        if self.undamped:
            return math.inf, "undamped: every discrete mode pole is on the unit circle"
        if self.accumulation >= r:
            return math.inf, f"the overdamped modes accumulate at {self.accumulation:.6g} >= {r:g}"
        total = 0.0
        m = M
        step = 4096
        while True:
            b = self.mode_bounds(r, m, m + step)
            if not np.all(np.isfinite(b)):
                return math.inf, f"a mode beyond {M} has a discrete pole outside |z| = {r:g}"
            total += float(b.sum())
            env = b * np.arange(m + 1, m + step + 1, dtype=float) ** 4
            m += step
            w_last = (m * np.pi) ** 2
            a_last = float(modal_damping(w_last, self.damping))
            if a_last * self.tau * (1 - self.f) > 60 and a_last / w_last > 10:
                break
            if m >= BOUND_MODES:
                return math.inf, f"mode {m} is not yet far overdamped: no envelope"
        # beyond m: the far-overdamped modes' coefficients decay like 1/omega^2 (docs/sampled.md Sec. 5);
        # the envelope max B_m m^4 over the last explicit tenth and at m 10^j (j = 1..6), doubled
        far = np.array([m * 10.0**j for j in range(1, 7)])
        b_far = self.mode_bounds_at(r, far)
        if not np.all(np.isfinite(b_far)):
            return math.inf, "a far mode has a discrete pole outside the contour"
        c_env = 2.0 * max(float(env[-(step // 10):].max()), float(np.max(b_far * far**4)))
        return total + c_env / (3.0 * m**3), (f"modes {M + 1}..{m} bounded one by one, beyond by the envelope "
                                              f"B_m <= {c_env:.3g}/m^4 (far-overdamped modes, checked to m = "
                                              f"{far[-1]:.0e})")

    def mode_bounds_at(self, r: float, m) -> np.ndarray:
        """:meth:`mode_bounds` of the modes ``m`` (1-based, any size), computed directly (not cached)."""
        m = np.atleast_1d(np.asarray(m, dtype=float))
        A, omega = self.modal_terms(m)
        return _bounds(_mode_coefficients(A, omega, self.damping, self.tau, self.f, self.sigma), r, self.sigma)

    def open_loop_poles_outside(self, r: float, M: int) -> int:
        """Number of discrete open-loop mode poles (modes 1..M with A_m != 0) with modulus > r."""
        co = self.coefficients(0, M)
        live = co["A"] != 0
        return int(np.sum(np.abs(co["E"][live]) > r))

    def modes_needed(self, r: float, tol: float = 1e-14) -> int:
        """Smallest M (>= 16, a power of 2 times 16) with every mode beyond M inside ``|z| < r`` and tail bound < tol.

        Undamped plants: :data:`UNDAMPED_MODES` (no bound exists on or inside the unit circle).
        """
        if self.undamped:
            return UNDAMPED_MODES
        if self.accumulation >= r * (1 - 1e-6):
            raise InputError(f"no tail bound on |z| = {r:g}: the overdamped modes accumulate at "
                             f"{self.accumulation:.6g}")
        M = 16
        while M < BOUND_MODES:
            co = self.coefficients(0, M)
            if np.max(np.abs(co["E"][-1])) < r * (1 - 1e-6):
                b, _ = self.tail_bound(r, M)
                if b < tol:
                    return M
            M *= 2
        return BOUND_MODES

    def modes_that_matter(self, floor: float = 0.05) -> int:
        """Leading modes (>= 16) with a lightly damped discrete pole outside ``floor`` (the overdamped ones never
        leave the disc of radius :attr:`accumulation`)."""
        if self.undamped:   # every mode is on the unit circle: those up to 8 times the Nyquist mode
            nyquist = math.sqrt(1.0 / (math.pi * self.tau))
            return int(min(MATRIX_MODES, max(64, 8 * nyquist)))
        M = 16
        while M < MATRIX_MODES:
            co = self.coefficients(0, 2 * M)
            E = np.abs(co["E"][M:2 * M])
            under = np.abs(co["E"][M:2 * M, 0].imag) > 0
            if np.any(under & (E.max(axis=1) > floor)):
                M = min(2 * M, MATRIX_MODES)
            else:
                break
        return M


def _controller(integrator, plant, ki):
    cb, cf = INTEGRATORS[_check_integrator(integrator)]
    kappa = ki * plant.length * plant.tau
    return cb, cf, kappa


def _chi(plant, z, M, cb, cf, kappa):
    """chi(z) and chi'(z) with modes 1..M summed."""
    S, dS = plant.mode_sum(z, M)
    w, dw = plant.weight(z)
    D, dD = plant.dc(z)
    P = D + w * S
    dP = dD + dw * S + w * dS
    c = cb * z + cf
    return (z - 1) + kappa * c * P, 1 + kappa * (cb * P + c * dP)


def _chi_regular(plant, z, n, M, cb, cf, kappa):
    """``h(z) = chi(z) Delta_n(z)`` (mode n's pole removed) and h'(z); n < 0: chi itself."""
    z = np.asarray(z, dtype=complex)
    n = np.asarray(n)
    reg = n >= 0
    out = np.empty(z.shape, dtype=complex)
    dout = np.empty(z.shape, dtype=complex)
    if np.any(~reg):
        out[~reg], dout[~reg] = _chi(plant, z[~reg], M, cb, cf, kappa)
    if np.any(reg):
        zr, nr = z[reg], n[reg]
        S, dS = plant.mode_sum(zr, M, skip=nr)
        w, dw = plant.weight(zr)
        D, dD = plant.dc(zr)
        zN, dzN, zd, dzd = plant.mode_term(zr, nr)
        Dn, dDn = plant.mode_denominator(zr, nr)
        c = cb * zr + cf
        inner = D + w * (S + zd)                     # regular part of P (mode n's direct term included)
        dinner = dD + dw * (S + zd) + w * (dS + dzd)
        f1 = (zr - 1) + kappa * c * inner
        df1 = 1 + kappa * (cb * inner + c * dinner)
        g2 = kappa * c * w * zN
        dg2 = kappa * (cb * w * zN + c * dw * zN + c * w * dzN)
        out[reg] = f1 * Dn + g2
        dout[reg] = df1 * Dn + f1 * dDn + dg2
    return out, dout


def _loop_matrix(plant, M, cb, cf, kappa):
    """The one-period map of the M-mode sampled loop (state: modes, held inputs, e_{k-1}, [y_k])."""
    co = plant.coefficients(0, M)
    q, f, sig = plant.q, plant.f, plant.sigma
    tau = plant.tau
    # per-mode 2x2 maps (recomputed: the cache keeps only the scalar coefficients)
    _, omega = plant.modal_terms(np.arange(1, M + 1))
    a = modal_damping(omega, plant.damping)
    b = omega**2
    Phi, Psi = oscillator_maps(a, b, tau)
    z0, z1, zi = jump_response(a, b, (1 - f) * tau)
    h = np.stack([z0, z1], axis=-1)
    A = co["A"]
    nx = 2 * M
    nb = q + 1                      # u_{k-1} .. u_{k-q-1}
    iu = nx                         # index of u_{k-1}
    ie = nx + nb                    # e_{k-1}
    iy = ie + 1 if sig else None    # y_k (average sampler)
    n = ie + 1 + sig
    # measurement y_k as a row over the state
    ym = np.zeros(n)
    if sig == 0:
        ym[0:nx:2] = A
        ym[iu + q] = plant.A0       # u_{k-q-1}
    else:
        ym[iy] = 1.0
    # u_k = u_{k-1} + kappa (cb e_k + cf e_{k-1}), e_k = r - y_k
    urow = np.zeros(n)
    urow[iu] = 1.0
    urow -= kappa * cb * ym
    urow[ie] += kappa * cf
    S = np.zeros((n, n))
    # buffer shift: new u_{k-j} = old u_{k-j} for j >= 1 -> new index iu + j  <- old iu + j - 1
    newu = urow
    # v_k = u_{k-q} - u_{k-q-1}
    u_kq = newu if q == 0 else np.eye(n)[iu + q - 1]
    v = u_kq - np.eye(n)[iu + q]
    for m in range(M):
        S[2 * m:2 * m + 2, 2 * m:2 * m + 2] = Phi[m]
        S[2 * m:2 * m + 2] += np.outer(h[m], v)
    S[iu] = newu
    for j in range(1, nb):
        S[iu + j, iu + j - 1] = 1.0
    S[ie] = -ym                      # e_k (reference excluded)
    if sig:
        c = (A / tau)[:, None] * Psi[:, 0, :]
        d = (A / tau) * zi
        row = np.zeros(n)
        for m in range(M):
            row[2 * m:2 * m + 2] += c[m]
        row += d.sum() * v
        u_kq1 = np.eye(n)[iu + q]     # u_{k-q-1}
        row += plant.A0 * (f * u_kq1 + (1 - f) * u_kq)
        S[iy] = row
    return S


def _nearest_mode(plant, z, M):
    """For each z: the 0-based mode whose discrete pole is nearest (and the distance)."""
    co = plant.coefficients(0, M)
    E = co["E"]
    live = co["A"] != 0
    d = np.abs(z[:, None, None] - E[None, :, :]).min(axis=2)
    d[:, ~live] = np.inf
    n = np.argmin(d, axis=1)
    return n, d[np.arange(z.size), n]


def _newton(plant, z0, n, M, cb, cf, kappa, tol=1e-14, maxiter=50):
    z = np.array(z0, dtype=complex)
    ok = np.zeros(z.size, dtype=bool)
    for _ in range(maxiter):
        act = ~ok
        if not np.any(act):
            break
        h, dh = _chi_regular(plant, z[act], n[act], M, cb, cf, kappa)
        step = np.where(dh != 0, h / np.where(dh != 0, dh, 1), 0)
        lim = 0.1 * np.maximum(np.abs(z[act]), 1e-3)
        big = np.abs(step) > lim
        step[big] *= lim[big] / np.abs(step[big])
        z[act] -= step
        conv = np.abs(step) <= tol * np.maximum(np.abs(z[act]), 1e-3)
        idx = np.flatnonzero(act)
        ok[idx[conv]] = True
    return z, ok


@dataclass(frozen=True)
class SampledPoles:
    """The closed-loop poles of the sampled loop, its spectral radius and the certificate of the count.

    Attributes
    ----------
    z : complex ndarray
        Closed-loop poles (both half-planes), by decreasing modulus; ``s_hat = ln(z)/h_hat`` equivalents in
        :attr:`s_hat`.
    labels : list of str
        Per pole: ``"mode n"`` (nearest discrete open-loop pole), ``"integrator"`` or ``"delay"``.
    spectral_radius : float
        ``max |z|`` (> 1: unstable).
    stability_degree : float
        ``-ln(rho)/h_hat`` (1/T): the equivalent continuous-time stability degree; per second in
        :attr:`per_second`.
    stable : bool
    certified : bool
        The count of poles outside the unit circle (and outside a circle just inside the spectral radius) was
        checked by the argument principle with the tail bound (damped plants); False for undamped plants
        (infinitely many poles accumulate on the unit circle; see :attr:`note`).
    count : dict
        Per contour: radius, poles found outside, poles counted, the tail bound and ``min |chi|`` on it.
    unstable : list of dict
        The poles outside the unit circle: z, |z|, growth [1/s], label.
    """

    k: float
    ki: float
    hold: SampleHold
    integrator: str
    damping: float
    T: float
    z: np.ndarray
    labels: list
    spectral_radius: float
    limited_by: str
    stable: bool
    certified: bool
    count: dict
    modes_matrix: int
    modes_summed: int
    note: str = ""
    high_mode_estimate: dict | None = None
    warnings: list = field(default_factory=list)

    @property
    def h_hat(self) -> float:
        return self.hold.period_hat(self.T)

    @property
    def s_hat(self) -> np.ndarray:
        with np.errstate(divide="ignore"):
            return np.log(self.z.astype(complex)) / self.h_hat

    @property
    def stability_degree(self) -> float:
        return -math.log(self.spectral_radius) / self.h_hat

    @property
    def per_second(self) -> float:
        return self.stability_degree / self.T

    @property
    def unstable(self) -> list:
        out = []
        for zi, lab in zip(self.z, self.labels, strict=True):
            if abs(zi) > 1.0 and zi.imag >= 0:
                out.append({"z": complex(zi), "modulus": float(abs(zi)),
                            "growth_per_s": math.log(abs(zi)) * self.hold.rate, "label": lab})
        return out

    def to_dict(self) -> dict:
        keep = np.abs(self.z) > 0.5 * self.spectral_radius
        return {
            "k": self.k, "ki": self.ki, "hold": self.hold.to_dict(), "integrator": self.integrator,
            "damping": self.damping, "T": self.T, "spectral_radius": self.spectral_radius,
            "stability_degree": self.stability_degree, "stability_degree_per_s": self.per_second,
            "stable": self.stable, "certified": self.certified, "limited_by": self.limited_by,
            "count": self.count, "unstable": self.unstable, "modes_matrix": self.modes_matrix,
            "modes_summed": self.modes_summed, "note": self.note, "high_mode_estimate": self.high_mode_estimate,
            "poles": [{"z": complex(zi), "modulus": float(abs(zi)), "s_hat": complex(si), "label": lab}
                      for zi, si, lab, kp in zip(self.z, self.s_hat, self.labels, keep, strict=True)
                      if kp and zi.imag >= 0],
            "warnings": list(self.warnings),
            "units": "z per sample; s_hat = ln(z)/h_hat in 1/T; stability degree -ln(rho)/h_hat (1/T) and per s",
        }

    def __str__(self) -> str:
        hd = self.hold
        lines = [f"Sampled loop: k = {self.k:g}, k_I = {self.ki:g}, {hd.rate:g} Hz ({hd.sampler} sampler, "
                 f"{self.integrator} Euler" if self.integrator != "tustin" else
                 f"Sampled loop: k = {self.k:g}, k_I = {self.ki:g}, {hd.rate:g} Hz ({hd.sampler} sampler, Tustin"]
        lines[0] += f", delay {hd.delay:g} s, damping zeta_1 = {self.damping:g})"
        verdict = "STABLE" if self.stable else "UNSTABLE"
        lines.append(f"  spectral radius {self.spectral_radius:.9f} ({verdict}; limited by {self.limited_by}); "
                     f"stability degree {self.stability_degree:.6g} (1/T) = {self.per_second:.6g} 1/s")
        lines.append(f"  certified: {'yes' if self.certified else 'no'}; {self.modes_matrix} modes in the matrix, "
                     f"{self.modes_summed} summed in chi")
        for name, c in self.count.items():
            lines.append(f"  count outside |z| = {c['radius']:.9g} ({name}): found {c['found']}, "
                         f"argument principle {c['counted']}, tail bound {c['tail_bound']:.2e} < min|chi| "
                         f"{c['min_abs_chi']:.2e}")
        lines.append("  poles (|z| > rho/2, Im >= 0):   |z|          s_hat = ln(z)/h_hat            label")
        for zi, si, lab in zip(self.z, self.s_hat, self.labels, strict=True):
            if zi.imag >= 0 and abs(zi) > 0.5 * self.spectral_radius:
                lines.append(f"    {abs(zi):.9f}   {si.real:+13.6f} {si.imag:+14.6f}j   {lab}")
        if self.note:
            lines.append(f"  note: {self.note}")
        lines += [f"  warning: {w}" for w in self.warnings]
        return "\n".join(lines)

    def plot(self, ax=None):
        """The poles in the z-plane with the unit circle."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(5, 5))
        th = np.linspace(0, 2 * np.pi, 721)
        ax.plot(np.cos(th), np.sin(th), "k-", lw=0.8)
        z = self.z
        out = np.abs(z) > 1
        ax.plot(z[~out].real, z[~out].imag, "o", ms=3, color="C0", label="|z| < 1")
        if np.any(out):
            ax.plot(z[out].real, z[out].imag, "x", ms=6, color="C3", label="|z| > 1")
        ax.set_aspect("equal")
        ax.set_xlabel("Re z")
        ax.set_ylabel("Im z")
        ax.set_title(f"{self.hold.rate:g} Hz: spectral radius {self.spectral_radius:.6f}", fontsize=10)
        ax.legend(fontsize=8)
        return ax


def _label(plant, z, M):
    n, dist = _nearest_mode(plant, z, M)
    labels = []
    for zi, ni, di in zip(z, n, dist, strict=True):
        if abs(zi) < 1e-6:
            labels.append("hold/delay")
        elif di > 0.25 or abs(zi - 1.0) < di:
            labels.append("integrator loop")
        else:
            labels.append(f"mode {ni + 1}")
    return labels


def _count(plant, r, M, cb, cf, kappa):
    """Zeros of chi outside |z| = r: 1 - winding + open-loop poles outside; with the Rouche check.

    The Rouche condition ``tail < min |chi|`` is checked on the adaptive samples of the winding number, whose
    segments are shorter than a quarter of the local distance ``|chi/chi'|`` to the nearest zero.
    """
    low = [math.inf]

    def f(zz):
        v, dv = _chi(plant, zz, M, cb, cf, kappa)
        low[0] = min(low[0], float(np.min(np.abs(v))))
        return v, dv

    w = winding_number(f, circle(0.0, r), n0=2048, with_derivative=True)
    P = plant.open_loop_poles_outside(r, M)
    counted = 1 - w.count + P
    tb, note = plant.tail_bound(r, M)
    bound = kappa * (abs(cb) * r + abs(cf)) * (1 + 1 / r) * r ** (-plant.q) * tb
    return {"radius": r, "counted": int(counted), "winding": int(w.count), "open_loop_outside": P,
            "min_abs_chi": low[0], "tail_bound": float(bound), "rouche": bool(bound < 0.5 * low[0]),
            "tail_note": note, "points": int(w.points), "modes": int(M)}


def _high_mode_estimate(plant, M, cb, cf, kappa, upto):
    """First-order discrete poles of modes M+1..upto (undamped plants): z_m + delta, delta = -kappa c R/chi_rest."""
    co = plant.coefficients(M, upto)
    E = co["E"][:, 0]                                   # e^{+j omega h}
    al, be, _dd = co["alpha"], co["beta"], co["d"]
    Dp = E - co["E"][:, 1]
    R = E ** (-plant.sigma) * (al * E + be) / Dp         # residue of G_m at E
    w, _ = plant.weight(E)
    R = R * w
    chi_rest, _ = _chi(plant, E, M, cb, cf, kappa)       # the loop without the tail modes, at the aliased point
    c = cb * E + cf
    dz = -kappa * c * R / chi_rest
    z = E + dz
    mod = np.abs(z)
    i = int(np.argmax(mod))
    return {"modes": [M + 1, upto], "largest_modulus": float(mod[i]), "at_mode": M + 1 + i,
            "unstable_modes": int(np.sum(mod > 1)), "largest_growth_per_s": math.log(float(mod[i])) * plant.hold.rate,
            "method": "first order in the mode's residue, chi of modes 1..M at the aliased pole"}


def sampled_poles(k: float, ki: float, hold: SampleHold, *, integrator: str = "backward", damping: float | None = None,
                  arm: Arm = PAPER_ARM, certify: bool = True, modes: int | None = None) -> SampledPoles:
    """All closed-loop poles of the sampled loop that matter, the spectral radius and its certificate.

    Parameters
    ----------
    k, ki : float
        Output weight (Eq. 18) and integral gain k_I (Eq. 28, > 0).
    hold : SampleHold
        Sample rate, sampler ("average" or "point") and computation delay.
    integrator : {"backward", "forward", "tustin"}
    damping : float
        Kelvin-Voigt damping zeta_1 (0: the paper's undamped arm; the loop is then unstable at every rate).
    certify : bool
        Check the count by the argument principle (damped plants; costs a few contour evaluations).
    modes : int, optional
        Modes in the truncated matrix whose eigenvalues start the search (default: every mode whose
        discrete poles lie outside ``|z| = 0.05``, between 16 and :data:`MATRIX_MODES`).
    """
    ki = check_ki(ki)
    _check_integrator(integrator)
    plant = DiscretePlant(k, hold, damping, arm)
    cb, cf, kappa = _controller(integrator, plant, ki)
    warnings = []
    msg = k_regime(plant.k)[2]
    if msg:
        warnings.append(msg)
    M0 = plant.modes_that_matter() if modes is None else int(modes)
    r_eval = max(0.5, math.sqrt(plant.accumulation))   # roots outside r_eval are polished on the full chi
    Msum = max(plant.modes_needed(r_eval, 1e-8), M0)
    S = _loop_matrix(plant, M0, cb, cf, kappa)
    ev = np.linalg.eigvals(S)
    ev = ev[np.abs(ev) > 1e-8]
    outer = np.abs(ev) > r_eval
    n, dist = _nearest_mode(plant, ev[outer], M0)
    nreg = np.where(dist < 0.25, n, -1)
    # converge with a few modes, then finish with every mode summed (the high modes move the roots little)
    Ma = min(Msum, 4 * M0)
    zo, ok = _newton(plant, ev[outer], nreg, Ma, cb, cf, kappa)
    if Msum > Ma:
        zo, ok2 = _newton(plant, np.where(ok, zo, ev[outer]), nreg, Msum, cb, cf, kappa, maxiter=6)
        ok = ok2
    zp = ev.copy()
    zp[outer] = np.where(ok, zo, ev[outer])
    if not np.all(ok):
        warnings.append(f"{int(np.sum(~ok))} eigenvalue(s) of the {M0}-mode truncation did not converge under "
                        "Newton's method on the full chi; kept unpolished")
    # modes the loop does not see (A_m = 0, e.g. odd modes at k = 1/2) stay at their open-loop poles
    co = plant.coefficients(0, Msum)
    dead = co["A"] == 0
    if np.any(dead):
        zp = np.concatenate([zp, co["E"][dead].ravel()])
    # deduplicate (distinct eigenvalues converging to one root)
    order = np.argsort(-np.abs(zp))
    zp = zp[order]
    keep = np.ones(zp.size, dtype=bool)
    for i in range(zp.size):
        if keep[i]:
            same = np.abs(zp[i + 1:] - zp[i]) < 1e-9 * max(1.0, abs(zp[i]))
            keep[i + 1:][same] = False
    if np.sum(~keep):
        warnings.append(f"{int(np.sum(~keep))} truncation eigenvalue(s) converged to roots already found")
    zp = zp[keep]
    rho = float(np.max(np.abs(zp)))
    labels = _label(plant, zp, M0)
    i_max = int(np.argmax(np.abs(zp)))
    count = {}
    certified = False
    note = ""
    hm = None
    if plant.undamped:
        note = ("undamped arm: every mode has its discrete open-loop poles on the unit circle; the poles above are "
                f"those of the first {M0} modes (eigenvalues of the truncation, polished with {Msum} modes summed); "
                "infinitely many higher modes lie just outside the unit circle (docs/sampled.md Sec. 4), "
                "so the loop is unstable whatever these show; no count is certified")
        hm = _high_mode_estimate(plant, M0, cb, cf, kappa, min(20 * M0, UNDAMPED_MODES))
    elif certify:
        certified = True
        radii = {"unit circle": 1.0}
        mods = np.abs(zp)
        below = mods[mods < rho * (1 - 1e-9)]
        nxt = float(below.max()) if below.size else 0.0
        rc = 0.5 * (rho + nxt) if rho - nxt > 1e-7 else rho * (1 - 1e-7)
        if abs(rc - 1.0) > 1e-9 and rc > plant.accumulation * (1 + 1e-3):
            radii["spectral radius"] = rc
        elif rc <= plant.accumulation * (1 + 1e-3):
            note = (f"the spectral radius is at the accumulation point {plant.accumulation:.6g} of the overdamped "
                    "modes' slow poles; only the unit-circle count is certified")
        for name, r in radii.items():
            Mr = max(plant.modes_needed(r, 1e-5), M0)
            try:
                c = _count(plant, r, Mr, cb, cf, kappa)
            except ContourError as e:
                c = {"radius": r, "counted": -1, "error": str(e), "min_abs_chi": 0.0, "tail_bound": math.inf,
                     "rouche": False}
            c["found"] = int(np.sum(np.abs(zp) > r))
            count[name] = c
            if not (c["rouche"] and c["counted"] == c["found"]):
                certified = False
                warnings.append(f"count outside |z| = {r:.6g} not certified: found {c['found']}, argument principle "
                                f"{c['counted']}, tail bound {c['tail_bound']:.2e}, min|chi| {c['min_abs_chi']:.2e}")
    stable = bool(rho < 1.0) and not plant.undamped
    if hm is not None:
        note += (f"; first-order estimate for modes {hm['modes'][0]}..{hm['modes'][1]}: {hm['unstable_modes']} "
                 f"outside the unit circle, largest |z| {hm['largest_modulus']:.6f} (mode {hm['at_mode']})")
    return SampledPoles(plant.k, ki, hold, integrator, plant.damping, arm.T, zp, labels, rho, labels[i_max], stable,
                        certified, count, M0, Msum, note, hm, warnings)


def sampled_spectral_radius(k, ki, hold, *, integrator="backward", damping=None, arm=PAPER_ARM) -> float:
    """The spectral radius only (no certificate): for scans."""
    return sampled_poles(k, ki, hold, integrator=integrator, damping=damping, arm=arm, certify=False).spectral_radius


@dataclass(frozen=True)
class StableRate:
    """Result of :func:`lowest_stable_rate`.

    Attributes
    ----------
    rate : float or None
        The lowest rate [Hz] from which the loop is stable at every rate scanned up to ``rate_range[1]``
        (None if unstable at the top of the range).
    crossings : list of dict
        Every change of stability found by the scan, refined by bisection: ``{"rate", "to"}`` (``to``:
        "stable" or "unstable" as the rate increases).
    scan : dict
        ``{"rate": [...], "spectral_radius": [...]}``.
    """

    k: float
    ki: float
    sampler: str
    integrator: str
    delay: float
    damping: float
    rate: float | None
    crossings: list
    scan: dict
    rate_range: tuple
    certificate: dict | None = None
    note: str = ""

    def to_dict(self) -> dict:
        return {"k": self.k, "ki": self.ki, "sampler": self.sampler, "integrator": self.integrator,
                "delay": self.delay, "damping": self.damping, "lowest_stable_rate": self.rate,
                "crossings": self.crossings, "scan": self.scan, "rate_range": list(self.rate_range),
                "certificate": self.certificate, "note": self.note}

    def __str__(self) -> str:
        head = (f"Lowest stable sample rate: k = {self.k:g}, k_I = {self.ki:g}, {self.sampler} sampler, "
                f"{self.integrator}, delay {self.delay:g} s, damping zeta_1 = {self.damping:g}")
        if self.rate is None:
            body = f"  none in {self.rate_range[0]:g} .. {self.rate_range[1]:g} Hz: unstable at the top of the range"
        else:
            body = f"  {self.rate:.6g} Hz (stable at every rate scanned from there to {self.rate_range[1]:g} Hz)"
        lines = [head, body]
        for c in self.crossings:
            lines.append(f"  crossing at {c['rate']:.6g} Hz: {c['to']} above")
        if self.note:
            lines.append(f"  note: {self.note}")
        return "\n".join(lines)


def _crossings(stable_at, grid, rtol: float, key: str) -> tuple[np.ndarray, list]:
    """Every change of ``stable_at(x) -> (stable, rho)`` on a log grid, bisected to ``rtol``: (values, crossings)."""
    vals = np.array([stable_at(x) for x in grid])
    st = vals < 1.0
    crossings = []
    for i in np.flatnonzero(st[1:] != st[:-1]):
        a, b = grid[i], grid[i + 1]
        sa = st[i]
        while b / a - 1 > rtol:
            m = math.sqrt(a * b)
            if (stable_at(m) < 1.0) == sa:
                a = m
            else:
                b = m
        crossings.append({key: float(b), "to": "unstable" if sa else "stable"})
    return vals, crossings


def lowest_stable_rate(k: float, ki: float, *, sampler: str = "average", integrator: str = "backward",
                       delay: float = 0.0, damping: float | None = None, arm: Arm = PAPER_ARM,
                       rate_range=(10.0, 1.0e5), per_decade: int = 12, rtol: float = 1e-4) -> StableRate:
    """The lowest sample rate for which the loop is stable (log scan for every crossing, then bisection).

    Stability need not be monotonic in the rate (aliasing moves modes near z = 1 at particular rates), so the
    rates are scanned (``per_decade`` per decade) and every change of sign of ``rho - 1`` is bisected to the
    relative tolerance ``rtol``; the result is the lowest rate above which every scanned rate is stable.
    The delay is held fixed in seconds.
    """
    ki = check_ki(ki)
    lo, hi = (check_finite("rate_range", v) for v in rate_range)
    if not 0 < lo < hi:
        raise InputError(f"rate_range must be 0 < low < high [Hz], got {rate_range!r}")
    damping = check_damping(arm.damping if damping is None else damping)
    n = max(3, int(math.ceil(per_decade * math.log10(hi / lo))) + 1)
    rates = np.geomspace(lo, hi, n)

    def rho(f):
        hold = SampleHold(f, sampler, delay)
        return sampled_spectral_radius(k, ki, hold, integrator=integrator, damping=damping, arm=arm)

    if damping == 0.0:
        SampleHold(hi, sampler, delay)  # check the options
        DiscretePlant(k, SampleHold(hi, sampler, delay), 0.0, arm)
        return StableRate(k, ki, sampler, integrator, delay, damping, None, [], {"rate": [], "spectral_radius": []},
                          (lo, hi), None, "undamped arm: the sampled loop is unstable at every rate "
                          "(docs/sampled.md Sec. 4); give damping > 0")
    vals, crossings = _crossings(rho, rates, rtol, "rate")
    st = vals < 1.0
    if not st[-1]:
        rate = None
        note = f"unstable at {hi:g} Hz"
    elif np.all(st):
        rate = float(lo)
        note = f"stable at every rate scanned from {lo:g} Hz (the lower end of the range)"
    else:
        rate = crossings[-1]["rate"]
        note = ""
    cert = None
    if rate is not None and rate > lo:
        above = sampled_poles(k, ki, SampleHold(rate * (1 + rtol), sampler, delay), integrator=integrator,
                              damping=damping, arm=arm)
        below = sampled_poles(k, ki, SampleHold(rate / (1 + rtol), sampler, delay), integrator=integrator,
                              damping=damping, arm=arm, certify=False)
        cert = {"above": {"rate": above.hold.rate, "spectral_radius": above.spectral_radius,
                          "certified": above.certified},
                "below": {"rate": below.hold.rate, "spectral_radius": below.spectral_radius,
                          "limited_by": below.limited_by}}
    return StableRate(float(k), ki, sampler, integrator, float(delay), damping, rate, crossings,
                      {"rate": rates.tolist(), "spectral_radius": vals.tolist()}, (lo, hi), cert, note)


def damping_needed(k: float, ki: float, hold: SampleHold, *, integrator: str = "backward", arm: Arm = PAPER_ARM,
                   per_decade: int = 8, rtol: float = 1e-3) -> dict:
    """The smallest Kelvin-Voigt ``zeta_1`` for which the sampled loop is stable (log scan 1e-9 .. 0.05, bisection).

    Returns ``{"zeta_1", "crossings", "scan"}`` (``zeta_1`` None: unstable even at 0.05); like the rate,
    stability need not be monotonic in the damping, so every crossing of the scan is reported.
    """
    ki = check_ki(ki)
    arm = arm.replace(damping=0.0)  # the damping is what is scanned
    zs = np.geomspace(1e-9, MAX_DAMPING, int(per_decade * math.log10(MAX_DAMPING / 1e-9)) + 1)

    def rho(z):
        if hold.sampler == "point" and z == 0:
            return math.inf
        return sampled_spectral_radius(k, ki, hold, integrator=integrator, damping=z, arm=arm)

    vals, crossings = _crossings(rho, zs, rtol, "zeta_1")
    st = vals < 1.0
    z = None if not st[-1] else (float(zs[0]) if np.all(st) else crossings[-1]["zeta_1"])
    return {"zeta_1": z, "crossings": crossings, "scan": {"zeta_1": zs.tolist(), "spectral_radius": vals.tolist()},
            "rate": hold.rate, "sampler": hold.sampler, "delay": hold.delay, "integrator": integrator}


@dataclass(frozen=True)
class SampledDesign:
    """Result of :func:`design_ki_sampled`: the k_I maximising the discrete stability degree."""

    k: float
    hold: SampleHold
    integrator: str
    damping: float
    ki: float | None
    stability_degree: float
    per_second: float
    limited_by: str
    curve: dict
    at_paper_ki: dict
    T: float
    warnings: list = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"k": self.k, "hold": self.hold.to_dict(), "integrator": self.integrator, "damping": self.damping,
                "ki": self.ki, "stability_degree": self.stability_degree, "stability_degree_per_s": self.per_second,
                "limited_by": self.limited_by, "curve": self.curve, "at_paper_ki": self.at_paper_ki, "T": self.T,
                "units": "stability degree -ln(rho)/h_hat in 1/T (and 1/s)", "warnings": list(self.warnings)}

    def __str__(self) -> str:
        h = self.hold
        lines = [f"Integral-gain design of the sampled loop, k = {self.k:g}, {h.rate:g} Hz ({h.sampler} sampler, "
                 f"{self.integrator}, delay {h.delay:g} s, damping zeta_1 = {self.damping:g})"]
        if self.ki is None:
            lines.append(f"  no k_I in the range stabilises the loop (best stability degree "
                         f"{self.stability_degree:.6g} (1/T))")
        else:
            lines.append(f"  k_I* = {self.ki:.6f}   stability degree {self.stability_degree:.6f} (1/T) = "
                         f"{self.per_second:.4g} 1/s, limited by {self.limited_by}")
        p = self.at_paper_ki
        if p:
            lines.append(f"  at k_I = {p['ki']}: stability degree {p['stability_degree']:.6f} (1/T), spectral radius "
                         f"{p['spectral_radius']:.9f}")
        lines += [f"  warning: {w}" for w in self.warnings]
        return "\n".join(lines)


def design_ki_sampled(k: float, hold: SampleHold, *, integrator: str = "backward", damping: float | None = None,
                      ki_range=(0.1, 200.0), arm: Arm = PAPER_ARM, n_scan: int = 41) -> SampledDesign:
    """The k_I maximising ``-ln(rho)/h`` of the sampled loop (log scan, then bounded Brent)."""
    from .design import _optimise

    k = check_k(k)
    lo, hi = (check_ki(v) for v in ki_range)
    if not lo < hi:
        raise InputError(f"ki_range must be increasing, got {ki_range!r}")
    damping = DiscretePlant(k, hold, damping, arm).damping   # checks the options (point sampling of the undamped arm)
    warns = []
    msg = k_regime(k)[2]
    if msg:
        warns.append(msg)

    def sd(x):
        return sampled_poles(k, x, hold, integrator=integrator, damping=damping, arm=arm,
                             certify=False).stability_degree

    xo, vo, (xs, vs) = _optimise(sd, lo, hi, n_scan)
    best = sampled_poles(k, xo, hold, integrator=integrator, damping=damping, arm=arm)
    from .. import paper

    pap = {}
    if math.isclose(k, paper.K_SIM):
        pp = sampled_poles(k, paper.K_I, hold, integrator=integrator, damping=damping, arm=arm, certify=False)
        pap = {"ki": paper.K_I, "stability_degree": pp.stability_degree, "spectral_radius": pp.spectral_radius}
    if damping == 0.0:
        warns.append("undamped arm: every sampled loop is unstable (docs/sampled.md Sec. 4); the values are those "
                     "of the modes computed")
    if not best.certified and damping > 0:
        warns.append("the pole count at the optimum is not certified")
    ki_out = xo if vo > 0 and damping > 0 else None
    return SampledDesign(k, hold, integrator, float(damping), ki_out, vo, vo / arm.T, best.limited_by,
                         {"ki": xs.tolist(), "stability_degree": vs.tolist()}, pap, arm.T, warns)
