r"""Sample and hold of the modal expansion: damped modes and their exact one-period maps.

A digital controller holds its output ``u`` constant between samples (zero-order hold) and reads the
output ``y`` once per period, either as the instantaneous value (``"point"``) or as its average over the
period (``"average"``, an integrating converter). This module holds what both the exact discrete-time
analysis (:mod:`flexarm.control.sampled`) and the sampled-data simulation (:mod:`flexarm.simulate.sampled`)
need of the plant (derivations in ``docs/sampled.md``):

* the **damped modal expansion**: with Kelvin-Voigt damping ``EI -> EI(1 + c d/dt)`` every force or
  moment ratio of the arm is the undamped one at ``beta^4 = -s_hat^2/(1 + c_hat s_hat)``, so each term of the
  Mittag-Leffler expansion becomes

  .. math:: A_m \frac{\hat s^2}{\hat s^2 + a_m \hat s + b_m}, \qquad a_m = \hat c\,\omega_m^2,\ b_m = \omega_m^2,

  with ``damping = zeta_1 = c_hat pi^2/2`` the damping ratio of the first pinned-pinned mode
  (:func:`modal_damping`; the convention of :class:`flexarm.control.robust.RobustPlant`);
* the state of one mode, ``zeta_m = u - eta_m`` and its derivative (``eta_m`` the modal coordinate of
  ``docs/simulation.md`` Sec. 1), which between input changes is a free damped oscillator
  ``zeta'' + a zeta' + b zeta = 0`` and jumps by ``(du, -a du)`` when the held input jumps by ``du``
  (:func:`jump_vector`);
* the exact maps over a time ``t`` of that oscillator, ``Phi(t) = e^{F t}`` and ``Psi(t) = int_0^t e^{F s} ds``
  with ``F = [[0, 1], [-b, -a]]`` (:func:`oscillator_maps`), in forms that neither cancel nor overflow for
  any damping (light, critical, heavy) and any ``t`` (:func:`oscillator_maps` documents the branches);
* :class:`SampleHold`: the rate, the sampler and the computation delay, with their checked ranges.

Everything is in the dimensionless time ``t_hat = t/T`` of the arm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..validation import InputError, check_finite

__all__ = [
    "MAX_DELAY_SAMPLES",
    "MAX_SAMPLE_RATE",
    "SAMPLERS",
    "SampleHold",
    "check_sample_rate",
    "jump_response",
    "jump_vector",
    "modal_damping",
    "oscillator_maps",
]

#: the samplers: the instantaneous value at the sample instant, or the average over the last period
SAMPLERS = ("average", "point")
#: the largest sample rate accepted [Hz]
MAX_SAMPLE_RATE = 1.0e7
#: the largest computation delay accepted, in sample periods
MAX_DELAY_SAMPLES = 1000

# |mu t| below which the eigen-decomposition is replaced by the series (scaling and squaring)
_SERIES = 0.3
_TAYLOR_TERMS = 24


def modal_damping(omega, damping: float) -> np.ndarray:
    """``a_m = c_hat omega_m^2`` of the Kelvin-Voigt modal terms, ``c_hat = 2 zeta_1/pi^2`` (1/T units)."""
    return (2.0 * float(damping) / math.pi**2) * np.asarray(omega, dtype=float) ** 2


def jump_vector(a) -> np.ndarray:
    """The jump of ``(zeta, zeta')`` per unit jump of the held input: ``(1, -a)`` (shape ``a.shape + (2,)``)."""
    a = np.asarray(a, dtype=float)
    return np.stack([np.ones_like(a), -a], axis=-1)


def _series_maps(a, b, t):
    """Phi(t), Psi(t) by Taylor series with scaling and squaring, in the scaled basis (zeta, zeta'/omega)."""
    w = np.sqrt(b)
    n = a.shape[0]
    F = np.zeros((n, 2, 2))
    F[:, 0, 1] = w * t
    F[:, 1, 0] = -w * t
    F[:, 1, 1] = -a * t
    norm = np.abs(F).sum(axis=-1).max(axis=-1)
    s = np.maximum(0, np.ceil(np.log2(np.maximum(norm, 1e-300) / 0.5))).astype(int)
    scale = 2.0 ** (-s)
    X = F * scale[:, None, None]
    eye = np.broadcast_to(np.eye(2), X.shape)
    E = eye.copy()          # e^X
    P = eye.copy()          # sum X^k/(k+1)!  (Psi/t_scaled)
    term = eye.copy()
    for j in range(1, _TAYLOR_TERMS):
        term = term @ X / j
        E = E + term
        P = P + term / (j + 1)
    P = P * (t * scale)[:, None, None]   # Psi over t * 2^-s in the scaled basis
    for _ in range(int(s.max(initial=0))):
        more = s > 0
        if not np.any(more):
            break
        Pm = P[more] + E[more] @ P[more]      # Psi(2h) = Psi(h) + Phi(h) Psi(h)
        Em = E[more] @ E[more]
        P[more], E[more] = Pm, Em
        s = s - more.astype(int)
    # back to (zeta, zeta'): M = S^-1 M~ S, S = diag(1, 1/w)
    for M in (E, P):
        M[:, 0, 1] /= w
        M[:, 1, 0] *= w
    return E, P


def oscillator_maps(a, b, t):
    r"""Exact ``Phi(t) = e^{F t}`` and ``Psi(t) = int_0^t e^{F s} ds`` of ``zeta'' + a zeta' + b zeta = 0``.

    Parameters
    ----------
    a, b : array_like
        Damping and stiffness coefficients (``a >= 0``, ``b > 0``), broadcast with ``t``.
    t : array_like
        Times ``>= 0`` (dimensionless).

    Returns
    -------
    Phi, Psi : ndarray, shape ``broadcast(a, b, t).shape + (2, 2)``, real

    Notes
    -----
    With the roots ``l1, l2 = -a/2 +- mu``, ``mu = sqrt(a^2/4 - b)`` (``l2 = -a/2 - mu`` and ``l1 = b/l2`` so
    that the slow root of a heavily damped mode keeps its digits), and ``E_i = e^{l_i t}``,
    ``p_i = (E_i - 1)/l_i``:

    ``Phi = [[(l1 E2 - l2 E1), (E1 - E2)], [-b (E1 - E2), (l1 E1 - l2 E2)]] / (l1 - l2)``,
    ``Psi = [[(l1 p2 - l2 p1), (p1 - p2)], [-b (p1 - p2), (E1 - E2)]] / (l1 - l2)``.

    Where ``|mu t| < 0.3`` (a nearly critically damped mode, or a short time) these divided differences
    would cancel; there the exponential is summed as a Taylor series in the scaled basis
    ``(zeta, zeta'/sqrt(b))`` with scaling and squaring (``Psi(2h) = Psi(h) + Phi(h) Psi(h)``).
    """
    a, b, t = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float),
                                  np.asarray(t, dtype=float))
    shape = a.shape
    a, b, t = a.ravel(), b.ravel(), t.ravel()
    Phi = np.empty((a.size, 2, 2))
    Psi = np.empty((a.size, 2, 2))
    mu = np.sqrt((0.25 * a * a - b).astype(complex))
    series = np.abs(mu * t) < _SERIES
    eig = ~series
    if np.any(eig):
        ae, be, te, me = a[eig], b[eig], t[eig], mu[eig]
        l2 = -0.5 * ae - me
        l1 = be / l2
        E1, E2 = np.exp(l1 * te), np.exp(l2 * te)
        p1, p2 = np.expm1(l1 * te) / l1, np.expm1(l2 * te) / l2
        d = l1 - l2
        dE = (E1 - E2) / d
        dp = (p1 - p2) / d
        Phi[eig, 0, 0] = ((l1 * E2 - l2 * E1) / d).real
        Phi[eig, 0, 1] = dE.real
        Phi[eig, 1, 0] = (-be * dE).real
        Phi[eig, 1, 1] = ((l1 * E1 - l2 * E2) / d).real
        Psi[eig, 0, 0] = ((l1 * p2 - l2 * p1) / d).real
        Psi[eig, 0, 1] = dp.real
        Psi[eig, 1, 0] = (-be * dp).real
        Psi[eig, 1, 1] = dE.real
    if np.any(series):
        E, P = _series_maps(a[series], b[series], t[series])
        Phi[series], Psi[series] = E, P
    return Phi.reshape(shape + (2, 2)), Psi.reshape(shape + (2, 2))


