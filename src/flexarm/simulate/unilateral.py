r"""Unilateral contact: a tip that can lift off the surface, fly and hit it again (``docs/unilateral.md``).

The surface pushes and never pulls. In contact the force is ``lambda = max(0, K delta + c delta_t)``
(``delta = w(l)``, the penetration; K, c of the arm's ``[contact]`` table); separated, ``lambda = 0``
and the tip is free (the beam driven at the hub by the root moment u, tip free). Each phase is a linear
system ``X' = A X + B r(t)``, ``r = (y_d, d)`` linear between output samples, propagated **exactly** (matrix
exponential of the system augmented by ``r`` and ``r'``); the phase ends where its guard function changes
sign -- the contact force ``lambda`` in contact, ``-min(K delta, K delta + c delta_t)`` separated -- found by
scanning the guard at steps of an eighth of the shortest period of the phase's modes and refining the bracketed
root by safeguarded Newton on the exact solution (not by the output grid).

Two engines on the same cubic Hermite discretisation (:mod:`flexarm.simulate.fem`):

``"fem"``
    All dofs, the tip deflection free in both phases; the contact element (spring and dashpot on the tip
    deflection) is switched on and off. A rigid surface (the paper's arm, ``K = inf``) is regularised by a
    penalty spring ``K_reg`` (:data:`DEFAULT_PENALTY`; results converge as ``K_reg`` grows, measured in
    ``docs/unilateral.md``).
``"modal"``
    Mode switching: N contact modes (tip pinned on a rigid surface -- no regularisation --, or on the spring)
    and N free-tip modes, each with the quasi-static correction of the modes beyond N; at each event the state
    is projected onto the other basis in the mass inner product. On a rigid surface the projection is the
    impact law: the tip velocity is removed, with the smallest kinetic energy loss compatible with the
    constraint (a perfectly plastic impact of the discrete model; the loss tends to 0 as the mesh is refined).

Energies (work of the hub torque, kinetic and strain energy, contact-spring energy, dissipation in the
dashpot, the structural damping, at separations and at impacts) are integrated exactly by Van Loan's
formula on the same propagator; :func:`simulate_unilateral` returns their balance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from ..model.arm import Arm
from ..ranges import PENALTY_RANGE
from ..validation import InputError, check_finite, check_k, check_positive
from .fem import TipTerms, _outputs, assemble, tip_terms

__all__ = ["CONTACT_LAWS", "DEFAULT_PENALTY", "ENGINES", "MAX_EVENTS", "UnilateralHoldPlant", "flights",
           "simulate_unilateral", "summarise_events"]

CONTACT_LAWS = ("bilateral", "unilateral")
ENGINES = ("modal", "fem")
#: penalty stiffness of a rigid surface in the fem engine [N/m]
DEFAULT_PENALTY = 1e6
#: damping ratio of the penalty contact mode (the tip's effective mass on the penalty spring): critical, so that
#: the penalty tends to the perfectly plastic impact of the discrete model as K_reg grows
PENALTY_DAMPING = 1.0
#: a guard changes sign when it falls below -GUARD_TOL (dimensionless force EI/l^2, times the largest reference
#: if above 1): dips shallower than this are not events
GUARD_TOL = 1e-10
#: more events than this (chatter) stop the run with an error
MAX_EVENTS = 5000
#: guard samples per shortest modal period of a phase
_SAMPLES_PER_PERIOD = 8
_OUT_KEYS = ("lambda", "y", "u", "tau", "shear", "theta", "theta_dot", "theta_ddot", "moment", "tipdef")


@dataclass
class _Phase:
    """One linear phase in its own coordinates ``X = [a, a_t, xi]`` with ``q = Phi a + r_res u``."""

    name: str            # "contact" or "flight"
    A: np.ndarray        # (n, n)
    B: np.ndarray        # (n, 2) on r = (y_d, d)
    rows: dict           # output rows on the augmented state [X, r, r']
    guard: object        # callable(values dict) -> guard value, and its rows
    Phi: np.ndarray      # (nf, N) basis in the flight dofs
    r_res: np.ndarray    # (nf,) quasi-static correction per unit u
    M: np.ndarray        # reduced mass
    energy: dict         # quadratic forms on the augmented state: "kin", "strain", "spring"; "power", "d_struct", ...
    omega_max: float
    K_hat: float = math.inf
    Kr: np.ndarray | None = None   # reduced stiffness and input vector (the static state under a held u)
    er: np.ndarray | None = None

    @property
    def n(self) -> int:
        return self.A.shape[0]


def _aug(phase: _Phase) -> np.ndarray:
    n = phase.n
    At = np.zeros((n + 4, n + 4))
    At[:n, :n] = phase.A
    At[:n, n:n + 2] = phase.B
    At[n:n + 2, n + 2:] = np.eye(2)
    return At


def _embed(model_r, nf: int) -> np.ndarray:
    """Matrix taking the free dofs of a pinned-tip model into the flight model's free dofs."""
    S = np.zeros((nf, model_r.free.size))
    tip = nf - 2
    idx = [i for i in range(nf) if i != tip]
    S[idx, np.arange(model_r.free.size)] = 1.0
    return S


