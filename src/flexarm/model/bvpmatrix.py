r"""The general arm's 4 x 4 boundary system solved as a linear system: the independent check, and shapes.

The same boundary-value problem as :mod:`flexarm.model.bvp` (``W'''' = z W``, ``z = -s_hat^2/kappa``,
two root and two tip conditions; ``docs/real-arms.md``), but solved numerically, without the
closed-form reduction: the four boundary conditions are applied to a basis of the solution space
and the 4 x 4 linear system is solved point by point (batched LAPACK).

* For ``|beta| > 2`` the basis is ``e^{-a x}``, ``e^{-a(1-x)}``, ``e^{-b x}``, ``e^{-b(1-x)}``
  with ``a = +-beta``, ``b = +-i beta`` chosen with ``Re a, Re b >= 0``: each function decays away
  from one end, so every entry of the system is bounded by ``|beta|^3`` for any complex beta and
  nothing overflows (the growth ``e^{|Re beta| + |Im beta|}`` of the classical basis never appears).
* For ``|beta| <= 2`` the Krylov functions ``K_j`` (``K_j^{(i)}(0) = delta_ij``, power series in
  z), with the root state ``(W, W', W'', W''')(0)`` as unknowns.

Each row is divided by its largest entry. The solution gives every output, and the deflection
``w(x)`` at interior points (:func:`deflection`). It shares nothing with the closed forms except the
boundary conditions, so agreement of the two (``tests/model/test_bvp.py``: 1e-12 relative at
well-conditioned points) checks the reduction.
"""

from __future__ import annotations

from math import factorial

import numpy as np

from ..validation import InputError
from .arm import Arm
from .bvp import arm_coefficients

__all__ = ["deflection", "solve_outputs"]

_NK = 24  # Krylov series terms (|z| <= 16: the last is below 1e-40 relative)


def _rows(coef, s):
    """Boundary rows as derivative-order coefficient vectors: (near rows at x=0, far rows at x=1) per input."""
    s = np.asarray(s, dtype=complex)
    kap = 1.0 + coef.c_hat * s
    s2 = s * s
    Y = coef.mu_J * s2
    zero = np.zeros_like(s)
    one = np.ones_like(s)
    r_w0 = np.stack([one, zero, zero, zero], -1)
    r_mom0 = np.stack([zero, zero, kap, zero], -1)  # kappa W''(0) = -u
    r_hub = np.stack([zero, coef.eps * s2, -kap, zero], -1)  # eps s^2 W'(0) - kappa W''(0) = tau
    r_mom1 = np.stack([zero, Y, kap, zero], -1)
    if coef.rigid:
        r_sh1 = np.stack([one, zero, zero, zero], -1)
    else:
        Z = coef.mu_M * s2 + coef.K_hat + coef.c_c * s
        r_sh1 = np.stack([-Z, zero, zero, kap], -1)
    return r_w0, r_mom0, r_hub, r_mom1, r_sh1, kap


def _exp_basis(beta, x):
    """Derivatives 0..3 of the four decaying exponentials at points x: shape (..., 4 orders, 4 functions)."""
    a = np.where(beta.real >= 0, beta, -beta)
    ib = 1j * beta
    b = np.where(ib.real >= 0, ib, -ib)
    n = np.arange(4)
    a_, b_ = a[..., None], b[..., None]
    x = np.asarray(x, dtype=float)
    e1 = np.exp(-a * x)[..., None]
    e2 = np.exp(-a * (1.0 - x))[..., None]
    e3 = np.exp(-b * x)[..., None]
    e4 = np.exp(-b * (1.0 - x))[..., None]
    cols = [(-a_) ** n * e1, a_**n * e2, (-b_) ** n * e3, b_**n * e4]
    return np.stack(cols, axis=-1)


def _krylov_basis(z, x):
    """Derivatives 0..3 of the Krylov functions K_1..K_4 at x: shape (..., 4 orders, 4 functions)."""
    z = np.asarray(z, dtype=complex)
    x = float(x)
    out = np.zeros(z.shape + (4, 4), dtype=complex)
    for j in range(4):  # K_{j+1}(x) = sum_n z^n x^(4n+j)/(4n+j)!
        for m in range(4):  # m-th derivative: sum_n z^n x^(4n+j-m)/(4n+j-m)!, terms with 4n+j-m >= 0
            acc = np.zeros(z.shape, dtype=complex)
            for nn in range(_NK - 1, -1, -1):
                p = 4 * nn + j - m
                term = x**p / factorial(p) if p >= 0 else 0.0
                acc = acc * z + term
            out[..., m, j] = acc
    return out


