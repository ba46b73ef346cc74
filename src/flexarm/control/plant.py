r"""Plants of the integral force loop, in the plant protocol the closed-loop pole finder works on.

Plant protocol
--------------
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
pole of mode n, valid for high modes), ``tail(ki, n_from)`` (a
:class:`flexarm.control.highmodes.TailBound`: the infimum of the decay rates of all
modes ``n >= n_from``, from the plant's asymptotics), ``tail_modes_needed(ki,
best)`` and ``max_modes`` (finite plants). Without ``tail`` the stability
degree is the minimum over the computed modes only and says so.

:class:`YuPlant` is G_yu (Eq. 20) in this form; :class:`TruncatedPlant` is any
finite modal model (:func:`truncated_plant`: the N-pair product of Eq. 25 or
the N-mode series of Eq. 26). Elsewhere: :class:`flexarm.control.baseline.LambdaTauPlant`
is G_lambda_tau (Eq. 16) and :class:`flexarm.control.robust.RobustPlant` G_yu under
implementation errors, :class:`flexarm.control.armplant.ArmPlant` G_yu of a general arm (a tip
body, a compliant contact, damping). :func:`as_plant` turns a number k and an arm into the plant of
that arm (the factory of :mod:`flexarm.control.armplant`, registered with :func:`register_arm_plant`,
for an arm that is not the paper's). :func:`flexarm.control.poles.characteristic` turns any of them
into the characteristic function whose zeros are the closed-loop poles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model.arm import PAPER_ARM, Arm
from ..model.transfer import G_yu
from ..validation import InputError, InputTypeError, check_count, check_k
from .highmodes import TailBound, yu_asymptotic_pole, yu_tail, yu_tail_modes_needed
from .regime import check_ki

__all__ = ["TruncatedPlant", "YuPlant", "as_plant", "register_arm_plant", "truncated_plant"]

#: the factory ``(k, arm) -> plant`` for arms that are not the paper's (set by flexarm.control.armplant)
_ARM_PLANTS: list = []


def register_arm_plant(factory) -> None:
    """Register the plant factory ``factory(k, arm)`` :func:`as_plant` uses for arms with
    ``not arm.uses_paper_model`` (:func:`flexarm.control.armplant.arm_plant`)."""
    _ARM_PLANTS[:] = [factory]


@dataclass(frozen=True)
class YuPlant:
    """G_yu(s_hat, k) (Eq. 20) in the plant protocol of this module."""

    k: float
    arm: Arm = PAPER_ARM

    def __post_init__(self):
        object.__setattr__(self, "k", check_k(self.k))
        if not self.arm.uses_paper_model:
            raise InputError(f"YuPlant is G_yu of the paper's boundary; this arm has {self.arm.describe_tip()}: use "
                             "flexarm.control.arm_plant(k, arm) (or as_plant), which models it")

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
        """The two-term asymptotic pole :func:`flexarm.control.highmodes.yu_asymptotic_pole`."""
        return yu_asymptotic_pole(n, self.k, ki)

    def tail(self, ki: float, n_from: int) -> TailBound:
        """:func:`flexarm.control.highmodes.yu_tail`."""
        return yu_tail(self.k, ki, n_from)

    def tail_modes_needed(self, ki: float, best: float) -> int:
        """Smallest n_max beyond which the asymptotic tail bound exceeds ``best``."""
        return yu_tail_modes_needed(self.k, ki, best)

    def describe(self) -> str:
        return f"G_yu (Eq. 20), k = {self.k:g}"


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
            with np.errstate(divide="ignore", invalid="ignore"):
                term = dfac[..., j:j + 1] * _prod_except_pair(f, j)
            term[..., j] = 0.0
            dothers += term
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
    k = check_k(k)
    count = check_count("count", count, maximum=100_000)
    tf = G_yu(k, arm)
    l = arm.length
    i = np.arange(1, count + 1, dtype=float)
    omega = (i * np.pi) ** 2
    if kind not in ("pairs", "modes"):
        raise InputError(f"kind must be 'pairs' or 'modes', got {kind!r}")
    if tf.general:  # a real arm: its certified poles (undamped), residues and zeros
        return _general_truncation(k, count, kind, arm, tf)
    if kind == "modes":
        m = tf.modal(count)
        return TruncatedPlant(m.A0, np.asarray(m.A, float), omega, l, "modes", f"{count}-mode truncation (Eq. 26)")
    z = tf.zero_z(count)  # w_an^2
    if np.any(np.abs(np.imag(z)) > 0):
        raise InputError(f"k = {k:g}: some of the first {count} zeros left the imaginary axis; "
                         "the N-pair product is not a real modal model")
    z = np.real(z)
    return TruncatedPlant(1.0 / l, _pair_residues(z, omega**2, l), omega, l, "pairs",
                          f"{count}-pair truncation (Eq. 25)")


def _pair_residues(z, w2, l):
    """Residues ``A_i = -(1/l) prod_n (1 - w_i^2/z_n) / prod_{n != i} (1 - w_i^2/w_n^2)`` of an N-pair product."""
    count = w2.size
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
    return A


def _general_truncation(k, count, kind, arm, tf):
    """N-mode or N-pair truncation of G_yu of a real arm (undamped): certified poles, exact residues or zeros."""
    if arm.damping or (arm.contact_damping and not arm.rigid_contact):
        raise InputError("truncations are built for the undamped arm; this arm has damping (use the exact plant)")
    m = tf.modal(count)
    omega = np.asarray(m.omega, float)
    if kind == "modes":
        return TruncatedPlant(m.A0, np.asarray(m.A, float), omega, arm.length, "modes",
                              f"{count}-mode truncation (exact residues, real arm)")
    from ..analysis.realarms import arm_zeros

    zs = arm_zeros(arm, k, count)
    if zs.rhp or zs.beta.size < count:
        raise InputError(f"k = {k:g}: this arm's G_yu has {zs.rhp} zeros in Re s > 0 (or fewer than {count} real "
                         "ones): the N-pair product is not a real modal model; use kind='modes'")
    return TruncatedPlant(m.A0, _pair_residues(zs.beta**4, omega**2, arm.length), omega, arm.length, "pairs",
                          f"{count}-pair truncation (real arm)")


def as_plant(plant_or_k, arm: Arm = PAPER_ARM):
    """A plant of the protocol: a number k becomes :class:`YuPlant` ``(k, arm)`` (the plant of the registered
    factory, :func:`flexarm.control.armplant.arm_plant`, for an arm that is not the paper's), a plant is
    returned as it is."""
    if isinstance(plant_or_k, (int, float, np.floating, np.integer)) and not isinstance(plant_or_k, bool):
        if isinstance(arm, Arm) and not arm.uses_paper_model:
            if not _ARM_PLANTS:
                raise InputError("no plant for a general arm is registered (import flexarm.control)")
            return _ARM_PLANTS[0](float(plant_or_k), arm)
        return YuPlant(float(plant_or_k), arm)
    if not hasattr(plant_or_k, "num_den"):
        raise InputTypeError(f"k must be a number (the output weight of G_yu) or a plant with num_den(), got "
                             f"{type(plant_or_k).__name__} {plant_or_k!r}", "k")
    return plant_or_k
