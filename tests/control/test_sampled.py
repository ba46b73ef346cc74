"""The exact sampled-data loop (flexarm.control.sampled) against an independent construction and the continuous loop.

The independent check builds the N-mode continuous model in another realisation (controllable canonical form per
mode, ``x'' + a x' + b x = u``, ``eta = b x + a x'``), discretises it with scipy's matrix exponential of an augmented
matrix (Van Loan: the held input and the integral of y as states) and closes the digital loop on it. Nothing but
the modal residues is shared with the module under test.
"""

import numpy as np
import pytest
import scipy.linalg as sl

from flexarm import PAPER_ARM
from flexarm.control.robust import RobustPlant, robust_stability_degree
from flexarm.control.sampled import (
    DiscretePlant,
    _controller,
    _loop_matrix,
    design_ki_sampled,
    lowest_stable_rate,
    sampled_poles,
)
from flexarm.model.sampling import SampleHold
from flexarm.validation import InputError

K, KI = 0.4, 7.533
INTEG = {"backward": (1.0, 0.0), "forward": (0.0, 1.0), "tustin": (0.5, 0.5)}


def _independent_loop(N, rate, sampler="average", integrator="backward", delay=0.0, damping=0.0, k=K, ki=KI,
                      arm=PAPER_ARM):
    """One-period map of the N-mode digital loop from scipy.linalg.expm (state: x, u_held, pending, u_c, e, ybar)."""
    l, T = arm.length, arm.T
    m = np.arange(1, N + 1)
    omega = (m * np.pi) ** 2
    A = (2 / l) * (1 - k + k * (-1.0) ** m)
    G0 = 1 / l
    c_hat = 2 * damping / np.pi**2
    a, b = c_hat * omega**2, omega**2
    n = 2 * N
    F = np.zeros((n + 2, n + 2))            # (x, u, Y): x' = F x + B u, u' = 0, Y' = C x + D u
    for i in range(N):
        F[2 * i, 2 * i + 1] = 1
        F[2 * i + 1, 2 * i] = -b[i]
        F[2 * i + 1, 2 * i + 1] = -a[i]
        F[2 * i + 1, n] = 1
        F[n + 1, 2 * i] = -A[i] * b[i]
        F[n + 1, 2 * i + 1] = -A[i] * a[i]
    F[n + 1, n] = G0 + A.sum()
    tau = 1 / (rate * T)
    x = delay * rate
    q = int(np.floor(x + 1e-12))
    f = x - q if x - q > 1e-12 else 0.0
    E1, E2, E = sl.expm(F * f * tau), sl.expm(F * (1 - f) * tau), sl.expm(F * tau)
    cb, cf = INTEG[integrator]
    kappa = ki * l * tau
    dim = n + 1 + q + 3                      # x, u_held, pending (q), u_c, e_prev, ybar

    def step(s):
        xs, u_h = s[:n], s[n]
        pend = list(s[n + 1:n + 1 + q])
        u_c, e_prev, ybar = s[n + 1 + q:]
        if sampler == "point":
            y = F[n + 1, :n] @ xs + F[n + 1, n] * u_h
        else:
            y = ybar
        e = -y
        u_c = u_c + kappa * (cb * e + cf * e_prev)
        pend.append(u_c)
        u_new = pend.pop(0)
        w = np.concatenate([xs, [u_h, 0.0]])
        if f == 0:
            w[n] = u_new
            w = E @ w
        else:
            w = E1 @ w
            w[n] = u_new
            w = E2 @ w
        return np.concatenate([w[:n], [w[n]], pend, [u_c, e, w[n + 1] / tau]])

    M = np.empty((dim, dim))
    for j in range(dim):
        s = np.zeros(dim)
        s[j] = 1.0
        M[:, j] = step(s)
    return M


def _rho(M):
    return float(np.max(np.abs(np.linalg.eigvals(M))))


def _spectrum(M, floor=1e-6):
    ev = np.linalg.eigvals(M)
    ev = ev[np.abs(ev) > floor]
    return ev[np.lexsort((ev.imag, ev.real))]


@pytest.mark.parametrize("sampler, integrator, delay, damping", [
    ("average", "backward", 0.0, 1e-3),
    ("point", "backward", 0.0, 1e-3),
    ("average", "forward", 3.7e-4, 1e-3),
    ("point", "tustin", 2.3e-3, 1e-2),
    ("average", "tustin", 1e-3, 0.0),
])
def test_truncated_loop_equals_independent_expm_construction(sampler, integrator, delay, damping):
    N, rate = 10, 1000.0
    hold = SampleHold(rate, sampler, delay)
    plant = DiscretePlant(K, hold, damping) if not (sampler == "point" and damping == 0) else None
    cb, cf, kappa = _controller(integrator, plant, KI)
    mine = _spectrum(_loop_matrix(plant, N, cb, cf, kappa))
    ref = _spectrum(_independent_loop(N, rate, sampler, integrator, delay, damping))
    assert mine.size == ref.size
    # match each eigenvalue to its nearest
    d = np.abs(mine[:, None] - ref[None, :]).min(axis=1)
    assert np.max(d) < 1e-9, np.max(d)


def test_exact_spectral_radius_is_the_limit_of_truncations():
    # damped: the N-mode truncations' spectral radius converges to the exact one (every mode) as N grows
    hold = SampleHold(2000.0, "average")
    exact = sampled_poles(K, KI, hold, damping=1e-4)
    assert exact.certified and exact.stable
    errs = [abs(_rho(_independent_loop(N, 2000.0, damping=1e-4)) - exact.spectral_radius) for N in (2, 8, 32, 48)]
    assert errs[0] > errs[1] > errs[2] > errs[3]
    assert errs[0] > 1e-5 and errs[3] < 1e-12
    # and its count is certified on the unit circle and just inside the spectral radius
    for c in exact.count.values():
        assert c["rouche"] and c["counted"] == c["found"]


