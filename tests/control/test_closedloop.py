"""Exact closed-loop poles of the integral force loop."""

from __future__ import annotations

import json
import math

import mpmath as mp
import numpy as np
import pytest

from flexarm import PAPER_ARM, InputError
from flexarm.control.continuation import characteristic
from flexarm.control.highmodes import yu_asymptotic_pole
from flexarm.control.locus import gain_root_locus
from flexarm.control.plant import YuPlant, truncated_plant
from flexarm.control.poles import closed_loop_poles, high_mode_study
from flexarm.control.regime import K_MINIMUM_PHASE, k_regime
from flexarm.control.stability import stability_degree
from flexarm.fileio import json_ready


@pytest.mark.parametrize("k", [0.4, 0.0, -2.0, 0.45])
@pytest.mark.parametrize("ki", [0.3, 7.533, 60.0])
def test_poles_satisfy_characteristic_equation_and_count(k, ki):
    cl = closed_loop_poles(k, ki, radius=600.0)
    assert cl.count_check["agree"]
    assert cl.count_check["winding_number"] == 2 * np.sum(cl.s_hat.imag > 0) + np.sum(cl.s_hat.imag == 0)
    assert np.max(cl.residual) <= 1e-10
    assert np.all(cl.s_hat.imag >= 0)
    assert np.all(np.diff(np.abs(cl.s_hat.imag)) >= 0)  # sorted by |Im|
    assert np.all(np.abs(cl.s_hat) <= 600.0)
    assert np.all(cl.s_hat.real < 0)  # k < 1/2: stable
    # no duplicates
    d = np.abs(cl.s_hat[:, None] - cl.s_hat[None, :]) + np.eye(len(cl)) * 1e9
    assert d.min() > 1e-6


def test_poles_against_mpmath_unscaled_equation():
    """1 + (k_I l / s) G_yu(s) = 0 with G_yu from its closed form in 30-digit arithmetic (independent of flexarm)."""
    k, ki = 0.4, 7.533
    l = PAPER_ARM.length
    cl = closed_loop_poles(k, ki, radius=300)
    with mp.workdps(30):
        _check_mp(cl.s_hat, k, ki, l)


def _check_mp(poles, k, ki, l):
    for p in poles:
        s = mp.mpc(p.real, p.imag)
        b = mp.sqrt(-1j * s)
        N = (1 - k) * (mp.cosh(b) * mp.sin(b) + mp.sinh(b) * mp.cos(b)) + k * (mp.sin(b) + mp.sinh(b))
        S = mp.sin(b) * mp.sinh(b)
        G = b / (2 * l) * N / S
        L = ki * l / s * G
        # relative to the size of the two terms: |1 + L| / (1 + |L|)
        assert abs(1 + L) / (1 + abs(L)) < 1e-10, p


def test_count_check_recovers_a_missed_pole():
    """A plant that hides one open-loop pole: continuation misses a closed-loop pole, the count finds it."""

    class Hiding(YuPlant):
        def mode_count(self, radius):  # report one mode too few
            return max(super().mode_count(radius) - 4, 0)

    plant = Hiding(0.4)
    cl = closed_loop_poles(plant, 7.533, radius=200.0)
    ref = closed_loop_poles(0.4, 7.533, radius=200.0)
    assert cl.count_check["agree"]
    assert cl.count_check["found_by_search"] >= 1
    assert len(cl) == len(ref)
    np.testing.assert_allclose(np.sort_complex(cl.s_hat), np.sort_complex(ref.s_hat), rtol=1e-10, atol=1e-10)


def test_closedloop_doctest_and_units():
    cl = closed_loop_poles(0.4, 7.533, radius=100)
    assert (len(cl), cl.count_check["agree"]) == (4, True)
    T = PAPER_ARM.T
    d = cl.to_dict()
    p = d["poles"][1]
    assert p["freq_rad_s"] == pytest.approx(p["im"] / T)
    assert p["damping"] == pytest.approx(-p["re"] / math.hypot(p["re"], p["im"]))
    assert d["stability_degree"] == pytest.approx(-max(q["re"] for q in d["poles"]))
    json.dumps(d)
    assert "integrator" in str(cl)


def test_high_mode_asymptotics_from_below():
    k, ki = 0.4, 7.533
    hm = high_mode_study(k, ki, 800)
    assert hm.approach == {"odd": "below", "even": "below"}
    n = hm.n
    B = n * np.pi
    # the two-term formula (with the B^-3 term) is accurate to O(K^4 / B^4)
    err = np.abs(hm.decay - hm.asymptotic)
    m = n >= 20
    assert np.all(err[m] <= 5.0 * ki**5 / B[m] ** 4)
    # and the decay tends to k_I (1-2k) (odd), k_I (even): last ones within 1e-5
    assert abs(hm.decay[-2] - ki * (1 - 2 * k)) < 1e-5
    assert abs(hm.decay[-1] - ki) < 1e-4
    # the complex asymptotic pole too
    p = yu_asymptotic_pole(n[m], k, ki)
    assert np.max(np.abs(p - hm.s_hat[m]) / ki**4 * B[m] ** 3) < 10.0


