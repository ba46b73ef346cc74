"""The general arm in the model layer: the arm file, the boundary-value engine, the certified eigenvalues.

Literature values: the cantilever (clamped-free) 1.87510407, 4.69409113 (1 + cosh b cos b = 0), the
clamped-pinned beam 3.92660231 (tan b = tanh b), the cantilever with a tip mass equal to its own mass
1.24791741 (Blevins, Formulas for Natural Frequency and Mode Shape, Table 8-8); each also recomputed
here with mpmath from its frequency equation, independently of flexarm's special functions.
"""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np
import pytest

from flexarm import PAPER_ARM, load_arm, transfer_function
from flexarm.model.bvp import arm_coefficients, boundary_functions, output_factor, output_num_den
from flexarm.model.bvpmatrix import deflection, solve_outputs
from flexarm.model.modes import eigenvalue_count, eigenvalues, natural_frequencies, rigid_body_modes, u_poles
from flexarm.model.reduced import NAMES, reduced
from flexarm.model.roots import clamped_pinned_roots, force_pole_roots
from flexarm.validation import InputError

SENSOR = PAPER_ARM.replace(tip_mass=0.05, tip_inertia=2e-5, name="sensor")
COMPLIANT = SENSOR.replace(contact_stiffness=5e4, contact_damping=2.0, name="compliant")
ARMS = [
    SENSOR,
    COMPLIANT,
    COMPLIANT.replace(contact_damping=0.0),
    PAPER_ARM.replace(contact_stiffness=10.0),
    PAPER_ARM.replace(contact_stiffness=0.0, tip_mass=0.3),
    PAPER_ARM.replace(tip_inertia=1e-3, damping=0.01),
    PAPER_ARM.replace(contact_stiffness=300.0, tip_mass=0.1, tip_inertia=1e-4, damping=0.02),
]
S_POINTS = np.concatenate([1j * np.array([0.5, 3.0, 17.3, 55.5, 130.1, 800.7, 5000.3]),
                           np.array([0.3 + 2j, -1 + 40j, 5 - 300j, 20 + 7j, -0.7 + 0.2j, 1e-3 + 1e-3j])])


# -- the arm file ---------------------------------------------------------------------------------------


def test_arm_defaults_are_the_paper_and_ratios():
    assert PAPER_ARM.uses_paper_model and PAPER_ARM.rigid_contact and not PAPER_ARM.free_tip
    assert PAPER_ARM.replace(tip_mass=0.5).uses_paper_model  # a tip mass on a rigid surface has no effect
    assert not SENSOR.uses_paper_model and not PAPER_ARM.replace(damping=0.01).uses_paper_model
    a = COMPLIANT
    assert math.isclose(a.tip_mass_ratio, 0.05 / (0.307 * 0.85))
    assert math.isclose(a.tip_inertia_ratio, 2e-5 / (0.307 * 0.85**3))
    assert math.isclose(a.contact_stiffness_ratio, 5e4 * 0.85**3 / 5.425)
    assert math.isclose(a.contact_damping_ratio, 2.0 * a.T / (0.307 * 0.85))
    d = a.to_dict()
    assert d["tip_mass"] == 0.05 and d["contact_stiffness"] == 5e4 and d["uses_paper_model"] is False
    assert str(PAPER_ARM).endswith("T=0.171873 s")  # the paper's arm prints as before


def test_arm_file_tables(tmp_path):
    p = tmp_path / "arm.toml"
    p.write_text('[arm]\nrho = 0.307\ndamping = 0.002\n[tip]\nmass = 0.05\nrotary_inertia = 2e-5\n'
                 '[contact]\nstiffness = 5e4\ndamping = 2.0\n')
    a = load_arm(p)
    assert (a.tip_mass, a.tip_inertia, a.contact_stiffness, a.contact_damping, a.damping) == (0.05, 2e-5, 5e4, 2.0,
                                                                                              0.002)
    p.write_text("[contact]\nstiffness = inf\n")
    assert load_arm(p).contact_stiffness == math.inf and load_arm(p).uses_paper_model
    p.write_text("rho = 0.3\n[tip]\nmass = 0.1\n")  # top-level arm keys with a [tip] table
    assert load_arm(p).rho == 0.3 and load_arm(p).tip_mass == 0.1


