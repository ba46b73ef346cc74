"""The product engine: the paper's N-pair truncated products, realised in partial fractions."""

import numpy as np
import pytest

from flexarm import PAPER_ARM, paper, transfer_function
from flexarm.simulate import samples, simulate
from flexarm.simulate.modal import modal_plant
from flexarm.simulate.openloop import OUTPUT_KEYS
from flexarm.simulate.product import product_plant
from flexarm.simulate.scenarios import fig5

K, KI = paper.K_SIM, paper.K_I


@pytest.mark.parametrize("N", [1, 2, 4, 8, 40])
def test_partial_fractions_equal_the_products(N):
    plant = product_plant(PAPER_ARM, K, N)
    s = np.array([0.3j, 5j, 20 + 3j, 100j + 1, 1e3 + 1e4j])
    for key in OUTPUT_KEYS:
        tf = transfer_function(key, k=K if key == "y" else None, arm=PAPER_ARM)
        want = tf.product(s, N)
        assert np.allclose(plant(key, s), want, rtol=1e-11, atol=0), key
        assert plant.feedthrough[key] == pytest.approx(plant.dc[key] + plant.residues[key].sum(), rel=1e-10)


def test_product_residues_tend_to_the_exact_residues():
    """Hadamard product -> Mittag-Leffler residues, at least like N^-3 (lambda is the slowest)."""
    exact = modal_plant(PAPER_ARM, K, 200)
    errs = []
    for N in (25, 50, 100, 200):
        p = product_plant(PAPER_ARM, K, N)
        errs.append(max(np.max(np.abs(p.residues[k][:3] - exact.residues[k][:3]) / np.abs(exact.residues[k][:3]))
                        for k in OUTPUT_KEYS))
    ratios = np.array(errs[1:]) / np.array(errs[:-1])
    assert np.all(ratios < 0.2)
    assert errs[-1] < 1e-5


def test_product_engine_against_python_control_small_N():
    """python-control's own zpk -> ss -> forced_response on the same N = 2 product model (well conditioned)."""
    control = pytest.importorskip("control")
    arm = PAPER_ARM
    N, T, l = 2, arm.T, arm.length
    t = np.linspace(0, 1.0, 1001)
    yd = 1 - np.exp(-10 * t)
    gy = transfer_function("y", k=K, arm=arm)
    gl = transfer_function("lambda", arm=arm)

    def zpk(tf):
        z, p = tf.zero_z(N), (np.arange(1, N + 1) * np.pi) ** 4
        zeros = np.concatenate([1j * np.sqrt(z + 0j), -1j * np.sqrt(z + 0j)])
        poles = np.concatenate([1j * np.sqrt(p), -1j * np.sqrt(p)])
        return control.zpk(zeros, poles, tf.dcgain() * np.prod(p / z).real)

    C = control.tf([KI * l], [1, 0])
    H = control.ss(zpk(gl)) * control.feedback(control.ss(C), control.ss(zpk(gy)))
    ref = control.forced_response(H, t / T, yd).outputs
    r = simulate(K, KI, method="product", modes=N, reference=samples(t, yd), t=t, estimate_error=False)
    assert np.max(np.abs(r.lam - ref)) < 1e-8


def test_product_converges_to_modal():
    exact = simulate(**fig5(), modes=256, estimate_error=False)
    errs = [np.max(np.abs(simulate(**fig5(), method="product", modes=n, estimate_error=False).lam - exact.lam))
            for n in (2, 4, 8, 16)]
    assert all(b < a for a, b in zip(errs, errs[1:], strict=False))
    assert errs[-1] < 2e-4


def test_paper_claim_hardly_discernible_for_N_ge_4():
    """Sec. 3: the curves for N >= 4 are 'hardly discernible'. Measured, not assumed."""
    p4 = simulate(**fig5(), method="product", modes=4, estimate_error=False)
    p8 = simulate(**fig5(), method="product", modes=8, estimate_error=False)
    exact = simulate(**fig5(), modes=256, estimate_error=False)
    # on the scale of the figure (1 N, 0.85 N m, 0.044 rad) the N = 4 and N = 8 curves differ by < 1%
    assert np.max(np.abs(p4.lam - p8.lam)) < 0.01 * 1.0
    assert np.max(np.abs(p4.theta - p8.theta)) < 0.01 * 0.0444
    # but the N = 4 torque is 2% off the exact one: discernible for tau
    assert np.max(np.abs(p4.tau - exact.tau)) > 0.01 * 0.85


def test_product_estimate_and_fig6():
    r = simulate(**fig5(), method="product", modes=8)
    assert r.resolution == {"modes": 8} and r.error_estimate["lambda"]["converging"]
    assert r.info["tail_correction"] is False
