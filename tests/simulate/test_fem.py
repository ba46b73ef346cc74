"""Finite-element engine: convergence to the exact model at the theoretical rates.

Independent of the modal and product engines: the references are the exact
eigenvalues (n^2 pi^2, :func:`flexarm.force_pole_roots`), the exact transfer
functions (:func:`flexarm.transfer_function`), the exact closed-loop poles
(Newton/secant on the scaled characteristic function built from
:mod:`flexarm.model.special`) and the static solution. Rates are fitted on log-log
data under mesh refinement (scikit-fem's ``test_convergence_h2`` style).
"""

from __future__ import annotations

import numpy as np
import pytest

from flexarm import PAPER_ARM, Arm, force_pole_roots, static_solution, transfer_function
from flexarm.model.special import beta_from_shat, terms
from flexarm.simulate.fem import assemble, fe_closed_loop_poles, fe_eigenvalues, fe_transfer_function, simulate_fem
from flexarm.validation import InputError

K, KI = 0.4, 7.533  # the paper's Fig. 5 gains
MESHES = np.array([4, 8, 16, 32])


def slope(h, err):
    """Least-squares slope of log(err) against log(h)."""
    return np.polyfit(np.log(h), np.log(err), 1)[0]


def random_arms(n, seed=11):
    rng = np.random.default_rng(seed)
    return [Arm(rho=10 ** rng.uniform(-1.5, 1), length=10 ** rng.uniform(-1, 0.7), EI=10 ** rng.uniform(-1, 3),
                hub_inertia=10 ** rng.uniform(-4, 0), name=f"random {i}") for i in range(n)]


# -- exact closed-loop characteristic function (for Newton / secant) --------------------------------------------

def closed_loop_function(s, k, ki, delta=0.0):
    """Scaled ``s D_delta/beta^2 + ki N/beta``: zero iff ``s + ki l G_yu(s) = 0`` (delta = dI/(rho l^3) = 0).

    With a residual hub inertia delta the plant is ``y/u = (beta/l) N / D_delta``,
    ``N = (1-k)P + kQ``, ``D_delta = 2S - delta beta^3 R`` (docs/fem.md).
    """
    s = np.asarray(s, dtype=complex)
    t = terms(beta_from_shat(s))
    n_over_b = 2.0 * np.exp(-t.log_scale) + (1 - k) * t.Pr2 + k * t.Qr2
    d_over_b2 = 2.0 * t.Sr + delta * s**2 * t.Rr
    return s * d_over_b2 + ki * n_over_b


def secant(f, s0, tol=1e-14):
    a, b = complex(s0), complex(s0) * (1 + 1e-7) + 1e-9
    fa, fb = f(a), f(b)
    for _ in range(100):
        c = b - fb * (b - a) / (fb - fa)
        a, fa, b, fb = b, fb, c, f(c)
        if abs(b - a) <= tol * max(1.0, abs(b)):
            return b
    raise AssertionError(f"secant did not converge from {s0}")


# -- free vibration ------------------------------------------------------------------------------------------

def test_assembly_is_symmetric_and_definite():
    m = assemble(6)
    assert np.allclose(m.M, m.M.T) and np.allclose(m.K, m.K.T)
    assert np.all(np.linalg.eigvalsh(m.K) > 0) and np.all(np.linalg.eigvalsh(m.M) > 0)
    # total mass of the link (rho = l = 1): rigid translation of all w dofs
    ones = np.zeros(m.M_full.shape[0])
    ones[0::2] = 1.0
    assert ones @ m.M_full @ ones == pytest.approx(1.0, rel=1e-14)


def test_pinned_pinned_eigenvalues_converge_at_h4():
    """Input u (hub inertia cancelled): the link is pinned-pinned, omega_hat_n = n^2 pi^2."""
    n = np.arange(1, 4)
    exact = (n * np.pi) ** 2
    err = np.array([np.abs(np.sqrt(fe_eigenvalues(PAPER_ARM, E)[:3]) / exact - 1) for E in MESHES])
    for j in range(3):
        p = slope(1.0 / MESHES, err[:, j])
        assert 3.8 < p < 4.2, (j + 1, p, err[:, j])
    assert np.all(err[-1] < 2e-5)


