r"""The cost of a simulation (time and memory), estimated from its inputs before it runs.

:func:`simulation_cost` from the engine, its resolution (modes or elements), the number of
output times and the runs of the error estimate: the modal and product engines cost
``O(N)`` to find the closed-loop modes and ``O(N n_t)`` to propagate them; the FE engine
decomposes a dense ``(4E + 1)``-state matrix (``O(E^3)``) and propagates in its eigenbasis
(``O(E n_t)``). A sampled controller adds a step per sample period (``O(1 + 10^-4 N)`` each:
the interpreter loop over the periods dominates). The constants (:data:`COST_CONSTANTS`) were
measured on the development machine, on the high side. The ranges of the inputs are in :mod:`flexarm.ranges`.
"""

from __future__ import annotations

from ..budget import Cost

__all__ = ["COST_CONSTANTS", "preload_cost", "simulation_cost"]

#: measured cost constants (one core of the development machine; upper side of repeated runs)
COST_CONSTANTS = {
    "start": 1.0,             # s: one run's fixed cost (static solution, references, result)
    "per_mode": 4e-3,         # s per mode: closed-loop modes of the modal/product plant
    "per_mode_sample": 4e-7,  # s per mode and output time: propagation
    "fem_per_state3": 3e-8,   # s per (4E+2)^3: dense eigen-decomposition and inverse (measured 1.8-3.6e-8)
    "fem_per_state_sample": 5e-8,  # s per FE state and output time
    "per_sample_bytes": 8.0 * 40,  # bytes per output time: the signals and their error estimate
    "per_period": 1e-4,       # s per sample period of a sampled controller (measured 9e-5 at 1e5 periods)
    "per_mode_period": 2e-8,  # s per mode and sample period (measured ~1.5e-8 at 4096 modes)
    "switched_per_state2_sample": 4e-9,  # s per state^2 and output time: a unilateral contact's propagation and guard
    "switched_per_state3": 1e-6,  # s per state^3: the propagators of its two phases (measured ~5e-7)
    "switched_per_event_state3": 4e-8,  # s per state^3 and contact event (root, projection, energy integrals)
    "switched_events": 300,   # contact events allowed for in the estimate (the Fig. 5 case has 16-290)
    # the preload's runs (lambda only, no error estimate; measured 256..1024 modes, 4e4..2e5 output times)
    "preload_run": 0.05,           # s: one run's fixed cost
    "preload_per_mode": 2e-4,      # s per mode of a run (its closed-loop modes; measured 0.5-1.7e-4)
    "preload_per_mode_sample": 1e-7,  # s per mode and output time (measured 4-6.5e-8 idle, ~1e-7 at load 3)
    "preload_per_mode_sample_sampled": 5e-7,  # the same under a sampled controller (measured 3.4-4.6e-7)
}


def _switched(elements: int, nt: int) -> Cost:
    """A unilateral-contact run (:mod:`~flexarm.simulate.unilateral`): two phases of 4E + 6 states at most."""
    c = COST_CONSTANTS
    n = 4 * elements + 6
    sec = (c["start"] + c["switched_per_state2_sample"] * n * n * nt + c["switched_per_state3"] * n**3
           + c["switched_events"] * c["switched_per_event_state3"] * n**3)
    return Cost(sec, 8.0 * 40 * n * n + c["per_sample_bytes"] * nt,
                f"a switched {n}-state model at {nt} output times, up to {c['switched_events']} contact events")


def _run(method: str, modes: int, elements: int, nt: int, periods: float = 0.0) -> Cost:
    c = COST_CONSTANTS
    if periods:
        sec = c["start"] + c["per_mode"] * modes + periods * (c["per_period"] + c["per_mode_period"] * modes)
        return Cost(sec, 16.0 * 1_500_000 * 4 + c["per_sample_bytes"] * nt,
                    f"{periods:.3g} sample periods of {modes} modes")
    if method == "fem":
        n = 4 * elements + 2
        sec = c["start"] + c["fem_per_state3"] * n**3 + c["fem_per_state_sample"] * n * nt
        return Cost(sec, 16.0 * 10 * n * n + c["per_sample_bytes"] * nt,
                    f"eigen-decomposition of a {n - 1}-state FE model")
    sec = c["start"] + c["per_mode"] * modes + c["per_mode_sample"] * modes * nt
    return Cost(sec, 16.0 * 1_500_000 * 4 + c["per_sample_bytes"] * nt,
                f"{modes} closed-loop modes at {nt} output times")


def simulation_cost(method: str, *, modes: int = 128, elements: int = 32, samples: int = 2001,
                    estimate_error: bool = True, compare: bool = False, periods: float = 0.0,
                    contact: str = "bilateral") -> Cost:
    """Estimated cost of :func:`flexarm.simulate.simulate` (``compare``: all three engines, as ``--compare``;
    ``periods``: the sample periods of a sampled controller, ``rate * t_end``; ``contact="unilateral"``: the
    switched model of both engines on ``elements``, with the E/2 run of the error estimate)."""
    if contact == "unilateral":
        one = _switched(elements, samples)
        if estimate_error:
            one = Cost(one.seconds + _switched(max(1, elements // 2), samples).seconds, one.bytes, one.what)
        return one + one if compare else one
    methods = ("modal", "product", "fem") if compare else (method,)
    total = Cost()
    for m in methods:
        main = _run(m, modes, elements, samples, periods)
        if estimate_error:
            if m == "fem":
                extra = _run(m, modes, max(1, elements // 2), samples) + _run(m, modes, max(1, elements // 4), samples)
            else:
                extra = (_run(m, 2 * modes, elements, samples, periods)
                         + _run(m, max(1, modes // 2), elements, samples, periods))
            main = Cost(main.seconds + extra.seconds, max(main.bytes, extra.bytes),
                        f"{main.what}, and the error estimate's runs")
        total = total + main
    return total


def preload_cost(*, modes: int = 256, t_end: float = 2.0, dt: float = 5e-5, rate: float = 0.0) -> Cost:
    """Estimated cost of :func:`flexarm.simulate.preload.contact_preload`: lambda on its ``t_end/dt`` grid
    with N, 2N and 4N modes, each minimum refined by 5 short runs (and the sign changes by 5 more at N); a
    sampled controller at ``rate`` Hz steps through the sample periods of each run."""
    c = COST_CONSTANTS
    nt = int(t_end / dt) + 1
    periods = rate * t_end
    per_sample = c["preload_per_mode_sample_sampled"] if rate else c["preload_per_mode_sample"]
    sec = 0.0
    for n, short in ((modes, 10), (2 * modes, 5), (4 * modes, 5)):
        step = periods * (c["per_period"] + c["per_mode_period"] * n)
        sec += c["preload_run"] + c["preload_per_mode"] * n + per_sample * n * nt + step  # the grid
        sec += short * (c["preload_run"] + c["preload_per_mode"] * n + step)  # the refinement
    what = f"lambda(t) at {nt} times with {modes}, {2 * modes} and {4 * modes} modes, and its refinement"
    if periods:
        what += f" ({periods:.3g} sample periods a run)"
    return Cost(sec, 16.0 * 1_500_000 * 4 + c["per_sample_bytes"] * nt, what)