def _phase(name, model, S, N, k, ki, eps, K_hat, c_c, hold=False) -> _Phase:
    """Closed loop of one phase on ``model`` (its dofs embedded in the flight dofs by S), N modes (None: all dofs)."""
    M, K, C, e = model.M, model.K, model.C, model.e
    nd = e.size
    forms = _outputs(model, k=k, eps_hat=eps, delta=0.0)
    if N is None or N >= nd:
        Phi = np.eye(nd)
        res = np.zeros(nd)
        Mr, Kr, Cr, er = M, K, C, e
    else:
        w2, V = sla.eigh(K, M)
        order = np.argsort(w2)
        w2, V = w2[order], V[:, order]
        Phi = V[:, :N]
        elastic = np.arange(N, nd)
        res = V[:, elastic] @ ((V[:, elastic].T @ e) / w2[elastic])   # flexibility of the modes beyond N
        Mr, Kr, Cr, er = np.eye(N), Phi.T @ K @ Phi, Phi.T @ C @ Phi, Phi.T @ e
    m = Phi.shape[1]
    Minv = np.linalg.inv(Mr)
    # rows on X = [a, a_t, xi] plus the input coefficient (u = xi + d) of an output form (cq, ca, cv, cu)

    def row(form):
        cq, ca, cv, cu = (np.asarray(c_, dtype=float) for c_ in form)
        cqP, caP, cvP = cq @ Phi, ca @ Phi, cv @ Phi
        ra = cqP - caP @ Minv @ Kr
        rv = cvP - caP @ Minv @ Cr
        ru = float(cq @ res + caP @ Minv @ er + cu)
        return ra, rv, ru

    n = 2 * m + 1
    A = np.zeros((n, n))
    B = np.zeros((n, 2))
    A[:m, m:2 * m] = np.eye(m)
    A[m:2 * m, :m] = -Minv @ Kr
    A[m:2 * m, m:2 * m] = -Minv @ Cr
    A[m:2 * m, 2 * m] = Minv @ er
    B[m:2 * m, 1] = Minv @ er
    ya, yv, yu = row(forms["y"])
    if hold:   # a held input: xi = u is constant between the jumps of a sampled controller
        B[:] = 0.0
    else:
        A[2 * m, :m], A[2 * m, m:2 * m], A[2 * m, 2 * m] = -ki * ya, -ki * yv, -ki * yu
        B[2 * m] = [ki, -ki * yu]

    def aug_row(form):
        ra, rv, ru = row(form)
        return np.concatenate([ra, rv, [ru], [0.0, ru, 0.0, 0.0]])

    z = np.zeros(nd)
    tipdef = np.zeros(nd)
    if model.rigid:
        tipdef_form = (z, z, z, 0.0)
    else:
        tipdef[model.tip_dof] = 1.0
        tipdef_form = (tipdef, z, z, 0.0)
    rows = {key: aug_row(forms[key]) for key in ("lambda", "y", "u", "tau", "shear", "theta", "theta_dot",
                                                  "theta_ddot", "moment")}
    rows["tipdef"] = aug_row(tipdef_form)
    tipvel = aug_row((z, z, tipdef, 0.0))
    yd_row = np.zeros(n + 4)
    yd_row[n] = 1.0
    rows["y_d"] = yd_row
    # guards: contact -> lambda >= 0; flight -> -min(K delta, K delta + c delta_t) >= 0 (delta = -gap)
    if name == "contact":
        guards = [rows["lambda"]]
    else:
        kk = 1.0 if math.isinf(K_hat) else K_hat
        guards = [-kk * rows["tipdef"]]
        if c_c > 0 and not math.isinf(K_hat):
            guards.append(-(kk * rows["tipdef"] + c_c * tipvel))
    # energies (quadratic forms on the augmented state)
    Z = np.zeros((n + 4, n + 4))

    def block(Mq, where):
        Q = Z.copy()
        sl = slice(0, m) if where == "a" else slice(m, 2 * m)
        Q[sl, sl] = Mq
        return Q

    kin = block(Mr, "v") / 2
    Kbeam_r = Phi.T @ model.K_beam @ Phi
    strain = block(Kbeam_r, "a") / 2
    spring = Z.copy()
    if name == "contact" and not model.rigid:
        w_tip = np.zeros(n + 4)  # the Galerkin tip deflection (without the quasi-static correction)
        w_tip[:m] = tipdef @ Phi
        spring = 0.5 * K_hat * np.outer(w_tip, w_tip)
    th_dot = rows["theta_dot"]
    hub = 0.5 * eps * np.outer(th_dot, th_dot)
    u_row = rows["u"]
    power = 0.5 * (np.outer(u_row, th_dot) + np.outer(th_dot, u_row))
    d_struct = block(Phi.T @ (model.tip.c_hat * model.K_beam if model.tip else 0 * model.K_beam) @ Phi, "v")
    d_dash = Z.copy()
    if name == "contact" and not model.rigid and c_c > 0:
        d_dash = c_c * np.outer(tipvel, tipvel)
    energy = {"kin": kin, "hub": hub, "strain": strain, "spring": spring, "power": power, "d_struct": d_struct,
              "d_dash": d_dash}
    w = np.abs(np.linalg.eigvals(A))
    return _Phase(name, A, B, rows, guards, S @ Phi, S @ res, Mr, energy, float(np.max(w)), K_hat, Kr, er)