@pytest.mark.parametrize("arm", [PAPER_ARM, PAPER_ARM.replace(hub_inertia=0.9, name="heavy hub")])
def test_hub_inertia_eigenvalues_converge_to_force_poles(arm):
    """Input tau (hub inertia on the rotation): the poles of G_lambda_tau, beta_n(eps)^2."""
    exact = force_pole_roots(3, arm.epsilon).omega
    err = np.array([np.abs(np.sqrt(fe_eigenvalues(arm, E, input="tau")[:3]) / exact - 1) for E in MESHES])
    for j in range(3):
        p = slope(1.0 / MESHES, err[:, j])
        assert 3.7 < p < 4.3, (j + 1, p, err[:, j])


# -- transfer functions ------------------------------------------------------------------------------------------

S_HAT = np.array([3j, 30j, 70j, 5 + 20j, 2 - 50j])  # off the poles


@pytest.mark.parametrize("output", ["y", "lambda", "shear", "theta", "tau"])
def test_transfer_functions_from_u_converge_at_h4(output):
    G = transfer_function(output, k=K if output == "y" else None, arm=PAPER_ARM)
    exact = G(S_HAT)
    meshes = np.array([8, 16, 32, 64])
    err = np.array([np.abs(fe_transfer_function(PAPER_ARM, output, S_HAT, elements=E, k=K) / exact - 1)
                    for E in meshes])
    for j in range(S_HAT.size):
        p = slope(1.0 / meshes, err[:, j])
        assert 3.8 < p < 4.2, (output, S_HAT[j], p, err[:, j])
    assert np.all(err[-1] < 2e-5)


def test_lambda_tau_converges_at_h4():
    exact = transfer_function("lambda", "tau", arm=PAPER_ARM)(S_HAT)
    meshes = np.array([8, 16, 32, 64])
    err = np.array([np.abs(fe_transfer_function(PAPER_ARM, "lambda", S_HAT, elements=E, input="tau") / exact - 1)
                    for E in meshes])
    for j in range(S_HAT.size):
        assert 3.8 < slope(1.0 / meshes, err[:, j]) < 4.2


# -- static solution ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("arm", random_arms(5))
def test_static_reactions_are_exact_for_random_arms(arm):
    """Constant u: lambda = u/l, EI v_xxx(0) = -u/l, theta = u l/(3 EI), tau = u, to rounding."""
    u = 0.37
    for E in (1, 3, 16):
        g = {o: complex(fe_transfer_function(arm, o, 0.0, elements=E, k=0.25)).real * u
             for o in ("lambda", "shear", "theta", "tau", "y")}
        st = static_solution(u / arm.length, arm)
        assert g["lambda"] == pytest.approx(st.lam, rel=1e-11)
        assert g["shear"] == pytest.approx(st.shear, rel=1e-11)
        assert g["theta"] == pytest.approx(st.theta, rel=1e-11)
        assert g["tau"] == pytest.approx(st.tau, rel=1e-12)
        assert g["y"] == pytest.approx(st.lam, rel=1e-11)


@pytest.mark.parametrize("arm", random_arms(3, seed=5))
def test_steady_state_start_is_stationary(arm):
    """steady_lambda with y_d = lambda: the state is an equilibrium of the FE closed loop (all outputs constant)."""
    lam = 1.7
    x = np.array([0.0, 0.3, 0.8]) * arm.length
    t = np.linspace(0, 30 * arm.T, 301)
    r = simulate_fem(arm, K, KI, t, np.full(t.size, lam), elements=8, steady_lambda=lam, x=x, estimate_error=False)
    st = static_solution(lam, arm)
    for key, ref in [("lambda", st.lam), ("y", st.lam), ("shear", st.shear), ("u", st.u), ("tau", st.tau),
                     ("theta", st.theta), ("vxx0", st.vxx0), ("theta_dot", 0.0)]:
        scale = abs(ref) if ref else abs(st.theta) / arm.T
        assert np.max(np.abs(r[key] - ref)) < 1e-9 * scale, key
    assert np.max(np.abs(r["v"] - st.v(x))) < 1e-9 * np.max(np.abs(st.v(x)))


