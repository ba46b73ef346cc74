r"""Natural frequencies of real arms: a tip mass and rotary inertia, a compliant contact (docs/real-arms.md).

The unforced arm (tau = 0, the hub free with its inertia I_h) has no closed-form root brackets once the
tip carries a body or rests on a spring; flexarm counts its eigenvalues with the Wittrick-Williams
theorem, so that none is missed or found twice (:mod:`flexarm.model.modes`). This script lists the
first natural frequencies of the example arms in ``examples/arms/`` and checks the engine on the
textbook cantilever: with a huge hub inertia (a clamped root) and no contact (K = 0) the first
eigenvalue is beta_1 = 1.87510407 (1 + cosh b cos b = 0).

Headline: beta_1 of that cantilever, expected 1.87510407 (9 digits, relative 1e-8).

Run: ``python examples/real_arm_modes.py`` (prints the table); ``flexarm modes --params
examples/arms/sensor_compliant.toml --count 6`` gives the same numbers.
"""

from pathlib import Path

from flexarm import PAPER_ARM, load_arm
from flexarm.model.modes import natural_frequencies

ARMS = {p.stem: load_arm(p) for p in sorted((Path(__file__).resolve().parent / "arms").glob("*.toml"))}
freqs = {name: natural_frequencies(arm, 6) for name, arm in ARMS.items()}
cantilever = natural_frequencies(PAPER_ARM.replace(hub_inertia=1e12, contact_stiffness=0.0), 2)

HEADLINE = {"name": "beta_1 of the cantilever (I_h = 1e12 kg m^2, K = 0)", "value": float(cantilever.beta[0]),
            "expected": 1.87510407, "rtol": 1e-8}


def visualize():
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 4), layout="constrained")
    ax = fig.subplots()
    for name, nf in freqs.items():
        ax.plot(range(1, 7), nf.frequency_hz, "o-", label=f"{name}: {ARMS[name].describe_tip() or 'the paper'}"[:70])
    ax.set_yscale("log")
    ax.set_xlabel("mode n")
    ax.set_ylabel("natural frequency (Hz)")
    ax.set_title("tau = 0, hub free: the example arms")
    ax.legend(fontsize=7)
    return fig


if __name__ == "__main__":
    for name, nf in freqs.items():
        print(f"{name:>18}: " + ", ".join(f"{f:.2f}" for f in nf.frequency_hz) + " Hz")
    print(f"cantilever beta_1 = {cantilever.beta[0]:.10f}, beta_2 = {cantilever.beta[1]:.10f}")