def _build(arm: Arm, engine: str, k: float, ki: float, E: int, N, penalty: float | None, hold: bool = False):
    """The contact and flight phases of the engine, and the mass matrix of the flight dofs."""
    base = tip_terms(arm) or TipTerms()
    if base.K_hat == 0:
        raise InputError("contact_stiffness must be > 0 for the force loop (the tip is free without a contact spring)")
    eps = arm.epsilon
    K_hat, c_c = base.K_hat, base.c_c
    flight_model = assemble(E, TipTerms(base.mu_M, base.mu_J, 0.0, 0.0, base.c_hat))
    nf = flight_model.free.size
    if engine == "fem" or not base.rigid:
        if base.rigid:
            K_hat = penalty * arm.length**3 / arm.EI
            m_tip = 1.0 / np.linalg.inv(flight_model.M)[flight_model.tip_dof, flight_model.tip_dof]
            c_c = 2.0 * PENALTY_DAMPING * math.sqrt(K_hat * m_tip)
        contact_model = assemble(E, TipTerms(base.mu_M, base.mu_J, K_hat, c_c, base.c_hat))
        S = np.eye(nf)
    else:
        contact_model = assemble(E, TipTerms(base.mu_M, base.mu_J, math.inf, 0.0, base.c_hat))
        S = _embed(contact_model, nf)
    Nm = None if engine == "fem" else N
    contact = _phase("contact", contact_model, S, Nm, k, ki, eps, K_hat, c_c, hold)
    flight = _phase("flight", flight_model, np.eye(nf), Nm, k, ki, eps, K_hat, c_c, hold)
    return contact, flight, flight_model.M, K_hat, c_c