def test_stability_degree_covers_all_modes():
    sd = stability_degree(0.4, 7.533)
    assert sd.attained and sd.limited_by == "mode 1"
    assert sd.tail.infimum > sd.value
    # small gain: every mode moves by k_I l A_i/2 -> limit k_I (1-2k), approached from below
    sd2 = stability_degree(0.4, 0.01)
    assert 0.0 < sd2.value < 0.01 * 0.2
    assert sd2.value == pytest.approx(0.002, rel=1e-5)


def test_k_half_odd_modes_stay_on_axis():
    cl = closed_loop_poles(0.5, 5.0, radius=500)
    odd = cl.s_hat[(cl.mode > 0) & (cl.mode % 2 == 1)]
    assert odd.size >= 3
    np.testing.assert_allclose(odd.real, 0.0, atol=1e-9)
    np.testing.assert_allclose(odd.imag, (cl.mode[(cl.mode > 0) & (cl.mode % 2 == 1)] * np.pi) ** 2, rtol=1e-12)
    assert abs(cl.stability_degree.value) < 1e-9
    assert "1/2" in cl.warnings[0]


def test_k_above_half_unstable_limit_not_attained():
    sd = stability_degree(0.55, 2.0)
    assert sd.value == pytest.approx(2.0 * (1 - 2 * 0.55))
    assert not sd.attained and sd.limited_by == "high-mode limit"


def test_truncated_poles_converge_to_exact():
    k, ki = 0.4, 7.533
    ex = closed_loop_poles(k, ki, radius=100)
    target = ex.s_hat[:4]  # integrator, modes 1..3
    errs = []
    for N in (2, 4, 8, 16, 32, 64):
        ev = truncated_plant(k, N).closed_loop_poles(ki)
        ev = ev[ev.imag >= 0]
        errs.append(max(np.min(np.abs(ev - t)) for t in target))
    assert all(b < a for a, b in zip(errs, errs[1:], strict=False)), errs
    assert errs[-1] < 1e-3 * errs[0]
    # modal truncation (Eq. 26) converges too
    e2 = [max(np.min(np.abs(truncated_plant(k, N, kind="modes").closed_loop_poles(ki) - t)) for t in target)
          for N in (4, 64)]
    assert e2[1] < 0.1 * e2[0]


def test_truncated_plant_protocol_matches_eigenvalues():
    """The generic pole finder on a finite plant reproduces its 2N+1 eigenvalues (protocol reuse)."""
    tp = truncated_plant(0.4, 3)
    s = np.array([0.3 + 2j, -1 + 40j, 5 - 7j])
    num, den, dnum, dden = tp.num_den(s, derivative=True)
    np.testing.assert_allclose(num / den, tp(s), rtol=1e-12)
    h = 1e-6
    n1, d1 = tp.num_den(s + h)
    n0, d0 = tp.num_den(s - h)
    np.testing.assert_allclose((n1 / d1 - n0 / d0) / (2 * h), (dnum * den - num * dden) / den**2, rtol=1e-6)
    cl = closed_loop_poles(tp, 7.533, radius=1e4)
    ev = tp.closed_loop_poles(7.533)
    ev = ev[ev.imag >= -1e-12]
    assert cl.count_check["winding_number"] == 7 and len(cl) == 4
    np.testing.assert_allclose(np.sort_complex(cl.s_hat), np.sort_complex(ev), rtol=1e-9)


def test_characteristic_is_entire_at_open_loop_poles():
    plant = YuPlant(0.4)
    s = 1j * (np.arange(1, 6) * np.pi) ** 2
    chi = characteristic(plant, s, 2.0)
    assert np.all(np.isfinite(chi)) and np.all(np.abs(chi) > 0)


def test_input_checks():
    for bad in (0, -1, float("nan"), float("inf"), "x"):
        with pytest.raises(InputError, match="k_I"):
            closed_loop_poles(0.4, bad)
    with pytest.raises(InputError, match="radius"):
        closed_loop_poles(0.4, 1.0, radius=-1)
    assert k_regime(0.4) == (True, True, None)
    mp_, pas, msg = k_regime(0.59)
    assert not mp_ and not pas and "minimum-phase" in msg and f"{K_MINIMUM_PHASE:.6f}" in msg
    assert "passive" in k_regime(0.55)[2]


def test_gain_root_locus_small():
    loc = gain_root_locus(0.4, [0.1, 1.0, 7.533, 50.0], pairs=(1, 2), radius=120)
    assert loc.stable_for_all
    assert "every k_I > 0" in loc.verdict()
    assert set(loc.truncated) == {1, 2}
    assert loc.truncated[2].shape == (4, 5)
    fig = loc.figure()
    assert len(fig.axes) == 2
    json.dumps(json_ready(loc.to_dict()))


