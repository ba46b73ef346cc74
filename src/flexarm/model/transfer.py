r"""Exact transfer functions of the constrained arm and their product forms.

All transfer functions are functions of the dimensionless Laplace variable
``s_hat = T s`` (``T = sqrt(rho l^4/EI)``) and carry physical units of gain.
From the new input ``u = EI v_xx(0, t)`` (Eq. 19: ``tau = I_h theta_ddot + u``)
(derivation in ``docs/derivation.md``, with ``beta^4 = -s_hat^2``):

================  ==========================================  =============
output            closed form                                 DC gain
================  ==========================================  =============
``y``  (Eq. 20)   beta/(2l) [(1-k)P + kQ] / S                 1/l
``lambda``        beta/(2l) Q / S                             1/l
``shear``         -beta/(2l) P / S   (EI v_xxx(0, t))          -1/l
``theta``         l/(2 EI beta) R / S                         l/(3 EI)
``tau``           D / (2S),  D = 2S - eps beta^3 R             1
================  ==========================================  =============

and from the joint torque, ``G_lambda_tau = (beta/l) Q / D`` (Eq. 16), which
depends on ``epsilon``. Each is evaluated in the scaled form of
:mod:`flexarm.model.special` (no overflow for any ``s_hat``), in closed form or as
the N-pair truncated product of the Appendix (A1-A5, Eq. 25), and expands as

.. math:: G(\hat s) = G(0) + \sum_i A_i \frac{\hat s^2}{\hat s^2 + \omega_i^2}

(Mittag-Leffler; :meth:`ExactTF.modal`) with the residues in closed form.

An arm with a tip rotary inertia, a compliant contact or structural damping (``not
arm.uses_paper_model``) is evaluated by the general engine of :mod:`flexarm.model.bvp` instead,
through the same :class:`ExactTF` interface; so is any output the paper does not have
(``tip_shear``, ``tip_deflection``, ``y_tip``, and every output from tau). The paper's arm keeps
the closed forms above (and a tip mass on a rigid surface, which has no effect).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..validation import InputError, InputTypeError, check_count, check_k
from .arm import PAPER_ARM, Arm
from .bvp import ARM_OUTPUTS, arm_coefficients, boundary_functions, output_factor, output_num_den
from .roots import RootSet, clamped_pinned_roots, force_pole_roots, force_zero_roots, output_zero_roots, pinned_roots
from .special import REDUCED_SERIES, SERIES_RADIUS, beta_from_shat, force_pole_function, sin_scaled, sinh_scaled, terms

__all__ = [
    "ExactTF",
    "ModalExpansion",
    "OUTPUTS",
    "G_lambda_tau",
    "G_lambda_u",
    "G_shear_u",
    "G_tau_u",
    "G_theta_u",
    "G_yu",
    "deflection_tf",
    "reduced_derivatives",
    "transfer_function",
]

#: outputs available from the input u
OUTPUTS = ("y", "lambda", "shear", "theta", "tau")

_UNITS = {"y": "1/m", "lambda": "1/m", "shear": "1/m", "theta": "rad/(N m)", "tau": "1", "lambda/tau": "1/m",
          "tip_shear": "1/m", "tip_deflection": "m/(N m)", "y_tip": "1/m", "y/tau": "1/m", "shear/tau": "1/m",
          "theta/tau": "rad/(N m)", "tip_shear/tau": "1/m", "tip_deflection/tau": "m/(N m)", "y_tip/tau": "1/m"}
_DESCR = {
    "y": "y/u, y = (k-1)[EI v_xxx(0) + lambda] + lambda (Eq. 20)",
    "lambda": "lambda/u, contact force",
    "shear": "EI v_xxx(0)/u, root shear force",
    "theta": "theta/u, joint angle",
    "tau": "tau/u, joint torque tau = I_h theta_ddot + u",
    "lambda/tau": "lambda/tau, contact force from joint torque (Eq. 16)",
    "tip_shear": "EI w_xxx(l)/u, shear at the tip (contact force plus the tip mass's inertia force)",
    "tip_deflection": "w(l)/u, tip deflection (the contact surface's indentation)",
    "y_tip": "y_tip/u, y with the tip shear in place of lambda",
}
#: the keys the paper's closed forms cover (the rest always use the general engine)
_PAPER_KEYS = ("y", "lambda", "shear", "theta", "tau", "lambda/tau")


@dataclass(frozen=True)
class ModalExpansion:
    """``G(s_hat) = A0 + sum_i A[i] s_hat^2 / (s_hat^2 + omega[i]^2)``.

    The partial-fraction (Mittag-Leffler) form of an exact transfer function
    with its first ``len(A)`` pole pairs ``s_hat = +-j omega_i``; ``A`` are
    computed from the exact transcendental functions.
    """

    A0: float
    A: np.ndarray
    omega: np.ndarray

    def __call__(self, shat):
        s2 = np.asarray(shat, dtype=complex)[..., None] ** 2
        return self.A0 + np.sum(self.A * s2 / (s2 + self.omega**2), axis=-1)


def as_points(value, name: str = "s_hat", *, real: bool = False) -> np.ndarray:
    """``value`` as a complex (or real) array of finite numbers, or an error naming ``name``.

    Numbers and arrays of numbers only (the rule of :mod:`flexarm.validation`): None, strings, booleans and
    objects raise :class:`~flexarm.validation.InputTypeError`; NaN and infinities raise
    :class:`~flexarm.validation.InputError`.
    """
    a = np.asarray(value)
    ok = a.dtype.kind in ("iuf" if real else "iufc")
    if not ok:
        what = "real numbers" if real else "complex numbers"
        raise InputTypeError(f"{name} must be a number or an array of {what}, got {type(value).__name__} "
                             f"{value!r}"[:300], name)
    a = a.astype(float if real else complex)
    finite = np.isfinite(a)
    if not np.all(finite):
        bad = a.ravel()[int(np.argmin(finite.ravel()))]
        raise InputError(f"{name} must be finite, got {bad!r}" + (f" (in an array of {a.size})" if a.size > 1 else ""),
                         name)
    return a


@dataclass(frozen=True)
class ExactTF:
    """An exact transfer function of the arm, callable on dimensionless ``s_hat``.

    Create with :func:`transfer_function` or the ``G_*`` helpers.

    Attributes
    ----------
    output, input : str
        E.g. ``"y"`` and ``"u"``; ``"lambda"`` and ``"tau"`` for Eq. (16).
    k : float or None
        Output weight of Eq. (18) (only for ``output="y"``).
    arm : Arm
        Physical parameters (only ``epsilon`` and ``l``, ``EI`` enter).
    """

    output: str
    input: str
    k: float | None
    arm: Arm

    # -- evaluation ---------------------------------------------------------
    @property
    def general(self) -> bool:
        """True when the general engine (:mod:`flexarm.model.bvp`) evaluates it, not the paper's closed forms."""
        return not (self.arm.uses_paper_model and self.key in _PAPER_KEYS)

    def _general_num_den(self, shat, derivative=False):
        bf = boundary_functions(arm_coefficients(self.arm), shat, derivative=derivative)
        return output_num_den(bf, self.output, self.input, self.k, output_factor(self.output, self.arm),
                              derivative=derivative)

    def __call__(self, shat):
        """Closed-form value at complex ``s_hat`` (array_like, any shape; finite numbers)."""
        shat = as_points(shat, "s_hat")
        if self.general:
            num, den = self._general_num_den(shat)
            with np.errstate(divide="ignore", invalid="ignore"):
                return num / den
        t = terms(beta_from_shat(shat))
        scale = np.exp(-t.log_scale)
        l, EI, eps = self.arm.length, self.arm.EI, self.arm.epsilon
        key = self.key
        with np.errstate(divide="ignore", invalid="ignore"):
            if key == "y":
                k = self.k
                num = 2.0 * scale + (1.0 - k) * t.Pr2 + k * t.Qr2  # (1-k) P/beta + k Q/beta
                return num / (2.0 * l * t.Sr)
            if key == "lambda":
                return t.Qr / (2.0 * l * t.Sr)
            if key == "shear":
                return -t.Pr / (2.0 * l * t.Sr)
            if key == "theta":
                return l * t.Rr / (2.0 * EI * t.Sr)
            if key == "tau":
                return 1.0 + eps * shat**2 * t.Rr / (2.0 * t.Sr)
            if key == "lambda/tau":
                return t.Qr / (l * (2.0 * t.Sr + eps * shat**2 * t.Rr))
        raise AssertionError(key)

    def num_den(self, shat, *, derivative: bool = False):
        """Scaled entire numerator and denominator, ``G = num/den``, and their ``s_hat``-derivatives.

        Both are multiplied by the same positive factor ``exp(-(|Re beta| +
        |Im beta|))`` (so their ratio is exact and neither overflows) and are
        entire functions of ``s_hat`` (reduced forms ``P/beta``, ``S/beta^2``,
        ...): y: ``N/beta``, ``2l S/beta^2``; lambda: ``Q/beta``, ``2l S/beta^2``;
        shear: ``-P/beta``, ``2l S/beta^2``; theta: ``l R/beta^3``,
        ``2EI S/beta^2``; tau: ``2S/beta^2 + eps s^2 R/beta^3``, ``2S/beta^2``;
        lambda/tau (Eq. 16): ``Q/beta``, ``l(2S/beta^2 + eps s^2 R/beta^3)``.

        With ``derivative=True`` returns ``(num, den, dnum, dden)``, the
        derivatives d/d s_hat of the unscaled functions times the same factor.
        Used by :func:`flexarm.control.continuation.characteristic` (the characteristic function
        ``s den + k_I l num``).
        """
        shat = np.asarray(shat, dtype=complex)
        if self.general:
            return self._general_num_den(shat, derivative)
        beta = beta_from_shat(shat)
        t = terms(beta)
        scale = np.exp(-t.log_scale)
        l, EI, eps = self.arm.length, self.arm.EI, self.arm.epsilon
        key = self.key
        s2 = shat * shat
        if key == "y":
            k = self.k
            parts = (2.0 * scale + (1.0 - k) * t.Pr2 + k * t.Qr2, 2.0 * l * t.Sr)
        elif key == "lambda":
            parts = (t.Qr, 2.0 * l * t.Sr)
        elif key == "shear":
            parts = (-t.Pr, 2.0 * l * t.Sr)
        elif key == "theta":
            parts = (l * t.Rr, 2.0 * EI * t.Sr)
        elif key == "tau":
            parts = (2.0 * t.Sr + eps * s2 * t.Rr, 2.0 * t.Sr)
        elif key == "lambda/tau":
            parts = (t.Qr, l * (2.0 * t.Sr + eps * s2 * t.Rr))
        else:  # pragma: no cover
            raise AssertionError(key)
        if not derivative:
            return parts
        d = reduced_derivatives(shat, beta, t, scale)
        if key == "y":
            dn, dd = (1.0 - self.k) * d["Pr"] + self.k * d["Qr"], 2.0 * l * d["Sr"]
        elif key == "lambda":
            dn, dd = d["Qr"], 2.0 * l * d["Sr"]
        elif key == "shear":
            dn, dd = -d["Pr"], 2.0 * l * d["Sr"]
        elif key == "theta":
            dn, dd = l * d["Rr"], 2.0 * EI * d["Sr"]
        elif key == "tau":
            dd = 2.0 * d["Sr"]
            dn = dd + eps * (2.0 * shat * t.Rr + s2 * d["Rr"])
        else:  # lambda/tau
            dn = d["Qr"]
            dd = l * (2.0 * d["Sr"] + eps * (2.0 * shat * t.Rr + s2 * d["Rr"]))
        return (*parts, dn, dd)

    def at_s(self, s):
        """Value at the physical Laplace variable ``s`` [1/s] (``s_hat = T s``)."""
        return self(self.arm.T * as_points(s, "s"))

    def frequency_response(self, omega):
        """Complex response at physical angular frequencies ``omega`` [rad/s]."""
        return self.at_s(1j * as_points(omega, "omega", real=True))

    @property
    def key(self) -> str:
        return self.output if self.input == "u" else f"{self.output}/{self.input}"

    @property
    def units(self) -> str:
        return _UNITS[self.key]

    def dcgain(self) -> float:
        """Exact static gain (from the static solution, ``docs/derivation.md``; general arms: ``docs/real-arms.md``)."""
        if self.general:
            num, den = self._general_num_den(np.zeros(1, dtype=complex))
            if den[0] == 0:
                raise InputError(f"{self.key}: no static gain (the tip is free: a rigid-body mode at s = 0)")
            return float((num[0] / den[0]).real)
        l, EI = self.arm.length, self.arm.EI
        return {"y": 1 / l, "lambda": 1 / l, "shear": -1 / l, "theta": l / (3 * EI), "tau": 1.0,
                "lambda/tau": 1 / l}[self.key]

    # -- poles, zeros, product form -----------------------------------------
    def poles(self, count: int) -> RootSet:
        """The first ``count`` pole pairs ``s_hat = +-j omega_n`` as a :class:`RootSet`.

        General arms: the Wittrick-Williams-certified eigenvalues of :mod:`flexarm.model.modes`
        (undamped arms only; a damped arm's poles are complex, see :class:`flexarm.control.ArmPlant`).
        """
        if self.general:
            from .modes import eigenvalues

            self._require_undamped("poles")
            nf = eigenvalues(self.arm, count, "u" if self.input == "u" else "hub")
            b = nf.beta
            return RootSet("arm-poles", np.arange(1, b.size + 1), b, b * b, np.full(b.size, "simple"),
                           b.astype(complex), nf.residual, (b, b), {"rigid_body_modes": nf.rigid_body_modes})
        if self.key == "lambda/tau":
            return force_pole_roots(count, self.arm.epsilon)
        return pinned_roots(count)

    def _require_undamped(self, what: str):
        if self.arm.contact_damping and not self.arm.rigid_contact or self.arm.damping:
            raise InputError(f"{what} of a damped arm (contact or structural damping) are complex and not given by "
                             "the undamped eigenvalue problem; use flexarm.control.ArmPlant (poles) or "
                             "flexarm.analysis.arm_zeros (zeros)")

    def _require_paper(self, what: str):
        if self.general:
            raise InputError(f"{what} exists for the paper's boundary (rigid contact, no tip rotary inertia, no "
                             f"damping) only; this arm: {self.arm.describe_tip() or self.key}. Use the closed form "
                             "(ExactTF(s_hat)), modal(), or flexarm.analysis.arm_zeros for the zeros")

    def zeros(self, count: int) -> RootSet:
        """The first ``count`` zero pairs as a :class:`RootSet` (see :meth:`zero_z`).

        General arms: theta/u and tau/u (self-adjoint, Wittrick-Williams-certified); the other zeros
        may leave the axes and are found by :func:`flexarm.analysis.arm_zeros`.
        """
        if self.general:
            from .modes import eigenvalues

            self._require_undamped("zeros")
            if self.key == "tau":
                nf = eigenvalues(self.arm, count, "hub")
            elif self.key == "theta":
                nf = eigenvalues(self.arm, count, "clamped")
            else:
                self._require_paper(f"zeros of {self.key}")
            b = nf.beta
            return RootSet("arm-zeros", np.arange(1, b.size + 1), b, b * b, np.full(b.size, "simple"),
                           b.astype(complex), nf.residual, (b, b), {})
        key = self.key
        if key == "y":
            return output_zero_roots(count, self.k)
        if key in ("lambda", "lambda/tau", "shear"):
            return force_zero_roots(count)
        if key == "theta":
            return clamped_pinned_roots(count)
        if key == "tau":
            return force_pole_roots(count, self.arm.epsilon)
        raise AssertionError(key)

    def zero_z(self, count: int) -> np.ndarray:
        r"""Zeros as values of :math:`z_n = \beta_n^4` so that each factor is :math:`1 + \hat s^2 / z_n`.

        Real positive z_n are zeros on the imaginary axis (``s_hat = +-j
        sqrt(z_n)``); for the contact force z_n = -4 a_n^4 (``s_hat = +-2 a_n^2``,
        real, one in the right half-plane); non-real z_n come from merged roots.
        """
        self._require_paper("zero_z (the product form)")
        key = self.key
        if key in ("lambda", "lambda/tau"):
            a = force_zero_roots(count).beta
            return -4.0 * a**4
        if key == "shear":
            a = force_zero_roots(count).beta
            return a**4
        rs = self.zeros(count)
        z = rs.complex_beta**4
        if not np.all(np.isfinite(z)):
            bad = [int(n) for n in rs.n[~np.isfinite(z)]]
            raise InputError(f"k = {self.k:g}: zeros {bad[:5]} left the imaginary axis and could not be "
                             "located; the product form is unavailable (use the closed form)")
        return z

    def product(self, shat, pairs: int):
        """The N-pair truncated product form (Appendix A1-A5, Eqs. 17, 25) at ``s_hat``.

        ``G(0) prod_{n<=N} (1 + s_hat^2/z_n) / (1 + s_hat^2/p_n)`` with the exact
        roots ``z_n`` (zeros) and ``p_n`` (poles); factors are multiplied pairwise
        as ratios so that no partial product overflows.
        """
        pairs = check_count("pairs", pairs)
        self._require_paper("the product form")
        shat = as_points(shat, "s_hat")
        z = self.zero_z(pairs)
        p = self.poles(pairs).beta ** 4
        s2 = shat[..., None] ** 2
        ratio = (1.0 + s2 / z) / (1.0 + s2 / p)
        logs = np.sum(np.log(ratio), axis=-1)
        return self.dcgain() * np.exp(logs)

    def modal(self, count: int) -> ModalExpansion:
        """Mittag-Leffler form with the first ``count`` pole pairs (closed-form residues).

        ``A_i = 4 Num(beta_i) / (beta_i Den'(beta_i))`` at each pole
        ``beta_i``; for the u-input functions this gives (``docs/derivation.md``)
        y: ``(2/l)(1 - k + k(-1)^i)``, lambda: ``(2/l)(-1)^i``, shear: ``-2/l``,
        theta: ``-2l/(EI i^2 pi^2)``, tau: ``2 eps i^2 pi^2``.
        """
        count = check_count("count", count)
        if self.general:
            return self._general_modal(count)
        i = np.arange(1, count + 1, dtype=float)
        l, EI, eps = self.arm.length, self.arm.EI, self.arm.epsilon
        sign = (-1.0) ** i
        key = self.key
        if key == "lambda/tau":
            b = force_pole_roots(count, eps).beta
            t = terms(b.astype(complex))
            _, dD = force_pole_function(b, eps, derivative=True)
            A = (4.0 * t.Q.real / (l * dD)).astype(float)
            return ModalExpansion(self.dcgain(), A, b * b)
        omega = (i * np.pi) ** 2
        A = {
            "y": lambda: (2 / l) * (1 - self.k + self.k * sign),
            "lambda": lambda: (2 / l) * sign,
            "shear": lambda: np.full(count, -2 / l),
            "theta": lambda: -2 * l / (EI * omega),
            "tau": lambda: 2 * eps * omega,
        }[key]()
        return ModalExpansion(self.dcgain(), A, omega)

    def _general_modal(self, count: int) -> ModalExpansion:
        """Residues ``A_i = 2 num(p_i) / (p_i den'(p_i))`` at the certified undamped poles ``p_i = j w_i``."""
        rs = self.poles(count)
        if rs.parameter.get("rigid_body_modes"):
            raise InputError("the tip is free (no contact spring): the rigid-body mode gives a double pole at "
                             "s = 0 and no modal expansion of this form")
        w = rs.beta**2
        p = 1j * w
        num, _, _, dden = self._general_num_den(p, derivative=True)
        A = (2.0 * num / (p * dden)).real
        return ModalExpansion(self.dcgain(), A, w)

    def __str__(self) -> str:
        par = f", k={self.k:g}" if self.k is not None else ""
        return f"ExactTF({_DESCR[self.key]}{par}; {self.arm.name}) [{self.units}]"


