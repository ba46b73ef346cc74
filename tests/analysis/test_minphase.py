"""Breakaways, the exact minimum-phase set, argument-principle counts, the 6-pair reproduction, Fig. 2."""

import json
import math

import mpmath as mp
import numpy as np
import pytest

from flexarm import paper
from flexarm.analysis.minphase import (
    K_LIMIT,
    break_in_points,
    breakaway_points,
    count_rhp_zeros,
    is_minimum_phase,
    minimum_phase_analysis,
    rhp_zeros,
    six_pair_breakaways,
    six_pair_zeros,
    table1_revisited,
    zeros_root_locus,
)
from flexarm.model.roots import breakaway_values, clamped_pinned_roots, force_zero_roots, output_zero_roots
from flexarm.model.special import output_zero_function, terms_real
from flexarm.validation import InputError


def test_breakaways_solve_the_2x2_system():
    b = breakaway_points(12)
    assert [x.j for x in b] == list(range(1, 24, 2))
    for x in b:
        assert x.residual_N < 1e-12 and x.residual_dN < 1e-12
        # independent check of N = dN/dbeta = 0 at the returned (beta, k)
        F, dF = output_zero_function(np.array([x.beta]), x.k, derivative=True)
        t = terms_real(np.array([x.beta]))
        c = x.k / (1 - x.k)
        assert abs(F[0]) <= 1e-12 * (abs(t.P[0]) + abs(c * t.Q[0]))
        assert abs(dF[0]) <= 1e-12 * (2 * abs(t.C[0]) + abs(c * t.Qp[0]))
    # the 2x2 Newton lands on the clamped-pinned roots and on k_j* = -g/(1-g) (roots.breakaway_values)
    cp = clamped_pinned_roots(23).beta
    with np.errstate(divide="ignore"):  # g(c_0) = 1
        c, g = breakaway_values(23)
        kb = -g / (1 - g)
    np.testing.assert_allclose([x.beta for x in b], cp[0::2], rtol=1e-15)
    np.testing.assert_allclose([x.k for x in b], kb[1::2], rtol=1e-14)
    np.testing.assert_allclose([x.k for x in b], [x.k_closed for x in b], rtol=1e-14)


def test_breakaway_values_against_mpmath():
    mp.mp.dps = 40
    c1 = mp.findroot(lambda x: mp.tan(x) - mp.tanh(x), mp.mpf("3.9266"))
    g = (mp.cosh(c1) * mp.sin(c1) + mp.cos(c1) * mp.sinh(c1)) / (mp.sin(c1) + mp.sinh(c1))
    k1 = -g / (1 - g)
    b = breakaway_points(1)[0]
    assert abs(b.k - float(k1)) < 2e-16 and abs(b.beta - float(c1)) < 1e-15
    assert round(b.k, 7) == 0.5927228 and round(b.shat, 6) == 15.418206


def test_k_star_decreases_to_two_minus_sqrt2_with_the_asymptote():
    b = breakaway_points(20)
    k = np.array([x.k for x in b])
    assert np.all(np.diff(k[:6]) < 0) and np.all(np.diff(k) <= 4e-16)  # beyond j ~ 11: rounding
    assert np.all(k > K_LIMIT - 1e-16)
    assert K_LIMIT == pytest.approx(2 - math.sqrt(2), abs=0)
    # two-term asymptote: error O(exp(-2 c_j)), so relative error of (k - K) is O(exp(-c_j))
    for x in b[:4]:
        err = abs(x.k - x.k_asymptotic)
        assert err < 5 * math.exp(-2 * x.beta) + 2e-16
    assert round(b[1].k, 7) == 0.5857991 and round(b[2].k, 8) == 0.58578646


def test_exact_minimum_phase_verdict_at_the_boundary():
    assert is_minimum_phase(K_LIMIT)  # the double nearest 2 - sqrt 2 lies below it
    assert not is_minimum_phase(np.nextafter(K_LIMIT, 1))
    assert is_minimum_phase(K_LIMIT - 1e-9) and not is_minimum_phase(K_LIMIT + 1e-9)
    assert is_minimum_phase(-math.inf) and is_minimum_phase(-1e6) and is_minimum_phase(0.5)
    assert not is_minimum_phase(paper.MINIMUM_PHASE_K_MAX)  # 0.592: the paper says minimum phase
    with pytest.raises(InputError):
        is_minimum_phase(1.0)
    with pytest.raises(InputError):
        is_minimum_phase(float("nan"))


