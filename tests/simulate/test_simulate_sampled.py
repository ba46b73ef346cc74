"""The sampled-data loop in time (flexarm.simulate.sampled, simulate(controller=...)).

Checks: the time stepper's one-period map has the discrete poles of the exact z-domain loop of the same N modes
(flexarm.control.sampled, an independent construction); a sampled loop at a high rate recovers the continuous
modal engine; a damped 1 kHz loop settles to the static solution; the undamped one grows as its spectral radius
says; superposition; the torque limit and the anti-windups; seeded noise; bad input.
"""

import math

import numpy as np
import pytest

from flexarm import PAPER_ARM
from flexarm.control.sampled import DiscretePlant, _controller, _loop_matrix
from flexarm.model.sampling import SampleHold
from flexarm.model.static import static_solution
from flexarm.simulate import SampledController, simulate
from flexarm.simulate.reference import exponential
from flexarm.simulate.sampled import ModalHoldPlant, loop_monodromy, run_sampled
from flexarm.validation import InputError

K, KI = 0.4, 7.533


def _fig5_sampled(rate, damping=1e-3, modes=32, t_end=2.0, **ctrl):
    return simulate(K, KI, t_end, controller=SampledController(rate, **ctrl), damping=damping, modes=modes,
                    estimate_error=False)


@pytest.mark.parametrize("sampler, integrator, delay", [("average", "backward", 0.0), ("point", "tustin", 4e-4),
                                                        ("average", "forward", 1.7e-3)])
def test_time_stepper_map_has_the_exact_discrete_poles(sampler, integrator, delay):
    N, rate, z = 12, 1000.0, 2e-3
    ctrl = SampledController(rate, sampler, integrator, delay)
    ev = np.linalg.eigvals(loop_monodromy(ModalHoldPlant(PAPER_ARM, K, N, z), ctrl, K, KI))
    plant = DiscretePlant(K, SampleHold(rate, sampler, delay), z)
    cb, cf, kappa = _controller(integrator, plant, KI)
    ref = np.linalg.eigvals(_loop_matrix(plant, N, cb, cf, kappa))
    ev, ref = ev[np.abs(ev) > 1e-6], ref[np.abs(ref) > 1e-6]
    assert ev.size == ref.size
    assert np.max(np.abs(ev[:, None] - ref[None, :]).min(axis=1)) < 1e-9


def test_damped_1khz_loop_settles_to_the_static_solution():
    r = _fig5_sampled(1000.0)
    s = static_solution(1.0)
    assert r.info["sampled"]["spectral_radius"] < 1
    assert r.lam[-1] == pytest.approx(1.0, abs=1e-4)
    assert r.u[-1] == pytest.approx(s.u, abs=1e-4)
    assert r.theta[-1] == pytest.approx(s.theta, rel=1e-4)
    assert r["y_sample"][-1] == pytest.approx(1.0, abs=1e-4)
    assert r.metrics["settling_time"] < 1.0
    # the sampled loop also undershoots: lambda(t) < 0 early on
    assert r.contact_lost and -0.07 < r.contact["min_lambda"] < -0.04


def test_high_rate_recovers_the_continuous_loop():
    # average sampler: first order in the period (u, theta); lambda within 1e-3 N at 8 kHz. (The point sampler
    # converges like h^(3/4): its samples carry the ringing of the ~(zeta_1 h)^(-1/4) modes a jump excites.)
    t_end = 0.5
    cont = simulate(K, KI, t_end, modes=32, estimate_error=False)
    err_u, err_th, err_l = [], [], []
    for rate in (2000.0, 8000.0):
        r = _fig5_sampled(rate, damping=1e-4, t_end=t_end)
        err_u.append(float(np.max(np.abs(r.u - cont.u))))
        err_th.append(float(np.max(np.abs(r.theta - cont.theta))))
        err_l.append(float(np.max(np.abs(r.lam - cont.lam))))
    assert err_u[0] / err_u[1] == pytest.approx(4.0, rel=0.2)
    assert err_th[0] / err_th[1] == pytest.approx(4.0, rel=0.2)
    assert err_u[1] < 3e-4 and err_l[1] < 1e-3