@pytest.mark.parametrize("text, msg", [
    ("[tip]\nmass = -0.1\n", "tip.mass must be >= 0"),
    ("[tip]\nmass = nan\n", "tip.mass must be finite"),
    ("[tip]\nmass = inf\n", "tip.mass must be finite"),
    ("[tip]\nrotary_inertia = -1e-5\n", "tip.rotary_inertia must be"),
    ("[tip]\nmas = 0.1\n", "unknown parameter 'mas' in \\[tip\\]"),
    ("[contact]\nstiffness = -1\n", "contact.stiffness must be >= 0 \\(valid range \\[0, 1e15\\] or inf"),
    ("[contact]\nstiffness = nan\n", "contact.stiffness must be"),
    ("[contact]\ndamping = inf\n", "contact.damping must be finite"),
    ("[contact]\ndamping = -2\n", "contact.damping must be"),
    ("[contact]\nstiffness = 'hard'\n", "contact.stiffness must be"),
    ("[contact]\nfriction = 0.3\n", "unknown parameter 'friction' in \\[contact\\]"),
    ("[arm]\ndamping = 0.2\n", "damping must be <= 0.05 \\(valid range \\[0, 0.05\\]"),
    ("[arm]\ndamping = -0.01\n", "damping must be"),
    ("[tips]\nmass = 0.1\n", "unknown table \\[tips\\]"),
    ("tip = 3\n", "unknown parameter 'tip'"),
])
def test_arm_file_bad_input(tmp_path, text, msg):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(InputError, match=msg):
        load_arm(p)


def test_arm_constructor_checks():
    for kw, msg in [({"tip_mass": -1.0}, "tip_mass"), ({"contact_stiffness": -1.0}, "contact_stiffness"),
                    ({"contact_damping": math.inf}, "contact_damping"), ({"damping": 0.06}, "damping"),
                    ({"tip_inertia": math.nan}, "tip_inertia")]:
        with pytest.raises(InputError, match=msg):
            PAPER_ARM.replace(**kw)


# -- the reduced functions and the engine ----------------------------------------------------------------


def test_reduced_functions_against_mpmath():
    """Every reduced function and its z-derivative, scaled, against 30-digit mpmath, 1e-3 <= |beta| <= 3e3."""
    with mp.workdps(30):
        _check_reduced()


def _check_reduced():
    rng = np.random.default_rng(3)
    for r in (1e-3, 0.9, 1.99, 2.01, 7.0, 60.0, 3000.0):
        for ang in rng.uniform(-math.pi, math.pi, 3):
            b = r * complex(math.cos(ang), math.sin(ang))
            v = reduced(np.array([b**4]), np.array([b]))
            bb = mp.mpc(b)
            ch, sh, c, s = mp.cosh(bb), mp.sinh(bb), mp.cos(bb), mp.sin(bb)
            ref = {"Sr": s * sh / bb**2, "Pr": (ch * s + c * sh) / bb, "Rr": (ch * s - c * sh) / bb**3,
                   "C": ch * c, "Qr": (s + sh) / bb, "Qmr": (ch - c) / bb**2, "Tr": (1 - ch * c) / bb**4,
                   "Q3r": (sh - s) / bb**3, "One": mp.mpf(1)}
            scale = mp.exp(-(abs(bb.real) + abs(bb.imag)))
            for name in NAMES:
                got, want = complex(getattr(v, name)[0]), complex(ref[name] * scale)
                assert abs(got - want) <= 5e-14 * abs(want), (name, b)


@pytest.mark.parametrize("arm", ARMS, ids=lambda a: a.describe_tip()[:40])
def test_closed_forms_agree_with_the_4x4_solve(arm):
    """The closed-form reduction (model.bvp) against the direct 4 x 4 linear solve (model.bvpmatrix)."""
    bf = boundary_functions(arm_coefficients(arm), S_POINTS)
    for inp in ("u", "tau"):
        ref = solve_outputs(arm, S_POINTS, input=inp, k=0.4)
        outs = ["y", "lambda", "shear", "theta"] + (["tau", "tip_shear", "y_tip"] if inp == "u" else [])
        for out in outs:
            n, d = output_num_den(bf, out, inp, 0.4, output_factor(out, arm))
            tol = 1e-9 if out == "tip_shear" else 2e-12
            np.testing.assert_allclose(n / d, ref[out], rtol=tol, err_msg=f"{out}/{inp}")


def test_paper_closed_forms_agree_with_the_general_engine():
    """On the paper's arm the general engine reproduces Eqs. (16), (20) and companions to 1e-13 relative."""
    bf = boundary_functions(arm_coefficients(PAPER_ARM), S_POINTS)
    for out in ("y", "lambda", "shear", "theta", "tau"):
        tf = transfer_function(out, k=0.4 if out == "y" else None)
        assert not tf.general
        n, d = output_num_den(bf, out, "u", 0.4, output_factor(out, PAPER_ARM))
        np.testing.assert_allclose(n / d, tf(S_POINTS), rtol=1e-13, err_msg=out)
    n, d = output_num_den(bf, "lambda", "tau", None, output_factor("lambda", PAPER_ARM))
    np.testing.assert_allclose(n / d, transfer_function("lambda", "tau")(S_POINTS), rtol=1e-13)
    # a tip mass on a rigid surface changes nothing: the general engine with M > 0 equals the paper
    bm = boundary_functions(arm_coefficients(PAPER_ARM.replace(tip_mass=0.7)), S_POINTS)
    np.testing.assert_array_equal(bm.den, bf.den)


