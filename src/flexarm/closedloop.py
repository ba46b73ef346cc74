r"""Exact closed-loop poles of the integral force loop (Eqs. 28-30), found completely.

The controller of Eq. (28) is ``u(s_hat) = (k_I l / s_hat)(y_d - y)`` in the
dimensionless Laplace variable ``s_hat = T s`` (``T = sqrt(rho l^4 / EI)``), i.e.

    u(t) = (k_I l / T) * integral of (y_d - y) dt        (physical time t)

-- the one unit convention used everywhere in flexarm: ``k_I`` is
dimensionless, poles are given as ``s_hat`` (decay rates and frequencies in
units of 1/T) and in physical units (``s = s_hat / T``, rad/s and 1/s).

Characteristic function
-----------------------
For a plant ``G = num/den`` written as a ratio of *entire* functions of
``s_hat`` (scaled by a common positive factor, so neither overflows), the
closed-loop poles ``1 + (k_I l / s_hat) G = 0`` (Eq. 29) are exactly the zeros of

.. math:: \chi(\hat s) = \hat s\,\mathrm{den}(\hat s) + k_I\,l\,\mathrm{num}(\hat s),

which is entire, so it has no poles to cancel and counts *every* closed-loop
pole -- including modes that a pole-zero cancellation makes uncontrollable
(e.g. the odd pinned modes at k = 1/2, which stay at ``s_hat = j n^2 pi^2``).
For G_yu (Eq. 20), ``num = N(beta, k)/beta``, ``den = 2 l S/beta^2``.

Plant protocol (reused for perturbed plants, issue 7)
----------------------------------------------------
Any object with

``length`` : float
    ``l`` in the loop gain ``k_I l``.
``num_den(s_hat, derivative=False)``
    Scaled entire ``(num, den)`` with ``G = num/den`` (same positive scale
    factor), and with ``derivative=True`` ``(num, den, dnum, dden)``
    (d/d s_hat of the unscaled functions, same factor). Vectorised.
``mode_count(radius)`` -> int
    Number of open-loop pole pairs ``p_n`` (Im >= 0) with ``|p_n| <= radius``.
``poles(n)`` -> complex array
    Open-loop poles ``p_n`` of G for mode indices ``n`` (1-based array),
    Im >= 0, increasing ``|p_n|``; the starts of the continuation.
``residues(n)`` -> complex array
    Residues of G at ``p_n`` (first-order guess ``p_n - k_I l r_n / p_n``).

and optionally ``mode_guess(n, ki)`` (a better guess for the closed-loop
pole of mode n, valid for high modes) and ``tail(ki, n_from)`` (a
:class:`TailBound`: the infimum of the decay rates of all modes ``n >=
n_from``, from the plant's asymptotics). Without ``tail`` the stability
degree is the minimum over the computed modes only and says so.
:class:`YuPlant` is G_yu in this form; :class:`flexarm.baseline.LambdaTauPlant`
is G_lambda_tau (Eq. 16); :class:`TruncatedPlant` is any finite modal model.

Algorithm
---------
1. Integrator pole (start 0) and low modes: continuation in k_I from 0 with an
   Euler predictor ``dp/dk_I = -l num / chi'`` and a Newton corrector,
   adaptive steps (vectorised over all tracked poles).
2. High modes (first-order shift small against the mode spacing): Newton on
   ``chi`` directly from ``mode_guess`` (for G_yu the two-term asymptotic
   formula of :func:`yu_asymptotic_pole`).
3. Argument-principle count (:func:`flexarm.contour.winding_number`) of chi
   on ``|s_hat| = radius``; if it disagrees with the poles found, a recursive
   rectangle search (winding numbers + Newton) recovers the missing ones, or
   :class:`PoleCountError` is raised.

High modes of G_yu (docs/closedloop.md)
---------------------------------------
With ``s_hat = j beta^2``, ``beta = n pi + eta``, dividing chi by sinh(beta)
leaves, up to ``O(e^{-2 n pi})``,
``2j sin eta + (k_I/beta) [(1-k)(sin eta + cos eta) + k (-1)^n] = 0``, whose
series in ``1/B``, ``B = n pi``, gives

.. math::

    \hat s_n = jB^2 - K c_n - \frac{jK^2(1-k)c_n}{2B}
    + \frac{K^3 c_n q_n/24 + jK^2c_n^2/4}{B^2} + O(B^{-3}),

``K = k_I``, ``c_n = 1 - k + k(-1)^n``, ``q_n = 5k^2 + (k^2 - k)(-1)^n - 8k + 4 > 0``.
The decay rates tend to ``k_I (1 - 2k)`` (odd n) and ``k_I`` (even n) **from
below** (for k < 1/2), so the infimum over all modes is attained at a finite
mode; for ``k > 1/2`` the odd modes tend to the growth rate ``k_I (2k - 1)``
from below (infimum not attained).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from .arm import PAPER_ARM, Arm
from .contour import ContourError, winding_number
from .transfer import G_yu
from .validation import InputError, check_finite, check_k, check_positive

__all__ = [
    "ClosedLoopPoles",
    "HighModeStudy",
    "K_MINIMUM_PHASE",
    "K_PASSIVE",
    "PoleCountError",
    "StabilityDegree",
    "TailBound",
    "TruncatedPlant",
    "YuPlant",
    "characteristic",
    "check_ki",
    "closed_loop_poles",
    "gain_root_locus",
    "GainRootLocus",
    "high_mode_study",
    "k_regime",
    "stability_degree",
    "stability_degree_grid",
    "truncated_plant",
    "yu_asymptotic_pole",
]

#: G_yu is minimum phase iff k <= 2 - sqrt(2) (docs/derivation.md, Sec. 7)
K_MINIMUM_PHASE = 2.0 - math.sqrt(2.0)
#: G_yu / s_hat is passive (all residues A_i > 0) iff k < 1/2 (derivation Sec. 5)
K_PASSIVE = 0.5

_NEWTON_TOL = 1e-14
_TAIL_NMAX = 1_000_000


class PoleCountError(RuntimeError):
    """The argument-principle count disagrees with the poles found."""


# ---------------------------------------------------------------------------
# input checks and regimes
# ---------------------------------------------------------------------------


def check_ki(ki) -> float:
    """The integral gain k_I of Eq. (28): finite and > 0."""
    x = check_finite("k_I", ki)
    if x <= 0:
        raise InputError(f"k_I must be > 0 (the integral gain of Eq. 28), got {ki!r}")
    return x


def k_regime(k: float) -> tuple[bool, bool, str | None]:
    """``(minimum_phase, passive, warning)`` for the output weight k.

    G_yu is minimum phase iff ``k <= 2 - sqrt 2`` (its zeros leave the
    imaginary axis for every larger k, infinitely many into Re s > 0); G_yu/s
    is passive iff ``k < 1/2`` (odd residues ``A_i = (2/l)(1 - 2k)``).
    """
    k = check_k(k)
    mp = k <= K_MINIMUM_PHASE
    passive = k < K_PASSIVE
    if not mp:
        msg = (f"k = {k:g} is outside the minimum-phase set k <= 2 - sqrt(2) = {K_MINIMUM_PHASE:.6f}: "
               "G_yu has infinitely many zeros in Re s > 0, and G_yu/s is not passive (odd residues "
               f"(2/l)(1 - 2k) < 0), so the loop is unstable for every k_I > 0")
    elif not passive and k > K_PASSIVE:
        msg = (f"k = {k:g} is outside the passive set k < 1/2: the odd residues (2/l)(1 - 2k) of G_yu/s are "
               "negative, so the odd high modes move into Re s > 0 (growth rate -> k_I (2k - 1)) for every k_I > 0")
    elif not passive:
        msg = ("k = 1/2 is the edge of the passive set: the odd residues vanish, the odd pinned modes "
               "s_hat = j n^2 pi^2 cancel and stay on the imaginary axis (no exponential stability)")
    else:
        msg = None
    return mp, passive, msg


# ---------------------------------------------------------------------------
# plants
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class TailBound:
    """Infimum of the decay rates of all modes ``n >= n_from`` (from asymptotics).

    Attributes
    ----------
    infimum : float
        A lower bound (``attained``) or the exact infimum (a limit, not attained).
    attained : bool
        False when the infimum is a limit approached from above by infinitely
        many poles (then no pole has exactly this decay rate).
    limits : dict
        The limits of the decay rate per mode family.
    note : str
    """

    infimum: float
    attained: bool
    limits: dict
    note: str = ""


@dataclass(frozen=True)
class YuPlant:
    """G_yu(s_hat, k) (Eq. 20) in the plant protocol of this module."""

    k: float
    arm: Arm = PAPER_ARM

    def __post_init__(self):
        object.__setattr__(self, "k", check_k(self.k))

    @property
    def length(self) -> float:
        return self.arm.length

    @property
    def tf(self):
        return G_yu(self.k, self.arm)

    def num_den(self, shat, derivative: bool = False):
        return self.tf.num_den(shat, derivative=derivative)

    def mode_count(self, radius: float) -> int:
        return int(math.floor(math.sqrt(max(radius, 0.0)) / math.pi + 1e-12))

    def poles(self, n):
        n = np.asarray(n, dtype=float)
        return 1j * (n * np.pi) ** 2

    def residues(self, n):
        """Residue of G_yu at ``j w_n``: ``A_n j w_n / 2``, ``A_n = (2/l)(1 - k + k(-1)^n)``."""
        n = np.asarray(n, dtype=float)
        A = (2.0 / self.length) * (1.0 - self.k + self.k * (-1.0) ** n)
        return A * 1j * (n * np.pi) ** 2 / 2.0

    def mode_guess(self, n, ki):
        return yu_asymptotic_pole(n, self.k, ki)

    def tail(self, ki: float, n_from: int) -> TailBound:
        return yu_tail(self.k, ki, n_from)

    def tail_modes_needed(self, ki: float, best: float) -> int:
        """Smallest n_max beyond which the asymptotic tail bound exceeds ``best``."""
        K = float(ki)
        n = 3.0 * K / math.pi
        for sig in (-1.0, 1.0):
            c = 1.0 - self.k + self.k * sig
            q = 5.0 * self.k**2 + (self.k**2 - self.k) * sig - 8.0 * self.k + 4.0
            if c > 0 and K * c > best:
                n = max(n, math.sqrt(K**3 * c * q / (12.0 * (K * c - best))) / math.pi)
            elif c > 0:
                n = math.inf
        return int(min(math.ceil(n) + 2, _TAIL_NMAX))

    def describe(self) -> str:
        return f"G_yu (Eq. 20), k = {self.k:g}"


def _yu_cq(n, k):
    sig = (-1.0) ** np.asarray(n, dtype=float)
    c = 1.0 - k + k * sig
    q = 5.0 * k * k + (k * k - k) * sig - 8.0 * k + 4.0
    return c, q


def yu_asymptotic_pole(n, k: float, ki: float):
    r"""Two-term asymptotic closed-loop pole of mode n of G_yu (high modes).

    ``s_n = jB^2 - K c - jK^2(1-k)c/(2B) + (K^3 c q / 24 + jK^2 c^2/4)/B^2``,
    ``B = n pi``; error ``O(K^3 B^{-3})`` (docs/closedloop.md).
    """
    n = np.asarray(n, dtype=float)
    B = n * np.pi
    c, q = _yu_cq(n, k)
    K = float(ki)
    return 1j * B * B - K * c - 1j * K * K * (1.0 - k) * c / (2.0 * B) + (K**3 * c * q / 24.0
                                                                            + 1j * K * K * c * c / 4.0) / (B * B)


def yu_asymptotic_decay(n, k: float, ki: float):
    """Asymptotic decay rate ``K c - K^3 c q/(24 B^2) + K^3 (1-k) c^2/(2 B^3)`` of mode n."""
    n = np.asarray(n, dtype=float)
    B = n * np.pi
    c, q = _yu_cq(n, k)
    K = float(ki)
    return K * c - K**3 * c * q / (24.0 * B * B) + K**3 * (1.0 - k) * c * c / (2.0 * B**3)


def yu_tail(k: float, ki: float, n_from: int) -> TailBound:
    """:class:`TailBound` of G_yu for modes ``n >= n_from`` (asymptotic formula, margin 2x on the correction)."""
    K = float(ki)
    out_inf, attained, limits, notes = math.inf, True, {}, []
    for parity, n0 in (("odd", n_from if n_from % 2 else n_from + 1), ("even", n_from if n_from % 2 == 0
                                                                     else n_from + 1)):
        c, q = _yu_cq(n0, k)
        c, q = float(c), float(q)
        limits[parity] = K * c
        B = n0 * math.pi
        corr = K**3 * abs(c) * q / (24.0 * B * B)
        if B < 3.0 * K:  # the expansion in K/B is not yet valid: no bound
            corr = math.inf
        if c > 0:  # from below, increasing: the tail's values are >= the first one's lower bound
            val = K * c - 2.0 * corr
            notes.append(f"{parity} modes: decay -> {K * c:.6g} from below")
        elif c < 0:  # from above: infimum is the limit, not attained
            val = K * c
            notes.append(f"{parity} modes: decay -> {K * c:.6g} (< 0) from above, not attained")
            if val < out_inf:
                attained = False
        else:
            val = 0.0
            notes.append(f"{parity} modes: cancelled (k = 1/2), on the imaginary axis")
        if val < out_inf:
            out_inf = val
            if c < 0:
                attained = False
            else:
                attained = True
    return TailBound(out_inf, attained, limits, "; ".join(notes))


@dataclass(frozen=True)
class TruncatedPlant:
    r"""A finite modal model ``G = A0 + sum_i A_i s^2/(s^2 + w_i^2)`` in the plant protocol.

    Both truncations of G_yu have this form: ``kind="pairs"`` (the N-pair
    product of Eq. 25, residues in closed form from the product) and
    ``kind="modes"`` (the first N terms of the Mittag-Leffler series, Eq. 26).
    Its closed loop has exactly ``2N + 1`` poles: the eigenvalues of
    :meth:`closed_loop_matrix`.
    """

    A0: float
    A: np.ndarray
    omega: np.ndarray
    length: float
    kind: str = "pairs"
    label: str = ""

    @property
    def size(self) -> int:
        return len(self.A)

    @property
    def feedthrough(self) -> float:
        return float(self.A0 + np.sum(self.A))

    def __call__(self, shat):
        s2 = np.asarray(shat, dtype=complex)[..., None] ** 2
        return self.A0 + np.sum(self.A * s2 / (s2 + self.omega**2), axis=-1)

    def num_den(self, shat, derivative: bool = False):
        s = np.asarray(shat, dtype=complex)
        s2 = s[..., None] ** 2
        w2 = self.omega**2
        fac = 1.0 + s2 / w2  # den = prod fac, scaled by prod max(1, |fac|)
        sc = np.maximum(1.0, np.abs(fac))
        f = fac / sc
        den = np.prod(f, axis=-1)
        # num = A0 den + sum_i A_i (s^2/w_i^2) prod_{j != i} f_j  (G den with s^2/(s^2+w^2) = (s^2/w^2)/fac)
        with np.errstate(divide="ignore", invalid="ignore"):
            others = _prod_except(f)
        num = self.A0 * den + np.sum(self.A * (s2 / w2 / sc) * others, axis=-1)
        if not derivative:
            return num, den
        dfac = 2.0 * s[..., None] / w2 / sc
        dden = np.sum(dfac * others, axis=-1)
        # d num = A0 dden + sum_i A_i [ (2s/w_i^2/sc_i) others_i + (s^2/w_i^2/sc_i) d others_i ]
        n = f.shape[-1]
        dothers = np.zeros_like(others)
        for j in range(n):  # d/ds prod_{m != i} f_m = sum_{j != i} df_j prod_{m != i, j} f_m
            fj = f[..., j:j + 1]
            with np.errstate(divide="ignore", invalid="ignore"):
                term = dfac[..., j:j + 1] * _prod_except_pair(f, j)
            term[..., j] = 0.0
            dothers += term
            del fj
        dnum = self.A0 * dden + np.sum(self.A * (dfac * others + (s2 / w2 / sc) * dothers), axis=-1)
        return num, den, dnum, dden

    def mode_count(self, radius: float) -> int:
        return int(np.sum(self.omega <= radius))

    @property
    def max_modes(self) -> int:
        """Finite plant: only modes 1..N exist (indices beyond give +j inf, for spacing only)."""
        return self.size

    def poles(self, n):
        n = np.asarray(n, dtype=int)
        w = np.concatenate([self.omega, [np.inf]])[np.minimum(n, self.size + 1) - 1]
        out = np.zeros(w.shape, complex)
        out.imag = w
        return out

    def residues(self, n):
        i = np.asarray(n, dtype=int) - 1
        return self.A[i] * 1j * self.omega[i] / 2.0

    def closed_loop_matrix(self, ki: float) -> np.ndarray:
        """Real ``(2N+1)`` state matrix of the loop with ``u = (k_I l / s) (y_d - y)``.

        States ``x_i = w_i q_i``, ``v_i = q_i'`` with ``q_i'' = -w_i^2 q_i + u``,
        ``y = D u - sum A_i w_i x_i`` (``D`` the feedthrough), and the integrator
        ``x_I' = -y``, ``u = k_I l x_I``.
        """
        n = self.size
        g = ki * self.length
        M = np.zeros((2 * n + 1, 2 * n + 1))
        idx = np.arange(n)
        M[2 * idx, 2 * idx + 1] = self.omega
        M[2 * idx + 1, 2 * idx] = -self.omega
        M[2 * idx + 1, -1] = g
        M[-1, 2 * idx] = self.A * self.omega
        M[-1, -1] = -self.feedthrough * g
        return M

    def closed_loop_poles(self, ki: float) -> np.ndarray:
        """All ``2N + 1`` closed-loop poles (eigenvalues), sorted by |Im| then Re."""
        ev = np.linalg.eigvals(self.closed_loop_matrix(check_ki(ki)))
        return ev[np.lexsort((ev.real, np.abs(ev.imag)))]

    def describe(self) -> str:
        return self.label or f"{self.size}-{'pair' if self.kind == 'pairs' else 'mode'} truncation"


def _prod_except(f):
    """prod_{j != i} f_j along the last axis (no division; prefix/suffix products)."""
    n = f.shape[-1]
    ones = np.ones(f.shape[:-1] + (1,), dtype=f.dtype)
    pre = np.concatenate([ones, np.cumprod(f[..., :-1], axis=-1)], axis=-1)
    suf = np.concatenate([np.cumprod(f[..., :0:-1], axis=-1)[..., ::-1], ones], axis=-1) if n > 1 else ones
    return pre * suf


def _prod_except_pair(f, j):
    """prod_{m != i, m != j} f_m for every i (column j is meaningless)."""
    g = f.copy()
    g[..., j] = 1.0
    return _prod_except(g)


def truncated_plant(k: float, count: int, *, kind: str = "pairs", arm: Arm = PAPER_ARM) -> TruncatedPlant:
    r"""The N-pair (``kind="pairs"``, Eq. 25) or N-mode (``"modes"``, Eq. 26) truncation of G_yu.

    The N-pair product ``(1/l) prod_{n<=N} (1 + s^2/w_an^2)/(1 + s^2/w_n^2)``
    with the exact zeros ``w_an = beta_n(k)^2`` has residues
    ``A_i = -(1/l) prod_n (1 - w_i^2/w_an^2) / prod_{n != i} (1 - w_i^2/w_n^2)``
    (Eq. 27); the N-mode truncation keeps the exact residues
    ``A_i = (2/l)(1 - k + k(-1)^i)``.
    """
    from .validation import check_count

    k = check_k(k)
    count = check_count("count", count, maximum=100_000)
    tf = G_yu(k, arm)
    l = arm.length
    i = np.arange(1, count + 1, dtype=float)
    omega = (i * np.pi) ** 2
    if kind == "modes":
        m = tf.modal(count)
        return TruncatedPlant(m.A0, np.asarray(m.A, float), omega, l, "modes", f"{count}-mode truncation (Eq. 26)")
    if kind != "pairs":
        raise InputError(f"kind must be 'pairs' or 'modes', got {kind!r}")
    z = tf.zero_z(count)  # w_an^2
    if np.any(np.abs(np.imag(z)) > 0):
        raise InputError(f"k = {k:g}: some of the first {count} zeros left the imaginary axis; "
                         "the N-pair product is not a real modal model")
    z = np.real(z)
    w2 = omega**2
    A = np.empty(count)
    for ii in range(count):
        r = w2[ii]
        with np.errstate(divide="ignore"):
            lz = np.sum(np.log(np.abs(1.0 - r / z)))
        sz = np.prod(np.sign(1.0 - r / z))
        mask = np.arange(count) != ii
        lp = np.sum(np.log(np.abs(1.0 - r / w2[mask])))
        sp = np.prod(np.sign(1.0 - r / w2[mask]))
        A[ii] = -(1.0 / l) * sz * sp * math.exp(lz - lp)
    return TruncatedPlant(1.0 / l, A, omega, l, "pairs", f"{count}-pair truncation (Eq. 25)")


# ---------------------------------------------------------------------------
# characteristic function, Newton, continuation
# ---------------------------------------------------------------------------


def characteristic(plant, shat, ki: float, *, derivative: bool = False):
    """Scaled ``chi = s den + k_I l num`` (and ``chi'``, ``dchi/dk_I = l num``).

    Returns ``chi`` or ``(chi, dchi_ds, dchi_dki, size)`` where ``size = |s
    den| + k_I l |num|`` is the natural scale for the relative residual.
    """
    s = np.asarray(shat, dtype=complex)
    l = plant.length
    if not derivative:
        num, den = plant.num_den(s)
        return s * den + ki * l * num
    num, den, dnum, dden = plant.num_den(s, derivative=True)
    chi = s * den + ki * l * num
    return chi, den + s * dden + ki * l * dnum, l * num, np.abs(s * den) + ki * l * np.abs(num)


def _residual(plant, s, ki):
    chi, _, _, size = characteristic(plant, s, ki, derivative=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.abs(chi) / size
    return np.where(np.isfinite(r), r, np.inf)


def _newton(plant, ki, s, *, maxstep=None, maxiter=40, real=None, tol=_NEWTON_TOL):
    """Vectorised Newton on chi; returns (s, converged). ``real`` marks roots kept on the real axis."""
    s = np.array(s, dtype=complex, copy=True)
    conv = np.zeros(s.shape, bool)
    active = np.arange(s.size)
    for _ in range(maxiter):
        if active.size == 0:
            break
        sa = s[active]
        chi, dchi, _, _ = characteristic(plant, sa, ki, derivative=True)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = chi / dchi
        bad = ~np.isfinite(step)
        step[bad] = 0.0
        if maxstep is not None:
            ms = maxstep[active]
            big = np.abs(step) > ms
            step[big] *= ms[big] / np.abs(step[big])
        sn = sa - step
        if real is not None:
            ra = real[active]
            sn[ra] = sn[ra].real
        s[active] = sn
        done = (np.abs(step) <= tol * np.maximum(1.0, np.abs(sn))) & ~bad
        conv[active[done]] = True
        stop = done | bad
        active = active[~stop]
    return s, conv


_GAMMA = 0.318309886  # imaginary detour of the gain path (1/pi; any generic value)


def _continuation(plant, ki_target, p0, scale, k0=0.0):
    """Track the roots ``p0`` (at ``k_I = k0``) to ``k_I = ki_target``; all together, adaptive step.

    The gain follows the complex path ``k(t) = k0 + (ki - k0)(t + j g t(1-t))``,
    ``t: 0 -> 1`` (``g = 1/pi``): it is real only at the ends, so two roots
    generically never meet on the way (the "gamma trick" of homotopy
    continuation) -- a real-axis break-in/breakaway of the real-gain locus
    (e.g. the first pair and the integrator pole at k = -2) is passed without
    a double root. Roots are tracked in both half-planes (pass conjugates
    too). Euler predictor along ``dp/dt = -l num k'(t) / chi'``, loose Newton
    corrector (1e-9) on the way and a tight one (1e-14) at the end; a step is
    refused (and shortened) when the corrector does not converge, moves a
    root by more than a fraction of its length scale or makes two roots
    coincide.
    """
    p = np.array(p0, dtype=complex, copy=True)
    span = ki_target - k0

    def kof(t):
        return k0 + span * (t + 1j * _GAMMA * t * (1.0 - t))

    t = 0.0
    h = 0.25
    steps = 0
    while t < 1.0:
        h = min(h, 1.0 - t)
        kt = kof(t)
        _, dchi, dk, _ = characteristic(plant, p, kt, derivative=True)
        tangent = -dk * span * (1.0 + 1j * _GAMMA * (1.0 - 2.0 * t)) / dchi
        lim = 0.3 * np.maximum(scale, 0.1 * np.abs(p))
        move = np.abs(tangent) * h
        if np.any(move > lim):
            h = min(h, float(np.min(lim / np.maximum(np.abs(tangent), 1e-300))))
        pred = p + h * tangent
        tnew = t + h if t + h < 1.0 - 1e-15 else 1.0
        q, conv = _newton(plant, kof(tnew) if tnew < 1.0 else ki_target, pred, maxiter=6, maxstep=0.5 * lim, tol=1e-9)
        ok = bool(np.all(conv)) and bool(np.all(np.abs(q - pred) <= 0.5 * lim))
        if ok and q.size > 1:
            d = np.abs(q[:, None] - q[None, :]) + np.eye(q.size) * 1e300
            ok = bool(np.min(d) > 1e-8 * (1.0 + np.min(np.abs(q))))
        if ok:
            p, t = q, tnew
            h *= 2.0
        else:
            h *= 0.3
            if h < 1e-13:
                raise PoleCountError("continuation in k_I stalled (two closed-loop poles meet?); "
                                     "try a slightly different k_I")
        steps += 1
        if steps > 20000:  # pragma: no cover
            raise PoleCountError("continuation in k_I did not finish in 20000 steps")
    p, _ = _newton(plant, ki_target, p, maxiter=10)
    near_real = np.abs(p.imag) <= 1e-9 * np.maximum(1.0, np.abs(p))
    if np.any(near_real):  # polish on the real axis (chi is real there)
        pr, _ = _newton(plant, ki_target, p[near_real].real + 0j, maxiter=10, real=np.ones(int(near_real.sum()), bool))
        p[near_real] = pr.real
    return p, steps


def _guesses(plant, n, ki):
    if hasattr(plant, "mode_guess"):
        return np.asarray(plant.mode_guess(n, ki), dtype=complex)
    p = plant.poles(n)
    return p - ki * plant.length * plant.residues(n) / p


def _solve_modes(plant, ki, n, integrator=False):
    """Closed-loop poles of the modes with indices ``n`` (array, increasing).

    A mode is *easy* when its first-order shift ``k_I l |r_n / p_n|`` is below
    8% of the spacing of the open-loop poles around it: then Newton from
    ``mode_guess`` (checked not to wander off), otherwise continuation in k_I.
    Returns (poles, continuation steps, number continued).
    """
    n = np.asarray(n, dtype=int)
    if n.size == 0:
        if integrator:
            p0, st = _continuation(plant, ki, np.array([0j]), np.array([1.0]))
            return (p0, np.zeros(1, int)), st, 0
        return np.zeros(0, complex), 0, 0
    p_open = plant.poles(n)
    below = plant.poles(n - 1) if n[0] > 1 else np.concatenate([[0.0], plant.poles(n[1:] - 1)])
    below = np.where(n == 1, 0.0, below)
    above = plant.poles(n + 1)
    gap = np.minimum(np.abs(p_open - below), np.abs(above - p_open))
    shift = np.abs(ki * plant.length * plant.residues(n) / p_open)
    easy = shift < 0.08 * gap
    out = np.zeros(n.size, complex)
    steps = 0
    if np.any(easy):
        e = np.flatnonzero(easy)
        g = _guesses(plant, n[e], ki)
        on_axis = p_open[e].imag == 0  # real open-loop poles (perturbed plants): keep Newton on the real axis
        g = np.where(on_axis, g.real + 0j, g)
        pe, conv = _newton(plant, ki, g, maxstep=0.1 * gap[e], real=on_axis if np.any(on_axis) else None)
        moved = ~conv | (np.abs(pe - g) > 0.2 * gap[e])
        out[e] = pe
        easy[e[moved]] = False
    hard = np.flatnonzero(~easy)
    # track each hard mode and its conjugate (and the integrator), in the whole plane; a real open-loop
    # pole (a perturbed plant, flexarm.robust) is its own conjugate and is started once
    cj = hard[p_open[hard].imag != 0]
    starts = np.concatenate([p_open[hard], np.conj(p_open[cj])])
    scale = np.concatenate([gap[hard], gap[cj]])
    origin = np.concatenate([hard, cj])
    if integrator:
        starts = np.concatenate([[0j], starts])
        scale = np.concatenate([[abs(p_open[0])], scale])
        origin = np.concatenate([[-1], origin])
    if starts.size:
        ph, steps = _continuation(plant, ki, starts, scale)
        # the tracked set must be closed under conjugation; keep the upper half (reals as they are)
        up, lo = np.sort_complex(ph[ph.imag > 0]), np.sort_complex(np.conj(ph[ph.imag < 0]))
        if up.size != lo.size or (up.size and np.max(np.abs(up - lo) / np.maximum(1.0, np.abs(up))) > 1e-8):
            raise PoleCountError("continuation lost the conjugate symmetry of the roots; try a slightly different k_I")
        keep = ph.imag >= 0
        ph, origin = ph[keep], origin[keep]
        lab = np.where(origin < 0, 0, n[np.maximum(origin, 0)])
        hard_out = ph
        hard_lab = lab
    else:
        hard_out, hard_lab = np.zeros(0, complex), np.zeros(0, int)
    out_lab = n.copy()
    easy_idx = np.flatnonzero(easy)
    out = np.concatenate([hard_out, out[easy_idx]])
    labels_all = np.concatenate([hard_lab, out_lab[easy_idx]])
    order = np.argsort(labels_all, kind="stable")
    out, labels_all = out[order], labels_all[order]
    if not integrator:
        return out, steps, int(hard.size)
    return (out, labels_all), steps, int(hard.size)


def _mode_poles(plant, ki, nmax):
    """Closed-loop poles of the integrator (label 0) and modes 1..nmax (Im >= 0), with labels."""
    (poles, labels), steps, hard = _solve_modes(plant, ki, np.arange(1, nmax + 1), integrator=True)
    return poles, labels, {"continued": hard + 1, "newton_only": int(nmax - hard), "continuation_steps": steps}


# ---------------------------------------------------------------------------
# region search (fallback) and counting
# ---------------------------------------------------------------------------


def _rect_path(x0, x1, y0, y1):
    corners = np.array([x0 + 1j * y0, x1 + 1j * y0, x1 + 1j * y1, x0 + 1j * y1, x0 + 1j * y0])

    def path(t):
        t = np.asarray(t, dtype=float) * 4.0
        i = np.minimum(np.floor(t).astype(int), 3)
        f = t - i
        return corners[i] + f * (corners[i + 1] - corners[i])

    return path


def _circle(r):
    return lambda t: r * np.exp(2j * np.pi * np.asarray(t, float))


def _count(plant, ki, path, n0=256):
    w = winding_number(lambda z: characteristic(plant, z, ki), path, n0=n0)
    return w


def _search_missing(plant, ki, known, radius, depth=0, box=None, out=None):
    """Recursive rectangle search for roots of chi in the box not in ``known`` (full plane, both halves)."""
    if out is None:
        out = []
    if box is None:
        box = (-radius * 1.0000137, radius * 1.0000071, -radius * 1.0000093, radius * 1.0000113)
    x0, x1, y0, y1 = box
    try:
        w = _count(plant, ki, _rect_path(x0, x1, y0, y1))
    except ContourError:
        if depth > 14:
            return out
        dx = (x1 - x0) * 1.3e-3
        return _search_missing(plant, ki, known, radius, depth + 1, (x0 - dx, x1 + dx, y0 - dx, y1 + dx), out)
    pts = np.concatenate([known, np.array(out, complex)]) if out else known
    inside = np.sum((pts.real > x0) & (pts.real < x1) & (pts.imag > y0) & (pts.imag < y1))
    missing = w.count - inside
    if missing <= 0 or depth > 14:
        return out
    size = max(x1 - x0, y1 - y0)
    if missing == 1 or size < 1e-6 * radius:
        c = np.array([0.5 * (x0 + x1) + 0.5j * (y0 + y1)])
        for start in (c, c + 0.25 * (x1 - x0), c + 0.25j * (y1 - y0)):
            r, conv = _newton(plant, ki, start, maxiter=60)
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
        _search_missing(plant, ki, known, radius, depth + 1, b, out)
    return out


# ---------------------------------------------------------------------------
# results
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class StabilityDegree:
    """``-sup Re`` over all (infinitely many) closed-loop poles.

    Attributes
    ----------
    value : float
        In units of 1/T (``s_hat``); positive for an exponentially stable loop.
    per_second : float
        ``value / T`` [1/s].
    attained : bool
        Whether some pole has exactly this decay rate (False when it is the
        limit of the high modes approached from above).
    limited_by : str
        ``"integrator"``, ``"mode n"`` or ``"high-mode limit"``.
    modes_computed : int
        Modes solved exactly (the rest bounded by the asymptotic tail).
    tail : TailBound or None
    """

    value: float
    per_second: float
    attained: bool
    limited_by: str
    modes_computed: int
    tail: TailBound | None = None

    def to_dict(self) -> dict:
        d = {"value": self.value, "per_second": self.per_second, "attained": self.attained,
             "limited_by": self.limited_by, "modes_computed": self.modes_computed}
        if self.tail is not None:
            d["tail"] = {"infimum": self.tail.infimum, "attained": self.tail.attained, "limits": self.tail.limits,
                         "note": self.tail.note}
        return d


@dataclass(frozen=True)
class ClosedLoopPoles:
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
        """Pole map in the s_hat plane (both halves); returns the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        p = np.concatenate([self.s_hat, np.conj(self.s_hat[self.s_hat.imag > 0])])
        ax.plot(p.real, p.imag, "x", color="C3", label=f"closed loop, k_I = {self.ki:g}")
        ax.axvline(-self.stability_degree.value, color="0.5", ls=":", lw=1, label="-stability degree")
        ax.axvline(0, color="k", lw=0.6)
        ax.set_xlabel("Re s_hat")
        ax.set_ylabel("Im s_hat")
        ax.set_title(self.plant)
        ax.legend(fontsize="small")
        return ax


# ---------------------------------------------------------------------------
# public functions
# ---------------------------------------------------------------------------


def _as_plant(plant_or_k, arm):
    if isinstance(plant_or_k, (int, float, np.floating, np.integer)) and not isinstance(plant_or_k, bool):
        return YuPlant(float(plant_or_k), arm)
    if not hasattr(plant_or_k, "num_den"):
        raise InputError(f"plant must be a number k (for G_yu) or an object with num_den(), got {plant_or_k!r}")
    return plant_or_k


def _plant_warnings(plant) -> list:
    if isinstance(plant, YuPlant):
        msg = k_regime(plant.k)[2]
        return [msg] if msg else []
    return []


def stability_degree(plant_or_k, ki: float, *, arm: Arm = PAPER_ARM, _poles=None) -> StabilityDegree:
    """Stability degree ``-sup Re p`` over ALL closed-loop poles (exact, infinitely many).

    The integrator and low modes are solved exactly (continuation), then the
    high modes by Newton from the asymptotic guess up to a mode ``n_max``
    beyond which the plant's asymptotic :class:`TailBound` is larger than the
    minimum found (so the infimum is attained below ``n_max``), or, when the
    decay rates approach their limit from above (k > 1/2), the limit itself.

    Parameters
    ----------
    plant_or_k : float or plant
        The output weight k (plant G_yu) or an object of the plant protocol.
    ki : float
        Integral gain (> 0), Eq. (28).
    """
    plant = _as_plant(plant_or_k, arm)
    ki = check_ki(ki)
    T = getattr(getattr(plant, "arm", arm), "T", arm.T)
    n_base = plant.mode_count(max(200.0, 4.0 * ki * ki))
    n_base = max(n_base, 2)
    if isinstance(plant, TruncatedPlant):
        ev = plant.closed_loop_poles(ki)
        i = int(np.argmax(ev.real))
        return StabilityDegree(float(-ev.real[i]), float(-ev.real[i] / T), True,
                               "truncated model pole", plant.size, None)
    if _poles is None:
        poles, labels, _ = _mode_poles(plant, ki, n_base)
    else:
        poles, labels = _poles
        n_base = int(max(np.max(labels), 1))
    decay = -poles.real
    i = int(np.argmin(decay))
    best, who = float(decay[i]), ("integrator" if labels[i] == 0 else f"mode {int(labels[i])}")
    nmax = int(np.max(labels)) if labels.size else 0
    tail = None
    attained = True
    if hasattr(plant, "tail"):
        while True:
            tail = plant.tail(ki, nmax + 1)
            if tail.infimum >= best or not tail.attained or nmax >= _TAIL_NMAX:
                break
            need = plant.tail_modes_needed(ki, best) if hasattr(plant, "tail_modes_needed") else 4 * nmax
            top = int(min(max(need, 2 * nmax), _TAIL_NMAX, getattr(plant, "max_modes", _TAIL_NMAX)))
            for lo in range(nmax + 1, top + 1, 50_000):  # chunks keep the memory small
                new = np.arange(lo, min(lo + 50_000, top + 1))
                p, _, _ = _solve_modes(plant, ki, new)
                d = -p.real
                j = int(np.argmin(d))
                if d[j] < best:
                    best, who = float(d[j]), f"mode {int(new[j])}"
            nmax = top
        if tail.infimum < best:
            best, who, attained = tail.infimum, "high-mode limit", tail.attained
            if tail.attained:
                who = f"tail bound beyond mode {nmax} (lower bound)"
    return StabilityDegree(best, best / T, attained, who, nmax, tail)


def _classify(plant, ki, n):
    """Open-loop poles, their spacing and the easy/hard split of :func:`_solve_modes` for modes ``n``."""
    p_open = plant.poles(n)
    below = np.where(n == 1, 0.0, plant.poles(np.maximum(n - 1, 1)))
    above = plant.poles(n + 1)
    gap = np.minimum(np.abs(p_open - below), np.abs(above - p_open))
    shift = np.abs(ki * plant.length * plant.residues(n) / p_open)
    return p_open, gap, shift < 0.08 * gap


def stability_degree_grid(k_values, ki_values, *, arm: Arm = PAPER_ARM) -> np.ndarray:
    """Exact stability degrees on a (k, k_I) grid, shape ``(len(k_values), len(ki_values))``.

    The same numbers as :func:`stability_degree` point by point, computed
    faster: along each row (fixed k, increasing k_I) the low modes that need
    continuation are continued from the previous gain, not from k_I = 0; the
    high modes are solved by Newton from the asymptotic guess as usual.
    """
    ks = [check_k(v) for v in np.atleast_1d(k_values)]
    kis = np.array([check_ki(v) for v in np.atleast_1d(ki_values)], dtype=float)
    out = np.empty((len(ks), kis.size))
    order = np.argsort(kis)
    for i, k in enumerate(ks):
        plant = YuPlant(k, arm)
        prev_k, track, track_lab, upper = 0.0, np.array([0j]), np.array([0]), {}
        for j in order:
            ki = float(kis[j])
            n_base = max(plant.mode_count(max(200.0, 4.0 * ki * ki)), 2)
            n = np.arange(1, n_base + 1)
            p_open, gap, easy = _classify(plant, ki, n)
            e = np.flatnonzero(easy)
            pe = np.zeros(0, complex)
            if e.size:
                g = _guesses(plant, n[e], ki)
                pe, conv = _newton(plant, ki, g, maxstep=0.1 * gap[e])
                bad = ~conv | (np.abs(pe - g) > 0.2 * gap[e])
                easy[e[bad]] = False
                e, pe = e[~bad], pe[~bad]
            hard_lab = n[~easy]
            new = np.array([m for m in hard_lab if m not in set(track_lab.tolist())], dtype=int)
            starts, labs = [track], [track_lab]
            if new.size:  # newly hard modes: their root at the previous gain (Newton from the guess there)
                if prev_k == 0.0:
                    q = plant.poles(new)
                else:
                    q = np.array([upper[m] if m in upper else np.nan for m in new], dtype=complex)
                    miss = ~np.isfinite(q)
                    if np.any(miss):
                        q[miss], _, _ = _solve_modes(plant, prev_k, new[miss])
                starts += [q, np.conj(q)]
                labs += [new, new]
            starts = np.concatenate(starts)
            labs = np.concatenate(labs)
            scale = np.where(labs == 0, abs(p_open[0]), gap[np.maximum(labs, 1) - 1])
            track, _ = _continuation(plant, ki, starts, scale, k0=prev_k)
            track_lab = labs
            up = track.imag >= 0
            poles = np.concatenate([track[up], pe])
            labels = np.concatenate([labs[up], n[e]])
            upper = {int(m): p for m, p in zip(labels, poles, strict=True) if m > 0}
            out[i, j] = stability_degree(plant, ki, arm=arm, _poles=(poles, labels)).value
            prev_k = ki
    return out


def closed_loop_poles(plant_or_k, ki: float, *, radius: float = 2000.0, arm: Arm = PAPER_ARM,
                      count_check: bool = True) -> ClosedLoopPoles:
    """All closed-loop poles of ``1 + (k_I l / s_hat) G(s_hat) = 0`` (Eq. 29) in ``|s_hat| <= radius``.

    Parameters
    ----------
    plant_or_k : float or plant
        The output weight k (then the plant is G_yu, Eq. 20) or any object of
        the plant protocol (module docstring).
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
    plant = _as_plant(plant_or_k, arm)
    ki = check_ki(ki)
    radius = check_positive("radius", radius)
    T = getattr(getattr(plant, "arm", arm), "T", arm.T)
    msgs = _plant_warnings(plant)
    nmax = plant.mode_count(radius * 1.05 + 4.0 * ki * plant.length * 2.0 + 50.0) + 2
    nmax = min(nmax, getattr(plant, "max_modes", nmax))
    poles, labels, info = _mode_poles(plant, ki, nmax)
    keep_all = (poles, labels)
    sel = np.abs(poles) <= radius
    poles, labels = poles[sel], labels[sel]
    check = {"radius": radius}
    if count_check:
        r_used = radius
        w = None
        for attempt in range(4):
            try:
                w = winding_number(lambda z: characteristic(plant, z, ki), _circle(r_used),
                                   n0=max(512, 8 * (2 * nmax + 1)))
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
            extra = np.array(_search_missing(plant, ki, full, r_used), dtype=complex)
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
    res = _residual(plant, poles, ki) if poles.size else np.zeros(0)
    sd = stability_degree(plant, ki, arm=arm, _poles=keep_all)
    return ClosedLoopPoles(poles, labels, res, ki, radius, T, check, sd, plant.describe(),
                           getattr(plant, "k", None), msgs, info)


# ---------------------------------------------------------------------------
# high modes
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class HighModeStudy:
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
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        for name, m, c in (("odd", self.n % 2 == 1, "C0"), ("even", self.n % 2 == 0, "C1")):
            ax.plot(self.n[m], self.decay[m], ".", color=c, ms=3, label=f"{name} modes, exact")
            ax.plot(self.n[m], self.limit[m], "-", color=c, lw=0.8)
        ax.set_xscale("log")
        ax.set_xlabel("mode n")
        ax.set_ylabel("decay rate -Re s_hat")
        ax.set_title(f"k = {self.k:g}, k_I = {self.ki:g}: decay -> k_I(1-2k) (odd), k_I (even)")
        ax.legend(fontsize="small")
        return ax


def high_mode_study(k: float, ki: float, count: int = 500, *, arm: Arm = PAPER_ARM) -> HighModeStudy:
    """Exact closed-loop poles of modes 1..count of G_yu and their asymptotics (issue item 2)."""
    from .validation import check_count

    count = check_count("count", count, maximum=1_000_000)
    plant = YuPlant(k, arm)
    ki = check_ki(ki)
    poles, labels, _ = _mode_poles(plant, ki, count)
    m = labels > 0
    order = np.argsort(labels[m])
    n = labels[m][order]
    s = poles[m][order]
    c, _ = _yu_cq(n, plant.k)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        asym = yu_asymptotic_decay(n, plant.k, ki)
    return HighModeStudy(n, s, -s.real, ki * c, asym, plant.k, ki)


# ---------------------------------------------------------------------------
# root locus in k_I (Fig. 4)
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class GainRootLocus:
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
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(6, 6))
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
        return ax

    def figure(self):
        """Fig. 4 as a two-panel matplotlib Figure: root locus and stability degree vs k_I."""
        import matplotlib.pyplot as plt

        fig, (a, b) = plt.subplots(1, 2, figsize=(12, 5.5))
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
        fig.tight_layout()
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
    from .validation import check_count

    k = check_k(k)
    if ki_values is None:
        ki_values = np.geomspace(0.01, 1000.0, 61)
    ki = np.sort(np.array([check_ki(x) for x in np.atleast_1d(ki_values)], dtype=float))
    if ki.size == 0:
        raise InputError("ki_values must not be empty")
    radius = check_positive("radius", radius)
    pairs = [check_count("pairs", N, maximum=2000) for N in pairs]
    exact = [closed_loop_poles(k, x, radius=radius, arm=arm) for x in ki]
    sd = np.array([r.stability_degree.value for r in exact])
    trunc, tsd = {}, {}
    for N in pairs:
        tp = truncated_plant(k, N, arm=arm)
        P = np.array([tp.closed_loop_poles(x) for x in ki])
        trunc[N] = P
        tsd[N] = -np.max(P.real, axis=1)
    z = output_zero_omega(k, 60)
    return GainRootLocus(k, ki, exact, trunc, sd, tsd, z, radius)


def output_zero_omega(k, count):
    """``w_an = beta_n(k)^2`` of the real zeros (NaN where a pair has left the axis)."""
    from .roots import output_zero_roots

    return output_zero_roots(count, k).omega