def test_paper_claims_verdicts():
    r = minimum_phase_analysis(6)
    assert not r.paper_claim_holds
    mis = r.misclassified
    assert mis["interval"] == [K_LIMIT, 0.592] and mis["width"] == pytest.approx(0.0062135624, abs=1e-9)
    claims = {c["claim"][:5]: c for c in r.paper_claims()}
    assert not claims["(i) s"]["holds"]
    assert not claims["(ii) "]["holds"] and claims["(ii) "]["six_pair_truncation"]
    assert not claims["(iii)"]["holds"]
    d = json.loads(json.dumps(r.to_dict()))
    assert {"breakaways", "k_limit", "minimum_phase_k_max", "paper_claim_k_max", "paper_claim_holds"} <= set(d)
    assert {"n", "beta", "shat", "k"} <= set(d["breakaways"][0])


def test_six_pair_breakaways_reproduce_the_printed_digits():
    six = [d for d in six_pair_breakaways(6) if d["in_range"]]
    assert len(six) == 3
    printed = paper.BREAKAWAYS_6PAIR
    # the frequencies reproduce the printed digits
    assert [round(d["shat"], 3) for d in six] == [p[0] for p in printed]
    # k: 0.631 and 0.861 are the 6-pair values truncated to 3 decimals ...
    assert [math.floor(d["k"] * 1000) / 1000 for d in six[1:]] == [p[1] for p in printed[1:]]
    assert [round(d["k"], 6) for d in six] == [0.593718, 0.631751, 0.86183]
    # ... but 0.592 is not the 6-pair value (0.5937); it is the exact k_1* = 0.59272 truncated
    assert math.floor(six[0]["k"] * 1000) / 1000 != 0.592
    assert math.floor(breakaway_points(1)[0].k * 1000) / 1000 == 0.592


def test_six_pair_breakaway_is_a_double_root_in_mpmath():
    mp.mp.dps = 40
    a = [mp.findroot(lambda x: mp.tan(x) + mp.tanh(x), mp.mpf(v)) for v in force_zero_roots(6).beta]
    for d in six_pair_breakaways(6)[:5]:
        z, k = mp.mpf(d["shat"]) ** 2, mp.mpf(d["k"])

        def f(zz, k=k):
            return (1 - k) * mp.fprod([1 - zz / x**4 for x in a]) + k * mp.fprod([1 + zz / (4 * x**4) for x in a])

        scale = abs((1 - k) * mp.fprod([1 - z / x**4 for x in a]))
        assert abs(f(z)) < 1e-9 * scale
        assert abs(mp.diff(f, z)) * z < 1e-9 * scale


def test_six_pair_zeros_are_roots_of_the_truncation():
    a4 = force_zero_roots(6).beta ** 4
    for k in (-100.0, 0.0, 0.4, 0.7, 0.99):
        z = six_pair_zeros(k)
        assert len(z) == 6
        c = k / (1 - k)
        f = np.prod(1 - z[:, None] / a4, axis=1) + c * np.prod(1 + z[:, None] / (4 * a4), axis=1)
        assert np.all(np.abs(f) < 1e-9 * (1 + abs(c)) * np.prod(1 + np.abs(z[:, None]) / a4, axis=1))
    np.testing.assert_allclose(np.sort(six_pair_zeros(0.0).real), a4, rtol=1e-12)  # k = 0: z = a_n^4


K = K_LIMIT
REGIMES = [-1000.0, -1.0, 0.0, 0.3, 0.5, K - 1e-6, K + 1e-6, 0.7, 0.95]


@pytest.mark.parametrize("k", REGIMES)
def test_argument_principle_count_agrees_with_axis_analysis(k):
    for m in (1, 2, 3, 5):
        zc = count_rhp_zeros(k, m)
        assert zc.total == 2 * m, (k, m)
        assert zc.rhp == zc.rhp_sector == zc.predicted == len(zc.located), (k, m, zc)
        assert zc.agree
        if is_minimum_phase(k):
            assert zc.rhp_sector == 0
        if k >= 0.7:
            assert zc.rhp_sector == 2 * m  # every pair has left the axis


def test_rhp_count_grows_with_radius_just_above_the_boundary():
    k = K + 1e-6  # pairs j >= 5 merged (k_5* = 0.58578646 < k < k_3* = 0.5857991)
    counts = [count_rhp_zeros(k, m).rhp_sector for m in range(1, 10)]
    assert counts == [0, 0] + [2 * (m - 2) for m in range(3, 10)]
    assert all(count_rhp_zeros(K - 1e-6, m).rhp_sector == 0 for m in (4, 9))


