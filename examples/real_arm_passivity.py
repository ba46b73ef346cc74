r"""Minimum phase and passivity of G_yu on real arms, and the output redefinition that restores passivity.

The paper's results (G_yu minimum phase for k <= 2 - sqrt 2, G_yu/s_hat positive real for k <= 1/2)
hold for a massless tip pinned on a rigid surface. On a real arm (docs/real-arms.md Secs. 5-7):

* a tip mass on a rigid surface changes nothing; any rotary inertia J > 0 blocks the tip rotation at
  high frequency, the high-mode residues tend to l A_n/2 = 1 - k +- sqrt2 k, and the passive set is
  -(1 + sqrt2) <= k <= sqrt2 - 1 (minimum phase: k <= 1/2);
* a compliant surface with a tip mass adds the contact mode, which breaks the interlacing at the
  paper's k = 0.4 for a 50 g sensor on K = 5e4 N/m;
* measuring the tip shear (the force a sensor between the beam and the end effector sees, the tip
  mass's inertia force included) instead of the contact force restores the rigid surface's set.

Headline: the passive k_max of the 50 g sensor on a rigid surface (examples/arms/sensor.toml), expected
sqrt2 - 1 (the high-mode limit), relative 1e-9.
"""

import math
from pathlib import Path

from flexarm import load_arm
from flexarm.analysis.realarms import minimum_phase_set, passivity_interval

HERE = Path(__file__).resolve().parent / "arms"
sensor = load_arm(HERE / "sensor.toml")
compliant = load_arm(HERE / "sensor_compliant.toml").replace(contact_damping=0.0)  # the sets of the undamped arm
sets = {"sensor": (passivity_interval(sensor), minimum_phase_set(sensor)),
        "compliant (y)": (passivity_interval(compliant), minimum_phase_set(compliant)),
        "compliant (y_tip)": (passivity_interval(compliant, output="y_tip"), None)}

HEADLINE = {"name": "passive k_max of the 50 g sensor on a rigid surface", "value": float(sets["sensor"][0].k_max),
            "expected": math.sqrt(2.0) - 1.0, "rtol": 1e-9}


def visualize():
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 4), layout="constrained")
    ax = fig.subplots()
    py, pt = sets["compliant (y)"][0], sets["compliant (y_tip)"][0]
    n = range(1, 11)
    ax.axhline(0, color="k", lw=0.6)
    ax.plot([i - 0.1 for i in n], py.residues(0.4)[:10], "o", label="y (contact force)")
    ax.plot([i + 0.1 for i in n], pt.residues(0.4)[:10], "s", label="y_tip (tip shear)")
    ax.set_xlabel("pole n")
    ax.set_ylabel("l A_n/2 at k = 0.4")
    ax.set_title("50 g sensor on K = 5e4 N/m: residues of G/s (negative: not passive)")
    ax.legend()
    return fig


if __name__ == "__main__":
    for name, (pi, mp) in sets.items():
        print(f"{name:>18}: {pi}")
        if mp is not None:
            print(f"{'':>18}  {mp}")
