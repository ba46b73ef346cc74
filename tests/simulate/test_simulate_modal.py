"""The modal engine: closed-loop roots, exact propagation, Fig. 5 / Fig. 6, static limits, energy."""

import math

import mpmath as mp
import numpy as np
import pytest
import scipy.linalg as sla
from hypothesis import given, settings
from hypothesis import strategies as st

from flexarm import PAPER_ARM, Arm, G_lambda_u, G_yu, InputError, paper, static_solution
from flexarm.simulate import samples, simulate
from flexarm.simulate.engine import InitialModal, closed_loop_response
from flexarm.simulate.initial import modal_initial
from flexarm.simulate.modal import modal_plant
from flexarm.simulate.reference import exponential, expression
from flexarm.simulate.scenarios import fig5, fig6
from flexarm.simulate.secular import _closed_matrix, closed_loop_modes, secular

K, KI = paper.K_SIM, paper.K_I


# ------------------------------------------------------------------------------------------------ roots
@pytest.mark.parametrize("k, ki, N", [(0.4, 7.533, 60), (-3.0, 2.0, 40), (0.45, 80.0, 50), (0.2, 0.01, 30),
                                      (0.9, 7.533, 40), (-10.0, 300.0, 40)])
def test_roots_match_eigenvalues_and_identities(k, ki, N):
    m = np.arange(1, N + 1)
    kb = ki * 2 * (1 - k + k * (-1.0) ** m)
    cl = closed_loop_modes(m, kb, ki)
    ev = np.linalg.eigvals(_closed_matrix(m, kb, ki))
    ev = ev[ev.imag >= -1e-9 * np.abs(ev)]
    got = cl.p
    assert got.size == ev.size
    dist = np.abs(ev[:, None] - got[None, :])
    # each eigenvalue has a root next to it and vice versa (eig itself is the less accurate of the two)
    assert np.max(dist.min(axis=1) / np.abs(ev)) < 1e-9 and np.max(dist.min(axis=0) / np.abs(got)) < 1e-9
    assert cl.checks["trace_residual"] < 1e-12 and cl.checks["inverse_sum_residual"] < 1e-10
    F, dF = secular(cl.p, m, kb, ki)
    assert np.max(np.abs(cl.rho * dF - 1)) < 1e-7  # naive evaluation of F' for the check


def test_roots_full_precision_against_mpmath():
    N, k, ki = 200, 0.4, 7.533
    m = np.arange(1, N + 1)
    b = 2 * (1 - k + k * (-1.0) ** m)
    cl = closed_loop_modes(m, ki * b, ki)
    mp.mp.dps = 40
    pi2 = mp.pi**2

    def F(s):
        return s + ki + mp.fsum(mp.mpf(ki * b[j]) * s**2 / (s**2 + (int(m[j]) ** 2 * pi2) ** 2) for j in range(N))

    for j in (1, 2, 100, cl.p.size - 1):
        s = mp.findroot(F, mp.mpc(cl.p[j].real, cl.p[j].imag))
        delta = s - 1j * int(m[cl.near[j]]) ** 2 * pi2
        assert abs(complex(delta) - cl.delta[j]) <= 1e-14 * abs(cl.delta[j])


def test_roots_large_N_high_modes_asymptotics():
    N, k, ki = 2000, 0.4, 7.533
    m = np.arange(1, N + 1)
    b = 2 * (1 - k + k * (-1.0) ** m)
    cl = closed_loop_modes(m, ki * b, ki)
    assert int(np.sum(cl.weight)) == 2 * N + 1
    hi = cl.near >= N - 10
    # decay rates of the high modes -> k_I b_m / 2 (bounded, not growing): exponential stability
    assert np.allclose(-cl.p.real[hi], ki * b[cl.near[hi]] / 2, rtol=1e-3)
    assert cl.stability_degree() > 0.9


