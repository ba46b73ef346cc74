"""Unilateral contact (docs/unilateral.md): events, both engines, the rigid limit, energy, the command line."""

from __future__ import annotations

import json

import numpy as np
import pytest
import scipy.linalg as sla

from flexarm import PAPER_ARM
from flexarm.simulate import simulate
from flexarm.simulate.fem import TipTerms, assemble, simulate_fem
from flexarm.simulate.unilateral import flights, simulate_unilateral

T02 = np.linspace(0.0, 0.2, 201)
YD = 1.0 - np.exp(-10.0 * T02)


def _main_flight(res):
    """(separation, re-contact, impact speed) of the longest flight."""
    return max(flights(res["events"]), key=lambda f: f[1] - f[0])


@pytest.fixture(scope="module")
def fig5():
    """Fig. 5 over 0..0.2 s with both engines on 16 elements (the fem engine's penalty 1e6 and 1e8 N/m)."""
    return {name: simulate_unilateral(PAPER_ARM, 0.4, 7.533, T02, YD, engine=eng, elements=16, penalty=pen)
            for name, eng, pen in (("modal", "modal", None), ("fem", "fem", 1e6), ("fem8", "fem", 1e8))}


def test_free_tip_modes_are_the_textbook_beams():
    """The flight model: with a huge hub inertia on the hub rotation (tau input) the clamped-free beam
    (beta l = 1.8751040687, 4.6940911330, 7.8547574382); with the hub inertia cancelled (u input) the
    pinned-free beam (a rigid rotation, then tan(beta) = tanh(beta): 3.9266023120, 7.0685827500)."""
    model = assemble(64, TipTerms(0.0, 0.0, 0.0, 0.0, 0.0))
    M = model.M.copy()
    M[0, 0] += 1e9 / model.h**2
    beta = np.sqrt(np.sqrt(sla.eigh(model.K, M, eigvals_only=True)[1:4]))
    np.testing.assert_allclose(beta, [1.8751040687, 4.6940911330, 7.8547574382], rtol=1e-7)
    w2 = sla.eigh(model.K, model.M, eigvals_only=True)
    assert abs(w2[0]) < 1e-15 * w2[-1]
    np.testing.assert_allclose(np.sqrt(np.sqrt(w2[1:3])), [3.9266023120, 7.0685827500], rtol=1e-7)


def test_fig5_lifts_off_and_lands(fig5):
    for name, r in fig5.items():
        info = r["info"]
        assert np.all(r["lambda"] >= 0.0), name
        assert info["separations"] >= 1
        sep, hit, v = _main_flight(r)
        # the long flight starts where the bilateral lambda first dips deeply (12.5 ms, docs/simulation.md 9)
        assert 0.0115 < sep < 0.0130 and 0.0630 < hit < 0.0645, (name, sep, hit)
        assert 0.04 < v < 0.06
        assert 3.2e-4 < info["largest_gap"] < 3.4e-4
        # separated: lambda = 0 and the gap column positive somewhere, zero in contact
        sepd = r["contact"] == 0
        assert np.any(r["gap"][sepd] > 0) and np.all(r["gap"][~sepd] == 0)


def test_engines_agree(fig5):
    """Mode switching (rigid surface, plastic impact) against the penalised FE model: the long flight to 5 us and
    0.1 %, converging as the penalty grows."""
    m, f6, f8 = (_main_flight(fig5[k]) for k in ("modal", "fem", "fem8"))
    for f, tol_t, tol_v in ((f6, 5e-5, 2e-3), (f8, 1e-5, 5e-4)):
        assert abs(f[1] - m[1]) < tol_t
        assert abs(f[2] - m[2]) < tol_v * m[2]
    g = [fig5[k]["info"]["largest_gap"] for k in ("modal", "fem", "fem8")]
    assert abs(g[1] - g[0]) < 1e-3 * g[0] and abs(g[2] - g[0]) < 1e-4 * g[0]
    # after the landing the two impact laws (plastic projection; the penalty's restitution e^-2 on the tip's
    # effective mass, docs/unilateral.md) leave the loop slightly apart at 16 elements (measured 2.3e-4 rad, 4.5e-3 N m)
    late = T02 > 0.1
    for key, tol in (("theta", 5e-4), ("u", 1e-2)):
        assert np.max(np.abs(fig5["fem8"][key][late] - fig5["modal"][key][late])) < tol


