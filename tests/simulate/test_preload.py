"""The smallest preload (flexarm.simulate.preload): the exact minimum of lambda(t) of Fig. 5 and superposition."""

import numpy as np
import pytest

from flexarm import PAPER_ARM, G_lambda_u, G_yu
from flexarm.simulate import SampledController, simulate
from flexarm.simulate.preload import contact_preload
from flexarm.validation import InputError

K, KI = 0.4, 7.533


@pytest.fixture(scope="module")
def fig5_preload():
    return contact_preload(K, KI, 0.2, modes=48)


def _bromwich(func, th, c=-0.5, W=2e4, per_unit=40):
    w = np.linspace(-W, W, int(2 * W * per_unit) + 1)
    s = c + 1j * w
    return float(np.trapezoid(func(s) * np.exp(s * th), w).real / (2 * np.pi))


def test_minimum_against_an_independent_bromwich_inversion(fig5_preload):
    p = fig5_preload
    T, l = PAPER_ARM.T, PAPER_ARM.length
    gy, gl = G_yu(K), G_lambda_u()
    a = 10 * T
    exact = _bromwich(lambda s: gl(s) * KI * l / (s + KI * l * gy(s)) * (1 / s - 1 / (s + a)), p.min_time / T) + 1
    assert p.min_lambda == pytest.approx(exact, abs=2e-6)
    assert p.min_lambda == pytest.approx(-0.0582769387, abs=2e-9)
    assert p.min_time == pytest.approx(0.028667, abs=2e-6)
    assert p.error_bound < 1e-8
    # the three resolutions agree to the bound
    mins = [row["min_lambda"] for row in p.table]
    assert max(mins) - min(mins) < 1e-7 and abs(mins[2] - mins[1]) == pytest.approx(p.error_bound)


def test_preloads_by_superposition(fig5_preload):
    p = fig5_preload
    m = -p.min_lambda
    assert p.offset == pytest.approx(m) and p.pre_stress == pytest.approx(m)
    assert p.same_final == pytest.approx(m / (1 + m))
    # from the steady state at p with y_d = p + Eq. (31): lambda(t) = p + lambda_r(t) touches 0 at its minimum
    t = np.linspace(0.0, 0.1, 4001)
    r = simulate(K, KI, 0.1, steady_lambda=p.offset, reference=f"{p.offset!r} + 1 - exp(-10*t)", modes=48, t=t,
                 estimate_error=False)
    assert r.lam.min() == pytest.approx(0.0, abs=1e-7) and r.lam.min() > -1e-9
    # the same final force: start at p, go to 1 N
    q = p.same_final
    r = simulate(K, KI, 0.1, steady_lambda=q, reference=f"{q!r} + {1 - q!r} * (1 - exp(-10*t))", modes=48, t=t,
                 estimate_error=False)
    assert r.lam.min() == pytest.approx(0.0, abs=1e-7)
    # the main interval of lambda < 0
    a, b = max(p.negative, key=lambda ab: ab[1] - ab[0])
    assert a == pytest.approx(0.0125, abs=1e-4) and b == pytest.approx(0.0423, abs=1e-4)


def test_sampled_loop_preload_includes_the_intersample_minimum():
    c = SampledController(1000.0)
    p = contact_preload(K, KI, 0.1, modes=24, controller=c, damping=1e-3)
    r = simulate(K, KI, 0.1, modes=24, controller=c, damping=1e-3, t=np.linspace(0.0, 0.1, 101),
                 estimate_error=False)   # at the sample instants only
    assert p.min_lambda < r.lam.min() - 5e-3       # the ringing between samples goes deeper
    assert p.min_lambda == pytest.approx(-0.067455, abs=1e-5)


def test_bad_input():
    with pytest.raises(InputError, match="linear"):
        contact_preload(controller=SampledController(1000.0, torque_limit=1.0), damping=1e-3)
    with pytest.raises(InputError, match="modes"):
        contact_preload(modes=0)


def test_minimum_stays_inside_a_short_manoeuvre():
    """The zoom around the grid's minimum never leaves (0, t_end]; a t_end below the grid step is refused."""
    p = contact_preload(0.4, 7.533, 1e-4, modes=8)
    assert all(0.0 < row["min_time"] <= 1e-4 for row in p.table), p.table
    with pytest.raises(InputError, match="t_end = 2e-05 s is shorter than the 5e-05 s grid"):
        contact_preload(0.4, 7.533, 2e-5, modes=8)
