"""Unilateral contact: exact switched propagation vs scipy's solve_ivp with event detection, same model.

Case: Fig. 5 with a unilateral contact (paper's arm, k = 0.4, k_I = 7.533, y_d = 1 - exp(-10 t), 0..2 s, output
every 1 ms), the mode-switching engine on 8 elements (rigid surface: pinned contact modes, free-tip modes,
plastic impacts by projection). Peer: ``scipy.integrate.solve_ivp(method="DOP853", events=...)`` on the identical
phase matrices ``X' = A X + B r(t)``, with the same guards (contact force, tip deflection; terminal events at
the same hysteresis) and the same projection at every event, rtol = 1e-9, atol = 1e-12. Reported: the largest
differences in the long flight's separation and landing times [s] and impact velocity [m/s], and in lambda(t)
over 0.1..2 s [N] (after the early hops, whose number depends on the integrator's tolerance).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

sys.path.insert(0, str(Path(__file__).parent))
from _common import best_of, report  # noqa: E402

from flexarm import PAPER_ARM  # noqa: E402
from flexarm.simulate.unilateral import GUARD_TOL, _build, _project, flights, simulate_unilateral  # noqa: E402

K, KI, E = 0.4, 7.533, 8


def _long_flight(events):
    return max(flights(events), key=lambda f: f[1] - f[0])


def peer(t, yd):
    arm = PAPER_ARM
    contact, flight, Mf, _K, _c = _build(arm, "modal", K, KI, E, None, None)
    ff, T, l = arm.EI / arm.length**2, arm.T, arm.length
    tb, r_d = t / T, yd / ff
    gtol = GUARD_TOL * max(1.0, float(np.max(np.abs(r_d))))

    def r_at(s):
        return np.array([np.interp(s, tb, r_d), 0.0])

    def aug(ph, s, x):
        return np.concatenate([x, r_at(s), [0.0, 0.0]])

    lam = np.zeros(t.size)
    events = []
    ph, x, s0 = contact, np.zeros(contact.n), 0.0
    while s0 < tb[-1] - 1e-12:
        G = np.array(ph.guard)

        def guard(s, x, ph=ph, G=G):
            g = G @ aug(ph, s, x)
            return (g.min() if ph.name == "contact" else g.max()) + gtol
        guard.terminal, guard.direction = True, -1
        A, B = ph.A, ph.B
        sol = solve_ivp(lambda s, x, A=A, B=B: A @ x + B @ r_at(s), (s0, tb[-1]), x, method="DOP853",
                        t_eval=tb[(tb > s0) & (tb <= tb[-1])], events=guard, rtol=1e-9, atol=1e-12)
        for s, xs in zip(sol.t, np.asarray(sol.y).reshape(x.size, -1).T, strict=True):
            i = int(np.argmin(np.abs(tb - s)))
            lam[i] = max(0.0, float(ph.rows["lambda"] @ aug(ph, s, xs))) * (ph.name == "contact") * ff
        if sol.status != 1:
            break
        se, xe = float(sol.t_events[0][0]), sol.y_events[0][0]
        xa = aug(ph, se, xe)
        m = ph.Phi.shape[1]
        v_tip = float(ph.Phi[ph.Phi.shape[0] - 2] @ xe[m:2 * m]) * l / T
        new = flight if ph.name == "contact" else contact
        xn = _project(ph, new, xe, float(ph.rows["u"] @ xa), Mf)
        if new.name == "contact" and float(new.rows["lambda"] @ aug(new, se, xn)) < -1e-9:
            xn, new = _project(new, ph, xn, float(ph.rows["u"] @ xa), Mf), ph
        events.append({"time": se * T, "kind": "separation" if ph.name == "contact" else "contact",
                       "tip_velocity": v_tip})
        ph, x, s0 = new, xn, se
    return lam, events


def main():
    t = np.linspace(0.0, 2.0, 2001)
    yd = 1 - np.exp(-10 * t)
    run = lambda: simulate_unilateral(PAPER_ARM, K, KI, t, yd, engine="modal", elements=E)  # noqa: E731
    res = run()
    t_flex = best_of(run, repeat=2)
    out = {}

    def run_peer():
        out["lam"], out["events"] = peer(t, yd)

    t_peer = best_of(run_peer, repeat=1)
    a, b = _long_flight(res["events"]), _long_flight(out["events"])
    late = t >= 0.1
    rows = [{"elements": E, "flexarm_s": t_flex, "solve_ivp_s": t_peer, "ratio": t_peer / t_flex,
             "separations": res["info"]["separations"],
             "separations_peer": sum(e["kind"] == "separation" for e in out["events"]),
             "d_separation_s": abs(a[0] - b[0]), "d_landing_s": abs(a[1] - b[1]), "d_impact_m_s": abs(a[2] - b[2]),
             "max_diff_lambda_late_N": float(np.max(np.abs(res["lambda"][late] - out["lam"][late])))}]
    report("bench_unilateral", rows, notes="Same switched modal model and projection; the peer is scipy DOP853 with "
                                           "terminal events (rtol 1e-9). OPENBLAS_NUM_THREADS=1 recommended.")


if __name__ == "__main__":
    main()