def test_energy_balance(fig5):
    for name, r in fig5.items():
        e = r["info"]["energy"]
        assert abs(e["relative_residual"]) < 1e-7, (name, e)
        assert e["work_hub_torque"] > 0
    # the plastic impacts of the modal engine dissipate, a little
    assert 0 < fig5["modal"]["info"]["energy"]["dissipated_impact"] < 1e-3 * fig5["modal"]["info"]["energy"][
        "work_hub_torque"]


def test_preloaded_manoeuvre_recovers_the_bilateral_loop():
    """Start at the steady state of 0.1 N (> the preload 0.0583 N): no separation, and the bilateral FE result."""
    p = 0.1
    t = np.linspace(0.0, 0.3, 301)
    yd = p + 1.0 - np.exp(-10.0 * t)
    bil = simulate_fem(PAPER_ARM, 0.4, 7.533, t, yd, elements=12, steady_lambda=p, estimate_error=False)
    mod = simulate_unilateral(PAPER_ARM, 0.4, 7.533, t, yd, engine="modal", elements=12, steady_lambda=p)
    assert mod["info"]["separations"] == 0
    assert np.max(np.abs(mod["lambda"] - bil["lambda"])) < 1e-8
    errs = []
    for pen in (1e6, 1e8):
        fem = simulate_unilateral(PAPER_ARM, 0.4, 7.533, t, yd, engine="fem", elements=12, steady_lambda=p,
                                  penalty=pen)
        assert fem["info"]["separations"] == 0
        errs.append(np.max(np.abs(fem["lambda"] - bil["lambda"])))
    assert errs[1] < 0.1 * errs[0] and errs[1] < 1e-4


def test_compliant_damped_surface():
    """A compliant, dissipative surface (no regularisation): the same model in both engines; truncated mode
    switching close to it; every dissipation in the energy balance."""
    arm = PAPER_ARM.replace(contact_stiffness=2e3, contact_damping=0.5, damping=1e-3)
    t = np.linspace(0.0, 0.3, 301)
    yd = 1.0 - np.exp(-10.0 * t)
    fem = simulate_unilateral(arm, 0.4, 7.533, t, yd, engine="fem", elements=12)
    mod = simulate_unilateral(arm, 0.4, 7.533, t, yd, engine="modal", elements=12, modes=12)
    assert fem["info"]["separations"] >= 1 and mod["info"]["separations"] >= 1
    assert np.max(np.abs(fem["lambda"] - mod["lambda"])) < 2e-3
    assert abs(fem["info"]["largest_gap"] - mod["info"]["largest_gap"]) < 1e-3 * fem["info"]["largest_gap"]
    for r in (fem, mod):
        e = r["info"]["energy"]
        assert abs(e["relative_residual"]) < 1e-7, e
        assert e["dissipated_contact_damping"] > 0 and e["dissipated_structural"] > 0
        assert np.all(r["lambda"] >= 0)


def test_simulate_api_and_refusals():
    r = simulate(0.4, 7.533, 0.08, contact="unilateral", elements=8, estimate_error=False)
    assert r.contact["separations"] >= 1 and "contact" in r.extra and "gap" in r.extra
    assert r.info["contact_law"] == "unilateral"
    for kwargs, word in ((dict(contact="sideways"), "contact"), (dict(contact="unilateral", method="product"),
                                                                   "method"),
                         (dict(contact="unilateral", delta_theta=-0.2), "delta_theta"),
                         (dict(penalty=1e6), "penalty"), (dict(contact="unilateral", penalty=0.1), "penalty")):
        with pytest.raises(Exception, match=word):
            simulate(0.4, 7.533, 0.05, elements=4, estimate_error=False, **kwargs)


