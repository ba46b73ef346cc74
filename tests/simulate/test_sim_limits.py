"""The simulations' input ranges, the FE model's floating-point resolution, non-finite results, the cost estimate."""

from __future__ import annotations

import numpy as np
import pytest

from flexarm import PAPER_ARM
from flexarm.simulate import simulate, simulation_cost
from flexarm.simulate.fem import POLE_RESOLUTION, check_resolved, fe_stable, simulate_fem
from flexarm.validation import InputError, NotFiniteError


@pytest.mark.parametrize("kwargs, fragment", [
    ({"ki": 1e308}, "ki must be <= 1e6"),
    ({"ki": 1e-320}, "ki must be 0 or >= 1e-6"),
    ({"t_end": 1e308}, "t_end must be <= 1e6"),
    ({"dt": 1e-320}, "dt must be >= 1e-9"),
    ({"t_end": 1.0, "dt": 1e-7}, "dt = 1e-07 s gives t_end/dt = 1e+07 samples"),
    ({"steady_lambda": 1e308}, "steady_lambda must be <= 1e9"),
    ({"delta_theta": 10.0}, "delta_theta must be <= 1.5708"),
    ({"modes": 10**6}, "modes must be an integer <= 10000"),
    ({"elements": 5000, "method": "fem"}, "elements must be an integer <= 1024"),
    ({"reference": "exp(1000*t)"}, "reference is"),
    ({"reference": "1e308*1e308"}, "reference is nan"),
    ({"disturbance": "1e308*1e308"}, "disturbance is nan"),
    ({"ki": "7.5"}, "ki must be a real number"),
])
def test_simulate_refuses_before_any_work(kwargs, fragment):
    with pytest.raises(InputError, match=fragment.replace("(", r"\(").replace("+", r"\+")):
        simulate(**{"estimate_error": False, **kwargs})


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # numpy's overflow warnings on the way to the error
def test_a_response_that_overflows_is_an_error_naming_the_signal():
    with pytest.raises(NotFiniteError, match=r"is not finite from t = .* the closed loop is unstable"):
        simulate(0.9, 1000.0, 1000.0, dt=1.0, modes=8, estimate_error=False)


def test_unresolved_element_modes_are_refused_resolved_ones_kept():
    resolved = np.array([-0.93 + 9.0j, -1.4 + 88j])
    # the 1024-element case of the paper's loop: a pole far up the element spectrum with Re s_hat = +4.7
    with pytest.raises(InputError, match=r"elements = 1024: .* Re s_hat = \+4.69"):
        check_resolved(np.concatenate([resolved, [4.69 + 4.21e7j]]), 1024)
    # rounding-sized real parts up there are not refused, and do not count as unstable
    tiny = np.concatenate([resolved, [5.6e-8 + 3.29e6j]])
    check_resolved(tiny, 256)
    assert fe_stable(tiny) and 5.6e-8 < POLE_RESOLUTION * 3.29e6
    assert not fe_stable(np.array([1e-3 + 10j]))
    # an unstable loop (k > 1/2, or a residual inertia): growing high modes are physics, unless much faster
    check_resolved(np.array([0.7 + 9j, 0.75 + 5e4j]), 8, exact_stable=False)
    with pytest.raises(InputError):
        check_resolved(np.array([0.7 + 9j, 40.0 + 5e4j]), 8, exact_stable=False)


@pytest.mark.slow
def test_fe_stability_flag_of_a_stable_loop_at_256_elements():
    t = np.linspace(0.0, 0.1, 11)
    r = simulate_fem(PAPER_ARM, 0.4, 7.533, t, 1 - np.exp(-10 * t), elements=256, estimate_error=False)
    assert r["info"]["stable"] is True  # the top element pole's Re is rounding (+5.6e-8 at |s_hat| = 3.3e6)
    assert np.all(np.isfinite(r["lambda"]))


def test_simulation_cost_follows_the_resolution():
    base = simulation_cost("modal", modes=128, samples=2001)
    assert simulation_cost("modal", modes=1024, samples=2001).seconds > 3 * base.seconds
    assert simulation_cost("modal", modes=128, samples=2001, estimate_error=False).seconds < base.seconds
    fem = [simulation_cost("fem", elements=e, samples=2001, estimate_error=False).seconds for e in (64, 256, 1024)]
    assert fem[0] < fem[1] < fem[2] and fem[2] > 60 > fem[0]  # O(E^3): 1024 elements beyond the budget
    assert simulation_cost("modal", compare=True).seconds > base.seconds
    # a sampled controller: one step per sample period (the interpreter loop), 3e5 periods beyond the budget
    sampled = simulation_cost("modal", modes=128, samples=2001, periods=3.0e5)
    assert sampled.seconds > 60 > simulation_cost("modal", modes=128, samples=2001, periods=3.0e3).seconds
    assert "sample periods" in sampled.what
