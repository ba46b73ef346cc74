r"""Fig. 6 of Liu & Lin (2013): disturbance rejection -- and why its set-up must be read carefully.

Problem
-------
The loop of Fig. 5 (k = 0.4, k_I = 7.533) at its 1 N steady state, with an initial
joint-angle offset ``theta(0) - theta_ss = Delta_theta = -0.2 rad``, "the flexible link
remaining in the steady state". With the tip pinned, the link must deform; three readings
(docs/simulation.md §6, ``flexarm.simulate.initial``):

``input-step``
    ``w(x,0) = w_ss + Delta_theta phi(x)``, ``phi = x - 3x^2/(2l) + x^3/(2l^2)``, zero
    velocities, integrator unchanged. phi is the static shape of the root moment
    ``3 EI/l``, so the initial root moment ``u_ss + 3 EI Delta_theta/l`` differs from the
    controller output ``u(0) = u_ss``: in modal coordinates ``eta_m(0) - u(0) =
    3 EI Delta_theta/l`` for every m. The residues of lambda, y and the shear have constant
    magnitude and the high closed-loop modes decay at bounded rates (``k_I b_m/2``), so
    the modal series of lambda(t) has terms that do not decay: the exact response is
    not a function, and every truncation is N-dependent.
``bumpless``
    The same shape with the integrator set to its root moment (the arm held at the
    offset angle and handed to the controller): lambda, y, shear, u, theta converge;
    tau does not (the control error jumps at t = 0 and the joint-torque residues grow
    like the mode frequency).
``smooth``
    ``w(x,0) = w_ss + Delta_theta psi(x)``, psi a combination of the first two
    pinned-pinned modes with ``psi'(0) = 1`` that leaves the root moment and y unchanged;
    integrator unchanged. Compatible with the closed loop: every output converges like N^-3.

The figure shows the ``smooth`` reading: it is the only one whose panels (a)-(c),
including the joint torque of panel (b), are functions that the engines can converge
to. The table printed below shows the N-dependence of all three.
"""


from flexarm import paper, static_solution
from flexarm.report import figures
from flexarm.simulate import simulate
from flexarm.simulate.scenarios import FIG6_READING, fig6

readings = ("input-step", "bumpless", "smooth")
results = {r: simulate(**fig6(r), modes=128) for r in readings}
shown = results[FIG6_READING]
static = static_solution(1.0)

convergence = {r: {key: (e["max_abs_change"], e["converging"]) for key, e in res.error_estimate.items()}
               for r, res in results.items()}
input_step_min_lambda = {n: float(simulate(**fig6("input-step"), modes=n, estimate_error=False).lam.min())
                    for n in (16, 64, 256)}
theta_final = float(shown.theta[-1])
initial_contact_force = {r: float(res.lam[0]) for r, res in results.items()}

#: the disturbance is rejected: theta returns to the static value (decay 5.4 1/s: ~2e-5 left after 2 s)
HEADLINE = {"name": "theta(2 s) [rad]", "value": theta_final, "expected": static.theta, "rtol": 1e-3}


def visualize():
    """Fig. 6 panels (a) lambda, (b) tau and EI v_xx(0,t), (c) theta for the shown (smooth) reading.

    Panel (c) also shows theta(t) of the two other readings (the same theta(0), different responses).

    The same figure function as the report's step ``fig6`` (:func:`flexarm.report.figures.fig6_figure`).
    """
    others = {r: res for r, res in results.items() if r != FIG6_READING}  # their theta(t) in panel (c)
    return figures.fig6_figure(shown, FIG6_READING, paper.FIG6_DELTA_THETA, others=others,
                               label=f"{FIG6_READING} reading, modal N = 128")


def visualize_input_step():
    """lambda(t) of the input-step reading for N = 16, 64, 256: it has no limit as N grows.

    :func:`flexarm.report.figures.fig6_input_step_figure`, as in the report's step ``fig6``.
    """
    return figures.fig6_input_step_figure(modes=(16, 64, 256))


if __name__ == "__main__":
    for r, res in results.items():
        print(f"\n== reading '{r}' ==")
        print(res)
    print("\ninput-step reading, min lambda vs N:", {n: round(v, 2) for n, v in input_step_min_lambda.items()})
    print(f"theta(2 s) = {theta_final:.6g} rad (steady state {static.theta:.6g} rad)")
    from flexarm.fileio import save_figure

    save_figure(visualize(), "fig6_disturbance_rejection.png")
    save_figure(visualize_input_step(), "fig6_input_step.png")