class _Propagator:
    """Exact propagation of one phase over a step h, its guard samples and energy integrals (cached per h)."""

    def __init__(self, phase: _Phase, integrals: bool = False):
        self.phase = phase
        self.At = _aug(phase)
        #: rows whose integrals over a step are wanted (the measured forces of a sampled controller)
        self.lin = np.array([phase.rows["lambda"], phase.rows["shear"]]) if integrals else None
        self.G = np.array(phase.guard)
        self.cache = {}
        self.gap_scale = 1.0 if math.isinf(phase.K_hat) or phase.K_hat == 0 else phase.K_hat
        self.dt_max = (2 * math.pi / phase.omega_max) / _SAMPLES_PER_PERIOD if phase.omega_max > 0 else math.inf

    def step(self, h: float, scan: bool = True, keep: bool = True):
        key = float(f"{h:.12e}")  # output steps equal to 12 digits share one propagator
        got = self.cache.get(key) if scan else None
        if got is not None:
            return got
        # 2^p substeps no longer than dt_max: the guard rows at every substep, the propagator and the energy
        # integrals by doubling (Van Loan's formula on the substep, where |A| dt is small)
        p = max(0, math.ceil(math.log2(max(1.0, h / self.dt_max))))
        m = 2**p
        dt = h / m
        nn = self.At.shape[0]
        names = [name for name in ("power", "d_struct", "d_dash") if np.any(self.phase.energy[name])]
        sub = None
        ints = {name: None for name in ("power", "d_struct", "d_dash")}
        if names:
            VL = np.zeros((nn * (1 + len(names)), nn * (1 + len(names))))
            for i, name in enumerate(names):
                VL[nn * i:nn * (i + 1), nn * i:nn * (i + 1)] = -self.At.T
                VL[nn * i:nn * (i + 1), nn * len(names):] = self.phase.energy[name]
            VL[nn * len(names):, nn * len(names):] = self.At
            EV = sla.expm(VL * dt)
            sub = EV[nn * len(names):, nn * len(names):]
            for i, name in enumerate(names):
                ints[name] = sub.T @ EV[nn * i:nn * (i + 1), nn * len(names):]
        else:
            sub = sla.expm(self.At * dt)
        if scan:
            Rs = np.empty((m, *self.G.shape))
            row = self.G
            for j in range(m):
                row = row @ sub
                Rs[j] = row
        else:
            Rs = None
        Lr = None
        if self.lin is not None:   # int_0^dt e^{A s} ds from the block matrix [[A, I], [0, 0]]
            LB = np.zeros((2 * nn, 2 * nn))
            LB[:nn, :nn] = self.At
            LB[:nn, nn:] = np.eye(nn)
            Lr = self.lin @ sla.expm(LB * dt)[:nn, nn:]
        F = sub
        for _ in range(p):
            for name in names:
                ints[name] = ints[name] + F.T @ ints[name] @ F
            if Lr is not None:
                Lr = Lr + Lr @ F   # int_0^{2s} = int_0^s + e^{A s} int_0^s (they commute)
            F = F @ F
        ints["lin"] = Lr
        got = (F, Rs, np.linspace(h / m, h, m), ints)
        if scan and keep:
            if len(self.cache) >= 64:
                self.cache.clear()
            self.cache[key] = got
        return got

    def reduce(self, G):
        """The guard from its rows: contact holds while lambda >= 0; flight while K delta < 0 or
        K delta + c delta_t < 0 (the largest of their negatives > 0)."""
        return G.min(axis=1) if self.phase.name == "contact" else G.max(axis=1)

    def state_at(self, Xa, tau):
        return sla.expm(self.At * tau) @ Xa

    def guard(self, Xa, tau):
        X = self.state_at(Xa, tau)
        g = self.G @ X
        dg = self.G @ (self.At @ X)
        i = int(np.argmin(g)) if self.phase.name == "contact" else int(np.argmax(g))
        return float(g[i]), float(dg[i]), X


def _root(prop: _Propagator, Xa, ta, tb, ga, gb):
    """Root of the (smallest) guard in [ta, tb] (ga >= 0 > gb): Newton on the exact solution, kept in the bracket
    (regula falsi start, bisection when a step leaves it); converged when the step is below 1e-13 of the time."""
    a, b = ta, tb
    t = a + (b - a) * ga / (ga - gb) if ga - gb > 0 else 0.5 * (a + b)
    for _ in range(60):
        g, dg, _X = prop.guard(Xa, t)
        if g >= 0:
            a = t
        else:
            b = t
        tn = t - g / dg if dg != 0 else 0.5 * (a + b)
        if not a <= tn <= b:
            tn = 0.5 * (a + b)
        done = abs(tn - t) <= 1e-13 * max(1.0, t) or b - a <= 1e-13 * max(1.0, b)
        t = tn
        if done:
            break
    return t


