r"""The cost of the closed-loop computations (time and memory), estimated from their inputs before they run.

What the pole finder does is known before it starts (:mod:`flexarm.control.continuation`,
:mod:`flexarm.control.stability`): the stability degree solves the integrator and the modes
``1..n`` up to where the asymptotic tail bound takes over (:func:`modes_solved`); among them the
*hard* modes -- whose first-order shift ``k_I l |r_n/p_n|`` is not small against the spacing of
the open-loop poles (:func:`flexarm.control.continuation.classify_modes`) -- are continued in
k_I together, the others solved by Newton. The continuation of ``m`` roots costs
``O(steps (m + m^2))`` time and ``O(m^2)`` memory (the pairwise distances that keep roots from
merging), so :func:`stability_degree_cost` and :func:`closed_loop_cost` count the hard modes and
turn the counts into a :class:`flexarm.budget.Cost` with constants measured on the development
machine (:data:`COST_CONSTANTS`, on the high side). The gain of the odd modes is
``k_I (1 - 2k)``, so a large ``|k|`` costs like a large k_I. The ranges of the inputs are in
:mod:`flexarm.ranges`.
"""

from __future__ import annotations

import math

import numpy as np

from ..budget import Cost
from ..model.arm import PAPER_ARM, Arm
from ..ranges import RADIUS_RANGE
from ..validation import check_k, check_ki
from .continuation import classify_modes
from .highmodes import TAIL_NMAX, yu_tail, yu_tail_modes_needed
from .plant import YuPlant

__all__ = [
    "COST_CONSTANTS",
    "baseline_cost",
    "closed_loop_cost",
    "design_cost",
    "locus_cost",
    "lowest_rate_cost",
    "modes_solved",
    "sampled_design_cost",
    "sampled_poles_cost",
    "stability_degree_cost",
    "truncated_cost",
]

#: measured cost constants (2-core development machine, one core; upper side of repeated runs)
COST_CONSTANTS = {
    "steps_per_decade": 180.0,  # continuation steps per decade of the loop gain beyond ~12 (measured 3..610)
    "min_steps": 10.0,
    "per_step": 3e-4,       # s per continuation step (interpreter overhead)
    "per_root_step": 4e-6,  # s per tracked root and step (characteristic function, Newton corrector)
    "per_pair_step": 4e-10,  # s per pair of tracked roots and step (the pairwise-distance check)
    "pair_bytes": 40.0,     # bytes per pair of tracked roots (complex differences, their moduli)
    "per_newton_mode": 2e-5,  # s per mode solved by Newton only
    "per_contour_point": 2e-5,  # s per point of the argument-principle contour (with refinement)
    "per_eig_state3": 8.2e-9,  # s per (2N+1)^3 of a truncated model's eigenproblem (measured N = 100, 300)
    "base_seconds": 0.01,
    # a real arm (tip body, compliant contact, damping): its certified roots and general-engine evaluations
    # cost up to ~8x the paper's closed forms (benchmarks/bench_realarms.py, on a loaded machine)
    "general_arm_factor": 8.0,
    # the sampled loop (flexarm.control.sampled; measured at 16..400 matrix modes, 16..200,000 summed modes)
    "sampled_base": 0.01,          # s per evaluation of the sampled loop's poles
    "sampled_per_state3": 2.5e-9,  # s per (2M + 4)^3: eigenvalues of the M-mode one-period map
    "sampled_per_sum_mode": 8e-6,  # s per summed mode (times sqrt(M / 16)): Newton on the full chi
    "sampled_undamped_base": 0.1,  # s: the undamped plant's 4000 modes and its high-mode estimate
    "sampled_per_root_mode": 1.2e-7,  # s per root and summed mode of the undamped plant
    "sampled_per_count_mode": 3.5e-4,  # s per mode of the argument-principle count (the certificate)
    "sampled_bytes_per_mode": 1500.0,  # bytes per summed mode (the coefficients' cache)
    "sampled_bisection": 11,       # evaluations to bisect one crossing of a 12-per-decade scan to rtol 1e-4
}


def _model_plant(k: float, arm: Arm) -> tuple:
    """The plant whose pole finder the estimate follows, and the factor for the general engine.

    A real arm is estimated on the paper's model of it (the same rho, l, EI, I_h; its loop has the
    same structure of modes and tail), times :data:`COST_CONSTANTS` ``["general_arm_factor"]``.
    """
    if arm.uses_paper_model:
        return YuPlant(k, arm), 1.0
    return YuPlant(k, arm.paper_model()), COST_CONSTANTS["general_arm_factor"]