def transfer_function(output: str, input: str = "u", *, k: float | None = None, arm: Arm = PAPER_ARM) -> ExactTF:
    """Exact transfer function ``output/input`` of the arm.

    Parameters
    ----------
    output : {"y", "lambda", "shear", "theta", "tau", "tip_shear", "tip_deflection", "y_tip"}
        Eq. (20) and its companions; ``tip_shear = EI w_xxx(l)`` (the contact force plus the tip
        mass's inertia force), ``tip_deflection = w(l)``, ``y_tip`` (y with the tip shear in place of
        lambda). From ``input="tau"`` all but ``"tau"`` (``"lambda"``: Eq. 16).
    input : {"u", "tau"}
    k : float
        Output weight (required for ``output="y"`` and ``"y_tip"``), k < 1.
    arm : Arm
        Any arm (:class:`flexarm.model.arm.Arm`): the paper's closed forms when
        ``arm.uses_paper_model``, else the general engine of :mod:`flexarm.model.bvp`.
    """
    if not isinstance(arm, Arm):
        raise InputError(f"arm must be a flexarm.Arm, got {type(arm).__name__}")
    if input not in ("u", "tau"):
        raise InputError(f"input must be 'u' or 'tau', got {input!r}")
    allowed = tuple(o for o in ARM_OUTPUTS if not (input == "tau" and o == "tau"))
    if output not in allowed:
        raise InputError(f"output must be one of {', '.join(allowed)} (input {input!r}), got {output!r}")
    if output in ("y", "y_tip"):
        if k is None:
            raise InputError(f"output {output!r} needs the output weight k (a finite real number < 1)")
        return ExactTF(output, input, check_k(k), arm)
    return ExactTF(output, input, None, arm)