def _project(frm: _Phase, to: _Phase, X, u, Mf):
    """State of phase ``frm`` in the coordinates of ``to`` (mass-inner-product projection of q and q_t)."""
    m1 = frm.Phi.shape[1]
    a, v, xi = X[:m1], X[m1:2 * m1], X[2 * m1]
    q = frm.Phi @ a + frm.r_res * u
    qt = frm.Phi @ v
    Pt = to.Phi
    G = Pt.T @ Mf @ Pt
    a2 = np.linalg.solve(G, Pt.T @ Mf @ (q - to.r_res * u))
    v2 = np.linalg.solve(G, Pt.T @ Mf @ qt)
    return np.concatenate([a2, v2, [xi]])


def _energy(phase: _Phase, Xa, hub: bool = True) -> float:
    e = phase.energy
    Q = e["kin"] + e["strain"] + e["spring"] + (e["hub"] if hub else 0.0)
    return float(Xa @ Q @ Xa)


class _Switched:
    """The two phases and the event logic: :meth:`advance` propagates over [t0, t1] through every event."""

    def __init__(self, props, contact, flight, Mf, gtol, T, l, uf):
        self.props, self.contact, self.flight, self.Mf = props, contact, flight, Mf
        self.gtol, self.T, self.l, self.uf = gtol, T, l, uf
        self.ph = contact
        self.events: list[dict] = []
        self.en = {"work_u": 0.0, "d_struct": 0.0, "d_dash": 0.0, "d_separation": 0.0, "d_impact": 0.0,
                   "int_lambda": 0.0, "int_shear": 0.0}
        self.gmax = 0.0

    def _accumulate(self, Xa, ints):
        for name, key in (("power", "work_u"), ("d_struct", "d_struct"), ("d_dash", "d_dash")):
            if ints[name] is not None:
                self.en[key] += float(Xa @ ints[name] @ Xa)
        if ints.get("lin") is not None:
            il, ish = ints["lin"] @ Xa
            self.en["int_lambda"] += float(il)
            self.en["int_shear"] += float(ish)

    def advance(self, Xa, t0: float, t1: float, keep: bool = True):
        """The augmented state at t1 from Xa at t0 (dimensionless times), switching phases at every event."""
        tc = t0
        while True:
            ph = self.ph
            prop = self.props[ph.name]
            F, Rs, taus, ints = prop.step(t1 - tc, keep=keep and tc == t0)
            g = prop.reduce(Rs @ Xa)
            # an event: the guard falls below -gtol (a hysteresis: grazing at the rounding level is no event)
            neg = np.nonzero(g < -self.gtol)[0]
            if ph.name == "flight":
                self.gmax = max(self.gmax, float(np.max(Rs[:, 0] @ Xa)) / prop.gap_scale)
            if neg.size == 0:
                self._accumulate(Xa, ints)
                return F @ Xa
            j = int(neg[0])
            nonneg = np.nonzero(g[:j] >= 0)[0]
            jp = int(nonneg[-1]) if nonneg.size else -1
            ta = taus[jp] if jp >= 0 else 0.0
            ga = g[jp] if jp >= 0 else 0.0
            te = _root(prop, Xa, ta, taus[j], max(ga, 0.0), g[j])
            _F2, _Rs2, _t2, ints2 = prop.step(te, scan=False)
            self._accumulate(Xa, ints2)
            Xe = prop.state_at(Xa, te)
            Ebefore = _energy(ph, Xe, hub=False)  # the hub's jump is the work of tau
            new = self.flight if ph.name == "contact" else self.contact
            u_e = float(ph.rows["u"] @ Xe)
            v_tip = _tip_velocity(ph, Xe)
            Xn = _project(ph, new, Xe[:ph.n], u_e, self.Mf)
            Xna = np.concatenate([Xn, Xe[ph.n:]])
            kind = "separation" if ph.name == "contact" else "contact"
            if new.name == "contact" and float(new.rows["lambda"] @ Xna) < -1e-9 * max(1.0, abs(u_e)):
                # a plastic impact after which the surface would have to pull: the tip leaves at once with the
                # projected (tip-at-rest) state
                Xn = _project(new, ph, Xn, u_e, self.Mf)
                Xna = np.concatenate([Xn, Xe[ph.n:]])
                new = ph
                kind = "touch"   # an impact that does not end the flight
            loss = Ebefore - _energy(new, Xna, hub=False)
            self.en["d_separation" if kind == "separation" else "d_impact"] += loss
            self.events.append({"time": float((tc + te) * self.T), "kind": kind,
                                "tip_velocity": v_tip * self.l / self.T, "energy_loss": loss * self.uf})
            if len(self.events) > MAX_EVENTS:
                raise InputError(f"more than {MAX_EVENTS} contact events by t = {(tc + te) * self.T:.6g} s (the "
                                 "tip chatters on the surface); shorten t_end or add contact damping")
            self.ph, Xa = new, Xna
            tc = tc + te
            if t1 - tc <= 1e-14 * max(1.0, t1):
                return Xa


