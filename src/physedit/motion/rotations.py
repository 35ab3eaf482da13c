"""Unit quaternions in physedit's one layout, (..., 4) arrays ordered (w, x, y, z).

This is MuJoCo's layout; scipy's Rotation is used with ``scalar_first=True`` so no array is ever
reordered. Every function broadcasts over leading axes: a single quaternion has shape (4,), many have
shape (..., 4). Rotation vectors (axis times angle, radians) have shape (..., 3).
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy.spatial.transform import Rotation

from physedit.errors import ParameterError

IDENTITY_WXYZ = np.array([1.0, 0.0, 0.0, 0.0])


def multiply(q_a: np.ndarray, q_b: np.ndarray) -> np.ndarray:
    """Hamilton product a * b (apply b first, then a). Shapes broadcast, (..., 4)."""
    q_a = np.asarray(q_a, dtype=float)
    q_b = np.asarray(q_b, dtype=float)
    aw, ax, ay, az = q_a[..., 0], q_a[..., 1], q_a[..., 2], q_a[..., 3]
    bw, bx, by, bz = q_b[..., 0], q_b[..., 1], q_b[..., 2], q_b[..., 3]
    out = np.empty(np.broadcast_shapes(q_a.shape, q_b.shape))
    out[..., 0] = aw * bw - ax * bx - ay * by - az * bz
    out[..., 1] = aw * bx + ax * bw + ay * bz - az * by
    out[..., 2] = aw * by - ax * bz + ay * bw + az * bx
    out[..., 3] = aw * bz + ax * by - ay * bx + az * bw
    return out


def conjugate(q: np.ndarray) -> np.ndarray:
    """Inverse of a unit quaternion, (..., 4)."""
    q = np.asarray(q, dtype=float)
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors v (..., 3) by unit quaternions q (..., 4); shapes broadcast."""
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    vx, vy, vz = v[..., 0], v[..., 1], v[..., 2]
    # v' = v + w t + u x t with t = 2 u x v, written out: np.cross is several times slower here.
    tx = 2.0 * (y * vz - z * vy)
    ty = 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    out = np.empty(np.broadcast_shapes(q.shape[:-1], v.shape[:-1]) + (3,))
    out[..., 0] = vx + w * tx + (y * tz - z * ty)
    out[..., 1] = vy + w * ty + (z * tx - x * tz)
    out[..., 2] = vz + w * tz + (x * ty - y * tx)
    return out


def change_basis(q: np.ndarray, basis: np.ndarray) -> np.ndarray:
    """The rotations q (..., 4) seen in axes rotated by the unit quaternion ``basis``: basis * q * basis^-1.

    Conjugation only turns the rotation axis, so this is one 3x3 product on the vector part.
    """
    q = np.asarray(q, dtype=float)
    out = np.empty_like(q)
    out[..., 0] = q[..., 0]
    out[..., 1:] = q[..., 1:] @ to_matrix(basis).T
    return out


def normalize(q: np.ndarray) -> np.ndarray:
    """Scale quaternions (..., 4), or any vectors (..., n), to unit length along the last axis."""
    q = np.asarray(q, dtype=float)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def canonical(q: np.ndarray) -> np.ndarray:
    """The representative with w >= 0 of each rotation (q and -q are the same rotation)."""
    q = np.asarray(q, dtype=float)
    return np.where(q[..., :1] < 0.0, -q, q)


