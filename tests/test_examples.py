"""Every script in examples/ runs, draws its figure, and its headline number checks out.

Each script computes at module level and defines ``visualize()`` (returning a
matplotlib Figure, or Axes) and ``HEADLINE = {"name", "value", "expected", "rtol"}``
(optional ``"atol"``): one number it computes and the value it should have. The test
runs every script found (new ones are picked up automatically), checks the declared
headline and, where this file knows an independent way to compute it
(:data:`INDEPENDENT`), also checks the value against that.
"""

import math
import runpy
from pathlib import Path

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

EXAMPLES = sorted((Path(__file__).resolve().parent.parent / "examples").glob("*.py"))


def _beta_half_naive():
    # root 1 of N(beta, 1/2) = (P + Q)/2 by plain bisection on the unscaled formula (beta < 4: no overflow)
    from scipy.optimize import brentq

    def N(b):
        return 0.5 * (np.cosh(b) * np.sin(b) + np.sinh(b) * np.cos(b)) + 0.5 * (np.sin(b) + np.sinh(b))

    return brentq(N, 2.5, 3.9, xtol=1e-15, rtol=4 * np.finfo(float).eps)


def _c1_mpmath():
    import mpmath as mp

    with mp.workdps(30):
        return float(mp.findroot(lambda x: mp.tan(x) - mp.tanh(x), 3.93))


def _theta_quadrature():
    # theta = v(l)/l with v'' = M(x)/EI, M(x) = lambda (l - x), v(0) = v'(0) = 0:
    # v(l) = int_0^l (l - x) M(x)/EI dx, integrated numerically (lambda = 1 N, paper's arm)
    from scipy.integrate import quad

    from flexarm import PAPER_ARM as a

    vl, _ = quad(lambda x: (a.length - x) * (a.length - x) / a.EI, 0.0, a.length, epsabs=1e-15)
    return vl / a.length


def _rhp_0592_mpmath():
    # zeros of G_yu in Re s_hat > 0 with |beta| < c_6 at k = 0.592: the real roots of the unscaled N(beta)/cosh(beta)
    # by sign changes; the missing ones located as complex roots by mpmath (each conjugate pair beta, conj(beta)
    # gives the zeros +-j beta^2, +-j conj(beta)^2: two of them in Re s_hat > 0)
    import mpmath as mp
    from scipy.optimize import brentq

    k = 0.592
    c6 = brentq(lambda c: np.sin(c) - np.cos(c) * np.tanh(c), 6.1 * np.pi, 6.4 * np.pi, xtol=1e-14)
    b = np.linspace(1e-9, c6, 400_001)
    f = (1 - k) * (np.sin(b) + np.cos(b) * np.tanh(b)) + k * (np.sin(b) / np.cosh(b) + np.tanh(b))
    real = int(np.count_nonzero(np.sign(f[1:]) != np.sign(f[:-1])))
    found = set()
    with mp.workdps(30):
        def N(x):
            return (1 - k) * (mp.cosh(x) * mp.sin(x) + mp.cos(x) * mp.sinh(x)) + k * (mp.sin(x) + mp.sinh(x))

        for guess in np.arange(0.5, c6, 0.5):
            try:
                r = complex(mp.findroot(N, mp.mpc(guess, 0.3)))
            except (ValueError, ZeroDivisionError):
                continue
            if abs(r) < c6 and r.imag > 1e-6 and r.real > 0:
                found.add((round(r.real, 8), round(r.imag, 8)))
    assert real + 2 * len(found) == 6, (real, found)  # every root of |beta| < c_6 accounted for
    return 2 * len(found)


def _a1_mpmath():
    # A_1 of G_yu/s_hat at k = 0.55: lim (s^2 + pi^4) G_yu(s)/s^2 at s = j pi^2 (1 + d), d -> 0, 50 digits
    import mpmath as mp

    from flexarm import PAPER_ARM

    k = mp.mpf("0.55")
    with mp.workdps(50):
        d = mp.mpf("1e-30")
        w = mp.pi**2 * (1 + d)
        b = mp.sqrt(w)
        N = (1 - k) * (mp.cosh(b) * mp.sin(b) + mp.cos(b) * mp.sinh(b)) + k * (mp.sin(b) + mp.sinh(b))
        G = b * N / (2 * mp.mpf(PAPER_ARM.length) * mp.sin(b) * mp.sinh(b))
        return float(((1 + d) ** 2 - 1) / (1 + d) ** 2 * G)


def _high_mode_mpmath():
    # decay rate of mode 999 at k = 0.4, k_I = 7.533: Newton (mpmath secant) on the unscaled characteristic
    # function 2 s S/beta^2 + k_I N/beta (divided by cosh beta), 40 digits, from the first-order guess
    import mpmath as mp

    n = 999
    with mp.workdps(40):
        k, K = mp.mpf("0.4"), mp.mpf("7.533")

        def chi(s):
            b = mp.sqrt(-1j * s)
            N = (1 - k) * (mp.cosh(b) * mp.sin(b) + mp.sinh(b) * mp.cos(b)) + k * (mp.sin(b) + mp.sinh(b))
            return (2 * s * mp.sin(b) * mp.sinh(b) / b**2 + K * N / b) / mp.cosh(b)

        s = mp.findroot(chi, mp.mpc(-K * (1 - 2 * k), (n * mp.pi) ** 2))
        return float(-s.real)


