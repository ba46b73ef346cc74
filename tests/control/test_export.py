"""Truncated models as python-control objects."""

from __future__ import annotations

import numpy as np
import pytest

from flexarm import PAPER_ARM, G_yu, InputError
from flexarm.control.plant import truncated_plant

control = pytest.importorskip("control")

from flexarm.control.export import integral_controller, to_statespace, to_transfer_function  # noqa: E402


@pytest.mark.parametrize("kind", ["pairs", "modes"])
def test_statespace_matches_truncation(kind):
    sys = to_statespace(0.4, 4, kind=kind)
    tp = truncated_plant(0.4, 4, kind=kind)
    s = np.array([0.5 + 3j, 20j + 1, 100.0 + 0j])
    resp = np.array([sys(x)[0, 0] if np.ndim(sys(x)) else sys(x) for x in s])
    np.testing.assert_allclose(resp, tp(s), rtol=1e-10)
    assert control.dcgain(sys) == pytest.approx(1 / PAPER_ARM.length, rel=1e-12)
    np.testing.assert_allclose(np.sort(np.abs(sys.poles().imag))[::2], (np.arange(1, 5) * np.pi) ** 2, rtol=1e-12)


def test_pairs_equal_product_form_and_tf():
    sys = to_transfer_function(0.4, 3)
    s = np.array([0.3 + 5j, 2 + 50j])
    np.testing.assert_allclose([sys(x) for x in s], G_yu(0.4).product(s, 3), rtol=1e-9)


def test_closed_loop_through_control_equals_eigenvalues():
    G = to_statespace(0.4, 3)
    C = integral_controller(7.533)
    cl = control.feedback(C * G, 1)
    p = np.sort_complex(cl.poles())
    ref = np.sort_complex(truncated_plant(0.4, 3).closed_loop_poles(7.533))
    np.testing.assert_allclose(p, ref, rtol=1e-8, atol=1e-8)


def test_physical_time_scaling():
    T = PAPER_ARM.T
    Gs = to_statespace(0.4, 2, time="physical")
    Gh = to_statespace(0.4, 2)
    w = 30.0
    assert Gs(1j * w) == pytest.approx(Gh(1j * w * T), rel=1e-12)
    tfp = to_transfer_function(0.4, 2, time="physical")
    assert tfp(1j * w) == pytest.approx(Gh(1j * w * T), rel=1e-9)
    Cp = integral_controller(2.0, time="physical")
    assert Cp(1j * w) == pytest.approx(2.0 * PAPER_ARM.length / (T * 1j * w))
    with pytest.raises(InputError):
        to_statespace(0.4, 2, time="hours")


def test_modal_statespace_any_output_without_python_control():
    from flexarm.control.export import modal_statespace

    T = PAPER_ARM.T
    m = modal_statespace("y", 4, k=0.4)
    w = np.sort(np.linalg.eigvals(m.A).imag)
    np.testing.assert_allclose(w[w > 0], (np.arange(1, 5) * np.pi) ** 2 / T, rtol=1e-12)  # +-j (n pi)^2 / T
    s = 2j / T
    G = m.C @ np.linalg.solve(s * np.eye(8) - m.A, m.B) + m.D
    assert G[0, 0] == pytest.approx(truncated_plant(0.4, 4, kind="modes")(2j), rel=1e-12)  # G_N(s) = G_N_hat(T s)
    lam = modal_statespace("lambda", 3, time="dimensionless")
    assert lam.time == "dimensionless" and lam.metadata()["output"] == "lambda" and lam.info["k"] is None
    np.testing.assert_allclose(lam.D[0, 0] - lam.C @ np.linalg.solve(lam.A, lam.B), [[1 / PAPER_ARM.length]])
    with pytest.raises(InputError, match="needs the output weight k"):
        modal_statespace("y", 3)
    with pytest.raises(InputError, match="kind 'modes'"):
        modal_statespace("tau", 3, kind="pairs")
    with pytest.raises(InputError, match="count must be an integer <= 2000"):
        modal_statespace("y", 5000, k=0.4)


@pytest.mark.parametrize("fmt", ["mat", "npz", "json"])
def test_export_command_writes_a_loadable_model(run_cli, tmp_path, fmt):
    import json

    out = tmp_path / f"gyu.{fmt}"
    code, stdout, err = run_cli("export", "--modes", "6", "--format", fmt, "--out", out)
    assert code == 0, err
    assert f"wrote {out}" in stdout
    if fmt == "mat":
        from scipy.io import loadmat

        d = loadmat(out)
        T = float(d["T"][0, 0])
    elif fmt == "npz":
        d = dict(np.load(out))
        T = float(d["T"])
    else:
        d = {k: np.asarray(v) if k in "ABCD" else v for k, v in json.loads(out.read_text()).items()}
        T = d["T"]
    A, B, C, D = (np.asarray(d[k], dtype=float) for k in "ABCD")
    assert A.shape == (12, 12) and B.shape == (12, 1) and C.shape == (1, 12) and D.shape == (1, 1)
    assert T == pytest.approx(PAPER_ARM.T)
    p = np.linalg.eigvals(A)
    np.testing.assert_allclose(np.sort(p.imag[p.imag > 0]), (np.arange(1, 7) * np.pi) ** 2 / T, rtol=1e-12)
    np.testing.assert_allclose(p.real, 0.0, atol=1e-9)
    sys = control.ss(A, B, C, D)  # python-control takes it as it is
    assert control.dcgain(sys) == pytest.approx(1 / PAPER_ARM.length, rel=1e-12)