def test_undamped_sampled_loop_grows_at_its_spectral_radius():
    r = simulate(K, KI, 2.0, controller=SampledController(1000.0), modes=32, estimate_error=False)
    rho = r.info["sampled"]["spectral_radius"]
    assert rho > 1.009
    assert any("undamped arm" in w for w in r.warnings)
    assert any("unstable" in w for w in r.warnings)
    # growth of |u - u_final| between 1.2 s and 2 s close to ln(rho) * rate
    dev = np.abs(r.u - static_solution(1.0).u)
    i1, i2 = np.searchsorted(r.t, [1.2, 2.0])
    late = max(dev[i1 - 50:i1 + 50].max(), 1e-300)
    growth = math.log(dev[i2 - 100:i2 + 1].max() / late) / 0.8
    assert growth == pytest.approx(math.log(rho) * 1000.0, rel=0.25)


def test_linear_loop_superposition_and_left_limits():
    plant = ModalHoldPlant(PAPER_ARM, K, 24, 1e-3)
    t = np.linspace(0.0, 0.3, 301)
    ctrl = SampledController(500.0, "point", delay=3e-4)
    a = run_sampled(plant, ctrl, K, KI, t, exponential(1.0, 10.0))
    b = run_sampled(plant, ctrl, K, KI, t, exponential(3.0, 10.0))
    assert np.allclose(3 * a["lambda"], b["lambda"], atol=1e-12)
    assert np.all(np.isfinite(a["lambda"]))
    # at a sample instant the output is the left limit: u there is the value held before the update
    assert a["u"][2] == a["u"][1]  # t = 2 ms is a sample instant at 500 Hz; the update applies after 0.3 ms


def test_torque_limit_and_anti_windup():
    # the set point 2 N needs u = 1.7 N m; limited to 1.2 N m, then back to 1 N at t = 1 s
    ref = "1 + step(1 - t)"
    res = {}
    for aw in ("none", "conditional", "back-calculation"):
        res[aw] = simulate(K, KI, 3.0, reference=ref, controller=SampledController(1000.0, torque_limit=1.2,
                                                                                    anti_windup=aw),
                           damping=1e-3, modes=32, estimate_error=False)
    t = res["none"].t
    i09, i15, i30 = np.searchsorted(t, [0.9, 1.5, 3.0])
    for r in res.values():
        assert np.max(np.abs(r.u)) <= 1.2 + 1e-12
        assert r.info["limited_fraction"] > 0.2
        assert r.u[i09] == pytest.approx(1.2, abs=1e-3)
        # a limited loop is open: the lightly damped arm rings about the static force of 1.2 N m
        ring = r.lam[np.searchsorted(t, 0.5):i09]
        assert ring.min() < 0 < 1.2 / static_solution(1.0).u < ring.max()
    # without anti-windup the integrator winds up and u stays at the limit long after the set point drops
    assert res["none"]["u_integrator"][i09] > 10.0
    assert res["none"].u[i15] == pytest.approx(1.2)
    for aw in ("conditional", "back-calculation"):
        assert res[aw]["u_integrator"][i09] < 1.6
        assert res[aw].u[i15] < 1.0
        assert abs(res[aw].lam[i30] - 1.0) < 2e-3
    assert res["none"].info["limited_fraction"] > 2 * res["conditional"].info["limited_fraction"]


