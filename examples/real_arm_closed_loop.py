r"""The paper's design (k = 0.4, k_I = 7.533) on the example arms: exact closed-loop poles, and FE.

On the 50 g sensor on a rigid surface the loop stays stable, but its high modes decay only at
k_I (1 - k - sqrt2 k); on a compliant surface (K = 5e4 N/m, c = 2 N s/m) the contact mode grows:
the residue of G_yu/s at it is negative (docs/real-arms.md). The closed-loop poles come from
:class:`flexarm.control.ArmPlant` (all modes: the argument-principle count, the asymptotic tail);
the independent check is the FE model (cubic Hermite elements with the tip body and the contact as
lumped terms, no transfer function used).

Headline: the growth rate (1/s) of the contact mode on the compliant surface, exact; expected the
rightmost pole of the FE closed loop (32 elements), relative 1e-4.
"""

from pathlib import Path

from flexarm import load_arm, paper
from flexarm.control import closed_loop_poles
from flexarm.simulate.fem import fe_closed_loop_poles

HERE = Path(__file__).resolve().parent / "arms"
arms = {p.stem: load_arm(p) for p in sorted(HERE.glob("*.toml"))}
loops = {name: closed_loop_poles(paper.K_SIM, paper.K_I, radius=250, arm=arm) for name, arm in arms.items()}
comp = arms["sensor_compliant"]
fe = fe_closed_loop_poles(comp, paper.K_SIM, paper.K_I, 32)
growth = -loops["sensor_compliant"].stability_degree.value / comp.T

HEADLINE = {"name": "growth rate of the contact mode, 50 g sensor on K = 5e4 N/m, c = 2 N s/m (1/s)",
            "value": float(growth), "expected": float(fe.real.max() / comp.T), "rtol": 1e-4}  # FE: 4e-5 at 32 el.


def visualize():
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 4.5), layout="constrained")
    ax = fig.subplots()
    for (name, cl), m in zip(loops.items(), "oxs", strict=True):
        ax.plot(cl.s_hat.real, cl.s_hat.imag, m, label=f"{name}: stability degree {cl.stability_degree.value:.3g}")
    ax.axvline(0, color="k", lw=0.6)
    ax.set_xlabel("Re s_hat")
    ax.set_ylabel("Im s_hat")
    ax.set_title(f"closed-loop poles at k = {paper.K_SIM}, k_I = {paper.K_I}")
    ax.legend(fontsize=8)
    return fig


if __name__ == "__main__":
    for name, cl in loops.items():
        sd = cl.stability_degree
        print(f"{name}: stability degree {sd.value:.6g} (1/T), limited by {sd.limited_by}")