def test_cli(run_cli, tmp_path):
    csv = tmp_path / "u.csv"
    code, out, err = run_cli("simulate", "--t-end", "0.08", "--contact", "unilateral", "--elements", "8",
                             "--csv", str(csv), "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["contact"]["separations"] >= 1 and d["contact"]["impact_velocities"]
    header = csv.read_text().splitlines()[0].split(",")
    assert header[-2:] == ["contact", "gap"]
    for args, word in ((["--contact", "sideways"], "--contact"), (["--penalty", "0.5"], "--penalty"),
                       (["--contact", "unilateral", "--method", "product"], "product")):
        code, out, err = run_cli("simulate", "--t-end", "0.01", *args)
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert code == 2 and len(lines) == 1 and word in lines[0] and "Traceback" not in err, err


def test_sampled_controller_on_the_unilateral_plant():
    """The HoldPlant with contact switching: Fig. 5 at 1 kHz lifts off and lands; preloaded (no separation) it
    converges with the mesh to the modal hold plant of docs/sampled.md."""
    from flexarm.model.static import static_solution
    from flexarm.simulate import SampledController
    from flexarm.simulate.reference import as_reference
    from flexarm.simulate.sampled import ModalHoldPlant, run_sampled
    from flexarm.simulate.unilateral import UnilateralHoldPlant

    r = simulate(0.4, 7.533, 0.3, contact="unilateral", elements=12, estimate_error=False,
                 controller=SampledController(1000.0), damping=1e-3)
    assert r.contact["separations"] >= 1 and np.all(r.lam >= 0) and "y_sample" in r.extra
    sep, land = r.contact["separation_times"], r.contact["contact_times"]
    assert any(0.011 < a < 0.014 for a in sep) and any(0.062 < b < 0.066 for b in land)
    arm, ctrl = PAPER_ARM.replace(damping=1e-3), SampledController(1000.0)
    t = np.linspace(0.0, 0.3, 301)
    ref = as_reference("0.2 + 1 - exp(-10*t)")
    s = static_solution(0.2, PAPER_ARM)
    exact = run_sampled(ModalHoldPlant(PAPER_ARM, 0.4, 64, 1e-3), ctrl, 0.4, 7.533, t, ref, u0=s.u, y0=s.y(0.4))
    errs = []
    for E in (8, 16):
        plant = UnilateralHoldPlant(arm, 0.4, elements=E)
        out = run_sampled(plant, ctrl, 0.4, 7.533, t, ref, u0=s.u, y0=s.y(0.4))
        assert not plant.sw.events
        errs.append(np.max(np.abs(out["u"] - exact["u"])))
    assert errs[1] < errs[0] / 8 and errs[1] < 5e-6


def test_free_tip_is_refused():
    with pytest.raises(Exception, match="contact_stiffness must be > 0"):
        simulate_unilateral(PAPER_ARM.replace(contact_stiffness=0.0), 0.4, 7.533, T02, YD, elements=4)


@pytest.mark.parametrize("engine", ["modal", "fem"])
def test_flights_and_counts_agree_with_the_contact_state(fig5, engine):
    """Every separation starts a flight that ends at a landing ("contact"); a touch (an impact after which the
    tip leaves at once) does not end it. The time separated is the time the contact column is 0."""
    r = fig5[engine]
    info, kinds = r["info"], [e["kind"] for e in r["events"]]
    lands = [e["time"] for e in r["events"] if e["kind"] == "contact"]
    open_end = 0 if info["in_contact_at_end"] else 1
    assert info["separations"] == kinds.count("separation") == len(lands) + open_end
    assert len(info["impact_velocities"]) == len(lands) + len(info["touch_times"])
    seq = [k for k in kinds if k != "touch"]
    assert all(a != b for a, b in zip(seq, seq[1:], strict=False))   # separation, landing, separation, ...
    fl = flights(r["events"])
    assert len(fl) == len(lands) and sum(b - a for a, b, _ in fl) <= info["time_separated"] + 1e-15
    dt = float(T02[1] - T02[0])
    off = float(np.sum(r["contact"][:-1] == 0) * dt)   # the output grid's view of the same time
    assert info["time_separated"] == pytest.approx(off, abs=2 * dt * (info["separations"] + 1))