# -- closed loop ---------------------------------------------------------------------------------------------------

def _match(poles, exact):
    return np.array([np.min(np.abs(poles - s)) / abs(s) for s in exact])


def test_closed_loop_poles_converge_to_exact_roots():
    """FE closed-loop eigenvalues -> roots of s_hat + k_I l G_yu(s_hat) = 0, at O(h^4)."""
    start = fe_closed_loop_poles(PAPER_ARM, K, KI, 64)
    start = start[(start.imag >= 0) & (np.abs(start) < 300)][:6]
    exact = np.array([secant(lambda s: closed_loop_function(s, K, KI), s0) for s0 in start])
    assert np.all(np.abs(closed_loop_function(exact, K, KI)) < 1e-12)
    assert np.unique(np.round(exact, 6)).size == exact.size  # distinct roots
    assert np.all(exact.real < 0) and np.any(np.abs(exact.imag) < 1e-9)  # stable, one real pole
    meshes = np.array([8, 16, 32, 64])
    err = np.array([_match(fe_closed_loop_poles(PAPER_ARM, K, KI, E), exact) for E in meshes])
    for j in range(exact.size):
        p = slope(1.0 / meshes, err[:, j])
        assert 3.7 < p < 4.3, (exact[j], p, err[:, j])
    # high modes (here n = 4, 5): decay rate -> -k_I (1 - k + k(-1)^n), since the residues of G_yu are constant
    assert exact[-2].real == pytest.approx(-KI, rel=0.03)
    assert exact[-1].real == pytest.approx(-KI * (1 - 2 * K), rel=0.03)


@pytest.mark.parametrize("dI", [-1e-3, 1e-5, 1e-3])
def test_residual_inertia_poles_converge_and_are_unstable(dI):
    """Any residual hub inertia dI = I_h - I_h_hat (either sign) gives an unstable exact closed loop.

    dI < 0: a real unstable plant pole (negative hub inertia); dI > 0: the
    interlacing of poles and zeros of y/u breaks at the modes with
    delta beta^3 >~ 1 and a high mode becomes unstable. The FE pole converges
    to the exact root of s D_delta + k_I beta N = 0.
    """
    delta = dI / (PAPER_ARM.rho * PAPER_ARM.length**3)
    fine = fe_closed_loop_poles(PAPER_ARM, K, KI, 128, residual_inertia=dI)
    s0 = fine[np.argmax(fine.real)]
    exact = secant(lambda s: closed_loop_function(s, K, KI, delta), s0)
    assert abs(closed_loop_function(exact, K, KI, delta)) < 1e-12
    assert exact.real > 1.0
    meshes = np.array([32, 64, 128])
    err = np.array([_match(fe_closed_loop_poles(PAPER_ARM, K, KI, E, residual_inertia=dI), [exact])[0]
                    for E in meshes])
    assert err[-1] < 1e-5 and 3.6 < slope(1.0 / meshes, err) < 4.4, err


def test_negative_residual_inertia_plant_pole_is_exact():
    """dI < 0: FE eigenvalue z < 0 -> the real root of D(beta, dI/(rho l^3)) = 0 (both s = +-sqrt(-z))."""
    dI = -0.001
    delta = dI / (PAPER_ARM.rho * PAPER_ARM.length**3)
    z = [fe_eigenvalues(PAPER_ARM, E, residual_inertia=dI) for E in (8, 16, 32)]
    assert all(np.sum(zz < 0) == 1 for zz in z)  # exactly one unstable pair (Sylvester inertia of M_eff)

    def D(s):
        t = terms(beta_from_shat(np.asarray(s, dtype=complex)))
        return 2.0 * t.Sr + delta * s**2 * t.Rr

    exact = secant(D, np.sqrt(-z[-1][0]))
    assert abs(exact.imag) < 1e-10 and exact.real > 0
    err = np.array([abs(np.sqrt(-zz[0]) / exact.real - 1) for zz in z])
    assert err[-1] < 1e-6 and 3.7 < slope([1 / 8, 1 / 16, 1 / 32], err) < 4.3


