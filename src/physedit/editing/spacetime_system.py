"""The spacetime solver's linear algebra: products with J and the normal matrix S + c J^T J, by blocks.

A constraint Jacobian J = R (B kron I) is kept as per-frame rows R: row r, at frame t, is j_r (D,)
over the edited DoFs, spread over the four control points i = s_t .. s_t + 3 of t's span with the basis
weights w_t. So J^T J = sum_t kron(w_t w_t^T, G_t) with G_t = sum of j_r j_r^T over the rows at t:
(T, D, D) small products instead of a sparse matrix product, summed into the blocks of control points
at most 3 apart. The sparsity pattern of those blocks (DoF pairs that share a constrained point's
chain) is fixed, so the compressed-column structure is built once and only the values change.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from physedit.errors import ParameterError

#: A uniform cubic B-spline couples control points at most this many apart.
_BAND = 3


class SplineSystem:
    """Matrix products of one problem's unknowns (x[i * D + k]: control point i of DoF k).

    Args:
        span: Shape (T,), first control point of each frame's span (non-decreasing, every span 0 .. n - 4
            taken by some frame).
        weights: Shape (T, 4), the frame's basis weights on control points span .. span + 3.
        num_controls: Control points n.
        gram: Sparse (n, n) control-point matrix of the objective (bandwidth at most 3).
        dof_weights: Shape (D,), the objective's per-DoF weights: S = kron(gram, diag(dof_weights)).
        coupled: Shape (D, D) bool, DoF pairs that one constraint row may both touch.
    """

    def __init__(
        self,
        span: np.ndarray,
        weights: np.ndarray,
        num_controls: int,
        gram: sp.spmatrix,
        dof_weights: np.ndarray,
        coupled: np.ndarray,
    ):
        self.span, self.weights = span, weights
        self.num_controls, self.num_dofs = num_controls, dof_weights.size
        self.dof_weights = dof_weights
        self.gram = sp.csr_matrix(gram)
        self._spans = num_controls - 3
        if span[0] != 0 or np.any(np.diff(span) > 1) or span[-1] != self._spans - 1:
            raise ParameterError("every span of the spline needs a frame (knot spacing of at least 1 frame)")
        frames = np.arange(len(span))
        self._span_sum = sp.csr_matrix((np.ones(len(span)), (span, frames)), shape=(self._spans, len(span)))
        self._gram_bands = [self.gram.diagonal(o) for o in range(_BAND + 1)]
        self._pattern(coupled | np.eye(self.num_dofs, dtype=bool))

    @property
    def size(self) -> int:
        return self.num_controls * self.num_dofs

    def _pattern(self, coupled: np.ndarray) -> None:
        """The matrix's compressed structure, row by row, and where each entry's value sits in block storage.

        Block storage is (n, 4, D, D): [i, o] is the block of control points (i, i + o); a row's entries
        left of the diagonal block read the transposed entries of an upper block. The matrix is
        symmetric, so its compressed rows are also its compressed columns. Row (i, d1) holds, for each
        block offset o = -3 .. 3 inside the clip, the DoFs coupled with d1, in column order.
        """
        n, d = self.num_controls, self.num_dofs
        i = np.arange(n)[:, None, None]
        o = np.arange(-_BAND, _BAND + 1)[None, :, None]
        inside = (i + o >= 0) & (i + o < n)  # (n, 7, 1)
        top = np.where(o < 0, i + o, i)  # the upper block that stores the value
        sources, columns, valid = [], [], []
        for d1 in range(d):
            d2 = np.flatnonzero(coupled[d1])[None, None, :]
            first, second = np.where(o < 0, d2, d1), np.where(o < 0, d1, d2)
            sources.append((((top * (_BAND + 1) + np.abs(o)) * d + first) * d + second).reshape(n, -1))
            columns.append(((i + o) * d + d2).reshape(n, -1))
            valid.append(np.broadcast_to(inside, (n, o.size, d2.size)).reshape(n, -1))
        counts = np.concatenate([v.sum(axis=1)[:, None] for v in valid], axis=1).ravel()
        keep = np.concatenate(valid, axis=1).ravel()
        self._source = np.concatenate(sources, axis=1).ravel()[keep]
        self._columns = np.concatenate(columns, axis=1).ravel()[keep]
        self._entry_rows = np.repeat(np.arange(n * d), counts)

    def hessian_times(self, x: np.ndarray) -> np.ndarray:
        """S x."""
        controls = x.reshape(self.num_controls, self.num_dofs)
        return (np.asarray(self.gram @ controls) * self.dof_weights).ravel()

    def curves(self, x: np.ndarray) -> np.ndarray:
        """Shape (T, D), the curves of unknowns x at every frame."""
        controls = x.reshape(self.num_controls, self.num_dofs)
        return np.einsum("ta,tad->td", self.weights, controls[self.span[:, None] + np.arange(4)])

    def times(self, frames: np.ndarray, rows: np.ndarray, x: np.ndarray) -> np.ndarray:
        """J x, shape (R,)."""
        return np.einsum("rd,rd->r", rows, self.curves(x)[frames])

    def transpose_times(self, frames: np.ndarray, rows: np.ndarray, values: np.ndarray) -> np.ndarray:
        """J^T values, shape (N,)."""
        per_frame = np.zeros((len(self.span), self.num_dofs))
        np.add.at(per_frame, frames, rows * values[:, None])
        out = np.zeros((self.num_controls, self.num_dofs))
        for a in range(4):
            out[a : a + self._spans] += self._by_span(self.weights[:, a, None] * per_frame)
        return out.ravel()

    def normal_matrix(self, frames: np.ndarray, rows: np.ndarray, scale: float) -> sp.csc_matrix:
        """S + scale J^T J as a compressed-column matrix (entries that are zero this time left out)."""
        n, d = self.num_controls, self.num_dofs
        blocks = np.zeros((n, _BAND + 1, d, d))
        frame_gram = scale * _per_frame_gram(frames, rows, len(self.span), d)
        for a in range(4):
            for o in range(4 - a):
                coefficient = (self.weights[:, a] * self.weights[:, a + o])[:, None, None]
                blocks[a : a + self._spans, o] += self._by_span(coefficient * frame_gram)
        diagonal = np.arange(d)
        for o, band in enumerate(self._gram_bands):
            blocks[: n - o, o, diagonal, diagonal] += band[:, None] * self.dof_weights
        size = n * d
        values = blocks.ravel()[self._source]
        # entries zero in this iteration (a leg with no constraint over a swing) are dropped: with
        # them SuperLU's ordering sees a band twice as full (measured 0.64 s against 0.32 s, 1200 frames)
        keep = values != 0.0
        indptr = np.concatenate([[0], np.cumsum(np.bincount(self._entry_rows[keep], minlength=size))])
        return sp.csc_matrix((values[keep], self._columns[keep], indptr), shape=(size, size))

    def _by_span(self, per_frame: np.ndarray) -> np.ndarray:
        """Per-frame values summed over the frames of each span (spans 0 .. n - 4)."""
        summed = self._span_sum @ per_frame.reshape(len(per_frame), -1)
        return np.asarray(summed).reshape((-1,) + per_frame.shape[1:])


def _per_frame_gram(frames: np.ndarray, rows: np.ndarray, num_frames: int, d: int) -> np.ndarray:
    """Shape (T, D, D): sum of j j^T over the rows at each frame, as one batched product."""
    order = np.argsort(frames, kind="stable")
    frames, rows = frames[order], rows[order]
    counts = np.bincount(frames, minlength=num_frames)
    first = np.concatenate([[0], np.cumsum(counts)[:-1]])
    slot = np.arange(len(frames)) - first[frames]
    padded = np.zeros((num_frames, max(int(counts.max(initial=0)), 1), d))
    padded[frames, slot] = rows
    return np.einsum("tcd,tce->tde", padded, padded)