# ----------------------------------------------------------------------- brute force: the same N-mode model
def _brute_force(plant, ki, th, yd, d, x0):
    """Matrix-exponential propagation (first-order hold) of the (2N+1)-state loop on a uniform grid."""
    arm = plant.arm
    l = arm.length
    N, w2 = plant.N, plant.omega**2
    a0, a = plant.dc["y"], plant.residues["y"]
    n = 2 * N + 1
    A = np.zeros((n, n))
    B = np.zeros((n, 2))
    S = a0 + a.sum()
    A[0, 0], A[0, 1:N + 1], B[0] = -ki * l * S, ki * l * a, [ki * l, -ki * l * S]
    A[1:N + 1, N + 1:] = np.eye(N)
    A[N + 1:, 0], A[N + 1:, 1:N + 1], B[N + 1:, 1] = w2, -np.diag(w2), w2
    h = th[1] - th[0]
    Maug = np.zeros((n + 4, n + 4))
    Maug[:n, :n], Maug[:n, n:n + 2], Maug[n:n + 2, n + 2:] = A, B, np.eye(2)
    E = sla.expm(Maug * h)
    Phi, G0, G1 = E[:n, :n], E[:n, n:n + 2], E[:n, n + 2:] / h
    r = np.stack([yd, d], axis=1)
    X = np.zeros((th.size, n))
    X[0] = x0
    for j in range(th.size - 1):
        X[j + 1] = Phi @ X[j] + G0 @ r[j] + G1 @ (r[j + 1] - r[j])
    up = X[:, 0] + d
    eta, nu = X[:, 1:N + 1], X[:, N + 1:]
    out = {}
    for key in ("y", "lambda", "shear", "theta", "tau"):
        out[key] = plant.feedthrough[key] * up - eta @ plant.residues[key]
    dd = np.gradient(d, th)  # d is linear here: exact slopes except at kinks (none inside)
    udot = ki * l * (yd - out["y"]) + dd
    out["theta_dot"] = (plant.feedthrough["theta"] * udot - nu @ plant.residues["theta"]) / arm.T
    out["u"] = up
    return out


@pytest.mark.parametrize("k, ki", [(0.4, 7.533), (0.5, 7.533), (0.4, 0.0), (-1.0, 30.0)])
def test_engine_equals_matrix_exponential(k, ki):
    """Closed-form modes vs brute-force expm on the same 5-mode model (k = 0.5: decoupled odd modes)."""
    arm = PAPER_ARM
    plant = modal_plant(arm, k, 5)
    t = np.linspace(0, 0.6, 601)
    th = t / arm.T
    yd_ref = samples(t, 1 - np.exp(-10 * t) + 0.2 * np.sin(20 * t))
    d_ref = samples(t, 0.3 * t)
    ini = modal_initial(arm, k, 5, steady_lambda=0.5, delta_theta=-0.05, reading="smooth", d0=0.0)
    res = closed_loop_response(plant, ki, t, yd_ref, disturbance=d_ref, initial=ini, tail_correction=False)
    x0 = np.concatenate([[ini.u_c], ini.eta, ini.eta_dot])
    bf = _brute_force(plant, ki, th, yd_ref(t), d_ref(t), x0)
    for key in ("lambda", "y", "u", "theta", "shear", "tau", "theta_dot"):
        scale = max(np.max(np.abs(bf[key])), 1e-3)
        assert np.max(np.abs(res[key] - bf[key])) < 1e-9 * scale, key


# --------------------------------------------------------------------------------------------- Fig. 5
def test_fig5_modal_N_vs_2N_within_1e6_on_lambda():
    r = simulate(**fig5(), modes=64, estimate_error=True)
    assert r.error_estimate["lambda"]["max_abs_change"] < 1e-6
    # lambda converges like N^-3 (doubling N divides the change by about 8)
    assert r.error_estimate["lambda"]["observed_order"] > 2.5
    assert all(e["converging"] for e in r.error_estimate.values())


def _bromwich(func, t_hat, c=-0.5, W=2e4, per_unit=40):
    """Inverse Laplace transform on Re s = c (closed-loop poles lie left of it), plus the pole at 0."""
    w = np.linspace(-W, W, int(2 * W * per_unit) + 1)
    s = c + 1j * w
    vals = func(s)
    return np.array([np.trapezoid(vals * np.exp(s * th), w).real / (2 * np.pi) for th in t_hat])


