r"""Finite-element engine: cubic Hermite beam elements for Eqs. (1)-(5).

An independent cross-check of the exact (transfer-function) model: the
original PDE and boundary conditions are discretised directly, without using
any of the transcendental functions of :mod:`flexarm.model.special`. The full
derivation is in ``docs/fem.md``; in short, in the dimensionless variables
``xb = x/l``, ``tb = t/T``, ``wb = w/l`` (so rho = l = EI = 1):

* **Weak form** (Eqs. 2-5). For every admissible variation ``dw``,
  ``int(w_tt dw) + int(w'' dw'') + eps theta_tt dtheta = tau dtheta + lambda_0 dw(0) + lambda_l dw(l)``
  with ``theta = w'(0)``; the natural conditions are ``w''(l) = 0`` and the hub
  equation (5). Uniform mesh of ``E`` cubic Hermite elements, nodal dofs
  ``(w_j, h w'_j)`` (the rotation scaled by h for conditioning), consistent
  mass and stiffness.
* **Constraints.** ``w(0) = w(l) = 0`` are imposed by elimination; their
  Lagrange multipliers are the residuals of the eliminated rows,
  ``r = M_full a + K_full q`` (consistent-mass inertia included):
  ``lambda = EI w_xxx(l) = -r_tip`` and ``EI v_xxx(0) = -EI w_xxx(0) = -r_root``.
* **Control law** ``tau = I_h_hat theta_tt + u`` (Eq. 19 with an estimate
  ``I_h_hat`` of the hub inertia). Substituted into (5) it leaves
  ``(M + dI e e^T) q_tt + K q = e u`` with ``dI = I_h - I_h_hat``: the beam
  *without* hub inertia driven by the root moment u (``dI = 0``, the paper's
  case), plus a residual inertia on the hub rotation. This form has no
  algebraic loop; ``tau`` is then reconstructed from the computed
  ``theta_tt`` (``tau = I_h_hat theta_tt + u``) and the root moment is
  ``EI v_xx(0) = u - dI theta_tt``.
* **Controller** (Eq. 28): ``u = (k_I l/T) int (y_d - y) dt + d(t)``,
  ``y = (k-1)[EI v_xxx(0) + lambda] + lambda``.
* **Time integration.** The closed loop (FE modes plus the integrator) is a
  linear system ``X' = A X + B r(t)``, ``r = (y_d, d)``. Its quasi-static part
  ``P r(t)`` is split off in closed form and the rest is propagated exactly in
  the eigenbasis of A for inputs that are linear between samples (matrix
  exponential, first-order hold); the only discretisation error is the spatial
  one (O(h^4) for eigenvalues and transfer functions, measured in
  ``tests/simulate/test_fem.py``), plus rounding.

Real arms (``docs/real-arms.md`` Sec. 8). A tip body and a compliant contact enter as lumped
terms at the tip node, kept apart from the beam so that a contact can be switched (the
:class:`TipTerms` of :attr:`FEModel.tip`): the tip mass ``mu_M`` on the tip deflection dof
(:attr:`FEModel.tip_dof`, free unless the surface is rigid), the rotary inertia ``mu_J/h^2`` on the
tip rotation dof, the contact spring ``K_hat`` and dashpot ``c_c`` on the tip deflection
(:attr:`FEModel.K_contact`, :attr:`FEModel.C_contact`); the contact force is then the spring
force ``lambda = K_hat w(l) + c_c w_t(l)``, not a reaction. Structural damping is
``C_beam = c_hat K_beam`` (Kelvin-Voigt), and the root reaction carries its damping row. Undamped
arms keep the modal closed loop below; damped ones (contact dashpot, structural damping) use the
first-order form ``M q'' + C q' + K q = e u`` (:func:`closed_loop_first_order`), propagated the
same way.

Examples
--------
>>> import numpy as np
>>> from flexarm import PAPER_ARM
>>> from flexarm.simulate.fem import simulate_fem
>>> t = np.linspace(0.0, 2.0, 201)
>>> r = simulate_fem(PAPER_ARM, 0.4, 7.533, t, 1 - np.exp(-10 * t), elements=16, estimate_error=False)
>>> round(float(r["lambda"][-1]), 4), round(float(r["theta"][-1]), 5)
(1.0, 0.04439)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg as sla

from ..model.arm import Arm
from ..validation import InputError, check_count, check_finite, check_k, check_positive

__all__ = [
    "FEModel",
    "TipTerms",
    "closed_loop_first_order",
    "tip_terms",
    "MAX_ELEMENTS",
    "POLE_RESOLUTION",
    "assemble",
    "check_resolved",
    "closed_loop_matrices",
    "fe_stable",
    "fe_closed_loop_poles",
    "fe_eigenvalues",
    "fe_transfer_function",
    "simulate_fem",
]

#: upper limit of ``elements`` (dense eigen-decomposition of a 4E+1 state)
MAX_ELEMENTS = 1024
#: theoretical order of the eigenvalue and transfer-function error in h
SPATIAL_ORDER = 4
#: above this condition number of the closed-loop eigenvectors the expm propagator is used
_COND_LIMIT = 1e9

# cubic Hermite element on [0, h], dofs (w_a, h w'_a, w_b, h w'_b): K_e = _KE / h^3, M_e = h * _ME
_KE = np.array([[12, 6, -12, 6], [6, 4, -6, 2], [-12, -6, 12, -6], [6, 2, -6, 4]], dtype=float)
_ME = np.array([[156, 22, 54, -13], [22, 4, 13, -3], [54, 13, 156, -22], [-13, -3, -22, 4]], dtype=float) / 420


@dataclass(frozen=True)
class TipTerms:
    """Dimensionless tip and contact terms of an arm (:func:`tip_terms`): ``mu_M = M/(rho l)``,
    ``mu_J = J/(rho l^3)``, ``K_hat = K l^3/EI`` (inf: rigid surface, w(l) = 0), ``c_c = c T/(rho l)``,
    ``c_hat = 2 zeta_1/pi^2`` (Kelvin-Voigt)."""

    mu_M: float = 0.0
    mu_J: float = 0.0
    K_hat: float = math.inf
    c_c: float = 0.0
    c_hat: float = 0.0

    @property
    def rigid(self) -> bool:
        return math.isinf(self.K_hat)

    @property
    def damped(self) -> bool:
        return bool(self.c_hat or (self.c_c and not self.rigid))


def tip_terms(arm: Arm) -> TipTerms | None:
    """The :class:`TipTerms` of ``arm`` (None for the paper's boundary, where nothing is added)."""
    if arm.uses_paper_model:
        return None
    return TipTerms(arm.tip_mass_ratio, arm.tip_inertia_ratio, arm.contact_stiffness_ratio,
                    0.0 if arm.rigid_contact else arm.contact_damping_ratio, arm.c_hat)


@dataclass(frozen=True, eq=False)
class FEModel:
    """Dimensionless FE matrices of the link (rho = l = EI = 1) on ``elements`` equal elements.

    Full dofs are ``[w_0, h w'_0, w_1, h w'_1, ..., w_E, h w'_E]`` (``h = 1/E``);
    the *free* dofs are all but ``w_0`` and ``w_E`` (the constraints
    ``w(0) = w(l) = 0``), so the hub rotation is ``theta = q[0] / h``.
    Physical matrices follow as ``rho l M`` and ``(EI/l^3) K`` for the dofs
    ``(w, h w')`` in metres.

    With ``tip`` (a real arm) on a compliant surface ``w_E`` is free too (:attr:`tip_dof`), and the
    tip body and the contact add their lumped terms (:attr:`M_tip`, :attr:`K_contact`,
    :attr:`C_contact`): ``M = M_beam + M_tip``, ``K = K_beam + K_contact``, ``C = C_beam + C_contact``.
    """

    elements: int
    M_full: np.ndarray
    K_full: np.ndarray
    tip: TipTerms | None = None

    @property
    def h(self) -> float:
        return 1.0 / self.elements

    @property
    def rigid(self) -> bool:
        """w(l) = 0 (the paper's surface)."""
        return self.tip is None or self.tip.rigid

    @cached_property
    def free(self) -> np.ndarray:
        if self.rigid:
            return np.delete(np.arange(2 * self.elements + 2), [0, 2 * self.elements])
        return np.delete(np.arange(2 * self.elements + 2), [0])

    @property
    def tip_dof(self) -> int | None:
        """Index (in the free dofs) of the tip deflection w(l); None on a rigid surface."""
        return None if self.rigid else int(self.free.size - 2)

    @property
    def tip_rotation_dof(self) -> int:
        """Index (in the free dofs) of the scaled tip rotation ``h w'(l)``."""
        return int(self.free.size - 1)

    @cached_property
    def M_beam(self) -> np.ndarray:
        """Consistent mass of the beam on the free dofs."""
        return self.M_full[np.ix_(self.free, self.free)]

    @cached_property
    def K_beam(self) -> np.ndarray:
        """Stiffness of the beam on the free dofs."""
        return self.K_full[np.ix_(self.free, self.free)]

    @cached_property
    def M_tip(self) -> np.ndarray:
        """The tip body: ``mu_M`` on w(l), ``mu_J / h^2`` on the scaled tip rotation (zero without a tip)."""
        n = self.free.size
        out = np.zeros((n, n))
        if self.tip is not None:
            if not self.rigid:
                out[self.tip_dof, self.tip_dof] = self.tip.mu_M
            out[self.tip_rotation_dof, self.tip_rotation_dof] = self.tip.mu_J / self.h**2
        return out

    @cached_property
    def K_contact(self) -> np.ndarray:
        """The contact spring ``K_hat`` on w(l) (zero on a rigid surface: the constraint replaces it)."""
        n = self.free.size
        out = np.zeros((n, n))
        if not self.rigid:
            out[self.tip_dof, self.tip_dof] = self.tip.K_hat
        return out

    @cached_property
    def C_contact(self) -> np.ndarray:
        """The contact dashpot ``c_c`` on w(l)."""
        n = self.free.size
        out = np.zeros((n, n))
        if not self.rigid:
            out[self.tip_dof, self.tip_dof] = self.tip.c_c
        return out

    @cached_property
    def M(self) -> np.ndarray:
        """Consistent mass matrix on the free dofs (with the tip body)."""
        if self.tip is None:
            return self.M_full[np.ix_(self.free, self.free)]
        return self.M_beam + self.M_tip

    @cached_property
    def K(self) -> np.ndarray:
        """Stiffness matrix on the free dofs (with the contact spring); symmetric positive definite unless the
        tip is free (K = 0)."""
        if self.tip is None:
            return self.K_full[np.ix_(self.free, self.free)]
        return self.K_beam + self.K_contact

    @cached_property
    def C(self) -> np.ndarray:
        """Damping matrix: Kelvin-Voigt ``c_hat K_beam`` plus the contact dashpot (zero without them)."""
        n = self.free.size
        if self.tip is None:
            return np.zeros((n, n))
        return self.tip.c_hat * self.K_beam + self.C_contact

    @property
    def damped(self) -> bool:
        return self.tip is not None and self.tip.damped

    @cached_property
    def e(self) -> np.ndarray:
        """Generalised force of a unit moment on the hub rotation (``theta = q[0]/h``)."""
        v = np.zeros(self.free.size)
        v[0] = 1.0 / self.h
        return v

    def reaction_rows(self, end: str):
        """``(m, k)``: rows of M_full and K_full of the eliminated dof at ``end`` ("root" or "tip").

        The constraint reaction is ``m @ q_tt + k @ q``; ``EI w_xxx(0) = +r_root``,
        ``EI w_xxx(l) = -r_tip`` (dimensionless). On a compliant surface the tip is not constrained
        (no tip reaction: the contact force is the spring's). With structural damping the reaction
        also has ``c_hat k @ q_t``.
        """
        if end == "tip" and not self.rigid:
            raise InputError("the tip is not constrained on a compliant surface: lambda = K w(l) + c w_t(l)")
        row = {"root": 0, "tip": 2 * self.elements}[end]
        return self.M_full[row, self.free], self.K_full[row, self.free]

    def interpolation(self, xb) -> np.ndarray:
        """Matrix ``N`` with ``w(xb) = N @ q`` (Hermite interpolation, free dofs), xb in [0, 1]."""
        xb = np.atleast_1d(np.asarray(xb, dtype=float))
        E = self.elements
        j = np.minimum(np.floor(xb * E).astype(int), E - 1)
        s = xb * E - j
        shape = np.stack([1 - 3 * s**2 + 2 * s**3, s - 2 * s**2 + s**3, 3 * s**2 - 2 * s**3, -(s**2) + s**3], -1)
        N = np.zeros((xb.size, 2 * E + 2))
        rows = np.repeat(np.arange(xb.size), 4)
        N[rows, (2 * j[:, None] + np.arange(4)).ravel()] = shape.ravel()
        return N[:, self.free]

    def nodal(self, f, df) -> np.ndarray:
        """Free-dof vector interpolating a function with values ``f(xb)`` and slopes ``df(xb)`` at the nodes."""
        xn = np.linspace(0.0, 1.0, self.elements + 1)
        q = np.empty(2 * self.elements + 2)
        q[0::2], q[1::2] = f(xn), self.h * df(xn)
        return q[self.free]


def assemble(elements: int, tip: TipTerms | None = None) -> FEModel:
    """Assemble the dimensionless consistent mass and stiffness matrices on ``elements`` elements.

    ``tip`` (:func:`tip_terms` of a real arm) adds the tip body and the contact.
    """
    E = check_count("elements", elements, maximum=MAX_ELEMENTS)
    h = 1.0 / E
    n = 2 * E + 2
    dofs = 2 * np.arange(E)[:, None] + np.arange(4)
    rows = np.repeat(dofs, 4, axis=1).ravel()
    cols = np.tile(dofs, (1, 4)).ravel()
    M = np.zeros((n, n))
    K = np.zeros((n, n))
    np.add.at(M, (rows, cols), np.tile(h * _ME.ravel(), E))
    np.add.at(K, (rows, cols), np.tile(_KE.ravel() / h**3, E))
    return FEModel(E, M, K, tip)


# -- outputs as linear forms --------------------------------------------------------------------------------------
# An output is (cq, ca, cv, cu): value = cq @ q + ca @ q_tt + cv @ q_t + cu * u (dimensionless).

def _outputs(model: FEModel, *, k: float, eps_hat: float, delta: float) -> dict:
    z = np.zeros(model.free.size)
    e0 = model.e  # theta = e0 @ q
    mr, kr = model.reaction_rows("root")
    cr = z if model.tip is None else model.tip.c_hat * kr  # Kelvin-Voigt damping of the root reaction
    shear = (-kr, -mr, -cr, 0.0)
    if model.rigid:
        mt, kt = model.reaction_rows("tip")
        ct = z if model.tip is None else model.tip.c_hat * kt
        lam = (-kt, -mt, -ct, 0.0)
        tip_shear = lam
    else:
        t = model.tip
        et = np.zeros(model.free.size)
        et[model.tip_dof] = 1.0
        lam = (t.K_hat * et, z, t.c_c * et, 0.0)  # the contact force K w(l) + c w_t(l)
        tip_shear = (t.K_hat * et, t.mu_M * et, t.c_c * et, 0.0)  # plus the tip mass's inertia force
    out = {
        "lambda": lam,
        "shear": shear,
        "y": tuple(k * a + (k - 1.0) * b for a, b in zip(lam, shear, strict=True)),
        "theta": (e0, z, z, 0.0),
        "theta_dot": (z, z, e0, 0.0),
        "theta_ddot": (z, e0, z, 0.0),
        "u": (z, z, z, 1.0),
        "moment": (z, -delta * e0, z, 1.0),  # root moment EI v_xx(0) = u - dI theta_tt
        "tau": (z, eps_hat * e0, z, 1.0),  # tau = I_h_hat theta_tt + u
    }
    if model.tip is not None:
        out["tip_shear"] = tip_shear
        out["y_tip"] = tuple(k * a + (k - 1.0) * b for a, b in zip(tip_shear, shear, strict=True))
        if not model.rigid:
            et = np.zeros(model.free.size)
            et[model.tip_dof] = 1.0
            out["tip_deflection"] = (et, z, z, 0.0)
    return out


def _deflection_outputs(model: FEModel, xb) -> tuple:
    """v(xb) = xb theta - w(xb) as a (cq, ...) form with one row per position."""
    cq = xb[:, None] * model.e[None, :] - model.interpolation(xb)
    z = np.zeros_like(cq)
    return cq, z, z, np.zeros(xb.size)


# -- modes and the closed-loop realisation -------------------------------------------------------------------------

def _effective_mass(model: FEModel, delta: float) -> np.ndarray:
    M = model.M.copy()
    M[0, 0] += delta / model.h**2  # delta theta_tt^2 / 2 with theta = q[0]/h
    return M


def _modes(model: FEModel, delta: float):
    """``mu, Phi`` of ``M_eff Phi = K Phi diag(mu)``, ``Phi^T K Phi = I`` (``omega^2 = 1/mu``; mu < 0: unstable)."""
    mu, Phi = sla.eigh(_effective_mass(model, delta), model.K)
    if np.any(mu == 0.0):
        raise InputError("residual_inertia makes the effective mass matrix singular; change it slightly")
    return mu, Phi


def _modal_form(form, Phi, mu, b, qs):
    """Coefficients of an output on the modal state and u.

    Returns ``(alpha, beta, gamma, g)``: value = alpha @ x1 + beta @ x2 + gamma u with
    ``x1 = eta``, ``x2 = eta_t/omega``, and ``g = cq @ qs + cu`` its static gain
    (``qs = K^-1 e``), computed without the omega^2-weighted sums of alpha and gamma.
    """
    cq, ca, cv, cu = (np.asarray(c, dtype=float) for c in form)
    om = 1.0 / np.sqrt(np.abs(mu))
    pa = ca @ Phi
    alpha = cq @ Phi - pa / mu
    beta = (cv @ Phi) * om
    gamma = cu + pa @ (b / mu)
    return alpha, beta, gamma, cq @ qs + cu


def closed_loop_matrices(model: FEModel, k: float, ki: float, delta: float, eps_hat: float,
                         extra: dict | None = None) -> dict:
    """Closed-loop matrices (dimensionless time): ``X' = A X + B r``, outputs ``C X + D r``, r = (y_d, d).

    ``model`` from :func:`assemble`, ``k`` and ``ki`` of Eqs. (18), (28), ``delta = dI/(rho l^3)`` the
    residual hub inertia and ``eps_hat = I_h_hat/(rho l^3)`` the compensated one (``delta = 0``,
    ``eps_hat = epsilon``: the paper's loop); ``extra`` adds output forms. Returns ``{"A", "B", "C",
    "D", "P", "Dqs", "names", "mu", "Phi", "b", "g0"}`` (outputs in ``names`` order, ``P`` the
    quasi-static state per unit r).

    Modal coordinates ``q = Phi eta`` (``Phi^T K Phi = I``, ``Phi^T M_eff Phi = diag(mu)``),
    ``mu eta_tt + eta = b u``, ``b = Phi^T e``. The state is
    ``X = [x1 - b xi, eta_t/omega, xi]`` (``x1 = eta``, xi the integrator, ``omega = |mu|^-1/2``):
    subtracting the quasi-static response ``b xi`` (mode-acceleration form)
    makes every output ``alpha (x1 - b xi) + beta x2 + g xi + gamma d``, so
    near-static states carry no cancellation between the omega^2-weighted
    inertia terms of the reactions.
    """
    if model.damped:
        raise InputError("closed_loop_matrices is the modal (undamped) form; use closed_loop_first_order for a "
                         "damped model")
    mu, Phi = _modes(model, delta)
    b = Phi.T @ model.e
    qs = np.linalg.solve(model.K, model.e)
    m = mu.size
    om = 1.0 / np.sqrt(np.abs(mu))
    sg = np.sign(mu)
    forms = _outputs(model, k=k, eps_hat=eps_hat, delta=delta)
    if extra:
        forms.update(extra)
    ay, by, gy, g0 = _modal_form(forms["y"], Phi, mu, b, qs)
    # y = ay z1 + by x2 + g0 xi + gy d  (z1 = x1 - b xi);  xi' = ki (y_d - y)
    xi_row = np.concatenate([-ki * ay, -ki * by, [-ki * g0]])
    n = 2 * m + 1
    A = np.zeros((n, n))
    A[:m] = -np.outer(b, xi_row)  # z1' = omega x2 - b xi'
    A[np.arange(m), m + np.arange(m)] += om
    A[m + np.arange(m), np.arange(m)] = -sg * om  # x2' = sg omega (b d - z1)
    A[2 * m] = xi_row
    B = np.zeros((n, 2))
    B[:m, 0] = -ki * b
    B[:m, 1] = ki * gy * b
    B[m:2 * m, 1] = sg * om * b
    B[2 * m] = [ki, -ki * gy]
    P = np.zeros((n, 2))  # quasi-static state per unit (y_d, d), see _propagate_diag
    P[:m, 1] = b
    P[2 * m] = [1.0 / g0, -1.0]
    names, Crows, Drows, Qrows = [], [], [], []
    for name, form in forms.items():
        a_, b_, g_, s_ = _modal_form(form, Phi, mu, b, qs)
        multi = np.ndim(a_) == 2
        a_, b_, g_, s_ = np.atleast_2d(a_), np.atleast_2d(b_), np.atleast_1d(g_), np.atleast_1d(s_)
        for i in range(a_.shape[0]):
            names.append((name, i) if multi else name)
            Crows.append(np.concatenate([a_[i], b_[i], [s_[i]]]))
            Drows.append([0.0, g_[i]])
            Qrows.append([s_[i] / g0, 0.0])
    names.append("y_d")
    Crows.append(np.zeros(n))
    Drows.append([1.0, 0.0])
    Qrows.append([1.0, 0.0])
    return {"A": A, "B": B, "C": np.array(Crows), "D": np.array(Drows), "P": P, "Dqs": np.array(Qrows),
            "names": names, "mu": mu, "Phi": Phi, "b": b, "g0": g0}


def closed_loop_first_order(model: FEModel, k: float, ki: float, delta: float, eps_hat: float,
                            extra: dict | None = None, output: str = "y") -> dict:
    """Closed-loop matrices of a damped FE model in first-order form, the keys of :func:`closed_loop_matrices`.

    ``M_eff q'' + C q' + K q = e (xi + d)``, ``xi' = k_I (y_d - y)``; state ``X = [q, q', xi]``. Every
    output ``c_q q + c_a q'' + c_v q' + c_u u`` becomes ``a_q q + a_v q' + a_xi xi + a_d d`` with
    ``q'' = M_eff^-1 (e u - K q - C q')``. ``P = -A^-1 B`` is the quasi-static state per unit
    ``r = (y_d, d)`` and ``Dqs = C P + D`` the quasi-static outputs. ``output`` is the fed-back
    output (``"y"`` or ``"y_tip"``).
    """
    M = _effective_mass(model, delta)
    K, Cm, e = model.K, model.C, model.e
    n = e.size
    Minv = np.linalg.inv(M)
    MK, MC, Me = Minv @ K, Minv @ Cm, Minv @ e
    forms = _outputs(model, k=k, eps_hat=eps_hat, delta=delta)
    if extra:
        forms.update(extra)

    def first(form):
        cq, ca, cv, cu = (np.asarray(c, dtype=float) for c in form)
        aq = cq - ca @ MK
        av = cv - ca @ MC
        g = ca @ Me + cu
        return aq, av, g

    ay, av, g = first(forms[output])
    A = np.zeros((2 * n + 1, 2 * n + 1))
    A[:n, n:2 * n] = np.eye(n)
    A[n:2 * n, :n] = -MK
    A[n:2 * n, n:2 * n] = -MC
    A[n:2 * n, 2 * n] = Me
    A[2 * n] = np.concatenate([-ki * ay, -ki * av, [-ki * g]])
    B = np.zeros((2 * n + 1, 2))
    B[n:2 * n, 1] = Me
    B[2 * n] = [ki, -ki * g]
    P = -np.linalg.solve(A, B)
    names, Crows, Drows = [], [], []
    for name, form in forms.items():
        multi = np.ndim(form[0]) == 2
        rows = [form] if not multi else [tuple(np.atleast_2d(c)[i] if np.ndim(c) == 2 else np.atleast_1d(c)[i]
                                               for c in form) for i in range(np.shape(form[0])[0])]
        for i, f in enumerate(rows):
            aq, avv, gg = first(f)
            names.append((name, i) if multi else name)
            Crows.append(np.concatenate([aq, avv, [gg]]))
            Drows.append([0.0, gg])
    names.append("y_d")
    Crows.append(np.zeros(2 * n + 1))
    Drows.append([1.0, 0.0])
    C, D = np.array(Crows), np.array(Drows)
    return {"A": A, "B": B, "C": C, "D": D, "P": P, "Dqs": C @ P + D, "names": names, "kind": "first-order"}


def _phi1(Z):
    """``exp(Z)`` and ``phi1 = (exp(Z) - 1)/Z``, accurate for all Z (Taylor series for |Z| < 1/2)."""
    Z = np.asarray(Z, dtype=complex)
    small = np.abs(Z) < 0.5
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        eZ = np.exp(Z)
        p1 = (eZ - 1.0) / Z
    if np.any(small):
        zs = Z[small]
        acc = np.zeros_like(zs)
        for j in range(17, -1, -1):  # Horner: sum_j z^j/(j+1)!, truncation < 0.5^18/18! ~ 1e-21
            acc = acc * zs + 1.0 / math.factorial(j + 1)
        p1[small] = acc
    return eZ, p1


# The quasi-static split: X = X_qs(r(t)) + X_dyn with A X_qs + B r = 0, i.e. X_qs = P r,
# P = [[0, b], [0, 0], [1/g0, -1]] (z1 = b d, x2 = 0, xi = y_d/g0 - d; g0 = static gain of y).
# Then X_dyn' = A X_dyn - P r'(t), and r' is constant on each step for piecewise-linear r:
# X_dyn(t_k + h) = e^{Ah} X_dyn(t_k) - phi1(Ah) P (r_{k+1} - r_k), exact. The outputs are
# Dqs r + C X_dyn with Dqs = (static gain)/g0 on y_d (exact statics, no cancellation).

#: relative size of the real part of a pole that floating point cannot tell from zero (|Re p| <= tol |p|)
POLE_RESOLUTION = 1e-12


def check_resolved(poles, elements: int, *, exact_stable: bool = True) -> None:
    """Refuse an FE model whose unresolved element modes would dominate the response.

    The element modes above ``s_hat = (pi E / 2)^2`` (mode numbers beyond E/2) approximate no mode
    of the beam, and their decay rates are small against ``|s_hat|``. With many elements the
    modal form of the FE model loses them to rounding: at 1024 elements the closed loop of the
    paper (exact stability degree 0.934) gets poles with Re s_hat = +4.7 at |s_hat| = 4e7, and the
    propagated response grows without bound. When the exact loop is exponentially stable
    (``exact_stable``: the paper's arm, k < 1/2 and no residual inertia), every resolved pole must decay and an
    unresolved one with Re s_hat above :data:`POLE_RESOLUTION` ``|s_hat|`` is such an artifact;
    when the loop itself is unstable, an unresolved mode that grows more than twice as fast as
    the fastest resolved one is. Either is refused with :class:`InputError` naming ``elements``.
    (With a residual hub inertia the exact loop's high modes grow: the check is left out.)
    """
    lam = np.asarray(poles, dtype=complex)
    w_res = (math.pi * elements / 2.0) ** 2
    resolved = np.abs(lam.imag) <= w_res
    top = float(np.max(lam.real[resolved])) if np.any(resolved) else -math.inf
    un = np.flatnonzero(~resolved)
    if un.size == 0:
        return
    if exact_stable:
        excess = lam.real[un] - POLE_RESOLUTION * np.abs(lam[un])
    elif top > 0:
        excess = lam.real[un] - 2.0 * top - POLE_RESOLUTION * np.abs(lam[un])
    else:
        return
    if np.any(excess > 0):
        j = un[int(np.argmax(excess))]
        raise InputError(f"elements = {elements}: the FE model's element modes above |s_hat| = {w_res:.3g} (mode "
                         f"numbers beyond E/2) are not resolved in floating point: a computed pole at |s_hat| = "
                         f"{abs(lam[j]):.3g} has Re s_hat = {lam[j].real:+.3g} while every resolved mode has Re "
                         f"s_hat <= {top:+.3g}, so the response would be wrong; use fewer elements (512 or less) or "
                         "the modal engine", "elements")


def fe_stable(poles) -> bool:
    """Every pole in Re s < 0, counting ``|Re p| <= POLE_RESOLUTION |p|`` as not resolved (not unstable)."""
    lam = np.asarray(poles, dtype=complex)
    return bool(np.all(lam.real < POLE_RESOLUTION * np.abs(lam)))


def _propagate_diag(sys, X0, tb, R, check=None):
    """Exact propagation of X_dyn in the eigenbasis of A. Returns outputs and diagnostics."""
    A, P, C, Dqs = sys["A"], sys["P"], sys["C"], sys["Dqs"]
    lam, V = sla.eig(A)
    if check is not None:
        check(lam)
    Vinv = sla.inv(V)
    cond = float(np.linalg.norm(V, 1) * np.linalg.norm(Vinv, 1))
    if not np.isfinite(cond) or cond > _COND_LIMIT:
        return None, {"eigvec_cond": cond}
    Pt = Vinv @ P
    z = Vinv @ (X0 - P @ R[0])
    CV = C @ V
    nt, n = tb.size, lam.size
    out = R @ Dqs.T
    out[0] += (CV @ z).real
    dt = np.diff(tb)
    uniq, inv = np.unique(dt, return_inverse=True)  # linspace grids have ~10 distinct (exact) steps
    table = _phi1(lam[None, :] * uniq[:, None]) if uniq.size <= max(64, dt.size // 8) else None
    chunk = max(16, int(2_000_000 // max(n, 1)))
    for s in range(0, nt - 1, chunk):
        hs = dt[s:s + chunk]
        nc = hs.size
        eZ, p1 = _phi1(lam[None, :] * hs[:, None]) if table is None else (a[inv[s:s + nc]] for a in table)
        F = -p1 * (np.diff(R[s:s + nc + 1], axis=0) @ Pt.T)
        Zs = np.empty((nc, n), dtype=complex)
        for j in range(nc):
            z = eZ[j] * z + F[j]
            Zs[j] = z
        out[s + 1:s + nc + 1] += (Zs @ CV.T).real
    resid = float(np.linalg.norm(A @ V - V * lam) / (np.linalg.norm(A) * np.linalg.norm(V)))
    return out, {"eigvec_cond": cond, "eig_residual": resid, "poles": lam}


def _propagate_expm(sys, X0, tb, R):
    """Exact propagation of X_dyn with the block exponential ``expm([[A h, -P], [0, 0]])`` per distinct step."""
    A, P, C, Dqs = sys["A"], sys["P"], sys["C"], sys["Dqs"]
    n, p = P.shape
    dt = np.diff(tb)
    cache = {}
    out = R @ Dqs.T
    x = X0 - P @ R[0]
    out[0] += C @ x
    for j, h in enumerate(dt):
        prop = cache.get(h)
        if prop is None:
            H = np.zeros((n + p, n + p))
            H[:n, :n], H[:n, n:] = A * h, -P
            F = sla.expm(H)
            prop = cache[h] = (F[:n, :n], F[:n, n:])
        x = prop[0] @ x + prop[1] @ (R[j + 1] - R[j])
        out[j + 1] += C @ x
    return out, {"steps_distinct": len(cache)}


# -- public building blocks ----------------------------------------------------------------------------------------

def _check_arm(arm):
    if not isinstance(arm, Arm):
        raise InputError(f"arm must be a flexarm.Arm, got {type(arm).__name__}")
    return arm


def fe_eigenvalues(arm: Arm, elements: int = 32, *, input: str = "u", residual_inertia: float = 0.0) -> np.ndarray:
    r"""Dimensionless FE eigenvalues :math:`\hat\omega_n^2 = (T\omega_n)^2` of the constrained link, ascending.

    For a real arm the tip body and the contact are included (:func:`tip_terms`; damping left out);
    a free tip (K = 0) has a zero eigenvalue (the rigid-body mode).

    ``input="u"`` (the control law of Eq. 19 with a perfect estimate): the link
    without hub inertia, i.e. pinned-pinned, exact :math:`\hat\omega_n = n^2\pi^2`;
    a ``residual_inertia`` dI adds dI to the hub. ``input="tau"``: the hub
    inertia I_h on the rotation, exact :math:`\hat\omega_n = \beta_n(\varepsilon)^2`
    (the poles of G_lambda_tau, Eq. 16, :func:`flexarm.force_pole_roots`).
    A negative value is an exponentially growing mode ``exp(sqrt(-z) t / T)``.
    """
    arm = _check_arm(arm)
    dI = check_finite("residual_inertia", residual_inertia)
    if input not in ("u", "tau"):
        raise InputError(f"input must be 'u' or 'tau', got {input!r}")
    model = assemble(elements, tip_terms(arm))
    delta = arm.epsilon if input == "tau" else dI / (arm.rho * arm.length**3)
    if model.tip is not None and not model.rigid and model.tip.K_hat == 0:  # a free tip: K is singular
        w2 = sla.eigh(model.K, _effective_mass(model, delta), eigvals_only=True)
        return np.sort(np.where(np.abs(w2) < 1e-9 * np.max(np.abs(w2)), 0.0, w2))
    mu, _ = _modes(model, delta)
    return np.sort(1.0 / mu)


def fe_transfer_function(arm: Arm, output: str, s_hat, *, elements: int = 32, k: float | None = None,
                         input: str = "u", residual_inertia: float = 0.0) -> np.ndarray:
    r"""FE transfer function ``output/input`` at dimensionless ``s_hat`` (physical gain units, as ExactTF).

    ``(K + s_hat^2 M_eff) q = e`` per unit input; outputs from the constraint
    reactions (``lambda``, ``shear`` = EI v_xxx(0), ``y``), the hub rotation
    (``theta``) and, for input u, ``tau = I_h_hat s^2 theta + u``. Input
    ``"tau"`` puts the hub inertia I_h on the rotation (compare with
    :func:`flexarm.G_lambda_tau`); input ``"u"`` puts only the residual
    inertia there. Compare with :func:`flexarm.transfer_function`.
    """
    arm = _check_arm(arm)
    dI = check_finite("residual_inertia", residual_inertia)
    allowed = {"u": ("y", "lambda", "shear", "theta", "tau", "tip_shear", "tip_deflection", "y_tip"),
               "tau": ("y", "lambda", "shear", "theta", "tip_shear", "tip_deflection", "y_tip")}
    if input not in allowed:
        raise InputError(f"input must be 'u' or 'tau', got {input!r}")
    if output not in allowed[input]:
        raise InputError(f"output must be one of {', '.join(allowed[input])} for input {input!r}, got {output!r}")
    if output in ("y", "y_tip"):
        if k is None:
            raise InputError(f"output {output!r} needs the output weight k (a finite real number < 1)")
        k = check_k(k)
    model = assemble(elements, tip_terms(arm))
    if output in ("tip_shear", "tip_deflection", "y_tip") and model.tip is None:
        model = assemble(elements, TipTerms())
    scale = arm.rho * arm.length**3
    delta = arm.epsilon if input == "tau" else dI / scale
    eps_hat = arm.epsilon - dI / scale
    forms = _outputs(model, k=0.0 if k is None else k, eps_hat=eps_hat, delta=delta)
    if output == "tip_deflection" and output not in forms:  # a rigid surface: w(l) = 0
        return np.zeros(np.shape(s_hat), dtype=complex)
    cq, ca, cv, cu = forms[output]
    if input == "tau":
        cu = 0.0
    s = np.asarray(s_hat, dtype=complex)
    M, K, Cm = _effective_mass(model, delta), model.K, model.C
    flat = s.ravel()
    val = np.empty(flat.size, dtype=complex)
    for i, si in enumerate(flat):
        q = np.linalg.solve(K + si * si * M + si * Cm, model.e)
        val[i] = cq @ q + si * si * (ca @ q) + si * (cv @ q) + cu
    l, EI = arm.length, arm.EI
    factor = {"y": 1 / l, "lambda": 1 / l, "shear": 1 / l, "theta": l / EI, "tau": 1.0, "tip_shear": 1 / l,
              "y_tip": 1 / l, "tip_deflection": l * l / EI}[output]
    return (val * factor).reshape(s.shape)


def fe_closed_loop_poles(arm: Arm, k: float, ki: float, elements: int = 32, *,
                         residual_inertia: float = 0.0) -> np.ndarray:
    r"""Dimensionless closed-loop poles ``s_hat = T s`` of the FE model with the integral controller (Eq. 28).

    The exact ones solve :math:`\hat s + k_I l G_{yu}(\hat s) = 0`; the FE model
    has ``4E + 1`` of them (one pair per FE mode plus the real integrator pole),
    sorted by ``|Im|``. With a residual inertia ``dI`` the plant is
    ``y/u = (beta/l) N/D_delta``, ``D_delta = 2S - delta beta^3 R``, ``delta = dI/(rho l^3)``.
    """
    arm = _check_arm(arm)
    k = check_k(k)
    ki = check_positive("ki", ki)
    dI = check_finite("residual_inertia", residual_inertia)
    scale = arm.rho * arm.length**3
    model = assemble(elements, tip_terms(arm))
    _check_contact(model)
    build = closed_loop_first_order if model.damped else closed_loop_matrices
    sys = build(model, k, ki, dI / scale, arm.epsilon - dI / scale)
    lam = np.linalg.eigvals(sys["A"])
    return lam[np.lexsort((lam.real, np.abs(lam.imag)))]


def _check_contact(model: FEModel) -> None:
    if model.tip is not None and not model.rigid and model.tip.K_hat == 0:
        raise InputError("contact_stiffness must be > 0 for the force loop (the tip is free without a contact spring)")


# -- simulation ---------------------------------------------------------------------------------------------------

def _check_samples(name, values, nt):
    a = np.asarray(values, dtype=float) if values is not None else None
    if a is None:
        return np.zeros(nt)
    if a.ndim == 0:
        a = np.full(nt, float(a))
    if a.shape != (nt,):
        raise InputError(f"{name} must have one sample per time point ({nt}), got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be finite, got a non-finite sample at index {int(np.argmin(np.isfinite(a)))}")
    return a


def _check_times(t):
    try:
        t = np.asarray(t, dtype=float)
    except (TypeError, ValueError):
        raise InputError("t must be a 1-D array of times [s]") from None
    if t.ndim != 1 or t.size < 2:
        raise InputError(f"t must be a 1-D array of at least 2 times [s], got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise InputError("t must be finite")
    if t[0] != 0.0:
        raise InputError(f"t must start at 0, got t[0] = {t[0]!r}")
    if np.any(np.diff(t) <= 0):
        i = int(np.argmax(np.diff(t) <= 0))
        raise InputError(f"t must be strictly increasing, got t[{i}] = {t[i]!r} >= t[{i + 1}] = {t[i + 1]!r}")
    return t


def simulate_fem(arm: Arm, k: float, ki: float, t, y_d, *, elements: int = 32, steady_lambda: float | None = None,
                 delta_theta: float = 0.0, disturbance=None, residual_inertia: float = 0.0, x=None,
                 estimate_error: bool = True, propagator: str = "auto") -> dict:
    r"""Closed-loop time response of the FE model under the integral controller (Eqs. 1-5, 18, 19, 28).

    Parameters
    ----------
    arm : Arm
    k : float
        Output weight of Eq. (18), k < 1.
    ki : float
        Integral gain k_I > 0 of Eq. (28): ``u = (k_I l/T) int (y_d - y) dt``.
    t : array_like
        Output times [s], strictly increasing, ``t[0] = 0``.
    y_d : array_like
        Reference contact force [N] at ``t``, linear between samples.
    elements : int
        Number of equal cubic Hermite elements (1..MAX_ELEMENTS).
    steady_lambda : float, optional
        Start from the closed-loop steady state with this contact force [N]:
        the static FE shape for root moment ``u = lambda l``, zero velocities
        and integrator state ``lambda l - d(0)``. Default: rest.
    delta_theta : float
        Add ``delta_theta * phi(x)``, ``phi = x - 3x^2/(2l) + x^3/(2l^2)``, to
        the initial ``w(x, 0)`` (Fig. 6), velocities zero, integrator unchanged.
    disturbance : array_like, optional
        Samples of an input disturbance d(t) [N m] added to u at the plant input.
    residual_inertia : float
        ``dI = I_h - I_h_hat`` [kg m^2], the hub inertia the control law fails
        to cancel (either sign; dI < 0 makes the plant unstable).
    x : array_like, optional
        Positions [m] in [0, l] for the deflection v(x, t).
    estimate_error : bool
        Also run on ``elements // 2`` and ``elements // 4`` elements and report
        the change, the observed order and the estimated error in ``info``.
    propagator : {"auto", "diag", "expm"}
        ``auto``: eigen-decomposition, or a block ``expm`` per distinct step if
        the eigenvectors are ill-conditioned. Both are exact for piecewise-linear inputs.

    Returns
    -------
    dict
        ``t, lambda, y, y_d, u, tau, shear, theta, theta_dot, vxx0`` (shape
        (nt,), SI units; ``u`` is the plant input (controller output plus d),
        ``shear = EI v_xxx(0)``, ``vxx0 = v_xx(0) = (u - dI theta_ddot)/EI``,
        ``tau = I_h_hat theta_ddot + u``), ``v`` (nt, nx) when ``x`` is given,
        and ``info``.
    """
    arm = _check_arm(arm)
    k = check_k(k)
    ki = check_positive("ki", ki)
    E = check_count("elements", elements, maximum=MAX_ELEMENTS)
    t = _check_times(t)
    nt = t.size
    yd = _check_samples("y_d", y_d, nt)
    d = _check_samples("disturbance", disturbance, nt)
    lam_ss = None if steady_lambda is None else check_finite("steady_lambda", steady_lambda)
    dth = check_finite("delta_theta", delta_theta)
    dI = check_finite("residual_inertia", residual_inertia)
    if propagator not in ("auto", "diag", "expm"):
        raise InputError(f"propagator must be 'auto', 'diag' or 'expm', got {propagator!r}")
    l = arm.length
    xb = None
    if x is not None:
        xa = np.atleast_1d(np.asarray(x, dtype=float))
        if xa.ndim != 1 or not np.all(np.isfinite(xa)) or np.any(xa < 0) or np.any(xa > l):
            raise InputError(f"x must be positions in [0, l] = [0, {l:g}] m, got {x!r}")
        xb = xa / l

    res = _run(arm, k, ki, t, yd, d, E, lam_ss, dth, dI, xb, propagator)
    info = res["info"]
    if estimate_error and E >= 2:
        info["error_estimate"] = _error_estimate(res, arm, k, ki, t, yd, d, E, lam_ss, dth, dI, propagator)
    return res


_ESTIMATE_KEYS = ("lambda", "y", "u", "tau", "shear", "theta", "vxx0")


def _error_estimate(res, arm, k, ki, t, yd, d, E, lam_ss, dth, dI, propagator):
    """Change when the mesh is halved, observed order from a third (E/4) mesh, Richardson-type estimate."""
    mid = _run(arm, k, ki, t, yd, d, E // 2, lam_ss, dth, dI, None, propagator)
    d1 = {key: float(np.max(np.abs(res[key] - mid[key]))) for key in _ESTIMATE_KEYS}
    out = {"compared_with_elements": E // 2, "max_change": d1, "observed_order": None, "estimated_error": None}
    if E >= 4:
        low = _run(arm, k, ki, t, yd, d, E // 4, lam_ss, dth, dI, None, propagator)
        r = E / (E // 2)
        order, est = {}, {}
        for key in _ESTIMATE_KEYS:
            d2 = float(np.max(np.abs(mid[key] - low[key])))
            p = math.log(d2 / d1[key]) / math.log(r) if d1[key] > 0 and d2 > 0 else None
            order[key] = p
            est[key] = d1[key] / (r**p - 1) if p is not None and p >= 0.5 else None  # None: not converging
        out.update(observed_order=order, estimated_error=est, third_mesh_elements=E // 4)
    out["note"] = ("max over t of the change when the mesh is halved; estimated_error = change / (2^p - 1) with the "
                   "order p observed on E/4, E/2, E (None where the output does not converge, e.g. initial states "
                   "incompatible with u = -EI w_xx(0); see docs/fem.md)")
    return out


def _run(arm, k, ki, t, yd, d, E, lam_ss, dth, dI, xb, propagator):
    """One validated FE simulation (see :func:`simulate_fem`)."""
    l, EI, T = arm.length, arm.EI, arm.T
    model = assemble(E, tip_terms(arm))
    _check_contact(model)
    scale = arm.rho * l**3
    delta, eps_hat = dI / scale, arm.epsilon - dI / scale
    extra = {"v": _deflection_outputs(model, xb)} if xb is not None else None
    first_order = model.damped
    sys = (closed_loop_first_order if first_order else closed_loop_matrices)(model, k, ki, delta, eps_hat, extra)

    # initial state: nodal vector q0, zero velocities, integrator xi0 (dimensionless)
    uf, ff = EI / l, EI / l**2  # moment and force units
    q0 = np.zeros(model.free.size)
    xi0 = 0.0
    if lam_ss is not None:
        u_ss = lam_ss * l / uf
        q0 = np.linalg.solve(model.K, model.e * u_ss)
        xi0 = u_ss - d[0] / uf
    if dth != 0.0:
        q0 = q0 + dth * model.nodal(lambda s: s - 1.5 * s**2 + 0.5 * s**3, lambda s: 1 - 3 * s + 1.5 * s**2)
    if first_order:
        X0 = np.concatenate([q0, np.zeros(q0.size), [xi0]])
    else:
        X0 = np.concatenate([sys["Phi"].T @ (model.K @ q0) - sys["b"] * xi0, np.zeros(q0.size), [xi0]])
    R = np.column_stack([yd / ff, d / uf])
    tb = t / T

    out, diag = (None, {})

    # the paper's loop is exponentially stable for k < 1/2; a real arm's may not be (its passive set of k is
    # smaller, its contact mode can grow: docs/real-arms.md), so only a growth faster than every resolved mode's
    # marks an unresolved element mode there
    exact_stable = dI == 0.0 and k < 0.5 and arm.uses_paper_model

    def check(lam):
        check_resolved(lam, E, exact_stable=exact_stable)

    if propagator in ("auto", "diag"):
        out, diag = _propagate_diag(sys, X0, tb, R, check=check)
        if out is None and propagator == "diag":
            raise RuntimeError(f"closed-loop eigenvectors ill-conditioned (cond {diag['eigvec_cond']:.3g}); "
                               "use propagator='expm' or change elements")
    method = "diag"
    if out is None:
        check(np.linalg.eigvals(sys["A"]))
        out, d2 = _propagate_expm(sys, X0, tb, R)
        diag.update(d2)
        method = "expm"
    col = {name: out[:, i] for i, name in enumerate(sys["names"]) if not isinstance(name, tuple)}
    res = {
        "t": t,
        "lambda": col["lambda"] * ff,
        "y": col["y"] * ff,
        "y_d": yd.copy(),
        "u": col["u"] * uf,
        "tau": col["tau"] * uf,
        "shear": col["shear"] * ff,
        "theta": col["theta"],
        "theta_dot": col["theta_dot"] / T,
        "vxx0": col["moment"] / l,
    }
    if "tip_shear" in col:
        res["tip_shear"] = col["tip_shear"] * ff
    if "tip_deflection" in col:
        res["tip_deflection"] = col["tip_deflection"] * l
    if xb is not None:
        iv = [i for i, name in enumerate(sys["names"]) if isinstance(name, tuple)]
        res["v"] = out[:, iv] * l
    poles = np.linalg.eigvals(sys["A"]) if "poles" not in diag else diag["poles"]
    info = {
        "engine": "fem",
        "elements": E,
        "dofs": int(model.free.size),
        "states": int(sys["A"].shape[0]),
        "dt": float(np.max(np.diff(t))),
        "dt_min": float(np.min(np.diff(t))),
        "method": ("cubic Hermite FE (consistent mass), constraint reactions from the eliminated rows; closed loop "
                   f"propagated exactly for piecewise-linear y_d, d ({'eigenbasis' if method == 'diag' else 'expm'})"),
        "propagator": method,
        "eigvec_cond": diag.get("eigvec_cond"),
        "eig_residual": diag.get("eig_residual"),
        "max_real_pole": float(np.max(poles.real) / T),
        "stable": fe_stable(poles),
        "pole_resolution": POLE_RESOLUTION,
        "spatial_order": SPATIAL_ORDER,
        "error_estimate": None,
    }
    res["info"] = info
    return res