def log(q: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle, radians, angle in [0, pi]) of unit quaternions: (..., 4) -> (..., 3)."""
    q = canonical(q)
    w = np.clip(q[..., 0], -1.0, 1.0)
    u = q[..., 1:]
    s = np.linalg.norm(u, axis=-1)
    angle = 2.0 * np.arctan2(s, w)
    # angle / sin(angle / 2) -> 2 as the angle -> 0; the series keeps small rotations exact.
    small = s < 1e-8
    scale = np.where(small, 2.0 / np.where(w == 0, 1.0, w), angle / np.where(small, 1.0, s))
    return u * scale[..., None]


def exp(rotvec: np.ndarray) -> np.ndarray:
    """Unit quaternion of rotation vectors (radians): (..., 3) -> (..., 4)."""
    rotvec = np.asarray(rotvec, dtype=float)
    angle = np.linalg.norm(rotvec, axis=-1)
    half = 0.5 * angle
    small = angle < 1e-8
    # sin(a/2)/a -> 1/2 - a^2/48 near zero.
    k = np.where(small, 0.5 - angle**2 / 48.0, np.sin(half) / np.where(small, 1.0, angle))
    return np.concatenate([np.cos(half)[..., None], rotvec * k[..., None]], axis=-1)


def mean(q: np.ndarray) -> np.ndarray:
    """The chordal mean rotation of quaternions (N, 4) (scipy's ``Rotation.mean``), shape (4,), w >= 0."""
    return canonical(Rotation.from_quat(np.asarray(q, dtype=float), scalar_first=True).mean().as_quat(scalar_first=True))


def angle_between(q_a: np.ndarray, q_b: np.ndarray) -> np.ndarray:
    """Angle in [rad] of the rotation taking a to b, in [0, pi], sign of q ignored. Shape (...,).

    From atan2 of the relative rotation's parts, not arccos of a dot product, which loses
    half the digits for small angles (1e-8 rad would read as 0 or 1.5e-8).
    """
    relative = multiply(conjugate(q_a), q_b)
    sine = np.linalg.norm(relative[..., 1:], axis=-1)
    return 2.0 * np.arctan2(sine, np.abs(relative[..., 0]))


def from_matrix(matrix: np.ndarray) -> np.ndarray:
    """Quaternions (..., 4) from rotation matrices (..., 3, 3)."""
    matrix = np.asarray(matrix, dtype=float)
    flat = Rotation.from_matrix(matrix.reshape(-1, 3, 3)).as_quat(scalar_first=True)
    return flat.reshape(matrix.shape[:-2] + (4,))


def to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) from unit quaternions (..., 4)."""
    q = np.asarray(q, dtype=float)
    flat = Rotation.from_quat(q.reshape(-1, 4), scalar_first=True).as_matrix()
    return flat.reshape(q.shape[:-1] + (3, 3))


def _intrinsic(order: str, angles: np.ndarray) -> tuple[str, np.ndarray]:
    """An Euler order as uppercase intrinsic axes; lowercase (extrinsic, as in scipy) is reversed."""
    if (
        not order
        or any(axis not in "XYZ" for axis in order.upper())
        or not (order.isupper() or order.islower())
    ):
        raise ParameterError(
            f"Euler order must be letters of XYZ, all upper (intrinsic) or all lower (extrinsic); got {order!r}"
        )
    if angles.shape[-1:] != (len(order),):
        raise ParameterError(
            f"Euler order {order!r} needs angles of shape (..., {len(order)}), got {angles.shape}"
        )
    if order.islower():
        # Extrinsic x-y-z about fixed axes is intrinsic Z-Y-X about moving ones, angles reversed.
        return order[::-1].upper(), angles[..., ::-1]
    return order, angles


def from_euler(angles: np.ndarray, order: str, degrees: bool = False) -> np.ndarray:
    """Quaternions from Euler angles; uppercase axes are intrinsic (BVH's convention), as in scipy.

    Args:
        angles: Shape (..., k), one angle per axis of ``order`` [rad, or deg with ``degrees``].
        order: k axes, e.g. "ZYX" (intrinsic: R = Rz @ Ry @ Rx, the BVH reading of channels
            "Zrotation Yrotation Xrotation"), or lowercase "xyz" for extrinsic (the same rotation).
        degrees: Angles in degrees instead of radians.

    Returns:
        Shape (..., 4), unit quaternions (w, x, y, z).
    """
    angles = np.asarray(angles, dtype=float)
    order, angles = _intrinsic(order, angles)
    half = angles * (np.pi / 360.0 if degrees else 0.5)
    cos, sin = np.cos(half), np.sin(half)
    if len(order) == 3 and len(set(order)) == 3:
        return _tait_bryan(cos, sin, order)
    # Any other sequence (one or two axes, repeated axes): R = R_first @ R_second @ ..., left to right.
    result = None
    for slot, axis in enumerate(order):
        q = np.zeros(angles.shape[:-1] + (4,))
        q[..., 0] = cos[..., slot]
        q[..., 1 + "XYZ".index(axis)] = sin[..., slot]
        result = q if result is None else multiply(result, q)
    return result


def _tait_bryan(cos: np.ndarray, sin: np.ndarray, order: str) -> np.ndarray:
    """(c1 + s1 e_i)(c2 + s2 e_j)(c3 + s3 e_k) written out; e_i e_j = parity * e_k.

    One pass over the data instead of two general products: most of a BVH load is this.
    """
    i, j, k = ("XYZ".index(axis) for axis in order)
    parity = 1.0 if (j - i) % 3 == 1 else -1.0
    c1, c2, c3 = cos[..., 0], cos[..., 1], cos[..., 2]
    s1, s2, s3 = sin[..., 0], sin[..., 1], sin[..., 2]
    c1c2, s1s2, s1c2, c1s2 = c1 * c2, s1 * s2, s1 * c2, c1 * s2
    if parity < 0:
        s1s2 = -s1s2
    out = np.empty(cos.shape[:-1] + (4,))
    out[..., 0] = c1c2 * c3 - s1s2 * s3
    out[..., 1 + i] = s1c2 * c3 + parity * c1s2 * s3
    out[..., 1 + j] = c1s2 * c3 - parity * s1c2 * s3
    out[..., 1 + k] = s1s2 * c3 + c1c2 * s3
    return out


def to_euler(q: np.ndarray, order: str, degrees: bool = False) -> np.ndarray:
    """Euler angles (..., 3) in ``order`` (uppercase intrinsic, lowercase extrinsic) from quaternions (..., 4).

    The inverse of from_euler for three-axis orders. At gimbal lock the split between the first and
    third angle is arbitrary (scipy sets the third to zero), but the rotation is reproduced exactly.
    """
    q = np.asarray(q, dtype=float)
    _intrinsic(order, np.zeros(len(order)))
    if len(order) != 3:
        raise ParameterError(f"to_euler needs a three-axis order, got {order!r}")
    flat = Rotation.from_quat(q.reshape(-1, 4), scalar_first=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        angles = flat.as_euler(order, degrees=degrees)
    return angles.reshape(q.shape[:-1] + (3,))


def slerp(q_a: np.ndarray, q_b: np.ndarray, fraction: np.ndarray) -> np.ndarray:
    """Spherical interpolation along the shorter arc. q_a, q_b (..., 4); fraction (...,) in [0, 1]."""
    q_a = np.asarray(q_a, dtype=float)
    q_b = np.asarray(q_b, dtype=float)
    fraction = np.asarray(fraction, dtype=float)
    dot = np.sum(q_a * q_b, axis=-1)
    q_b = np.where(dot[..., None] < 0.0, -q_b, q_b)
    delta = log(multiply(conjugate(q_a), q_b))
    return multiply(q_a, exp(delta * fraction[..., None]))
