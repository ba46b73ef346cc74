r"""The general arm's boundary-value problem in the Laplace domain, solved exactly in scaled closed form.

The arm of :class:`flexarm.model.arm.Arm` with a tip body (mass M, rotary inertia J), a
contact surface (stiffness K, damping c; ``lambda = K w(l) + c w_t(l)``) and Kelvin-Voigt damping
``EI -> EI(1 + c_kv d/dt)``. In ``xb = x/l``, ``W = w/l``, ``s_hat = T s`` (``docs/real-arms.md``):

.. math::

    W'''' = z W, \quad z = \beta^4 = -\hat s^2/\kappa, \quad \kappa = 1 + \hat c \hat s,

    W(0) = 0, \quad \kappa W''(0) = -\hat u \quad (\text{input } u = EI v_{xx}(0,t),\ \tau = I_h\ddot\theta + u),

    \kappa W''(1) + Y W'(1) = 0, \quad \kappa W'''(1) = Z W(1), \qquad
    Y = \mu_J \hat s^2, \quad Z = \mu_M \hat s^2 + \hat K + \hat c_c \hat s,

with ``mu_M = M/(rho l)``, ``mu_J = J/(rho l^3)``, ``K_hat = K l^3/EI``, ``c_c = c T/(rho l)``,
``c_hat = 2 zeta_1/pi^2``; a rigid surface (K = inf) replaces the shear condition by ``W(1) = 0``.
Eliminating the two root conditions and reducing the 2 x 2 tip system with
``cosh^2 - sinh^2 = cos^2 + sin^2 = 1`` leaves every transfer function as a ratio of
combinations of the reduced entire functions of :mod:`flexarm.model.reduced` (finite K):

.. math::

    \Delta &= YZ\,R_r + \kappa\hat s^2 R_r + 2\kappa Z S_r + 2\kappa Y C \\
    n_\theta &= \kappa(1 + C) + (YZ/\kappa)\,T_r + Z R_r + Y P_r \\
    n_{sh} &= -(\kappa\hat s^2 S_r + YZ S_r + \kappa Z P_r + \hat s^2 Y R_r) \\
    n_w &= \kappa Q_r + Y Q_{mr}

and ``theta/u = (l/EI) n_theta/Delta``, ``EI v_xxx(0)/u = (1/l) n_sh/Delta``, ``w(l)/u = (l^2/EI)
n_w/Delta``, ``lambda/u = (1/l)(K_hat + c_c s_hat) n_w/Delta``, ``EI w_xxx(l)/u = (1/l) Z n_w/Delta``,
``tau/u = (Delta + eps s_hat^2 n_theta)/Delta``. On a rigid surface (the limit ``Z -> inf``):
``Delta = Y R_r + 2 kappa S_r``, ``n_theta = (Y/kappa) T_r + R_r``, ``n_sh = -(Y S_r + kappa P_r)``,
``lambda/u = (1/l)(kappa Q_r + Y Q_mr)/Delta``; M does not appear. With ``M = J = 0``, K = inf and
no damping these are exactly the paper's Eqs. (10)-(20) (:mod:`flexarm.model.transfer`), to which
:class:`flexarm.model.transfer.ExactTF` keeps its closed forms.

Every numerator and denominator is entire in ``s_hat`` (apart from the point ``kappa = 0``, where
damping puts an essential singularity) and returned multiplied by the same positive factor
``exp(-(|Re beta| + |Im beta|))``; ``derivative=True`` adds the ``s_hat``-derivatives of the
unscaled functions times that factor, the form the closed-loop pole finders need. The
independent check is :mod:`flexarm.model.bvpmatrix` (the same 4 x 4 boundary system solved as a
linear system, no identities used).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..validation import InputError
from .arm import Arm
from .reduced import reduced

__all__ = [
    "ARM_INPUTS",
    "ARM_OUTPUTS",
    "ArmCoefficients",
    "BoundaryFunctions",
    "arm_coefficients",
    "boundary_functions",
    "output_factor",
    "output_num_den",
]

#: outputs of the general engine (from u; from tau all but "tau"); "y_tip" is y with the tip shear in place of lambda
ARM_OUTPUTS = ("y", "lambda", "shear", "theta", "tau", "tip_shear", "tip_deflection", "y_tip")
ARM_INPUTS = ("u", "tau")


@dataclass(frozen=True)
class ArmCoefficients:
    """The dimensionless boundary coefficients of an arm (``docs/real-arms.md``).

    ``mu_M = M/(rho l)``, ``mu_J = J/(rho l^3)``, ``K_hat = K l^3/EI`` (inf: rigid),
    ``c_c = c T/(rho l)``, ``c_hat = 2 zeta_1/pi^2``, ``eps = I_h/(rho l^3)``.
    """

    mu_M: float
    mu_J: float
    K_hat: float
    c_c: float
    c_hat: float
    eps: float

    @property
    def rigid(self) -> bool:
        return math.isinf(self.K_hat)


def arm_coefficients(arm: Arm) -> ArmCoefficients:
    """The :class:`ArmCoefficients` of ``arm``."""
    if not isinstance(arm, Arm):
        raise InputError(f"arm must be a flexarm.Arm, got {type(arm).__name__}")
    return ArmCoefficients(arm.tip_mass_ratio, arm.tip_inertia_ratio, arm.contact_stiffness_ratio,
                           arm.contact_damping_ratio if not arm.rigid_contact else 0.0, arm.c_hat, arm.epsilon)


@dataclass(frozen=True)
class BoundaryFunctions:
    """Scaled numerators and the denominator of the u-input transfer functions at ``s_hat``.

    ``den`` is Delta; ``num`` maps each output of :data:`ARM_OUTPUTS` but y (which is a combination)
    to its dimensionless numerator (``lambda``, ``shear``, ``theta``, ``tau``, ``tip_shear``,
    ``tip_deflection``); ``dden``, ``dnum`` the ``s_hat``-derivatives (None without
    ``derivative=True``). All share the positive factor ``scale``.
    """

    shat: np.ndarray
    den: np.ndarray
    num: dict
    dden: np.ndarray | None
    dnum: dict | None
    scale: np.ndarray
    beta: np.ndarray


def _kappa_z(shat, c_hat):
    """``kappa = 1 + c_hat s``, ``z = -s^2/kappa``, ``dz/ds``, and a fourth root beta of z."""
    s = np.asarray(shat, dtype=complex)
    if c_hat == 0.0:
        kap = np.ones_like(s)
        z = -s * s
        dz = -2.0 * s
        beta = np.sqrt(-1j * s)
    else:
        kap = 1.0 + c_hat * s
        z = -s * s / kap
        dz = -s * (2.0 + c_hat * s) / (kap * kap)
        beta = np.sqrt(-1j * s / np.sqrt(kap))
    return s, kap, z, dz, beta


def boundary_functions(coef: ArmCoefficients, shat, *, derivative: bool = False) -> BoundaryFunctions:
    """Delta and the numerators of every u-input transfer function of the arm with coefficients ``coef``.

    Vectorised over ``shat`` (any shape). See the module docstring for the formulas.
    """
    s, kap, z, dz, beta = _kappa_z(shat, coef.c_hat)
    f = reduced(z, beta, derivative=derivative)
    s2 = s * s
    Y = coef.mu_J * s2
    dY = 2.0 * coef.mu_J * s
    dk = coef.c_hat
    # d/ds of a reduced function F(z(s)): dF/dz * dz/ds
    if derivative:
        g = {n: getattr(f, "d" + n) * dz for n in ("Sr", "Pr", "Rr", "C", "Qr", "Qmr", "Tr")}
    num, dnum = {}, ({} if derivative else None)
    eps = coef.eps
    if coef.rigid:
        den = Y * f.Rr + 2.0 * kap * f.Sr
        nth = (Y / kap) * f.Tr + f.Rr
        nsh = -(Y * f.Sr + kap * f.Pr)
        nw = kap * f.Qr + Y * f.Qmr
        num.update({"lambda": nw, "tip_shear": nw, "tip_deflection": np.zeros_like(nw)})
        if derivative:
            dden = dY * f.Rr + Y * g["Rr"] + 2.0 * (dk * f.Sr + kap * g["Sr"])
            dYk = (dY * kap - Y * dk) / (kap * kap)
            dnth = dYk * f.Tr + (Y / kap) * g["Tr"] + g["Rr"]
            dnsh = -(dY * f.Sr + Y * g["Sr"] + dk * f.Pr + kap * g["Pr"])
            dnw = dk * f.Qr + kap * g["Qr"] + dY * f.Qmr + Y * g["Qmr"]
            dnum.update({"lambda": dnw, "tip_shear": dnw, "tip_deflection": np.zeros_like(dnw)})
    else:
        Z = coef.mu_M * s2 + coef.K_hat + coef.c_c * s
        dZ = 2.0 * coef.mu_M * s + coef.c_c
        YZ = Y * Z
        dYZ = dY * Z + Y * dZ
        den = YZ * f.Rr + kap * s2 * f.Rr + 2.0 * kap * Z * f.Sr + 2.0 * kap * Y * f.C
        nth = kap * (f.One + f.C) + (YZ / kap) * f.Tr + Z * f.Rr + Y * f.Pr
        nsh = -(kap * s2 * f.Sr + YZ * f.Sr + kap * Z * f.Pr + s2 * Y * f.Rr)
        nw = kap * f.Qr + Y * f.Qmr
        spring = coef.K_hat + coef.c_c * s
        num.update({"lambda": spring * nw, "tip_shear": Z * nw, "tip_deflection": nw})
        if derivative:
            ks2 = kap * s2
            dks2 = dk * s2 + 2.0 * kap * s
            dden = (dYZ * f.Rr + YZ * g["Rr"] + dks2 * f.Rr + ks2 * g["Rr"]
                    + 2.0 * ((dk * Z + kap * dZ) * f.Sr + kap * Z * g["Sr"])
                    + 2.0 * ((dk * Y + kap * dY) * f.C + kap * Y * g["C"]))
            dYZk = (dYZ * kap - YZ * dk) / (kap * kap)
            dnth = (dk * (f.One + f.C) + kap * g["C"] + dYZk * f.Tr + (YZ / kap) * g["Tr"] + dZ * f.Rr + Z * g["Rr"]
                    + dY * f.Pr + Y * g["Pr"])
            dnsh = -(dks2 * f.Sr + ks2 * g["Sr"] + dYZ * f.Sr + YZ * g["Sr"] + (dk * Z + kap * dZ) * f.Pr
                     + kap * Z * g["Pr"] + 2.0 * s * Y * f.Rr + s2 * dY * f.Rr + s2 * Y * g["Rr"])
            dnw = dk * f.Qr + kap * g["Qr"] + dY * f.Qmr + Y * g["Qmr"]
            dnum.update({"lambda": coef.c_c * nw + spring * dnw, "tip_shear": dZ * nw + Z * dnw,
                         "tip_deflection": dnw})
    num.update({"theta": nth, "shear": nsh, "tau": den + eps * s2 * nth})
    if derivative:
        dnum.update({"theta": dnth, "shear": dnsh, "tau": dden + eps * (2.0 * s * nth + s2 * dnth)})
    else:
        dden = None
    return BoundaryFunctions(s, den, num, dden, dnum, f.scale, beta)


def output_factor(output: str, arm: Arm) -> float:
    """The physical unit factor of an output per unit u: 1/l (forces), l/EI (theta), l^2/EI (w(l)), 1 (tau)."""
    l, EI = arm.length, arm.EI
    if output in ("y", "lambda", "shear", "tip_shear", "y_tip"):
        return 1.0 / l
    if output == "theta":
        return l / EI
    if output == "tip_deflection":
        return l * l / EI
    if output == "tau":
        return 1.0
    raise InputError(f"output must be one of {', '.join(ARM_OUTPUTS)}, got {output!r}")


def output_num_den(bf: BoundaryFunctions, output: str, input: str, k: float | None, factor: float,
                   derivative: bool = False):
    """``(num, den[, dnum, dden])`` of ``output/input`` from :func:`boundary_functions` (physical gain units).

    ``num`` carries ``factor`` (:func:`output_factor`); y is ``k lambda + (k - 1) shear``, y_tip
    ``k tip_shear + (k - 1) shear``; from tau the denominator is the numerator of tau/u.
    """
    if output in ("y", "y_tip"):
        force = "lambda" if output == "y" else "tip_shear"
        num = k * bf.num[force] + (k - 1.0) * bf.num["shear"]
        dnum = None if not derivative else k * bf.dnum[force] + (k - 1.0) * bf.dnum["shear"]
    else:
        num = bf.num[output]
        dnum = bf.dnum[output] if derivative else None
    if input == "u":
        den, dden = bf.den, bf.dden
    else:
        den, dden = bf.num["tau"], (bf.dnum["tau"] if derivative else None)
    if not derivative:
        return factor * num, den
    return factor * num, den, factor * dnum, dden