def test_cli_closedloop(run_cli, tmp_path):
    code, out, err = run_cli("closedloop", "--k", "0.4", "--ki", "7.533", "--radius", "200", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert {"poles", "stability_degree", "count_check"} <= set(d)
    assert {"re", "im", "freq_rad_s", "damping"} <= set(d["poles"][0])
    assert d["count_check"]["agree"]
    code, out, err = run_cli("closedloop", "--k", "0.4", "--ki", "0")
    assert code == 2 and err.startswith("Error:") and "k_I" in err and "Traceback" not in err
    code, out, err = run_cli("closedloop", "--k", "0.59", "--ki", "1", "--radius", "50")
    assert code == 0 and "minimum-phase" in err
    fig = tmp_path / "f4.png"
    code, out, err = run_cli("rootlocus", "gain", "--k", "0.4", "--out", fig, "--points", "4", "--pairs", "1",
                             "--radius", "100")
    assert code == 0, err
    assert fig.stat().st_size > 1000
    code, out, err = run_cli("rootlocus", "gain", "--k", "0.4", "--out", tmp_path / "bad.txt", "--points", "3")
    assert code == 2 and not (tmp_path / "bad.txt").exists()


def test_grid_equals_pointwise():
    from flexarm.control.stability import stability_degree_grid

    ks = [-1.0, 0.4]
    kis = [0.5, 3.0, 12.0]
    g = stability_degree_grid(ks, kis)
    ref = np.array([[stability_degree(k, x).value for x in kis] for k in ks])
    np.testing.assert_allclose(g, ref, rtol=1e-12, atol=1e-14)


def test_real_axis_breakaway_k_minus_two():
    """At k = -2 the first pair reaches the real axis (k_I ~ 1.6) and leaves it again: tracked exactly."""
    for ki in (1.5, 1.7, 3.0):
        cl = closed_loop_poles(-2.0, ki, radius=300)
        assert cl.count_check["agree"] and np.max(cl.residual) < 1e-10
        ev = truncated_plant(-2.0, 60).closed_loop_poles(ki)
        low = cl.s_hat[np.abs(cl.s_hat) < 30]
        assert all(np.min(np.abs(ev - p)) < 1e-3 * (1 + abs(p)) for p in low)


def test_integrator_pole_runs_to_minus_ki_squared():
    """On the negative real axis the integrator pole tends to -k_I^2 (1-k)^2 / 2 (docs/closedloop.md)."""
    cl = closed_loop_poles(0.4, 100.0, radius=3000, count_check=False)
    p = cl.s_hat[cl.mode == 0][0]
    assert p.imag == 0 and p.real == pytest.approx(-100.0**2 * 0.6**2 / 2, rel=1e-4)


def test_control_package_reexports_its_modules_names():
    """flexarm.control re-exports the public names of its small modules (the same objects)."""
    import importlib

    import flexarm.control as cl

    homes = {"armplant": ["ArmPlant", "arm_plant"],
             "baseline": ["BaselineStudy", "LambdaTauPlant", "baseline_poles", "baseline_study"],
             "continuation": ["PoleCountError", "characteristic"],
             "design": ["GainDesign", "design_ki"],
             "highmodes": ["TailBound", "yu_asymptotic_decay", "yu_asymptotic_pole", "yu_tail"],
             "locus": ["GainRootLocus", "gain_root_locus", "output_zero_omega"],
             "margins": ["LoopMargins", "loop_gain", "loop_margins"],
             "plant": ["TruncatedPlant", "YuPlant", "truncated_plant"],
             "poles": ["ClosedLoopPoles", "HighModeStudy", "closed_loop_poles", "high_mode_study"],
             "regime": ["K_MINIMUM_PHASE", "K_PASSIVE", "check_ki", "k_regime"],
             "robust": ["RobustPlant", "perturbed_plant", "robust_poles", "robust_stability_degree"],
             "robustbatch": ["robust_stability_degrees"],
             "stability": ["StabilityDegree", "StabilityDegrees", "stability_degree", "stability_degree_grid",
                           "stability_degrees"]}
    listed = []
    for mod, names in homes.items():
        home = importlib.import_module(f"flexarm.control.{mod}")
        for name in names:
            assert getattr(cl, name) is getattr(home, name), name
            assert name in home.__all__, name
        listed += names
    assert sorted(cl.__all__) == sorted(listed)


def test_gain_root_locus_figure_is_not_pyplot():
    """GainRootLocus.figure builds a matplotlib.figure.Figure without pyplot: nothing for the caller to close."""
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    loc = gain_root_locus(0.4, [0.5, 7.533], pairs=(1,), radius=100.0)
    before = plt.get_fignums()
    fig = loc.figure()
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    assert plt.get_fignums() == before


def test_cli_closedloop_warns_once_on_stderr(run_cli):
    """Outside the passive set the regime warning goes to stderr once and not to stdout."""
    msg = k_regime(0.55)[2]
    code, out, err = run_cli("closedloop", "--k", "0.55", "--ki", "1", "--radius", "100")
    assert code == 0
    assert err.count(msg) == 1 and err.startswith("Warning: ")
    assert msg not in out and "warning" not in out.lower()
    assert "stability degree" in out
