import numpy as np
import pytest

from flexarm.analysis.contour import ContourError, circle, winding_number


def test_polynomial_zero_count():
    roots = np.array([0.5, -0.3 + 0.2j, 2.0, 0.1j])
    f = lambda z: np.prod(z[..., None] - roots, axis=-1)  # noqa: E731
    assert winding_number(f, circle(0, 1)).count == 3
    assert winding_number(f, circle(0, 3)).count == 4
    assert winding_number(f, circle(2, 0.1)).count == 1


def test_scaled_exponential_function():
    # sin(z) scaled by exp(-|Im z|) keeps its argument: zeros n pi inside |z| < 10 -> 7
    f = lambda z: (np.exp(1j * z - np.abs(z.imag)) - np.exp(-1j * z - np.abs(z.imag))) / 2j  # noqa: E731
    w = winding_number(f, circle(0, 10.0))
    assert w.count == 7 and abs(w.raw - 7) < 1e-9


def test_zero_on_contour_raises():
    with pytest.raises(ContourError):
        winding_number(lambda z: z - 1.0, circle(0, 1.0), n0=4)