def jump_response(a, b, t):
    r"""The response at time t to a unit jump of the held input: ``(zeta(t), zeta'(t), int_0^t zeta)``.

    A jump ``du = 1`` sets ``(zeta, zeta') = (1, -a)`` (:func:`jump_vector`); then ``zeta(t) = Phi_11(t)``
    and ``int_0^t zeta = Phi_01(t)`` (from ``(l1 p1 - l2 p2)/(l1 - l2) = (E1 - E2)/(l1 - l2)``), and
    ``zeta'(t) = (l1^2 E1 - l2^2 E2)/(l1 - l2)``: the forms without the cancellation of ``Phi g`` for a
    heavily damped mode (``Phi_00 - a Phi_01`` and ``-b Phi_01 - a Phi_11`` each cancel to a few digits there).
    Arrays of shape ``broadcast(a, b, t).shape``.
    """
    a, b, t = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float),
                                  np.asarray(t, dtype=float))
    shape = a.shape
    a, b, t = a.ravel(), b.ravel(), t.ravel()
    Phi, _ = oscillator_maps(a, b, t)
    zeta, integral = Phi[:, 1, 1].copy(), Phi[:, 0, 1].copy()
    dzeta = Phi[:, 1, 0] - a * Phi[:, 1, 1]
    mu = np.sqrt((0.25 * a * a - b).astype(complex))
    eig = np.abs(mu * t) >= _SERIES
    if np.any(eig):
        l2 = -0.5 * a[eig] - mu[eig]
        l1 = b[eig] / l2
        te = t[eig]
        dzeta[eig] = ((l1 * l1 * np.exp(l1 * te) - l2 * l2 * np.exp(l2 * te)) / (l1 - l2)).real
    return zeta.reshape(shape), dzeta.reshape(shape), integral.reshape(shape)