def test_fig5_against_independent_bromwich_inversion():
    """lambda(t) from the exact closed-form transfer functions, no modal expansion at all."""
    arm = PAPER_ARM
    T, l = arm.T, arm.length
    gy, gl = G_yu(K), G_lambda_u()
    a = 10 * T

    def lam(s):
        return gl(s) * KI * l / (s + KI * l * gy(s)) * (1 / s - 1 / (s + a))

    t = np.array([0.0, 0.029, 0.2])
    exact = _bromwich(lam, t[1:] / T) + 1.0  # + residue at s = 0 (lambda_inf = 1)
    r = simulate(**fig5(), modes=128, t=t, estimate_error=False)
    assert np.max(np.abs(r.lam[1:] - exact)) < 2e-6
    # the contact force undershoots below zero near t = 29 ms (non-minimum-phase lambda)
    assert exact[0] < -0.05


def test_fig5_final_values_against_static_and_paper():
    r = simulate(**{**fig5(), "t_end": 8.0}, modes=32, estimate_error=False)
    st_ = static_solution(1.0)
    assert r.lam[-1] == pytest.approx(st_.lam, abs=1e-10)
    assert r.u[-1] == pytest.approx(st_.u, rel=1e-10)
    assert r.tau[-1] == pytest.approx(st_.tau, rel=1e-9)
    assert r.theta[-1] == pytest.approx(st_.theta, rel=1e-10)
    assert r.vxx0[-1] == pytest.approx(st_.vxx0, rel=1e-10)
    for key, printed in paper.FINAL_VALUES.items():
        text = f"{printed:.10g}"
        decimals = len(text.split(".")[1]) if "." in text else 0
        got = {"lambda": r.lam[-1], "vxx0": r.vxx0[-1], "theta": r.theta[-1], "tau": r.tau[-1]}[key]
        assert round(float(got), decimals) == pytest.approx(printed), key


def test_fig5_contact_flag_and_metrics():
    r = simulate(**fig5(), modes=32, estimate_error=False)
    assert r.contact_lost and r.contact["min_lambda"] < -0.05
    assert 0.02 < r.contact["min_time"] < 0.04
    m = r.metrics
    assert 0.1 < m["rise_time"] < 0.2 and 0.3 < m["settling_time"] < 1.0
    assert m["peak_torque"] == pytest.approx(np.max(np.abs(r.tau)))
    assert any("lose contact" in w for w in r.warnings)


def test_tail_correction_improves_torque():
    ref = simulate(**fig5(), modes=512, estimate_error=False)
    on = simulate(**fig5(), modes=32, estimate_error=False)
    off = simulate(**fig5(), modes=32, estimate_error=False, tail_correction=False)
    e_on, e_off = np.max(np.abs(on.tau - ref.tau)), np.max(np.abs(off.tau - ref.tau))
    assert e_on < 0.5 * e_off
    assert on.tau[0] == pytest.approx(0.0, abs=1e-12)  # tau(0) = 0 from rest (exact)


# ------------------------------------------------------------------------------ static limits, random arms
@settings(max_examples=15, deadline=None)
@given(rho=st.floats(0.05, 5), l=st.floats(0.2, 3), EI=st.floats(0.5, 100), Ih=st.floats(1e-3, 1),
       k=st.floats(-3, 0.45), ki=st.floats(0.5, 20), lam=st.floats(-2, 5))
def test_final_values_equal_static_solution_random_arms(rho, l, EI, Ih, k, ki, lam):
    arm = Arm(rho=rho, length=l, EI=EI, hub_inertia=Ih)
    m = np.arange(1, 17)
    cl = closed_loop_modes(m, ki * 2 * (1 - k + k * (-1.0) ** m), ki)
    t_end = 35.0 / cl.stability_degree() * arm.T
    r = simulate(k, ki, t_end, arm=arm, reference=exponential(lam, 3.0 / t_end * 35), modes=16, dt=t_end / 200,
                 estimate_error=False)
    s = static_solution(lam, arm)
    for got, want in ((r.lam[-1], s.lam), (r.u[-1], s.u), (r.tau[-1], s.tau), (r.theta[-1], s.theta),
                      (r.shear[-1], s.shear), (r.y[-1], s.y(k))):
        assert got == pytest.approx(want, rel=1e-7, abs=1e-9 * (abs(lam) + 1) * max(1, l, l * l / EI))