def test_stiff_contact_tends_to_the_rigid_surface():
    """G_yu -> its rigid-surface form like 1/K (K l^3/EI against the beam's dynamic stiffness ~ beta^3)."""
    s = S_POINTS[np.abs(S_POINTS) < 1000]
    G0 = transfer_function("y", k=0.4, arm=SENSOR)(s)
    errs = [np.max(np.abs(transfer_function("y", k=0.4, arm=SENSOR.replace(contact_stiffness=K))(s) / G0 - 1))
            for K in (1e9, 1e12, 1e15)]
    assert 500 < errs[0] / errs[1] < 2000 and 500 < errs[1] / errs[2] < 2000 and errs[2] < 1e-8


def test_derivatives_against_finite_differences():
    s = np.array([0.3 + 2j, 17.3j, -1 + 40j, 0.01 + 0.01j, 1.9j])
    for arm in ARMS[1:4] + ARMS[5:]:
        c = arm_coefficients(arm)
        bf = boundary_functions(c, s, derivative=True)
        h = 1e-6 * np.maximum(1.0, np.abs(s))
        bp, bm = boundary_functions(c, s + h), boundary_functions(c, s - h)
        for key in ("den", "theta", "shear", "lambda", "tau"):
            def unscaled(b, key=key):
                return (b.den if key == "den" else b.num[key]) / b.scale
            fd = (unscaled(bp) - unscaled(bm)) / (2 * h) * bf.scale
            an = bf.dden if key == "den" else bf.dnum[key]
            np.testing.assert_allclose(an, fd, rtol=2e-6, err_msg=key)


def test_static_gains_of_a_compliant_contact():
    a = COMPLIANT.replace(contact_damping=0.0)
    l, EI, K = a.length, a.EI, a.contact_stiffness
    assert math.isclose(transfer_function("lambda", arm=a).dcgain(), 1 / l, rel_tol=1e-14)
    assert math.isclose(transfer_function("y", k=0.3, arm=a).dcgain(), 1 / l, rel_tol=1e-14)
    assert math.isclose(transfer_function("shear", arm=a).dcgain(), -1 / l, rel_tol=1e-14)
    assert math.isclose(transfer_function("theta", arm=a).dcgain(), l / (3 * EI) + 1 / (K * l * l), rel_tol=1e-13)
    assert math.isclose(transfer_function("tip_deflection", arm=a).dcgain(), 1 / (K * l), rel_tol=1e-13)
    with pytest.raises(InputError, match="no static gain"):
        transfer_function("lambda", arm=PAPER_ARM.replace(contact_stiffness=0.0)).dcgain()


def test_deflection_shape_at_the_ends():
    a = COMPLIANT.replace(contact_damping=0.0)
    s = np.array([3j, 40j, 1 + 1j])
    w = deflection(a, s, [0.0, a.length])
    np.testing.assert_allclose(w[:, 0], 0.0, atol=1e-12)
    np.testing.assert_allclose(w[:, 1], transfer_function("tip_deflection", arm=a)(s), rtol=1e-10)


# -- the eigenvalues ---------------------------------------------------------------------------------------


def _mp_root(f, x0):
    with mp.workdps(30):
        return float(mp.findroot(f, x0))