def test_undamped_average_sampler_is_unstable_and_truncations_agree():
    hold = SampleHold(1000.0, "average")
    res = sampled_poles(K, KI, hold)
    assert not res.stable and not res.certified and res.spectral_radius > 1.009
    # the low unstable modes are those near and above the Nyquist frequency (mode 7.4 at 1 kHz)
    labels = [u["label"] for u in res.unstable[:4]]
    assert all(lab.startswith("mode") and int(lab.split()[1]) >= 8 for lab in labels)
    # truncations (independent construction) show the same spectral radius, converging in N
    r = [_rho(_independent_loop(N, 1000.0)) for N in (32, 64)]
    assert all(x > 1.009 for x in r)
    assert abs(r[1] - res.spectral_radius) < 2e-4
    # the first-order estimate finds infinitely many (here: hundreds) unstable modes beyond the matrix
    assert res.high_mode_estimate["unstable_modes"] > 100


def test_undamped_point_sampling_diverges_with_the_modes():
    # not defined for the exact plant: the truncations' spectral radius keeps changing with N
    r = [_rho(_independent_loop(N, 1000.0, sampler="point")) for N in (32, 64, 128)]
    assert max(r) - min(r) > 0.1
    with pytest.raises(InputError, match="point sampling of the undamped arm is not defined"):
        sampled_poles(K, KI, SampleHold(1000.0, "point"))


def test_high_rate_recovers_the_continuous_damped_loop():
    cont = robust_stability_degree(RobustPlant(K, PAPER_ARM, damping=1e-4), KI).value
    err = []
    for rate in (2e3, 1e4, 5e4):
        r = sampled_poles(K, KI, SampleHold(rate, "point"), damping=1e-4)
        assert r.stable and r.certified
        err.append(abs(r.stability_degree - cont))
    assert err[0] > err[1] > err[2]
    assert err[2] / cont < 2e-3
    # the error is about first order in the period (the hold is a delay of order h): ratio 5 per factor 5
    assert 3.0 < err[1] / err[2] < 9.0


def test_high_mode_first_order_estimate_matches_a_polished_pole():
    # undamped, average sampler: a mode beyond the matrix, Newton on the full chi from its first-order estimate
    from flexarm.control.sampled import _high_mode_estimate, _newton

    hold = SampleHold(1000.0, "average")
    plant = DiscretePlant(K, hold)
    cb, cf, kappa = _controller("backward", plant, KI)
    est = _high_mode_estimate(plant, 40, cb, cf, kappa, 60)
    n = est["at_mode"] - 1
    co = plant.coefficients(0, n + 1)
    z0 = co["E"][n, 0]
    zi, ok = _newton(plant, np.array([z0]), np.array([n]), 4000, cb, cf, kappa)
    assert ok[0]
    assert abs(abs(zi[0]) - est["largest_modulus"]) < 0.1 * abs(est["largest_modulus"] - 1) + 1e-7


def test_lowest_stable_rate_point_sampler_and_its_certificate():
    res = lowest_stable_rate(K, KI, sampler="point", damping=1e-3, rate_range=(50.0, 2000.0), per_decade=8)
    assert res.rate is not None and 100 < res.rate < 250
    assert res.certificate["above"]["spectral_radius"] < 1 < res.certificate["below"]["spectral_radius"]
    assert res.certificate["above"]["certified"]
    # undamped: no stable rate
    none = lowest_stable_rate(K, KI, damping=0.0)
    assert none.rate is None and "unstable at every rate" in none.note


def test_design_ki_sampled_is_a_local_optimum():
    hold = SampleHold(500.0, "point")
    d = design_ki_sampled(K, hold, damping=1e-3, ki_range=(1.0, 30.0), n_scan=15)
    assert d.ki is not None
    sd = [sampled_poles(K, x, hold, damping=1e-3, certify=False).stability_degree for x in (0.98 * d.ki, 1.02 * d.ki)]
    assert d.stability_degree >= max(sd)


def test_bad_input():
    hold = SampleHold(1000.0)
    with pytest.raises(InputError, match="k_I must be > 0"):
        sampled_poles(K, -1.0, hold)
    with pytest.raises(InputError, match="integrator must be one of"):
        sampled_poles(K, KI, hold, integrator="euler")
    with pytest.raises(InputError, match=r"damping \(zeta_1\) must be <= 0.05"):
        sampled_poles(K, KI, hold, damping=0.1)
    with pytest.raises(InputError, match=r"damping \(zeta_1\) must be >= 0"):
        sampled_poles(K, KI, hold, damping=-1e-3)
    with pytest.raises(InputError, match="rate_range"):
        lowest_stable_rate(K, KI, damping=1e-3, rate_range=(100.0, 10.0))


def test_sampled_loop_with_delay_tends_to_the_continuous_delayed_loop():
    # a 1 ms computation delay at high rates: the discrete stability degree approaches the continuous loop with the
    # same delay and damping (flexarm.control.robust)
    cont = robust_stability_degree(RobustPlant(K, PAPER_ARM, delay=1e-3, damping=1e-3), KI).value
    err = [abs(sampled_poles(K, KI, SampleHold(r, "point", 1e-3), damping=1e-3).stability_degree - cont)
           for r in (4e3, 2e4)]
    assert err[1] < err[0] and err[1] < 0.05 * abs(cont)