# ----------------------------------------------------------------------------------------- energy balance
def test_energy_balance_of_the_undamped_plant():
    """Open loop (k_I = 0): beam energy from the modal states equals the work of the root moment."""
    arm = PAPER_ARM
    N = 16
    plant = modal_plant(arm, K, N)
    t = np.linspace(0, 0.05, 25001)
    d = expression("0.3*(1 - exp(-40*t))**2")
    r = closed_loop_response(plant, 0.0, t, None, disturbance=d, states=True, tail_correction=False)
    u, th_dot = r["u"], r["theta_dot"]
    work = np.concatenate([[0.0], np.cumsum(0.5 * (u[1:] * th_dot[1:] + u[:-1] * th_dot[:-1]) * np.diff(t))])
    # the N-mode model keeps the static part of the modes beyond N: energy 0.5 * D_theta * u^2
    energy = r["energy"] + 0.5 * plant.feedthrough["theta"] * u**2
    assert np.max(np.abs(energy - work)) < 1e-6 * np.max(energy)
    assert np.max(energy) > 1e-3


# ------------------------------------------------------------------------------------------------ Fig. 6
@pytest.mark.parametrize("reading", ["input-step", "bumpless", "smooth"])
def test_fig6_returns_to_steady_state(reading):
    r = simulate(**{**fig6(reading), "t_end": 3.0}, modes=32, estimate_error=False)
    s = static_solution(1.0)
    # input-step reading: the N-mode model holds the modes beyond N at u(0), not at the shape's moment, so theta(0)
    # is off by exactly mismatch * sum_{m>N} |A^theta_m| (an O(1/N) error of representing the initial state)
    tol = 1e-6
    if reading == "input-step":
        tol = 1.01 * abs(r.info["initial_moment_mismatch"]) * modal_plant(PAPER_ARM, K, 32).feedthrough["theta"]
    assert r.theta[0] == pytest.approx(s.theta + paper.FIG6_DELTA_THETA, abs=tol)
    assert r.theta[-1] == pytest.approx(s.theta, abs=1e-7)
    assert r.u[-1] == pytest.approx(s.u, abs=1e-6)
    assert r.lam[-1] == pytest.approx(1.0, abs=1e-5)
    assert r.contact_lost  # -0.2 rad from the steady state pulls the tip off the surface in every reading


def test_fig6_issue_reading_is_not_a_function():
    """The analysis of docs/simulation.md §6: lambda, y, shear, tau do not converge; theta and u do."""
    r = simulate(**fig6("input-step"), modes=64)
    est = r.error_estimate
    for key in ("lambda", "y", "shear", "tau"):
        assert est[key]["converging"] is False, key
    for key in ("theta", "u"):
        assert est[key]["converging"] is True, key
    mins = [simulate(**fig6("input-step"), modes=n, estimate_error=False).lam.min() for n in (16, 64, 256)]
    assert all(m < -10 for m in mins) and mins[2] < mins[0]  # lambda < 0 for every N, growing with N
    assert "violates the boundary condition" in " ".join(r.warnings)


def test_fig6_bumpless_and_smooth_readings():
    b = simulate(**fig6("bumpless"), modes=64).error_estimate
    assert all(b[key]["converging"] for key in ("lambda", "y", "shear", "u", "theta", "theta_dot"))
    assert b["tau"]["converging"] is False  # the control error jumps at t = 0
    s = simulate(**fig6("smooth"), modes=64).error_estimate
    assert all(e["converging"] for e in s.values())
    assert s["tau"]["observed_order"] > 2.5 and s["lambda"]["max_abs_change"] < 1e-4


def test_fig6_bumpless_equals_a_step_from_the_held_steady_state():
    lam_held = 1.0 + 3 * PAPER_ARM.EI * paper.FIG6_DELTA_THETA / PAPER_ARM.length**2
    a = simulate(**fig6("bumpless"), modes=32, estimate_error=False)
    b = simulate(K, KI, 2.0, reference=1.0, steady_lambda=lam_held, modes=32, estimate_error=False)
    assert np.max(np.abs(a.lam - b.lam)) < 1e-12 and np.max(np.abs(a.theta - b.theta)) < 1e-14
    assert a.lam[0] == pytest.approx(lam_held, abs=1e-3)