def _solve(arm: Arm, shat, input: str):
    coef = arm_coefficients(arm)
    s = np.atleast_1d(np.asarray(shat, dtype=complex)).ravel()
    kap = 1.0 + coef.c_hat * s
    z = -s * s / kap
    beta = np.sqrt(-1j * s / np.sqrt(kap)) if coef.c_hat else np.sqrt(-1j * s)
    r_w0, r_mom0, r_hub, r_mom1, r_sh1, _ = _rows(coef, s)
    force = r_mom0 if input == "u" else r_hub
    rhs = np.zeros((s.size, 4), dtype=complex)
    rhs[:, 1] = -1.0 if input == "u" else 1.0  # u_hat = 1 (kappa W''(0) = -1) or tau_hat = 1
    small = np.abs(beta) <= 2.0
    bases = {}
    B0 = np.empty((s.size, 4, 4), dtype=complex)
    B1 = np.empty((s.size, 4, 4), dtype=complex)
    if np.any(~small):
        B0[~small] = _exp_basis(beta[~small], 0.0)
        B1[~small] = _exp_basis(beta[~small], 1.0)
    if np.any(small):
        B0[small] = _krylov_basis(z[small], 0.0)
        B1[small] = _krylov_basis(z[small], 1.0)
    bases.update(small=small, beta=beta, z=z)
    A = np.stack([np.einsum("pn,pnj->pj", r_w0, B0), np.einsum("pn,pnj->pj", force, B0),
                  np.einsum("pn,pnj->pj", r_mom1, B1), np.einsum("pn,pnj->pj", r_sh1, B1)], axis=1)
    sc = np.max(np.abs(A), axis=2)
    A = A / sc[..., None]
    rhs = rhs / sc
    c = np.linalg.solve(A, rhs[..., None])[..., 0]
    return coef, s, kap, c, B0, B1, bases


def solve_outputs(arm: Arm, shat, *, input: str = "u", k: float | None = None) -> dict:
    """Every output per unit input at ``s_hat`` from the 4 x 4 system (physical gain units, as ExactTF).

    Returns ``{"y" (if k given), "lambda", "shear", "theta", "tau" (input u), "u" (input tau),
    "tip_shear", "tip_deflection", "y_tip" (if k)}``, each of the shape of ``shat``.
    """
    if input not in ("u", "tau"):
        raise InputError(f"input must be 'u' or 'tau', got {input!r}")
    shape = np.shape(shat)
    coef, s, kap, c, B0, B1, _ = _solve(arm, shat, input)
    X0 = np.einsum("pnj,pj->pn", B0, c)  # (W, W', W'', W''') at x = 0
    X1 = np.einsum("pnj,pj->pn", B1, c)  # at x = 1
    l, EI = arm.length, arm.EI
    W1, W3_1 = X1[:, 0], X1[:, 3]
    if coef.rigid:
        lam = kap * W3_1
    else:
        lam = (coef.K_hat + coef.c_c * s) * W1
    shear = -kap * X0[:, 3]
    tip_shear = kap * W3_1
    out = {"lambda": lam / l, "shear": shear / l, "theta": X0[:, 1] * l / EI, "tip_shear": tip_shear / l,
           "tip_deflection": W1 * l * l / EI}
    if input == "u":
        out["tau"] = 1.0 + coef.eps * s * s * X0[:, 1]
    else:
        out["u"] = -kap * X0[:, 2]
    if k is not None:
        out["y"] = (k * lam + (k - 1.0) * shear) / l
        out["y_tip"] = (k * tip_shear + (k - 1.0) * shear) / l
    return {key: v.reshape(shape) for key, v in out.items()}


def deflection(arm: Arm, shat, x, *, input: str = "u") -> np.ndarray:
    """``w(x, s_hat)`` per unit input [m/(N m)] at positions ``x`` [m]; shape ``shat.shape + x.shape``.

    For ``|beta| <= 2`` the Krylov series, else the decaying exponentials (as :func:`solve_outputs`).
    """
    xs = np.atleast_1d(np.asarray(x, dtype=float))
    if not np.all(np.isfinite(xs)) or np.any(xs < 0) or np.any(xs > arm.length):
        raise InputError(f"x must lie in [0, l] = [0, {arm.length:g}] m, got {x!r}")
    shape = np.shape(shat)
    coef, s, kap, c, B0, B1, bases = _solve(arm, shat, input)
    out = np.empty((s.size, xs.size), dtype=complex)
    small, beta, z = bases["small"], bases["beta"], bases["z"]
    for i, xv in enumerate(xs / arm.length):
        B = np.empty((s.size, 4, 4), dtype=complex)
        if np.any(~small):
            B[~small] = _exp_basis(beta[~small], xv)
        if np.any(small):
            B[small] = _krylov_basis(z[small], xv)
        out[:, i] = np.einsum("pj,pj->p", B[:, 0, :], c)
    return (out * arm.length**2 / arm.EI).reshape(shape + xs.shape)