@pytest.mark.parametrize("arm", [PAPER_ARM, *random_arms(2, seed=3)])
@pytest.mark.parametrize("reference", ["step", "exp"])
def test_final_values_equal_static_solution(arm, reference):
    """The closed loop settles to the static solution for lambda = y_d(inf), for any arm.

    (For a step reference u' jumps at t = 0 and the exact torque tau = I_h theta_ddot + u is
    not a function of t: its ramp response has modal terms 2 eps sin(w_i t) of constant size,
    decaying only at the closed-loop rate. Its final value is therefore checked for the
    exponential reference only.)
    """
    t = np.linspace(0, 45 * arm.T, 1501)  # slowest pole Re s_hat = -0.934: e^-42
    yd = np.full(t.size, 2.5) if reference == "step" else 2.5 * (1 - np.exp(-10 * t / arm.T * PAPER_ARM.T))
    r = simulate_fem(arm, K, KI, t, yd, elements=12, x=[arm.length / 2], estimate_error=False)
    st = static_solution(2.5, arm)
    assert r["info"]["stable"]
    checks = [("lambda", st.lam), ("y", st.lam), ("u", st.u), ("theta", st.theta), ("vxx0", st.vxx0),
              ("shear", st.shear)] + ([("tau", st.tau)] if reference == "exp" else [])
    for key, ref in checks:
        assert r[key][-1] == pytest.approx(ref, rel=1e-8), key
    assert r["v"][-1, 0] == pytest.approx(st.v(arm.length / 2), rel=1e-8)


def test_constant_disturbance_is_rejected():
    arm = PAPER_ARM
    t = np.linspace(0, 8, 801)
    d = np.where(t > 0.5, 0.3, 0.0)
    r = simulate_fem(arm, K, KI, t, np.ones(t.size), elements=8, steady_lambda=1.0, disturbance=d,
                     estimate_error=False)
    st = static_solution(1.0, arm)
    assert np.max(np.abs(r["lambda"][t < 0.5] - 1.0)) < 1e-9  # at rest until the disturbance starts
    assert np.max(np.abs(r["lambda"][t > 0.6] - 1.0)) > 1e-2  # it is felt
    assert r["lambda"][-1] == pytest.approx(1.0, abs=1e-9)
    assert r["u"][-1] == pytest.approx(st.u, rel=1e-9)  # plant input back to lambda l, the integrator holds u - d


# -- time integration ----------------------------------------------------------------------------------------------

def _fig5(E, nt=2001, **kw):
    t = np.linspace(0, 2, nt)
    return simulate_fem(PAPER_ARM, K, KI, t, 1 - np.exp(-10 * t), elements=E, estimate_error=False, **kw)


def test_propagation_is_exact_for_piecewise_linear_inputs():
    """Inserting midpoints (on the same piecewise-linear y_d) does not change the samples; diag == expm."""
    t = np.linspace(0, 1, 201)
    yd = 1 - np.exp(-10 * t)
    d = 0.05 * np.sin(7 * t)
    a = simulate_fem(PAPER_ARM, K, KI, t, yd, elements=6, disturbance=d, estimate_error=False)
    t2 = np.linspace(0, 1, 401)
    b = simulate_fem(PAPER_ARM, K, KI, t2, np.interp(t2, t, yd), elements=6, disturbance=np.interp(t2, t, d),
                     estimate_error=False)
    c = simulate_fem(PAPER_ARM, K, KI, t, yd, elements=6, disturbance=d, estimate_error=False, propagator="expm")
    assert c["info"]["propagator"] == "expm"
    for key in ("lambda", "theta", "u", "tau", "y"):
        scale = np.max(np.abs(a[key]))
        assert np.max(np.abs(a[key] - b[key][::2])) < 1e-10 * scale, key
        assert np.max(np.abs(a[key] - c[key])) < 1e-10 * scale, key