def G_yu(k: float, arm: Arm = PAPER_ARM) -> ExactTF:
    """G_yu(s_hat, k) of Eq. (20)."""
    return transfer_function("y", k=k, arm=arm)


def G_lambda_u(arm: Arm = PAPER_ARM) -> ExactTF:
    """Contact force per unit u."""
    return transfer_function("lambda", arm=arm)


def G_shear_u(arm: Arm = PAPER_ARM) -> ExactTF:
    """Root shear ``EI v_xxx(0, t)`` per unit u."""
    return transfer_function("shear", arm=arm)


def G_theta_u(arm: Arm = PAPER_ARM) -> ExactTF:
    """Joint angle per unit u."""
    return transfer_function("theta", arm=arm)


def G_tau_u(arm: Arm = PAPER_ARM) -> ExactTF:
    """Joint torque ``tau = I_h theta_ddot + u`` per unit u."""
    return transfer_function("tau", arm=arm)


def G_lambda_tau(arm: Arm = PAPER_ARM) -> ExactTF:
    """G_lambda_tau(s_hat) of Eq. (16) (depends on epsilon)."""
    return transfer_function("lambda", "tau", arm=arm)


_SER_DERIV = {name: np.polyder(REDUCED_SERIES[name]) for name in ("Sr", "Pr", "Qr", "Rr")}


