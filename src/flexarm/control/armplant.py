r"""The integral force loop on a general arm: G_yu with a tip body, a compliant contact and damping.

:class:`ArmPlant` is the plant of an arm that is not the paper's (``not arm.uses_paper_model``:
a tip rotary inertia, a finite contact stiffness, damping; ``docs/real-arms.md``) in the plant
protocol of :mod:`flexarm.control.plant`, so that :func:`flexarm.control.closed_loop_poles`,
:func:`flexarm.control.stability_degree`, the gain design and the root locus work on it through
the generic path. :func:`arm_plant` chooses the plant for an arm: :class:`~flexarm.control.plant.YuPlant`
for the paper's boundary, :class:`~flexarm.control.robust.RobustPlant` for the paper's boundary with
structural damping only (its exact damped model), :class:`ArmPlant` otherwise; it is registered with
:func:`flexarm.control.plant.as_plant`, so ``closed_loop_poles(k, ki, arm=arm)`` works for any arm.

Open-loop poles
    Undamped: ``s_hat = j beta_n^2``, the eigenvalues of the arm with ``u = 0``, complete by the
    Wittrick-Williams count (:func:`flexarm.model.modes.eigenvalues`; no closed-form bracket
    exists for a general tip). With contact or structural damping the poles are followed from the
    undamped ones by continuation in the damping (a complex path, so that no two poles collide on
    the way; Newton corrector); the argument-principle count of the closed loop
    (:func:`flexarm.control.closed_loop_poles`) confirms that none is missed.
Residues
    ``num / den'`` at each pole, from the closed forms of :mod:`flexarm.model.bvp`.
High modes and the tail
    To first order in k_I the closed-loop decay of mode n is ``k_I l A_n / 2`` (``A_n`` the modal
    residue of G_yu), and ``l A_n/2`` tends to a limit fixed by what the tip does at high
    frequency (``docs/real-arms.md`` Sec. 5): on a rigid surface with a rotary inertia J > 0 the
    tip rotation is blocked and ``l A_n/2 -> 1 - k + sqrt2 k sigma_n`` (``sigma_n = +-1``, the
    sign of ``sin beta_n`` at the clamped-pinned-like poles ``tan beta = tanh beta``); on a compliant
    surface (0 < K < inf) ``l A_n/2 -> 1 - k`` (the contact force vanishes against the beam's shear
    at high frequency). :meth:`ArmPlant.tail` returns that limit (an asymptotic statement, not a
    rigorous bound: the residues approach it like ``1/beta_n``, which the computed modes show);
    when the computed decay rates still approach it from below, it asks for more modes
    (:meth:`ArmPlant.tail_modes_needed`) with a margin twice the observed ``1/beta`` deviation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..model.arm import Arm
from ..model.bvp import ArmCoefficients, arm_coefficients, boundary_functions
from ..model.modes import MAX_COUNT, crossover_beta, eigenvalue_count, eigenvalues
from ..model.transfer import transfer_function
from ..validation import InputError, check_k
from .continuation import PoleCountError, solve_modes
from .highmodes import TailBound
from .plant import YuPlant, register_arm_plant
from .regime import check_ki
from .robust import RobustPlant

__all__ = ["ArmPlant", "arm_plant", "residue_limits"]

_SQRT2 = math.sqrt(2.0)
_GAMMA = 0.318309886  # imaginary detour of the damping path (any generic value)
#: the most modes of a general arm solved exactly (beyond: the asymptotic tail)
MAX_MODES = 20_000


def residue_limits(arm: Arm, k: float, output: str = "y") -> dict:
    r"""Limits of ``l A_n / 2`` (A_n the modal residue of ``output/u``) as n -> inf, per ``sigma_n``.

    Returns ``{"sigma=+1": L_plus, "sigma=-1": L_minus, "regime": str}`` (``docs/real-arms.md``
    Sec. 5): rigid surface without rotary inertia (the paper's): ``1 - k + k sigma`` (``sigma = (-1)^n``);
    rigid with J > 0, or compliant with M, J > 0 and ``output="y_tip"``: ``1 - k + sqrt2 k sigma``;
    compliant with ``output="y"``: ``1 - k``; compliant, M > 0, J = 0, ``"y_tip"``: ``1 - k + k sigma``.
    """
    k = check_k(k)
    if arm.rigid_contact:
        if arm.tip_inertia > 0:
            return {"sigma=+1": 1 - k + _SQRT2 * k, "sigma=-1": 1 - k - _SQRT2 * k,
                    "regime": "rigid surface, tip rotation blocked at high frequency (poles -> tan b = tanh b)"}
        return {"sigma=+1": 1.0, "sigma=-1": 1 - 2 * k, "regime": "the paper's boundary (poles -> n pi)"}
    if output == "y" or arm.tip_mass == 0:
        return {"sigma=+1": 1 - k, "sigma=-1": 1 - k,
                "regime": "compliant surface: the contact force vanishes against the root shear at high frequency"}
    if arm.tip_inertia > 0:
        return {"sigma=+1": 1 - k + _SQRT2 * k, "sigma=-1": 1 - k - _SQRT2 * k,
                "regime": "compliant surface, tip shear output: tip pinned by M and blocked by J at high frequency"}
    return {"sigma=+1": 1.0, "sigma=-1": 1 - 2 * k,
            "regime": "compliant surface, tip shear output: tip pinned by M at high frequency (poles -> n pi)"}


def _sigma(arm: Arm, output: str, beta) -> np.ndarray:
    """sigma_n of :func:`residue_limits` at the undamped pole beta_n (sign of sin or cos there)."""
    b = np.asarray(beta, dtype=float)
    if arm.rigid_contact and arm.tip_inertia > 0 or (not arm.rigid_contact and output == "y_tip"
                                                       and arm.tip_inertia > 0 and arm.tip_mass > 0):
        return np.sign(np.sin(b))
    return np.sign(np.cos(b))


@dataclass(frozen=True)
class ArmPlant:
    """G_yu of a general arm (Eq. 20 with the tip body, contact and damping) in the plant protocol.

    Parameters
    ----------
    k : float
        Output weight of Eq. (18), k < 1.
    arm : Arm
        Any arm with a contact stiffness K > 0 (without contact there is no force loop).
    output : {"y", "y_tip"}
        ``y = k lambda + (k-1) EI v_xxx(0)`` (Eq. 18) or ``y_tip``, the same with the tip shear
        ``EI w_xxx(l) = lambda + M w_tt(l)`` (the force a sensor between beam and end effector
        measures) in place of lambda.
    """

    k: float
    arm: Arm
    output: str = "y"
    _cache: dict = field(default_factory=dict, compare=False, repr=False, hash=False)

    def __post_init__(self):
        if not isinstance(self.arm, Arm):
            raise InputError(f"arm must be a flexarm.Arm, got {type(self.arm).__name__}")
        object.__setattr__(self, "k", check_k(self.k))
        if self.output not in ("y", "y_tip"):
            raise InputError(f"output must be 'y' or 'y_tip', got {self.output!r}")
        if self.arm.contact_stiffness == 0:
            raise InputError("contact_stiffness must be > 0 for the force loop: without a contact spring the tip is "
                             "free (lambda = c w_t(l) at most) and G_yu has a pole at s = 0")
        self._cache["tf"] = transfer_function(self.output, "u", k=self.k, arm=self.arm)
        self._cache["coef"] = arm_coefficients(self.arm)

    # -- basics ---------------------------------------------------------------
    @property
    def length(self) -> float:
        return self.arm.length

    @property
    def tf(self):
        return self._cache["tf"]

    @property
    def damped(self) -> bool:
        """Contact damping (on a compliant surface) or structural damping."""
        c = self._cache["coef"]
        return bool(c.c_c or c.c_hat)

    @property
    def c_hat(self) -> float:
        return self.arm.c_hat

    @property
    def omega_cut(self) -> float:
        """Highest undamped frequency treated as an oscillatory mode: ``1.4/c_hat`` with structural damping
        (``zeta_n <= 0.7``, as :class:`flexarm.control.robust.RobustPlant`), else inf."""
        return 1.4 / self.c_hat if self.c_hat > 0 else math.inf

    @property
    def max_modes(self) -> int:
        if math.isfinite(self.omega_cut):
            return max(1, min(MAX_MODES, int(np.atleast_1d(eigenvalue_count(self.arm, self.omega_cut, "u"))[0])))
        return MAX_MODES

    def num_den(self, shat, derivative: bool = False):
        return self.tf.num_den(shat, derivative=derivative)

    def __call__(self, shat):
        return self.tf(shat)

    # -- open-loop poles ---------------------------------------------------------
    def _beta(self, count: int) -> np.ndarray:
        """Undamped ``beta_n``, n = 1..count (cached, extended by doubling)."""
        have = self._cache.get("beta")
        if have is not None and have.size >= count:
            return have[:count]
        n = min(max(count, 64, 2 * (0 if have is None else have.size)), MAX_COUNT)
        if count > n:  # pragma: no cover - max_modes keeps the callers below MAX_COUNT
            raise InputError(f"more than {MAX_COUNT} modes requested")
        b = eigenvalues(self.arm, n, "u").beta
        self._cache["beta"] = b
        return b[:count]

    def _poles_to(self, count: int) -> np.ndarray:
        """Open-loop poles 1..count (Im >= 0, increasing |p|), damped by continuation when the arm is damped."""
        if not self.damped:
            return 1j * self._beta(count) ** 2
        have = self._cache.get("poles")
        if have is not None and have.size >= count:
            return have[:count]
        n = min(max(count, 16, 2 * (0 if have is None else have.size)), self.max_modes)
        p = _damped_poles(self._cache["coef"], 1j * self._beta(n + 2) ** 2)[:n]
        self._cache["poles"] = p
        return p[:count]

    def mode_count(self, radius: float) -> int:
        if radius <= 0:
            return 0
        r = min(radius, self.omega_cut)
        n = int(np.atleast_1d(eigenvalue_count(self.arm, r, "u"))[0]) if r > 0 else 0
        return min(n, self.max_modes)

    def poles(self, n):
        n = np.asarray(n, dtype=int)
        out = np.full(n.shape, 1j * np.inf)
        if n.size == 0:
            return out.astype(complex)
        top = int(np.max(n))
        m = min(top, self.max_modes)
        p = self._poles_to(m)
        ok = n <= m
        out = out.astype(complex)
        out[ok] = p[n[ok] - 1]
        return out

    #: Residues ``num / den'`` of G at the open-loop poles (the same exact formula as RobustPlant's).
    residues = RobustPlant.residues

    def modal_residues(self, m) -> np.ndarray:
        """``A_m`` of ``G = A_0 + sum A_m s^2/(s^2 + w_m^2)`` (undamped arms): ``2 r_m / p_m``."""
        if self.damped:
            raise InputError("modal_residues is defined for the undamped arm")
        m = np.asarray(m, dtype=int)
        return (2.0 * self.residues(m) / self.poles(m)).real

    # -- high modes ----------------------------------------------------------------
    def limits(self) -> dict:
        """:func:`residue_limits` of this plant."""
        return residue_limits(self.arm, self.k, self.output)

    def _first_order(self, ki, n):
        """First-order closed-loop decay ``k_I l A_n/2`` (plus the open-loop decay of a damped pole)."""
        p = self.poles(n)
        r = self.residues(n)
        shift = -ki * self.length * r / p
        return -(p + shift).real

    def _limit_of(self, ki, n):
        L = self.limits()
        sg = _sigma(self.arm, self.output, self._beta(int(np.max(n)))[np.asarray(n) - 1])
        return ki * np.where(sg >= 0, L["sigma=+1"], L["sigma=-1"])

    @property
    def crossover(self) -> float:
        """:func:`flexarm.model.modes.crossover_beta`: beyond 4 times it the modes are asymptotic."""
        if "crossover" not in self._cache:
            self._cache["crossover"] = crossover_beta(self.arm)
        return self._cache["crossover"]

    def _tail_sample(self, ki, n_from):
        """Exact closed-loop decay rates of modes n_from..n_from+7 per family sigma = +-1: ``{sigma: (d, dev,
        beta)}`` with ``dev = decay - limit``; and the constants ``C_sigma = max |dev| beta`` (cached)."""
        top = min(n_from + 7, self.max_modes)
        n = np.arange(n_from, top + 1)
        P, _, _ = solve_modes(self, ki, n)
        d = -P.real
        beta = self._beta(int(n.max()))[n - 1]
        sg = _sigma(self.arm, self.output, beta)
        lim = self._limit_of(ki, n)
        out, C = {}, {}
        for s_ in (1.0, -1.0):
            m = sg == s_ if np.any(sg == s_) else np.ones(n.size, bool)
            out[s_] = (d[m], d[m] - lim[m], beta[m])
            C[s_] = float(np.max(np.abs(d[m] - lim[m]) * beta[m]))
        self._cache["tail_C"] = (float(ki), C)
        return n, out, C

    def tail(self, ki: float, n_from: int) -> TailBound:
        """Decay rates of the modes ``n >= n_from`` (asymptotic; see the module docstring).

        From the exact decay rates of modes ``n_from .. n_from + 7``, per family ``sigma_n = +-1``: when all
        of a family lie above its limit and the modes are asymptotic (beta beyond 4 times
        :attr:`crossover`), its infimum over the tail is the limit ``k_I L_sigma`` (not attained); otherwise
        the lower bound ``min(limit, decays) - 2 C/beta_{n_from}`` with
        ``C = max |decay_n - limit_n| beta_n`` on the sample (attained: the caller computes more modes,
        :meth:`tail_modes_needed`). The infimum is the smaller of the two families'.
        """
        K = check_ki(ki)
        n_from = max(int(n_from), 1)
        L = self.limits()
        lim = K * min(L["sigma=+1"], L["sigma=-1"])
        limits = {"sigma=+1": K * L["sigma=+1"], "sigma=-1": K * L["sigma=-1"]}
        if n_from > self.max_modes:
            if math.isfinite(self.omega_cut):
                b = 0.98 / self.c_hat - 3.0 * K
                return TailBound(b, False, {"above omega_cut": b}, f"modes above omega_cut = {self.omega_cut:.4g}: "
                                 f"open-loop damping zeta w >= {b:.4g} (estimate)")
            return TailBound(lim, False, limits, "beyond the modes computed: the high-mode limit (asymptotic)")
        n, fam, C = self._tail_sample(K, n_from)
        best, attained, how = math.inf, True, ""
        asymptotic = float(self._beta(int(n[0]))[n[0] - 1]) >= 4.0 * self.crossover
        for s_, (d, dev, beta) in fam.items():
            ls = limits["sigma=+1" if s_ > 0 else "sigma=-1"]
            if asymptotic and np.all(dev > 0):
                v, att, h = ls, False, "approached from above (infimum not attained)"
            else:
                v, att, h = min(ls, float(np.min(d))) - 2.0 * C[s_] / float(beta[0]), True, \
                    "lower bound with twice the observed deviation"
            if v < best:
                best, attained, how = v, att, h
        note = (f"asymptotic: the decay of mode n tends to k_I l A_inf/2, inf {lim:.6g} ({L['regime']}); "
                f"|decay - limit| <= C/beta_n, C = {max(C.values()):.3g}, on modes {n[0]}..{n[-1]}; {how}")
        return TailBound(best, attained, limits, note)

    def tail_modes_needed(self, ki: float, best: float) -> int:
        """The mode beyond which ``limit - 2C/beta_n`` exceeds ``best`` for both families (<= :attr:`max_modes`)."""
        K = float(ki)
        L = self.limits()
        kc, C = self._cache.get("tail_C", (None, None))
        if kc != K:
            _, _, C = self._tail_sample(K, 1)
        b = 0.0
        for s_, key in ((1.0, "sigma=+1"), (-1.0, "sigma=-1")):
            ls = K * L[key]
            if ls <= best:
                have = self._cache.get("beta")
                return int(min(2 * (have.size if have is not None else 16), self.max_modes))
            b = max(b, 2.0 * C[s_] / (ls - best))
        return int(min(max(math.ceil(b / math.pi) + 4, 8), self.max_modes))

    def describe(self) -> str:
        what = "G_yu" if self.output == "y" else "G_y_tip,u"
        return f"{what} of the general arm ({self.arm.describe_tip()}), k = {self.k:g}"

    # -- verdicts (computed by flexarm.analysis.realarms) ----------------------------------
    @property
    def is_nominal(self) -> bool:
        return False


def _damped_poles(coef: ArmCoefficients, p0: np.ndarray, max_steps: int = 4000) -> np.ndarray:
    """Poles of the damped arm from the undamped ones ``p0`` (Im > 0) by continuation in the damping.

    The damping coefficients follow ``t(u) = u + j g u (1 - u)`` (u from 0 to 1, ``g = 1/pi``): real only
    at the ends, so two poles generically never meet on the way; each pole and its conjugate are
    tracked (the path breaks the conjugate symmetry), Newton corrects every step. Returns the poles
    with Im >= 0 (real ones once), sorted by |p|.
    """
    starts = np.concatenate([p0, np.conj(p0)])

    def coef_at(t):
        return ArmCoefficients(coef.mu_M, coef.mu_J, coef.K_hat, coef.c_c * t, coef.c_hat * t, coef.eps)

    def newton(c, s, maxiter=12, tol=1e-13):
        s = s.copy()
        ok = np.zeros(s.size, bool)
        for _ in range(maxiter):
            bf = boundary_functions(c, s, derivative=True)
            with np.errstate(all="ignore"):
                step = bf.den / bf.dden
            step = np.where(np.isfinite(step), step, 0.0)
            s = s - step
            ok = np.abs(step) <= tol * np.maximum(1.0, np.abs(s))
            if np.all(ok):
                break
        return s, ok

    gap = np.abs(np.diff(np.concatenate([[0.0], np.abs(p0)])))
    scale = np.concatenate([gap, gap])
    p = starts.copy()
    u, h, steps = 0.0, 0.125, 0
    prev = None
    while u < 1.0:
        h = min(h, 1.0 - u)
        un = u + h if u + h < 1.0 - 1e-15 else 1.0
        t = un + 1j * _GAMMA * un * (1.0 - un)
        pred = p if prev is None else p + (p - prev[0]) * h / prev[1]
        q, ok = newton(coef_at(t), pred)
        good = bool(np.all(ok)) and bool(np.all(np.abs(q - pred) <= 0.2 * scale))
        if good and q.size > 1:
            d = np.abs(q[:, None] - q[None, :]) + np.eye(q.size) * 1e300
            good = bool(np.min(d) > 1e-8 * (1.0 + np.min(np.abs(q))))
        if good:
            prev = (p, h)
            p, u = q, un
            h *= 1.6
        else:
            h *= 0.4
            if h < 1e-10:
                raise PoleCountError("continuation of the open-loop poles in the damping stalled")
        steps += 1
        if steps > max_steps:  # pragma: no cover
            raise PoleCountError("continuation of the open-loop poles in the damping did not finish")
    p, _ = newton(coef_at(1.0), p, maxiter=20, tol=1e-15)
    tol = 1e-9
    near_real = np.abs(p.imag) <= tol * np.abs(p)
    p = np.where(near_real, p.real + 0j, p)
    keep = p[(p.imag > 0) | near_real]
    # a conjugate pair that stayed complex appears once in keep; a pair that became two real poles twice
    keep = np.unique(np.round(keep, 12))
    return keep[np.argsort(np.abs(keep))]


def arm_plant(k: float, arm: Arm, output: str = "y"):
    """The plant of the integral force loop for ``arm`` (see the module docstring)."""
    if not isinstance(arm, Arm):
        raise InputError(f"arm must be a flexarm.Arm, got {type(arm).__name__}")
    if output == "y" and arm.uses_paper_model:
        return YuPlant(k, arm)
    if output == "y" and arm.rigid_contact and arm.tip_inertia == 0:
        return RobustPlant(k, arm, damping=arm.damping)
    return ArmPlant(k, arm, output)


register_arm_plant(arm_plant)