def _baseline_growth_mpmath():
    # Re p_1 / k_I of the direct force loop at k_I = 1e-4: the pole of s D + k_I beta Q = 0 next to the first
    # root of D = 2 sinh sin - eps beta^3 (cosh sin - sinh cos) (paper's epsilon), 40 digits
    import mpmath as mp

    from flexarm import PAPER_ARM

    with mp.workdps(40):
        eps, K = mp.mpf(PAPER_ARM.epsilon), mp.mpf("1e-4")

        def D(b):
            return 2 * mp.sinh(b) * mp.sin(b) - eps * b**3 * (mp.cosh(b) * mp.sin(b) - mp.sinh(b) * mp.cos(b))

        def chi(s):
            b = mp.sqrt(-1j * s)
            return (s * D(b) + K * b * (mp.sinh(b) + mp.sin(b))) / mp.cosh(b)

        w1 = mp.findroot(D, 2.5) ** 2
        return float(mp.findroot(chi, mp.mpc(0, w1)).real / K)


#: script stem -> (independent computation, rtol)
INDEPENDENT = {
    "table1_roots": (_beta_half_naive, 1e-13),
    "first_breakaway": (_c1_mpmath, 1e-14),
    "final_values": (_theta_quadrature, 1e-12),
    "minimum_phase_zero_counts": (_rhp_0592_mpmath, 0.0),
    "passivity_residues": (_a1_mpmath, 1e-12),
    "closed_loop_high_modes": (_high_mode_mpmath, 1e-12),
    "baseline_force_feedback": (_baseline_growth_mpmath, 1e-10),
}


def _extra_fig4(ns):
    # headline: exact stability degree at the paper's k_I, held against a 200-pair model
    from flexarm.control.plant import truncated_plant
    from flexarm.control.stability import stability_degree

    assert ns["SD_PAPER"] == pytest.approx(stability_degree(truncated_plant(0.4, 200), 7.533).value, abs=1e-6)
    assert len(ns["visualize"]().axes) == 2


def _extra_fig2(ns):
    from flexarm.analysis.minphase import K_LIMIT

    assert round(ns["six_pair_first_breakaway"], 3) == 15.449
    assert round(ns["exact_first_breakaway"], 6) == 15.418206
    assert ns["minimum_phase_k_max"] == K_LIMIT
    assert int(np.sum(~np.isfinite(ns["locus"].exact_beta))) == 0
    assert len(ns["visualize"]().axes) == 2


def _extra_fig5(g):
    from flexarm import paper, static_solution

    s = static_solution(1.0)
    assert g["final_values"]["theta"] == pytest.approx(s.theta, rel=1e-9)
    assert round(g["final_values"]["vxx0"], 3) == pytest.approx(paper.FINAL_VALUES["vxx0"])
    assert g["min_contact_force"] < -0.05  # the contact force dips below zero (Sec. 3 does not mention it)
    assert g["product_vs_modal"][4]["lambda"] < 5e-3  # N = 4 products vs exact, lambda
    assert len(g["visualize"]().axes) == 3
    assert len(g["visualize_products"]().axes[0].lines) == 7  # 3 signals x (vs exact, vs N + 1) + the threshold


def _extra_fig6(g):
    from flexarm import static_solution

    assert g["FIG6_READING"] == "smooth"
    assert g["theta_final"] == pytest.approx(static_solution(1.0).theta, abs=1e-5)
    mins = g["input_step_min_lambda"]
    assert mins[256] < mins[16] < 0  # input-step reading: lambda < 0 and N-dependent
    assert all(conv for _, conv in g["convergence"]["smooth"].values())
    assert len(g["visualize"]().axes) >= 3  # panels (a)-(c)
    assert len(g["visualize_input_step"]().axes[0].lines) == 3  # lambda(t) for N = 16, 64, 256


#: script stem -> more checks of its results (each script runs once, here; tests/conftest.py)
EXTRA = {
    "fig4_gain_root_locus": _extra_fig4,
    "fig2_zeros_root_locus": _extra_fig2,
    "fig5_force_regulation": _extra_fig5,
    "fig6_disturbance_rejection": _extra_fig6,
}


def test_examples_found():
    assert {p.stem for p in EXAMPLES} >= set(INDEPENDENT) | set(EXTRA), "examples/ is missing scripts this test knows"


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example(path, tmp_path, monkeypatch):
    import matplotlib.pyplot as plt

    monkeypatch.chdir(tmp_path)  # a script that writes files on import would write here (it should not)
    ns = runpy.run_path(str(path), run_name="example")
    assert "visualize" in ns and callable(ns["visualize"]), f"{path.name} defines no visualize()"
    head = ns.get("HEADLINE")
    assert isinstance(head, dict) and {"name", "value", "expected", "rtol"} <= set(head), \
        f"{path.name}: HEADLINE must be a dict with name, value, expected, rtol"
    value, expected = float(head["value"]), float(head["expected"])
    assert math.isfinite(value), f"{path.name}: headline {head['name']} is not finite"
    tol = float(head.get("atol", 0.0)) + float(head["rtol"]) * abs(expected)
    assert abs(value - expected) <= tol, f"{path.name}: {head['name']} = {value!r}, expected {expected!r} +- {tol:g}"
    if path.stem in INDEPENDENT:
        fn, rtol = INDEPENDENT[path.stem]
        ref = fn()
        assert value == pytest.approx(ref, rel=rtol, abs=1e-300), f"{head['name']}: {value!r} vs independent {ref!r}"
    if path.stem in EXTRA:
        EXTRA[path.stem](ns)
    out = ns["visualize"]()
    fig = getattr(out, "figure", out) if not hasattr(out, "savefig") else out
    assert hasattr(fig, "savefig") and fig.axes, f"{path.name}: visualize() must return a Figure (or Axes) with axes"
    fig.savefig(tmp_path / f"{path.stem}.png", dpi=50)
    assert (tmp_path / f"{path.stem}.png").stat().st_size > 1000
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"{path.stem}.png"], "the script wrote files on import"
    plt.close("all")