# ----------------------------------------------------------------------------------------- deflection
def test_deflection_grid():
    x = np.linspace(0, PAPER_ARM.length, 5)
    r = simulate(**{**fig5(), "t_end": 8.0}, modes=32, x=x, dt=0.01)
    assert r.v.shape == (r.t.size, x.size)
    assert np.allclose(r.v[:, 0], 0.0, atol=1e-15)
    assert np.allclose(r.v[:, -1], PAPER_ARM.length * r.theta, atol=1e-14)  # w(l) = 0
    assert np.allclose(r.v[-1], static_solution(1.0).v(x), rtol=1e-8, atol=1e-12)
    assert r.error_estimate["v"]["max_abs_change"] < 1e-7


def test_user_initial_state_projection():
    from flexarm.simulate import InitialState
    from flexarm.simulate.initial import phi_shape

    arm, lam = PAPER_ARM, 1.0
    s = static_solution(lam)
    ini = InitialState(w=lambda x: s.w(x) - 0.2 * phi_shape(x, arm.length), u=s.u)
    a = simulate(**fig6("input-step"), modes=32, estimate_error=False)
    b = simulate(K, KI, 2.0, reference=1.0, initial=ini, modes=32, estimate_error=False)
    assert np.max(np.abs(a.theta - b.theta)) < 1e-9
    assert np.max(np.abs(a.u - b.u)) < 1e-8


# ----------------------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("kwargs, fragment", [
    ({"t_end": 0.0}, "t_end must be > 0"),
    ({"t_end": -1.0}, "t_end must be > 0"),
    ({"modes": 0}, "modes must be an integer >= 1"),
    ({"ki": -1.0}, "ki must be 0 or >= 1e-6"),
    ({"k": 1.0}, "k must be < 1"),
    ({"method": "rk45"}, "method must be one of"),
    ({"dt": 0.0}, "dt must be > 0"),
    ({"x": [2.0]}, "x must lie in [0, l]"),
    ({"method": "product", "x": [0.1]}, "not available from the product engine"),
    ({"perturbation": "other"}, "perturbation must be one of"),
    ({"residual_inertia": 1e-3}, "fem engine only"),
    ({"reference": "t + q"}, "unknown name 'q'"),
])
def test_bad_input(kwargs, fragment):
    with pytest.raises(InputError) as e:
        simulate(**kwargs)
    assert fragment in str(e.value)


def test_modal_vs_fem_fig5():
    m = simulate(**fig5(), modes=128, estimate_error=False)
    f = simulate(**fig5(), method="fem", elements=32, estimate_error=False)
    assert np.max(np.abs(m.lam - f.lam)) < 1e-3
    assert np.max(np.abs(m.theta - f.theta)) < 1e-5


def test_modal_vs_fem_fig6_bumpless():
    m = simulate(**fig6("bumpless"), modes=128, estimate_error=False)
    f = simulate(**fig6("bumpless"), method="fem", elements=32, estimate_error=False)
    assert np.max(np.abs(m.theta - f.theta)) < 1e-4
    assert np.max(np.abs(m.u - f.u)) < 1e-2


def test_result_exports():
    r = simulate(modes=16, estimate_error=False, dt=0.01)
    text = r.to_csv()
    header = text.splitlines()[0].split(",")
    assert header[:7] == ["t", "lambda", "y", "y_d", "u", "tau", "theta"]
    assert len(text.splitlines()) == r.t.size + 1
    d = r.to_dict(samples=True)
    assert d["signals"]["lambda"] is r.lam and d["final"]["lambda"] == r.lam[-1]
    assert "contact" in str(r) and math.isfinite(d["metrics"]["peak_torque"])
    import matplotlib

    matplotlib.use("Agg")
    fig = r.plot()
    assert len(fig.axes) == 3
    InitialModal(0.0, np.zeros(1), np.zeros(1))  # public container