def _scaled(cost: Cost, factor: float, what: str) -> Cost:
    if factor != 1.0:
        what += f" (x{factor:g} for the general engine of a real arm)"
    return Cost(cost.seconds * factor, cost.bytes, what)


def _steps(gain: float) -> float:
    """Continuation steps from k_I = 0 to a loop gain ``k_I max(1, |1 - 2k|)`` (measured: 3 at 1, 6 at 10, 133 at
    100, 257 at 1e3, 477 at 1e4, 606 at 2e4)."""
    c = COST_CONSTANTS
    return max(c["min_steps"], c["steps_per_decade"] * (math.log10(max(gain, 1.0)) - 1.1))


def _continuation(m: int, gain: float = 1e4) -> Cost:
    """Continuation of ``m`` roots (plus the integrator) from k_I = 0 to the loop gain ``gain``."""
    c = COST_CONSTANTS
    dim = 2 * m + 1
    seconds = _steps(gain) * (c["per_step"] + c["per_root_step"] * dim + c["per_pair_step"] * dim * dim)
    return Cost(seconds, c["pair_bytes"] * dim * dim, f"continuation of {m} modes in k_I")


def modes_solved(k: float, ki: float, n_start: int) -> int:
    """How many modes the stability degree of G_yu solves exactly, starting from modes ``1..n_start``.

    The loop of :func:`flexarm.control.stability.stability_degree`, without solving anything: while the
    tail bound of :func:`flexarm.control.highmodes.yu_tail` (valid from ``n pi >= 3 k_I``) is below the
    best decay rate, the modes up to :func:`~flexarm.control.highmodes.yu_tail_modes_needed` (at least
    twice as many) are solved. The best decay rate is not known before: 0 stands for it when k < 1/2
    (it is positive), the odd modes' limit ``k_I (1 - 2k)`` when k > 1/2.
    """
    best = 0.0 if k <= 0.5 else ki * (1.0 - 2.0 * k)
    nmax = n_start
    for _ in range(40):
        tail = yu_tail(k, ki, nmax + 1)
        if tail.infimum >= best or not tail.attained or nmax >= TAIL_NMAX:
            break
        need = yu_tail_modes_needed(k, ki, best)
        nmax = int(min(max(need, 2 * nmax), TAIL_NMAX))
    return nmax


def _hard_count(plant, ki: float, lo: int, hi: int) -> int:
    """Modes in ``lo..hi`` that the pole finder continues (not solved by Newton from the guess alone)."""
    if hi < lo:
        return 0
    total = 0
    for a in range(lo, hi + 1, 200_000):
        n = np.arange(a, min(a + 200_000, hi + 1))
        _, _, easy = classify_modes(plant, ki, n)
        total += int(np.sum(~easy))
    return total


def _gain(plant, ki: float) -> float:
    k = getattr(plant, "k", 0.0)
    return ki * max(1.0, abs(1.0 - 2.0 * k))


def _groups_cost(plant, ki: float, n_start: int, n_total: int) -> Cost:
    """Modes ``1..n_start`` with the integrator, then chunks of 50,000 (as the stability degree solves them)."""
    c = COST_CONSTANTS
    g = _gain(plant, ki)
    cost = _continuation(_hard_count(plant, ki, 1, n_start), g)
    for lo in range(n_start + 1, n_total + 1, 50_000):
        hi = min(lo + 49_999, n_total)
        h = _hard_count(plant, ki, lo, hi)
        if h:
            cost = cost + _continuation(h, g)
    newton = Cost(c["per_newton_mode"] * n_total, 64.0 * n_total, f"Newton on {n_total} modes")
    return cost + newton + Cost(c["base_seconds"], 0.0, "")


def stability_degree_cost(k: float, ki: float, *, arm: Arm = PAPER_ARM) -> Cost:
    """Estimated cost of :func:`flexarm.control.stability.stability_degree` of G_yu at (k, k_I)."""
    k, ki = check_k(k), check_ki(ki)
    plant, factor = _model_plant(k, arm)
    n_base = max(plant.mode_count(max(200.0, 4.0 * ki * ki)), 2)
    n = modes_solved(k, ki, n_base)
    cost = _groups_cost(plant, ki, n_base, n)
    return _scaled(cost, factor, f"{cost.what}; {n} modes solved exactly")