def test_nonuniform_steps_agree_with_expm():
    rng = np.random.default_rng(2)
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.5e-3, 3e-3, 150))])
    yd = np.minimum(1.0, 5 * t)
    a = simulate_fem(PAPER_ARM, K, KI, t, yd, elements=5, estimate_error=False)
    b = simulate_fem(PAPER_ARM, K, KI, t, yd, elements=5, estimate_error=False, propagator="expm")
    assert np.max(np.abs(a["lambda"] - b["lambda"])) < 1e-10


def test_hub_equation_holds_along_the_response():
    """I_h theta_ddot = tau - EI v_xx(0) (Eq. 5) with residual inertia; theta_ddot from differencing theta_dot."""
    dI = 2e-3
    t = np.linspace(0, 0.05, 5001)
    r = simulate_fem(PAPER_ARM, K, KI, t, 1 - np.exp(-10 * t), elements=4, residual_inertia=dI,
                     estimate_error=False)
    acc = np.gradient(r["theta_dot"], t, edge_order=2)
    hub = (r["tau"] - PAPER_ARM.EI * r["vxx0"]) / PAPER_ARM.hub_inertia
    inside = slice(10, -10)
    assert np.max(np.abs(acc[inside] - hub[inside])) < 2e-3 * np.max(np.abs(hub))
    # and the controller's torque is I_h_hat theta_ddot + u
    assert np.allclose(r["tau"] - r["u"], (PAPER_ARM.hub_inertia - dI) * hub, rtol=1e-9, atol=1e-12)


def test_fig5_lambda_converges_under_refinement():
    """Fig. 5 (k = 0.4, k_I = 7.533, y_d = 1 - exp(-10 t)): max |lambda_2E - lambda_E| falls at rate ~2.

    The rate of the time response is below the O(h^4) of the eigenvalues: y_d'(0) = 10
    makes u'' jump at t = 0, and the phase error of mode i, ~ i^6 h^4 t, weighted by its
    residue ~ 1/i^4, sums to O(h^2) (docs/fem.md). Measured: 1.6e-3, 3.5e-4, 7.5e-5,
    1.8e-5 for E = 4 -> 8, ..., 32 -> 64.
    """
    meshes = [4, 8, 16, 32, 64]
    runs = {E: _fig5(E) for E in meshes}
    diffs = np.array([np.max(np.abs(runs[2 * E]["lambda"] - runs[E]["lambda"])) for E in meshes[:-1]])
    p = slope(1.0 / np.array(meshes[:-1]), diffs)
    assert 1.8 < p < 2.8, (p, diffs)
    assert diffs[-1] < 5e-5
    for E in meshes:
        assert runs[E]["info"]["stable"] and runs[E]["info"]["eigvec_cond"] < 1e3
    r = runs[32]
    assert r["lambda"][-1] == pytest.approx(1.0, abs=1e-4)
    assert r["theta"][-1] == pytest.approx(static_solution(1.0).theta, rel=1e-4)
    est = simulate_fem(PAPER_ARM, K, KI, r["t"], r["y_d"], elements=32)
    ee = est["info"]["error_estimate"]
    assert ee["compared_with_elements"] == 16 and 1.8 < ee["observed_order"]["lambda"] < 2.8
    assert ee["estimated_error"]["lambda"] < 1e-4