def test_textbook_natural_frequencies():
    """Cantilever, clamped-pinned, cantilever with tip mass (mass ratio 1), against literature and mpmath (1e-8)."""
    huge = PAPER_ARM.replace(hub_inertia=1e12)
    cf = natural_frequencies(huge.replace(contact_stiffness=0.0), 3)
    assert cf.rigid_body_modes == 1
    ref1 = _mp_root(lambda b: 1 + mp.cosh(b) * mp.cos(b), 1.875)
    ref2 = _mp_root(lambda b: 1 + mp.cosh(b) * mp.cos(b), 4.69)
    assert abs(cf.beta[0] - 1.87510407) <= 1e-8 * 1.8751 and abs(cf.beta[1] - 4.69409113) <= 1e-8 * 4.694
    assert abs(cf.beta[0] / ref1 - 1) <= 1e-10 and abs(cf.beta[1] / ref2 - 1) <= 1e-10
    # clamped-pinned: with the huge hub the first mode is the hub on the beam (omega_hat^2 = 3/eps), then c_n
    cp = natural_frequencies(huge, 3)
    assert math.isclose(cp.beta[0], (3 / huge.epsilon) ** 0.25, rel_tol=1e-6)
    assert abs(cp.beta[1] - 3.92660231) <= 1e-8 * 3.93 and cp.rigid_body_modes == 0
    # cantilever with a tip mass equal to the beam's mass
    tm = natural_frequencies(huge.replace(contact_stiffness=0.0, tip_mass=huge.rho * huge.length), 2)

    def tipmass(b, mu=1.0, j=0.0):
        c, s, ch, sh = mp.cos(b), mp.sin(b), mp.cosh(b), mp.sinh(b)
        return 1 + c * ch + mu * b * (c * sh - s * ch) - j * b**3 * (ch * s + sh * c) + mu * j * b**4 * (1 - c * ch)

    assert abs(tm.beta[0] - 1.24791741) <= 1e-8 * 1.248
    assert abs(tm.beta[0] / _mp_root(tipmass, 1.25) - 1) <= 1e-10
    # with a rotary inertia too (the cantilever's frequency equation with tip mass mu and inertia j)
    mu, j = 0.7, 0.05
    tj = natural_frequencies(huge.replace(contact_stiffness=0.0, tip_mass=mu * huge.rho * huge.length,
                                          tip_inertia=j * huge.rho * huge.length**3), 3)
    for x0 in tj.beta:
        assert abs(x0 / _mp_root(lambda b: tipmass(b, mu, j), x0) - 1) <= 1e-10


def test_paper_arm_families():
    nf = natural_frequencies(PAPER_ARM, 40)
    np.testing.assert_allclose(nf.beta, force_pole_roots(40, PAPER_ARM.epsilon).beta, rtol=1e-14)
    np.testing.assert_allclose(u_poles(PAPER_ARM, 40).beta, np.arange(1, 41) * np.pi, rtol=1e-14)
    np.testing.assert_allclose(eigenvalues(PAPER_ARM, 40, "clamped").beta, clamped_pinned_roots(40).beta, rtol=1e-14)
    assert nf.count_check["count_below_top"] >= 40 and nf.to_dict()["rigid_body_modes"] == 0


def test_counts_certify_every_root():
    """The Wittrick-Williams count agrees with the roots found, and the roots are the zeros of the denominator."""
    a = COMPLIANT
    nf = eigenvalues(a, 30, "u")
    mid = 0.5 * (nf.beta[:-1] + nf.beta[1:])
    np.testing.assert_array_equal(eigenvalue_count(a, mid**2, "u"), np.arange(1, 30))
    bf = boundary_functions(arm_coefficients(a.replace(contact_damping=0.0)), 1j * nf.beta**2, derivative=True)
    assert np.max(np.abs(bf.den / (bf.dden * 2j * nf.beta)) / nf.beta) < 1e-13
    # the compliant contact with a tip mass adds one mode (the contact mode) below beta = 15
    assert np.sum(nf.beta < 15) == np.sum(eigenvalues(SENSOR, 30, "u").beta < 15) + 1
    assert rigid_body_modes(PAPER_ARM.replace(contact_stiffness=0.0)) == 1 and rigid_body_modes(a) == 0


def test_a_contact_mode_below_the_first_grid_point():
    """A contact so soft that its mode lies below beta = 1e-3, where the search starts: the search starts lower,
    and the soft-spring mode scales as beta^4 ~ K (ten times lower for 10^-4 the stiffness)."""
    for problem in ("u", "hub"):
        soft, softer = (eigenvalues(SENSOR.replace(contact_stiffness=K), 3, problem) for K in (1e-10, 1e-14))
        assert soft.count_check["rigid_below"] == 1e-3 and softer.count_check["rigid_below"] < softer.beta[0] < 1e-3
        assert softer.beta[0] / soft.beta[0] == pytest.approx(0.1, rel=1e-6)
        np.testing.assert_allclose(softer.beta[1:], soft.beta[1:], rtol=1e-9)  # the beam's own modes stay
        assert softer.count_check["count_below_top"] >= 3


def test_modal_expansion_of_a_general_arm():
    a = COMPLIANT.replace(contact_damping=0.0)
    G = transfer_function("y", k=0.4, arm=a)
    m = G.modal(2000)
    s = np.array([0.4j, 3 + 2j, 25j])
    np.testing.assert_allclose(m(s), G(s), rtol=2e-3)  # the tail beyond 2000 modes
    with pytest.raises(InputError, match="paper's boundary"):
        G.product(s, 6)
    with pytest.raises(InputError, match="damped"):
        transfer_function("y", k=0.4, arm=COMPLIANT).poles(3)