def reduced_derivatives(shat, beta, t, scale) -> dict:
    """d/d s_hat of P/beta, Q/beta, R/beta^3, S/beta^2 (scaled like ``t``).

    ``d/ds = (-j / (2 beta)) d/dbeta`` with ``S' = P, P' = 2C, R' = 2S``,
    ``Q' = cos + cosh``; for ``|beta| <= SERIES_RADIUS`` the derivative of the
    Taylor series in ``z = beta^4 = -s_hat^2`` (``dz/ds = -2 s_hat``) is used
    instead, which avoids the cancellation of the closed forms near 0.

    Parameters
    ----------
    shat : ndarray of complex
        The points s_hat.
    beta : ndarray of complex
        ``beta_from_shat(shat)`` (same shape).
    t : flexarm.model.special.Terms
        ``terms(beta)``.
    scale : ndarray
        ``exp(-t.log_scale)``, the scale factor of ``t``.

    Returns
    -------
    dict
        ``{"Sr", "Pr", "Qr", "Rr": ndarray of complex}``, each times ``scale``.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        b2 = beta * beta
        b3 = b2 * beta
        b4 = b2 * b2
        f = -0.5j
        out = {
            "Sr": f * (t.P / b3 - 2.0 * t.S / b4),
            "Pr": f * (2.0 * t.C / b2 - t.P / b3),
            "Qr": f * (t.Qp / b2 - t.Q / b3),
            "Rr": f * (2.0 * t.S / b4 - 3.0 * t.R / (b4 * beta)),
        }
    out = {k: np.array(v, dtype=complex, copy=True).reshape(beta.shape) for k, v in out.items()}
    small = np.abs(beta) <= SERIES_RADIUS
    if np.any(small):
        s = shat[small]
        z = -s * s
        for name in out:
            out[name][small] = np.polyval(_SER_DERIV[name], z) * (-2.0 * s) * scale[small]
    return out


@dataclass(frozen=True)
class DeflectionTF:
    """Transfer functions from u to the deflections w(x) and v(x) = x theta - w(x) (Eq. 1).

    ``w/u = -(l^2 / (2 EI beta^2)) [sinh(beta xi)/sinh beta - sin(beta xi)/sin beta]``,
    ``xi = 1 - x/l``; evaluated in scaled form, and through its modal
    expansion near ``s_hat = 0`` where the closed form cancels.
    """

    x: np.ndarray
    arm: Arm

    def static_w(self):
        """w(x)/u at DC: ``(l^2/EI)(xb^3/6 - xb^2/2 + xb/3)``, xb = x/l."""
        xb = self.x / self.arm.length
        return self.arm.length**2 / self.arm.EI * (xb**3 / 6 - xb**2 / 2 + xb / 3)

    def modal_w(self, count: int):
        """(static w, A_i(x)) with ``A_i(x) = -2 l^2 sin(i pi x/l) / (EI i^3 pi^3)`` (the paper's boundary)."""
        if not self.arm.uses_paper_model:
            raise InputError("the modal deflection residues are in closed form for the paper's boundary only; "
                             "use w(s_hat) or the FE engine for this arm")
        i = np.arange(1, count + 1, dtype=float)
        xb = self.x / self.arm.length
        A = -2 * self.arm.length**2 * np.sin(np.pi * np.outer(xb, i)) / (self.arm.EI * (i * np.pi) ** 3)
        return self.static_w(), A

    def w(self, shat):
        """w(x, s_hat)/u, shape ``shat.shape + x.shape`` (general arms: :func:`flexarm.model.bvpmatrix.deflection`)."""
        shat = np.asarray(shat, dtype=complex)
        if not self.arm.uses_paper_model:
            from .bvpmatrix import deflection

            return deflection(self.arm, shat, self.x)
        b = beta_from_shat(shat)[..., None]
        xi = 1.0 - self.x / self.arm.length
        l2 = self.arm.length**2 / self.arm.EI
        with np.errstate(divide="ignore", invalid="ignore"):
            r1 = sinh_scaled(b * xi) / sinh_scaled(b) * np.exp(-np.abs(b.real) * (1 - xi))
            r2 = sin_scaled(b * xi) / sin_scaled(b) * np.exp(-np.abs(b.imag) * (1 - xi))
            out = -l2 / (2 * b * b) * (r1 - r2)
        small = np.broadcast_to(np.abs(b) < 1.0, out.shape)
        if np.any(small):
            w0, A = self.modal_w(400)
            s2 = np.broadcast_to(shat[..., None], out.shape)[small] ** 2
            idx = np.nonzero(small)
            xi_idx = idx[-1]
            om2 = ((np.arange(1, 401) * np.pi) ** 2) ** 2
            dyn = np.sum(A[xi_idx] * (s2[:, None] / (s2[:, None] + om2)), axis=-1)
            out[small] = w0[xi_idx] + dyn
        return out

    def v(self, shat):
        """v(x, s_hat)/u = x theta/u - w/u."""
        shat = np.asarray(shat, dtype=complex)
        th = G_theta_u(self.arm)(shat)[..., None]
        return self.x * th - self.w(shat)


def deflection_tf(x, arm: Arm = PAPER_ARM) -> DeflectionTF:
    """Deflection transfer functions at positions ``x`` [m] (0 <= x <= l)."""
    x = np.atleast_1d(np.asarray(x, dtype=float))
    if not np.all(np.isfinite(x)) or np.any(x < 0) or np.any(x > arm.length):
        raise InputError(f"x must lie in [0, l] = [0, {arm.length:g}] m, got {x!r}")
    return DeflectionTF(x, arm)
