"""Uniform cubic B-splines over frames: the displacement curves both editing solvers fit.

A spline with knot spacing h frames over T frames has n = ceil((T - 1) / h) + 3 control points; frame t
lies in span i = floor(t / h) and depends on control points i .. i + 3 only, which makes every basis
matrix sparse with four entries per row. Changes built from it have no detail finer than about h frames.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from physedit.errors import ParameterError


def _span_weights(s: np.ndarray) -> np.ndarray:
    """Uniform cubic B-spline weights of the four control points of a span, at local parameter s in [0, 1]."""
    s2, s3 = s * s, s * s * s
    return np.stack(
        [(1 - s) ** 3, 3 * s3 - 6 * s2 + 4, -3 * s3 + 3 * s2 + 3 * s + 1, s3], axis=-1
    ) / 6.0


class UniformCubicBSpline:
    """The basis of cubic B-splines with uniform knots every ``spacing`` frames over ``num_frames`` frames.

    Args:
        num_frames: Frames the curve covers, indexed 0 .. num_frames - 1.
        spacing: Knot spacing in [frames] (> 0, may be fractional).
    """

    def __init__(self, num_frames: int, spacing: float):
        if num_frames < 1:
            raise ParameterError(f"a spline needs at least one frame, got {num_frames}")
        if not spacing > 0:
            raise ParameterError(f"knot spacing must be positive, got {spacing}")
        self.num_frames = int(num_frames)
        self.spacing = float(spacing)
        self.num_controls = int(np.ceil((self.num_frames - 1) / self.spacing - 1e-9)) + 3

    def basis(self, frames: np.ndarray | None = None) -> sp.csr_matrix:
        """Sparse (F, n) matrix B with curve(frames) = B @ controls; frames may be fractional."""
        t = np.arange(self.num_frames, dtype=float) if frames is None else np.asarray(frames, dtype=float)
        u = t / self.spacing
        span = np.clip(np.floor(u).astype(int), 0, self.num_controls - 4)
        weights = _span_weights(u - span)
        rows = np.repeat(np.arange(t.size), 4)
        cols = (span[:, None] + np.arange(4)).ravel()
        return sp.csr_matrix((weights.ravel(), (rows, cols)), shape=(t.size, self.num_controls))

    def evaluate(self, controls: np.ndarray, frames: np.ndarray | None = None) -> np.ndarray:
        """Curve values at frames (default all): controls (n, ...) -> (F, ...)."""
        controls = np.asarray(controls, dtype=float)
        flat = controls.reshape(self.num_controls, -1)
        return (self.basis(frames) @ flat).reshape((-1,) + controls.shape[1:])

    def roughness(self) -> sp.csr_matrix:
        """Sparse (n, n) matrix D^T D of second differences of the control points (a bending penalty)."""
        n = self.num_controls
        second = sp.diags([1.0, -2.0, 1.0], [0, 1, 2], shape=(max(n - 2, 0), n))
        return (second.T @ second).tocsr()

    def fit(
        self, frames: np.ndarray, values: np.ndarray, regularization: float = 1e-6, smoothness: float = 0.0
    ) -> np.ndarray:
        """Control points of a small curve through scattered data, by regularised least squares.

        Minimises |B c - values|^2 + regularization |c|^2 + smoothness |D c|^2. The first penalty keeps
        control points that no data touches at exactly zero, so the curve changes nothing a few knots away
        from the data; the optional second one (second differences D) trades that locality for smoothness.

        Args:
            frames: Shape (K,), data frames (may repeat).
            values: Shape (K, ...), data values.
            regularization: Weight of the magnitude penalty, relative to a unit data weight.
            smoothness: Weight of the bending penalty.

        Returns:
            Shape (n, ...), control points.
        """
        values = np.asarray(values, dtype=float)
        flat = values.reshape(len(values), -1)
        basis = self.basis(frames)
        penalty = regularization * sp.identity(self.num_controls)
        if smoothness:
            penalty = penalty + smoothness * self.roughness()
        normal = (basis.T @ basis + penalty).tocsc()
        controls = spla.splu(normal).solve(np.asarray(basis.T @ flat))
        return controls.reshape((self.num_controls,) + values.shape[1:])