@pytest.mark.slow
def test_fig6_theta_converges_but_contact_force_does_not():
    """Fig. 6 reading (delta_theta = -0.2 from the 1 N steady state, integrator unchanged).

    The initial shape (theta_ss + delta_theta) phi(x) is the static shape of
    lambda_0 = 3 EI (theta_ss + delta_theta)/l^2 = -3.505 N while u(0) = u_ss: the
    root moment jumps by 3 EI delta_theta / l. theta, u, v_xx(0) converge; lambda,
    y, EI v_xxx(0) and tau do not (their exact values are not functions of t).
    """
    t = np.linspace(0, 2, 2001)
    meshes = [8, 16, 32, 64]
    runs = {E: simulate_fem(PAPER_ARM, K, KI, t, np.ones(t.size), elements=E, steady_lambda=1.0,
                            delta_theta=-0.2, estimate_error=False) for E in meshes}

    def changes(key):
        pairs = zip(meshes[:-1], meshes[1:], strict=True)
        return np.array([np.max(np.abs(runs[b][key] - runs[a][key])) for a, b in pairs])

    for key in ("theta", "u", "vxx0"):
        c = changes(key)
        assert np.all(np.diff(c) < 0) and c[-1] < 0.5 * c[0], (key, c)
    for key in ("lambda", "y", "shear", "tau"):
        c = changes(key)
        assert c[-1] > 0.9 * c[0], (key, c)  # no convergence
    th = static_solution(1.0).theta
    lam0 = 3 * PAPER_ARM.EI * (th - 0.2) / PAPER_ARM.length**2
    assert lam0 == pytest.approx(-3.5052, abs=1e-4)
    assert runs[64]["lambda"][0] == pytest.approx(lam0, rel=1e-5)  # the initial contact force is already negative
    assert runs[64]["theta"][0] == pytest.approx(th - 0.2, rel=1e-10)
    assert runs[64]["theta"][-1] == pytest.approx(th, abs=1e-3)


# -- bad input -----------------------------------------------------------------------------------------------------

T5 = np.linspace(0, 1, 5)


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        ({"elements": 0}, "elements must be an integer >= 1"),
        ({"elements": 2.5}, "elements must be an integer >= 1"),
        ({"elements": 10**6}, "elements must be <= 1024"),
        ({"k": 1.0}, "k must be < 1"),
        ({"ki": 0.0}, "ki must be > 0"),
        ({"ki": float("inf")}, "ki must be finite"),
        ({"t": [0.1, 0.2, 0.3, 0.4, 0.5]}, "t must start at 0"),
        ({"t": [0, 0.2, 0.2, 0.4, 0.5]}, "t must be strictly increasing"),
        ({"t": [0.0]}, "at least 2 times"),
        ({"t": [0, 0.1, np.nan, 0.3, 0.4]}, "t must be finite"),
        ({"y_d": [0, 1, np.nan, 1, 1]}, "y_d must be finite"),
        ({"y_d": [0, 1, 1]}, "y_d must have one sample per time point (5)"),
        ({"disturbance": [0, 1]}, "disturbance must have one sample per time point"),
        ({"steady_lambda": float("nan")}, "steady_lambda must be finite"),
        ({"delta_theta": "x"}, "delta_theta must be a real number"),
        ({"residual_inertia": float("inf")}, "residual_inertia must be finite"),
        ({"x": [0.1, 2.0]}, "x must be positions in [0, l]"),
        ({"arm": "paper"}, "arm must be a flexarm.Arm"),
        ({"propagator": "rk4"}, "propagator must be"),
    ],
)
def test_bad_input_gives_one_line_input_error(kwargs, fragment):
    args = {"arm": PAPER_ARM, "k": K, "ki": KI, "t": T5, "y_d": np.ones(5)}
    args.update(kwargs)
    pos = [args.pop(n) for n in ("arm", "k", "ki", "t", "y_d")]
    with pytest.raises(InputError) as exc:
        simulate_fem(*pos, **args)
    msg = str(exc.value)
    assert fragment in msg and "\n" not in msg


def test_bad_input_building_blocks():
    with pytest.raises(InputError, match="output must be one of"):
        fe_transfer_function(PAPER_ARM, "tau", 1j, input="tau")
    with pytest.raises(InputError, match="needs the output weight k"):
        fe_transfer_function(PAPER_ARM, "y", 1j)
    with pytest.raises(InputError, match="input must be 'u' or 'tau'"):
        fe_eigenvalues(PAPER_ARM, 4, input="d")
    with pytest.raises(InputError, match="ki must be > 0"):
        fe_closed_loop_poles(PAPER_ARM, K, -1.0, 4)