@dataclass(frozen=True)
class SampleHold:
    """How the plant is sampled and held: rate [Hz], sampler and computation delay [s].

    Attributes
    ----------
    rate : float
        Sample rate [Hz], ``0 < rate <= 1e7``.
    sampler : {"average", "point"}
        ``"average"``: the sample at ``t_k`` is the mean of y over ``[t_{k-1}, t_k]`` (an integrating
        converter); ``"point"``: the value ``y(t_k^-)`` just before any input change at ``t_k``.
    delay : float
        Computation delay [s], ``>= 0``: the output computed from the sample at ``t_k`` is applied at
        ``t_k + delay`` (at most :data:`MAX_DELAY_SAMPLES` periods).
    """

    rate: float
    sampler: str = "average"
    delay: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "rate", check_sample_rate(self.rate))
        if self.sampler not in SAMPLERS:
            raise InputError(f"sampler must be one of {', '.join(SAMPLERS)}, got {self.sampler!r}")
        d = check_finite("delay", self.delay)
        if d < 0:
            raise InputError(f"delay must be >= 0 s, got {self.delay!r}")
        if d * self.rate > MAX_DELAY_SAMPLES:
            raise InputError(f"delay must be <= {MAX_DELAY_SAMPLES} sample periods "
                             f"({MAX_DELAY_SAMPLES / self.rate:g} s at {self.rate:g} Hz), got {d:g} s")
        object.__setattr__(self, "delay", d)

    @property
    def period(self) -> float:
        """The sample period h = 1/rate [s]."""
        return 1.0 / self.rate

    def period_hat(self, T: float) -> float:
        """The sample period in units of the arm's time scale T."""
        return 1.0 / (self.rate * T)

    @property
    def delay_split(self) -> tuple[int, float]:
        """``(q, f)`` with ``delay = (q + f) h``, ``q`` an integer >= 0 and ``0 <= f < 1``."""
        x = self.delay * self.rate
        q = math.floor(x + 1e-12)
        f = x - q
        if f < 1e-12:
            f = 0.0
        return int(q), float(f)

    def to_dict(self) -> dict:
        return {"rate": self.rate, "period": self.period, "sampler": self.sampler, "delay": self.delay}


def check_sample_rate(value) -> float:
    """A sample rate [Hz]: finite, ``> 0`` and ``<= MAX_SAMPLE_RATE``."""
    x = check_finite("sample_rate", value)
    if x <= 0:
        raise InputError(f"sample_rate must be > 0 Hz, got {value!r}")
    if x > MAX_SAMPLE_RATE:
        raise InputError(f"sample_rate must be <= {MAX_SAMPLE_RATE:g} Hz, got {value!r}")
    return x
