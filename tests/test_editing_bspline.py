import numpy as np
import pytest

from physedit.editing.bspline import UniformCubicBSpline
from physedit.errors import ParameterError


def test_basis_is_a_partition_of_unity_with_four_entries_per_row():
    spline = UniformCubicBSpline(101, 7.5)
    basis = spline.basis()
    assert basis.shape == (101, spline.num_controls)
    np.testing.assert_allclose(np.asarray(basis.sum(axis=1)).ravel(), 1.0, atol=1e-12)
    assert np.all(np.diff(basis.indptr) == 4)


def test_cubic_spline_reproduces_a_cubic_polynomial_exactly():
    # Uniform cubic B-splines span the cubics: a least-squares fit to dense cubic data is exact.
    frames = np.arange(60)
    values = 1e-4 * (frames - 20.0) ** 3 - 0.01 * frames + 0.3
    spline = UniformCubicBSpline(60, 6)
    controls = spline.fit(frames, values, regularization=1e-12)
    np.testing.assert_allclose(spline.evaluate(controls), values, atol=1e-7)


def test_fit_through_sparse_data_stays_local_and_hits_the_data():
    spline = UniformCubicBSpline(200, 10)
    frames = np.array([50, 51, 52])
    values = np.array([[0.1, -0.2], [0.1, -0.2], [0.1, -0.2]])
    curve = spline.evaluate(spline.fit(frames, values))
    np.testing.assert_allclose(curve[frames], values, atol=1e-3)
    # Control points far from the data stay at zero: nothing changes a few spans away.
    assert np.abs(curve[120:]).max() < 1e-9
    assert np.abs(curve[:10]).max() < 1e-9


def test_bad_parameters_raise():
    with pytest.raises(ParameterError):
        UniformCubicBSpline(10, 0)
    with pytest.raises(ParameterError):
        UniformCubicBSpline(0, 3)


def test_smoothness_penalty_bends_less():
    spline = UniformCubicBSpline(200, 10)
    frames = np.array([40, 41, 120, 121])
    values = np.array([0.1, 0.1, -0.1, -0.1])
    local = spline.fit(frames, values)
    smooth = spline.fit(frames, values, smoothness=1.0)
    bending = lambda c: np.sum(np.diff(c, 2) ** 2)  # noqa: E731
    assert bending(smooth) < bending(local)