def simulate_unilateral(arm: Arm, k: float, ki: float, t, y_d, *, engine: str = "modal", elements: int = 32,
                        modes: int | None = None, penalty: float | None = None, steady_lambda: float | None = None,
                        disturbance=None) -> dict:
    r"""Closed loop of Eq. (28) with a unilateral contact (the tip may leave the surface).

    Parameters
    ----------
    arm : Arm
    k, ki : float
        Output weight (k < 1) and integral gain (> 0).
    t : array_like
        Output times [s], strictly increasing from 0.
    y_d : array_like
        Reference [N] at ``t``, linear between samples.
    engine : {"modal", "fem"}
        Mode switching (contact and free-tip modes, projection at events) or the full FE model with a switched
        contact element.
    elements : int
        Cubic Hermite elements of the discretisation (both engines).
    modes : int, optional
        Modes kept per phase by the modal engine (default: all of the mesh).
    penalty : float, optional
        Penalty stiffness [N/m] of a rigid surface in the fem engine (default :data:`DEFAULT_PENALTY`).
    steady_lambda : float, optional
        Start from the (bilateral) steady state with this contact force [N] > 0 instead of rest.
    disturbance : array_like, optional
        Input disturbance d(t) [N m] at ``t``.

    Returns
    -------
    dict
        Signals ``t, lambda, y, y_d, u, tau, shear, theta, theta_dot, theta_ddot, vxx0, contact, gap`` (SI),
        ``events`` (list of dicts: time, kind, impact velocity) and ``info`` (counts, energies).
    """
    if engine not in ENGINES:
        raise InputError(f"engine must be one of {', '.join(ENGINES)}, got {engine!r}")
    k = check_k(k)
    ki = check_positive("ki", ki)
    pen = DEFAULT_PENALTY if penalty is None else PENALTY_RANGE.check("penalty", penalty)
    t = np.asarray(t, dtype=float)
    yd = np.asarray(y_d, dtype=float) * np.ones_like(t)
    d = np.zeros_like(t) if disturbance is None else np.asarray(disturbance, dtype=float) * np.ones_like(t)
    l, EI, T = arm.length, arm.EI, arm.T
    ff, uf = EI / l**2, EI / l
    contact, flight, Mf, K_hat, c_c = _build(arm, engine, k, ki, int(elements), modes, pen)
    props = {"contact": _Propagator(contact), "flight": _Propagator(flight)}
    tb = t / T
    R = np.column_stack([yd / ff, d / uf])
    slopes = np.diff(R, axis=0) / np.diff(tb)[:, None]

    # initial state: rest (tip on the surface, lambda = 0) or the steady state of a force
    ph = contact
    X = np.zeros(ph.n)
    if steady_lambda is not None:
        lam0 = check_finite("steady_lambda", steady_lambda)
        if lam0 < 0:
            raise InputError(f"steady_lambda must be >= 0 with a unilateral contact, got {lam0!r}")
        X = np.linalg.solve(ph.A, -ph.B @ np.array([lam0 / ff, R[0, 1]]))
    nt = t.size
    out = {key: np.empty(nt) for key in _OUT_KEYS}
    state = np.empty(nt)

    def record(i, phase, Xa):
        for key in _OUT_KEYS:
            out[key][i] = phase.rows[key] @ Xa
        state[i] = 1.0 if phase.name == "contact" else 0.0

    Xa = np.concatenate([X, R[0], slopes[0]])
    E0 = _energy(ph, Xa)
    hub0 = float(Xa @ ph.energy["hub"] @ Xa)
    record(0, ph, Xa)

    gtol = GUARD_TOL * max(1.0, float(np.max(np.abs(R[:, 0]))))
    sw = _Switched(props, contact, flight, Mf, gtol, T, l, uf)
    sw.ph = ph
    for i in range(nt - 1):
        Xa = np.concatenate([Xa[:sw.ph.n], R[i], slopes[i]])
        Xa = sw.advance(Xa, tb[i], tb[i + 1])
        record(i + 1, sw.ph, Xa)
    ph, events, en, gmax = sw.ph, sw.events, sw.en, [sw.gmax]
    E1 = _energy(ph, Xa)
    hub1 = float(Xa @ ph.energy["hub"] @ Xa)
    lam = out["lambda"] * ff
    tipdef = out["tipdef"] * l
    gap = np.where(state > 0, 0.0, np.maximum(0.0, -tipdef))
    res = {
        "t": t, "lambda": np.where(state > 0, np.maximum(lam, 0.0), 0.0), "y": out["y"] * ff, "y_d": yd.copy(),
        "u": out["u"] * uf,
        "tau": out["tau"] * uf, "shear": out["shear"] * ff, "theta": out["theta"], "theta_dot": out["theta_dot"] / T,
        "theta_ddot": out["theta_ddot"] / T**2, "vxx0": out["moment"] / l, "contact": state, "gap": gap,
        "tip_deflection": tipdef,
    }
    work_tau = en["work_u"] + hub1 - hub0  # tau theta_t = d/dt(I_h theta_t^2 / 2) + u theta_t
    dissip = en["d_struct"] + en["d_dash"] + en["d_separation"] + en["d_impact"]
    balance = {"work_hub_torque": work_tau * uf, "energy_change": (E1 - E0) * uf,
               "dissipated_structural": en["d_struct"] * uf, "dissipated_contact_damping": en["d_dash"] * uf,
               "dissipated_separation": en["d_separation"] * uf, "dissipated_impact": en["d_impact"] * uf,
               "initial_energy": E0 * uf, "final_energy": E1 * uf}
    resid = work_tau - (E1 - E0) - dissip
    scale = max(abs(work_tau), abs(E1 - E0), dissip, 1e-300)
    balance["residual"] = resid * uf
    balance["relative_residual"] = resid / scale
    res["events"] = events
    res["info"] = {"engine": f"{engine}, unilateral", "elements": int(elements),
                   "modes": None if engine == "fem" else (contact.Phi.shape[1], flight.Phi.shape[1]),
                   "penalty": pen if (engine == "fem" and math.isinf((tip_terms(arm) or TipTerms()).K_hat)) else None,
                   "energy": balance, **summarise_events(events, t, state, gap)}
    res["info"]["largest_gap"] = max(res["info"]["largest_gap"], gmax[0] * l)
    return res