def test_noise_is_seeded_and_has_the_stated_size():
    sl, ss = 0.02, 0.01
    a = _fig5_sampled(1000.0, t_end=1.5, noise_lambda=sl, noise_shear=ss, seed=3)
    b = _fig5_sampled(1000.0, t_end=1.5, noise_lambda=sl, noise_shear=ss, seed=3)
    c = _fig5_sampled(1000.0, t_end=1.5, noise_lambda=sl, noise_shear=ss, seed=4)
    assert np.array_equal(a.lam, b.lam) and not np.array_equal(a.lam, c.lam)
    quiet = _fig5_sampled(1000.0, t_end=1.5)
    tail = a.t > 0.8
    assert np.std(a.lam[tail]) > 10 * np.std(quiet.lam[tail])
    # with a negligible gain the loop does not respond: the samples are the noise k n_lambda + (k - 1) n_shear
    plant = ModalHoldPlant(PAPER_ARM, K, 16, 1e-3)
    t = np.linspace(0.0, 4.0, 4001)
    r = run_sampled(plant, SampledController(1000.0, "point", noise_lambda=sl, noise_shear=ss, seed=1), K, 1e-12, t,
                    exponential(0.0, 10.0))
    assert np.std(r["y_sample"]) == pytest.approx(math.hypot(K * sl, (1 - K) * ss), rel=0.05)
    assert abs(np.mean(r["y_sample"])) < 4 * math.hypot(K * sl, (1 - K) * ss) / math.sqrt(4000)


def test_steady_start_stays_put():
    r = simulate(K, KI, 0.5, steady_lambda=1.0, controller=SampledController(800.0, "point"), damping=1e-3,
                 modes=24, estimate_error=False)
    assert np.max(np.abs(r.lam - 1.0)) < 1e-9
    assert np.max(np.abs(r.theta - static_solution(1.0).theta)) < 1e-12


def test_csv_has_the_controller_columns(tmp_path):
    r = _fig5_sampled(500.0, t_end=0.2)
    text = r.to_csv()
    header = text.splitlines()[0].split(",")
    assert header[-2:] == ["y_sample", "u_integrator"]
    assert r.to_dict(samples=True)["signals"]["y_sample"].shape == r.t.shape


def test_bad_input():
    c = SampledController(1000.0)
    with pytest.raises(InputError, match="method 'modal'"):
        simulate(controller=c, method="fem", damping=1e-3)
    with pytest.raises(InputError, match="damping= sets the plant of a sampled controller"):
        simulate(damping=1e-3)
    with pytest.raises(InputError, match="point sampling of the undamped arm"):
        simulate(controller=SampledController(1000.0, "point"))
    with pytest.raises(InputError, match="disturbance is not supported"):
        simulate(controller=c, disturbance="0.1", damping=1e-3)
    with pytest.raises(InputError, match=r"damping must be <= 0.05 \(valid range \[0, 0.05\]"):
        simulate(controller=c, damping=0.2)
    with pytest.raises(InputError, match="differs from the arm's structural damping"):
        simulate(controller=c, damping=1e-3, arm=PAPER_ARM.replace(damping=2e-3))
    with pytest.raises(InputError, match="paper's boundary"):
        simulate(controller=c, arm=PAPER_ARM.replace(tip_inertia=1e-4, damping=1e-3))
    # the arm's structural damping is the sampled controller's plant damping by default
    a = simulate(0.4, 7.533, 0.05, controller=c, damping=1e-3, modes=8, estimate_error=False)
    b = simulate(0.4, 7.533, 0.05, controller=c, arm=PAPER_ARM.replace(damping=1e-3), modes=8, estimate_error=False)
    assert np.array_equal(a.lam, b.lam)
    for kwargs, msg in [(dict(rate=-1.0), "sample_rate must be > 0"), (dict(rate=100.0, delay=-1.0), "delay must be"),
                        (dict(rate=100.0, torque_limit=-2.0), "torque_limit must be > 0"),
                        (dict(rate=100.0, noise_lambda=-0.1), "noise_std"),
                        (dict(rate=100.0, integrator="rk4"), "integrator must be one of"),
                        (dict(rate=100.0, anti_windup="clamp"), "anti_windup must be one of"),
                        (dict(rate=100.0, tracking_time=0.0), "tracking_time must be > 0"),
                        (dict(rate=100.0, seed=-1), "seed must be")]:
        with pytest.raises(InputError, match=msg):
            SampledController(**kwargs)
    with pytest.raises(InputError, match="periods"):
        simulate(t_end=100.0, controller=SampledController(1e6), damping=1e-3)