def closed_loop_cost(k: float, ki: float, radius: float = 2000.0, *, arm: Arm = PAPER_ARM) -> Cost:
    """Estimated cost of :func:`flexarm.control.poles.closed_loop_poles` of G_yu (poles in the disc, the count,
    the stability degree)."""
    k, ki = check_k(k), check_ki(ki)
    radius = RADIUS_RANGE.check("radius", radius)
    plant, factor = _model_plant(k, arm)
    nmax = plant.mode_count(radius * 1.05 + 8.0 * ki * plant.length + 50.0) + 2
    n = modes_solved(k, ki, nmax)
    cost = _groups_cost(plant, ki, nmax, n)
    points = max(512, 8 * (2 * nmax + 1))
    contour = Cost(COST_CONSTANTS["per_contour_point"] * points * 4, 400.0 * points, f"{points}-point contour")
    total = cost + contour
    return _scaled(total, factor, f"{cost.what}; {n} modes solved exactly, {nmax} in the disc")


def truncated_cost(pairs, evaluations: int) -> Cost:
    """Estimated cost of ``evaluations`` closed-loop eigenproblems of each N-pair model in ``pairs``."""
    c = COST_CONSTANTS
    seconds = sum(c["per_eig_state3"] * (2 * int(N) + 1) ** 3 * evaluations for N in pairs)
    big = max((int(N) for N in pairs), default=0)
    return Cost(seconds, 16.0 * 6 * (2 * big + 1) ** 2, f"{evaluations} eigenproblems of the {big}-pair model")


def design_cost(k: float, pairs, ki_range, *, arm: Arm = PAPER_ARM) -> Cost:
    """Estimated cost of :func:`flexarm.control.design.design_ki`: a 41-point scan and ~30 Brent steps per model."""
    lo, hi = (check_ki(v) for v in ki_range)
    scan = np.geomspace(lo, hi, 41)
    per = [stability_degree_cost(k, x, arm=arm) for x in scan]
    seconds = sum(p.seconds for p in per) * 75.0 / 41.0 + per[-1].seconds * len(list(pairs))
    exact = Cost(seconds, max(p.bytes for p in per), max(per, key=lambda p: p.seconds).what)
    return exact + truncated_cost(pairs, 75)


def locus_cost(k: float, ki_values, pairs, radius: float, *, arm: Arm = PAPER_ARM) -> Cost:
    """Estimated cost of :func:`flexarm.control.locus.gain_root_locus` (one exact solve per gain)."""
    kis = np.atleast_1d(np.asarray(ki_values, dtype=float))
    # the cost grows with k_I: estimate on a few gains and interpolate on log k_I
    probe = np.unique(np.geomspace(kis.min(), kis.max(), min(kis.size, 9)))
    per = [closed_loop_cost(k, float(x), radius, arm=arm) for x in probe]
    sec = np.interp(np.log(kis), np.log(probe), [p.seconds for p in per]) if probe.size > 1 else \
        np.full(kis.size, per[0].seconds)
    exact = Cost(float(np.sum(sec)), max(p.bytes for p in per), max(per, key=lambda p: p.seconds).what)
    return exact + truncated_cost(pairs, kis.size)


def _baseline_hard(ki: float, n: int, arm: Arm) -> int:
    from .baseline import LambdaTauPlant

    return _hard_count(LambdaTauPlant(arm), ki, 1, n)


def baseline_cost(ki_values, radius: float, *, arm: Arm = PAPER_ARM) -> Cost:
    """Estimated cost of :func:`flexarm.control.baseline.baseline_study` (G_lambda_tau has no tail bound: the
    stability degree solves the modes up to ``|s_hat| <= max(200, 4 k_I^2)``, by Newton, their residues decaying)."""
    radius = RADIUS_RANGE.check("radius", radius)
    c = COST_CONSTANTS
    total = Cost()
    for ki in np.atleast_1d(np.asarray(ki_values, dtype=float)):
        ki = check_ki(float(ki))
        n_base = int(math.sqrt(max(200.0, 4.0 * ki * ki)) / math.pi) + 3
        nmax = int(math.sqrt(radius * 1.05 + 8.0 * ki * arm.length + 50.0) / math.pi) + 3
        n = max(n_base, nmax)
        hard = _baseline_hard(ki, min(n, 2000), arm)  # the residues of G_lambda_tau decay: few hard modes
        points = max(512, 8 * (2 * nmax + 1))
        run = (_continuation(hard, ki) + Cost(c["per_newton_mode"] * 2 * n + 2e-5 * n, 200.0 * n, f"{n} modes")
               + Cost(c["per_contour_point"] * points * 4, 400.0 * points, f"{points}-point contour"))
        total = total + run
    return total