class UnilateralHoldPlant:
    """A :class:`~flexarm.simulate.sampled.HoldPlant` with a unilateral contact, for a sampled controller.

    The switched model of :func:`simulate_unilateral` (``engine`` "modal" or "fem" on ``elements`` elements) with
    the integrator frozen: ``u`` is a state, constant between the jumps of the zero-order hold. Events (separations,
    landings) are found inside :meth:`segment` as in the continuous loop; the integrals of the measured forces
    over a stretch are exact (``int_0^dt e^{A s} ds`` by the block-matrix exponential, doubled with the propagator).
    Outputs: ``lambda, y, shear, theta, theta_dot, theta_ddot, tau`` and the extra columns ``contact``, ``gap``.
    """

    def __init__(self, arm: Arm, k: float, *, engine: str = "modal", elements: int = 16, modes: int | None = None,
                 penalty: float | None = None):
        if engine not in ENGINES:
            raise InputError(f"engine must be one of {', '.join(ENGINES)}, got {engine!r}")
        self.arm, self.k = arm, check_k(k)
        pen = DEFAULT_PENALTY if penalty is None else PENALTY_RANGE.check("penalty", penalty)
        contact, flight, Mf, _K, _c = _build(arm, engine, self.k, 0.0, int(elements), modes, pen, hold=True)
        self.phases = {"contact": contact, "flight": flight}
        props = {name: _Propagator(ph, integrals=True) for name, ph in self.phases.items()}
        l, EI, T = arm.length, arm.EI, arm.T
        self.ff, self.uf, self.T, self.l = EI / l**2, EI / l, T, l
        self.sw = _Switched(props, contact, flight, Mf, GUARD_TOL, T, l, self.uf)

    def start(self, u0: float) -> dict:
        ph = self.phases["contact"]
        m = ph.Phi.shape[1]
        xi = float(u0) / self.uf
        X = np.zeros(ph.n)
        if xi:
            X[:m] = np.linalg.solve(ph.Kr, ph.er) * xi
        X[2 * m] = xi
        return {"ph": "contact", "X": X, "t": 0.0, "u": float(u0)}

    def jump(self, state: dict, u_new: float) -> dict:
        X = state["X"].copy()
        X[-1] = float(u_new) / self.uf
        return {"ph": state["ph"], "X": X, "t": state["t"], "u": float(u_new)}

    def _outs(self, name: str, Xas) -> dict:
        ph = self.phases[name]
        Xas = np.atleast_2d(Xas)
        v = {key: Xas @ ph.rows[key] for key in ("lambda", "y", "shear", "theta", "theta_dot", "theta_ddot", "tau",
                                                  "tipdef")}
        on = name == "contact"
        return {"lambda": np.maximum(v["lambda"], 0.0) * self.ff if on else 0.0 * v["lambda"],
                "y": v["y"] * self.ff, "shear": v["shear"] * self.ff, "theta": v["theta"],
                "theta_dot": v["theta_dot"] / self.T, "theta_ddot": v["theta_ddot"] / self.T**2,
                "tau": v["tau"] * self.uf, "contact": np.full(Xas.shape[0], 1.0 if on else 0.0),
                "gap": np.zeros(Xas.shape[0]) if on else np.maximum(0.0, -v["tipdef"] * self.l)}

    def outputs(self, state: dict) -> dict:
        return self._outs(state["ph"], np.concatenate([state["X"], np.zeros(4)]))

    def segment(self, state: dict, dt: float, offsets=None):
        sw = self.sw
        sw.ph = self.phases[state["ph"]]
        sw.en["int_lambda"] = sw.en["int_shear"] = 0.0
        Xa = np.concatenate([state["X"], np.zeros(4)])
        t0 = state["t"]
        rows, names, prev = [], [], 0.0
        for o in ([] if offsets is None else np.asarray(offsets, dtype=float)):
            o = min(max(float(o), 0.0), dt)
            if o > prev:
                Xa = sw.advance(Xa, t0 + prev, t0 + o)
                prev = o
            rows.append(Xa.copy())
            names.append(sw.ph.name)
        if dt > prev:
            Xa = sw.advance(Xa, t0 + prev, t0 + dt)
        outs = None
        if rows:
            parts = [self._outs(nm, r) for nm, r in zip(names, rows, strict=True)]
            outs = {key: np.concatenate([np.ravel(p[key]) for p in parts]) for key in parts[0]}
        ints = {"lambda": sw.en["int_lambda"] * self.ff, "shear": sw.en["int_shear"] * self.ff}
        return {"ph": sw.ph.name, "X": Xa[:sw.ph.n], "t": t0 + dt, "u": state["u"]}, outs, ints


