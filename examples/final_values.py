"""Final values of the force-regulation run (Sec. 3 of Liu & Lin 2013, after Eq. 31).

With integral action the loop settles at y = y_d(inf) = 1 N; at rest the root shear
balances the tip force, so y = lambda for every k and lambda -> 1 N. The static beam
(w(0) = w(l) = 0, w_xx(l) = 0, root moment u) then gives

    tau = u = lambda l,   v_xx(0) = lambda l / EI,   theta = lambda l^2 / (3 EI),

0.85 N m, 0.157 1/m and 4.439e-2 rad for the paper's arm. Change ``arm`` to study
your own (``flexarm.load_arm("my_arm.toml")``).

Headline: the final joint angle theta for the paper's arm.
"""

from flexarm import PAPER_ARM, paper, static_solution
from flexarm.report.claims import printed_decimals
from flexarm.report.figures import static_shape_figure

arm = PAPER_ARM
sol = static_solution(1.0, arm)

# against the printed 4.439e-2 rad, within half a unit of its last printed digit
_printed = paper.FINAL_VALUES["theta"]
HEADLINE = {"name": "theta final [rad]", "value": sol.theta, "expected": _printed,
            "rtol": 0.5 * 10.0 ** -printed_decimals(_printed) / _printed}


def visualize():
    """The link at rest: neutral axis w(x), rigid line x theta and deflection v(x)."""
    return static_shape_figure(sol)


if __name__ == "__main__":
    print(sol.to_dict())
    visualize().savefig("final_values.png", dpi=120)
    print("written: final_values.png")