def sampled_poles_cost(k: float, hold, *, damping: float | None = None, arm: Arm = PAPER_ARM,
                       certify: bool = True) -> Cost:
    """Estimated cost of :func:`flexarm.control.sampled.sampled_poles`.

    The modes it will use are known before it starts (the plant's ``modes_that_matter`` for the matrix,
    ``modes_needed`` for the sums and the count; finding them costs up to ~0.4 s at the highest rates):
    the eigenvalues of the ``(2M + 4)``-state one-period map, Newton on the characteristic function
    summed over every mode whose tail is not yet below 1e-8, and for the certificate the argument
    principle with the modes that bound the tail on the circles by 1e-5.
    """
    from .sampled import UNDAMPED_MODES, DiscretePlant

    c = COST_CONSTANTS
    plant = DiscretePlant(k, hold, damping, arm)
    m0 = plant.modes_that_matter()
    eig = c["sampled_per_state3"] * (2 * m0 + 4) ** 3
    if plant.undamped:
        msum = max(UNDAMPED_MODES, m0)
        sec = c["sampled_base"] + c["sampled_undamped_base"] + eig + c["sampled_per_root_mode"] * 2 * m0 * msum
        what = f"{m0}-mode one-period map, {msum} modes summed"
        return Cost(sec, c["sampled_bytes_per_mode"] * msum + 24.0 * (2 * m0 + 4) ** 2, what)
    r_eval = max(0.5, math.sqrt(plant.accumulation))
    msum = max(plant.modes_needed(r_eval, 1e-8), m0)
    sec = c["sampled_base"] + eig + c["sampled_per_sum_mode"] * math.sqrt(m0 / 16.0) * msum
    what = f"{m0}-mode one-period map, {msum} modes summed"
    if certify:
        mr = max(plant.modes_needed(1.0, 1e-5), m0)
        sec += c["sampled_per_count_mode"] * mr
        what += f", a {mr}-mode count"
    return Cost(sec, c["sampled_bytes_per_mode"] * msum + 24.0 * (2 * m0 + 4) ** 2, what)


def sampled_design_cost(k: float, hold, *, damping: float | None = None, arm: Arm = PAPER_ARM) -> Cost:
    """Estimated cost of :func:`flexarm.control.sampled.design_ki_sampled`: 76 uncertified evaluations
    (the 41-point scan, ~34 Brent steps, the paper's k_I) and the certified optimum."""
    one = sampled_poles_cost(k, hold, damping=damping, arm=arm, certify=False)
    best = sampled_poles_cost(k, hold, damping=damping, arm=arm, certify=True)
    return one.times(76, f"76 evaluations of the sampled loop ({one.what})") + best


def lowest_rate_cost(k: float, *, sampler: str = "average", delay: float = 0.0, damping: float | None = None,
                     arm: Arm = PAPER_ARM, rate_range=(10.0, 1.0e5), per_decade: int = 12) -> Cost:
    """Estimated cost of :func:`flexarm.control.sampled.lowest_stable_rate`.

    The cost of one evaluation grows with the rate; it is estimated at the top of every decade of the
    range and charged to each scanned rate of that decade, with one crossing bisected per decade
    (:data:`COST_CONSTANTS` ``["sampled_bisection"]`` evaluations) and the two certified end points at
    the top of the range.
    """
    from ..model.sampling import SampleHold
    from .sampled import check_damping

    lo, hi = (float(v) for v in rate_range)
    damping = check_damping(arm.damping if damping is None else damping)
    if damping == 0.0:
        return Cost(COST_CONSTANTS["sampled_base"], 0.0, "undamped arm: nothing to scan")
    c = COST_CONSTANTS
    edges = [lo]
    while edges[-1] * 10.0 < hi:
        edges.append(edges[-1] * 10.0)
    edges.append(hi)
    total = Cost()
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        one = sampled_poles_cost(k, SampleHold(b, sampler, delay), damping=damping, arm=arm, certify=False)
        n = per_decade * math.log10(b / a) + 1 + c["sampled_bisection"]
        total = total + one.times(n, f"a {n:.0f}-evaluation scan up to {b:g} Hz ({one.what})")
    ends = sampled_poles_cost(k, SampleHold(hi, sampler, delay), damping=damping, arm=arm, certify=True)
    return total + ends.times(2)