def _tip_velocity(phase: _Phase, Xa) -> float:
    m = phase.Phi.shape[1]
    tip = phase.Phi.shape[0] - 2
    return float(phase.Phi[tip] @ Xa[m:2 * m])


def flights(events) -> list[tuple]:
    """``(separation time, landing time, impact speed)`` of every completed flight of a run's ``events``
    (a flight ends at a landing, ``"contact"``; a ``"touch"`` -- an impact after which the tip leaves at once
    -- does not end it)."""
    out, start = [], None
    for e in events:
        if e["kind"] == "separation":
            start = e["time"]
        elif e["kind"] == "contact" and start is not None:
            out.append((start, e["time"], abs(e["tip_velocity"])))
            start = None
    return out


def summarise_events(events, t, state, gap) -> dict:
    """Counts and times of the contact events (JSON-ready)."""
    seps = [e["time"] for e in events if e["kind"] == "separation"]
    lands = [e["time"] for e in events if e["kind"] == "contact"]
    hits = [e for e in events if e["kind"] in ("contact", "touch")]
    total = sum(b - a for a, b, _v in flights(events))
    start = None
    for e in events:   # a flight still on at the end
        if e["kind"] == "separation":
            start = e["time"]
        elif e["kind"] == "contact":
            start = None
    if start is not None:
        total += float(t[-1]) - start
    return {"separations": len(seps), "separation_times": seps, "contact_times": lands,
            "touch_times": [e["time"] for e in hits if e["kind"] == "touch"],
            "impact_velocities": [abs(e["tip_velocity"]) for e in hits], "time_separated": total,
            "largest_gap": float(np.max(gap)) if gap.size else 0.0, "in_contact_at_end": bool(state[-1] > 0)}
