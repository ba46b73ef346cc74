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


def test_rectangle_windings_equal_winding_number_on_each_rectangle():
    """Many rectangles at once: the counts of winding_number (with the distance-to-zero refinement) on each, and
    the true number of zeros inside, including near-double roots next to an edge and an exponential factor."""
    from flexarm.analysis.contour import rectangle, rectangle_windings

    rng = np.random.default_rng(7)
    roots = rng.normal(size=(40, 6)) + 1j * rng.normal(size=(40, 6))
    roots[0, 1] = roots[0, 0] + 1e-7  # a near-double root
    boxes = np.column_stack([-rng.uniform(0.2, 2, 40), rng.uniform(0.2, 2, 40), -rng.uniform(0.2, 2, 40),
                             rng.uniform(0.2, 2, 40)])
    boxes[0, 1] = roots[0, 0].real + 1e-6  # ... just inside an edge

    def f(r, z):
        d = z[..., None] - roots[r]
        v = np.prod(d, axis=-1) * np.exp(3.0 * z)
        return v, v * (np.sum(1.0 / d, axis=-1) + 3.0)

    count, failed = rectangle_windings(f, boxes, n0=64)
    ref = [winding_number(lambda z, r=r: f(np.full(z.shape, r), z), rectangle(*boxes[r]), n0=64,
                          with_derivative=True).count for r in range(40)]
    inside = [int(np.sum((R.real > b[0]) & (R.real < b[1]) & (R.imag > b[2]) & (R.imag < b[3])))
              for R, b in zip(roots, boxes, strict=True)]
    assert not failed.any()
    assert count.tolist() == ref == inside


def test_rectangle_windings_mark_a_contour_through_a_zero():
    from flexarm.analysis.contour import rectangle_windings

    count, failed = rectangle_windings(lambda r, z: (z - 1.0, np.ones_like(z)), [(-1, 1, -1, 1), (-2, 2, -2, 2)],
                                       n0=8)
    assert failed.tolist() == [True, False] and count.tolist() == [-1, 1]