def test_located_zeros_are_zeros_and_conjugate_pairs():
    for k in (0.5928, 0.6, 0.7, 0.9, 0.95, 0.999, 0.999999, K + 1e-6, 0.5927227800671336 + 1e-12):
        r = output_zero_roots(60, k)
        nr = np.flatnonzero(r.status == "complex")
        b = r.complex_beta[nr]
        assert np.all(np.isfinite(b)), k
        c = k / (1 - k)
        assert np.all(np.abs(output_zero_function(b, k)) <= 1e-10 * (1 + abs(c)) * np.abs(b)), k
        assert len(np.unique(np.round(b**4, 6))) == len(b)  # no root found twice
    s = rhp_zeros(0.7, 20)
    assert np.all(s.real > 0) and len(s) == 20


def test_break_in_on_the_real_axis():
    kb = break_in_points(2)
    assert kb[0]["k"] == pytest.approx(math.cosh(math.pi) / (1 + math.cosh(math.pi)), rel=1e-15)
    assert round(kb[0]["k"], 6) == 0.920584 and kb[0]["shat"] == pytest.approx(2 * math.pi**2)
    w = math.pi * (1 + 1j)
    below = output_zero_roots(2, kb[0]["k"] - 1e-8).complex_beta  # continuation arrives at pi (1 + i)
    assert abs(below[0] - w) < 1e-3 and below[1] == np.conj(below[0])
    above = output_zero_roots(2, kb[0]["k"] + 1e-8).complex_beta  # two zeros on the ray arg beta = pi/4
    assert abs(np.angle(above[0]) - math.pi / 4) < 1e-12 and abs(np.angle(above[1]) + math.pi / 4) < 1e-12
    assert abs(above[0] - w) < 1e-3 and abs(above[0]) < abs(w) < abs(above[1])
    # k -> 1: the pair ends at the contact-force zeros s_hat = 2 a_1^2, 2 a_2^2
    a = force_zero_roots(2).beta
    near1 = output_zero_roots(2, 1 - 1e-9).complex_beta
    np.testing.assert_allclose(np.abs(near1), np.sqrt(2) * a, rtol=1e-6)


def test_table1_revisited_lists_the_truncation_next_to_the_exact_answer():
    rows = table1_revisited()
    assert len(rows) == 72
    row592 = [r for r in rows if r["k"] == 0.592]
    assert [r["exact_beta"] is None for r in row592] == [False, False, True, True, True, True]
    assert round(row592[0]["exact_beta"], 5) == 3.85150 and round(row592[1]["exact_beta"], 5) == 4.00192
    # the 6-pair truncation still has six real roots at k = 0.592, none of them the printed values
    assert all(r["truncated_beta"] is not None and not r["truncated_matches_paper"] for r in row592)
    assert [round(r["truncated_beta"], 4) for r in row592] == [3.8147, 4.0469, 9.7117, 10.8459, 15.3042, 17.9344]


def test_locus_tracks_zeros_off_the_axis():
    loc = zeros_root_locus(6, True, k=[-10.0, 0.3, 0.6, 0.7, 0.93, 0.999])
    assert np.all(np.isfinite(loc.exact_beta))
    s = loc.exact_shat()
    assert np.any(np.abs(s.real) > 1) and np.any(np.abs(s.imag) < 1e-9)  # off the axis, and on the real axis
    d = loc.to_dict()
    assert d["exact_unlocated"] == 0 and d["pairs"] == 6


def test_cli_minphase_json(run_cli):
    code, out, err = run_cli("minphase", "--count", "4", "--radii", "2", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["paper_claim_k_max"] == 0.592 and d["paper_claim_holds"] is False
    assert d["minimum_phase_k_max"] == K_LIMIT and len(d["breakaways"]) == 4
    assert all(all(c["agree"] for c in row["by_radius"]) for row in d["zero_counts"])
    assert len(d["six_pair"]["reproduction"]) == 3 and len(d["table1_revisited"]) == 72


@pytest.mark.parametrize("args", [["minphase", "--count", "0"], ["passivity", "--k", "1"],
                                  ["passivity", "--k", "nan"], ["passivity", "--k", "1.5"],
                                  ["rootlocus", "zeros", "--pairs", "0"]])
def test_cli_bad_input(run_cli, args):
    code, out, err = run_cli(*args)
    assert code == 2 and err.startswith("Error:") and len(err.strip().splitlines()) == 1


def test_cli_rootlocus_zeros(run_cli, tmp_path):
    fig = tmp_path / "fig2.png"
    code, out, err = run_cli("rootlocus", "zeros", "--pairs", "6", "--out", fig)
    assert code == 0, err
    assert fig.stat().st_size > 10_000 and "15.449457" in out
    bad = tmp_path / "fig2.txt"
    code, out, err = run_cli("rootlocus", "zeros", "--out", bad)
    assert code == 2 and not bad.exists()
