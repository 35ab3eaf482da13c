"""Quaternion helpers, (w, x, y, z), against scipy's Rotation; q and -q are the same rotation."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from physedit import ParameterError
from physedit.motion import rotations

RNG = np.random.default_rng(42)
Q = Rotation.random(200, random_state=7).as_quat(scalar_first=True)  # (200, 4), wxyz
P = Rotation.random(200, random_state=8).as_quat(scalar_first=True)
V = RNG.normal(size=(200, 3))
TAIT_BRYAN = ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"]


def _scipy(q: np.ndarray) -> Rotation:
    return Rotation.from_quat(q.reshape(-1, 4), scalar_first=True)


def _same_rotation(a: np.ndarray, b: np.ndarray, atol: float = 1e-12) -> None:
    """Equal up to sign, quaternion by quaternion."""
    dots = np.abs(np.sum(a * b, axis=-1))
    np.testing.assert_allclose(dots, 1.0, atol=atol)


@pytest.mark.parametrize("order", TAIT_BRYAN + ["ZXZ", "YXY", "XY", "Z", "xyz", "zyx", "zxz"])
def test_from_euler_matches_scipy(order):
    angles = RNG.uniform(-np.pi, np.pi, size=(50, len(order)))
    _same_rotation(rotations.from_euler(angles, order), _scipy_euler(order, angles))
    degrees = np.degrees(angles)
    _same_rotation(rotations.from_euler(degrees, order, degrees=True), _scipy_euler(order, angles))


def _scipy_euler(order: str, angles: np.ndarray) -> np.ndarray:
    return Rotation.from_euler(order, angles).as_quat(scalar_first=True)


def test_from_euler_is_intrinsic_in_channel_order():
    # ZYX means R = Rz @ Ry @ Rx: the product of single-axis rotations, left to right.
    a, b, c = 0.3, -1.1, 2.0
    single = [
        rotations.from_euler(np.array([x]), axis) for x, axis in ((a, "Z"), (b, "Y"), (c, "X"))
    ]
    expected = rotations.multiply(rotations.multiply(single[0], single[1]), single[2])
    np.testing.assert_allclose(
        rotations.from_euler(np.array([a, b, c]), "ZYX"), expected, atol=1e-15
    )
    np.testing.assert_allclose(
        rotations.to_matrix(expected),
        Rotation.from_euler("Z", a).as_matrix()
        @ Rotation.from_euler("Y", b).as_matrix()
        @ Rotation.from_euler("X", c).as_matrix(),
        atol=1e-15,
    )


def test_from_euler_broadcasts_over_leading_axes():
    angles = RNG.uniform(-3, 3, size=(4, 5, 3))
    out = rotations.from_euler(angles, "YZX")
    assert out.shape == (4, 5, 4)
    np.testing.assert_allclose(out[2, 3], rotations.from_euler(angles[2, 3], "YZX"), atol=1e-15)
    assert rotations.from_euler(np.zeros(3), "XYZ").shape == (4,)


@pytest.mark.parametrize("order", TAIT_BRYAN + ["zxy"])
def test_to_euler_round_trips(order):
    angles = rotations.to_euler(Q, order)
    _same_rotation(rotations.from_euler(angles, order), Q)
    np.testing.assert_allclose(angles, _scipy(Q).as_euler(order), atol=1e-12)


def test_to_euler_at_gimbal_lock_still_reproduces_the_rotation():
    locked = rotations.from_euler(np.array([[0.4, np.pi / 2, -0.9], [1.0, -np.pi / 2, 2.0]]), "ZYX")
    angles = rotations.to_euler(locked, "ZYX")
    _same_rotation(rotations.from_euler(angles, "ZYX"), locked, atol=1e-7)


@pytest.mark.parametrize("order", ["XY1", "xYz", "", "W"])
def test_bad_orders_raise(order):
    with pytest.raises(ParameterError, match="Euler order must be letters of XYZ"):
        rotations.from_euler(np.zeros(len(order)), order)
    with pytest.raises(ParameterError, match="Euler order must be letters of XYZ"):
        rotations.to_euler(Q[:2], order)


def test_to_euler_needs_three_axes():
    with pytest.raises(ParameterError, match="three-axis order"):
        rotations.to_euler(Q[:2], "XY")


def test_from_euler_checks_the_angle_count():
    with pytest.raises(ParameterError, match=r"needs angles of shape \(\.\.\., 3\)"):
        rotations.from_euler(np.zeros(2), "XYZ")


def test_multiply_rotate_conjugate_match_scipy():
    _same_rotation(rotations.multiply(Q, P), (_scipy(Q) * _scipy(P)).as_quat(scalar_first=True))
    np.testing.assert_allclose(rotations.rotate(Q, V), _scipy(Q).apply(V), atol=1e-12)
    np.testing.assert_allclose(
        rotations.rotate(rotations.conjugate(Q), rotations.rotate(Q, V)), V, atol=1e-12
    )
    # Broadcasting: one rotation, many vectors; many rotations, one vector.
    np.testing.assert_allclose(rotations.rotate(Q[0], V), _scipy(Q[0]).apply(V), atol=1e-12)
    np.testing.assert_allclose(rotations.rotate(Q, V[0]), _scipy(Q).apply(V[0]), atol=1e-12)


def test_matrices_match_scipy():
    np.testing.assert_allclose(rotations.to_matrix(Q), _scipy(Q).as_matrix(), atol=1e-12)
    _same_rotation(rotations.from_matrix(_scipy(Q).as_matrix()), Q)
    assert rotations.to_matrix(Q.reshape(10, 20, 4)).shape == (10, 20, 3, 3)


def test_change_basis_is_conjugation():
    basis = Q[0]
    expected = rotations.multiply(rotations.multiply(basis, P), rotations.conjugate(basis))
    np.testing.assert_allclose(rotations.change_basis(P, basis), expected, atol=1e-12)


def test_log_exp_match_scipy_rotvec_including_small_and_half_turn_angles():
    rotvec = _scipy(Q).as_rotvec()
    np.testing.assert_allclose(rotations.log(Q), rotvec, atol=1e-12)
    _same_rotation(rotations.exp(rotvec), Q)
    tiny = np.array([[1e-12, -2e-12, 3e-13], [0.0, 0.0, 0.0], [1e-9, 0.0, 0.0]])
    np.testing.assert_allclose(rotations.log(rotations.exp(tiny)), tiny, rtol=1e-9, atol=1e-20)
    near_pi = np.array([[0.0, 0.0, np.pi - 1e-9]])
    np.testing.assert_allclose(rotations.log(rotations.exp(near_pi)), near_pi, atol=1e-9)


def test_sign_of_q_does_not_matter():
    np.testing.assert_allclose(rotations.rotate(-Q, V), rotations.rotate(Q, V), atol=1e-12)
    np.testing.assert_allclose(rotations.log(-Q), rotations.log(Q), atol=1e-12)  # angle in [0, pi]
    np.testing.assert_allclose(rotations.angle_between(Q, -Q), 0.0, atol=1e-7)
    np.testing.assert_allclose(rotations.to_matrix(-Q), rotations.to_matrix(Q), atol=1e-12)
    canonical = rotations.canonical(np.concatenate([Q, -Q]))
    assert np.all(canonical[:, 0] >= 0)
    np.testing.assert_allclose(canonical[:200], canonical[200:], atol=0)


def test_angle_between_is_exact_for_small_angles():
    for angle in (1e-10, 1e-6, 0.5, np.pi - 1e-6):
        turned = rotations.multiply(Q[:5], rotations.exp(np.array([0.0, angle, 0.0])))
        np.testing.assert_allclose(rotations.angle_between(Q[:5], turned), angle, rtol=1e-6)
    np.testing.assert_allclose(
        rotations.angle_between(Q, P), (_scipy(Q).inv() * _scipy(P)).magnitude(), atol=1e-12
    )


def test_slerp_matches_scipy_and_takes_the_short_arc():
    fraction = RNG.uniform(0, 1, 200)
    got = rotations.slerp(Q, P, fraction)
    expected = np.array(
        [
            Slerp([0, 1], _scipy(np.stack([q, p])))(f).as_quat(scalar_first=True)
            for q, p, f in zip(Q, P, fraction)
        ]
    )
    _same_rotation(got, expected, atol=1e-10)
    # Endpoints, and -P is treated like P.
    _same_rotation(rotations.slerp(Q, P, np.zeros(200)), Q)
    _same_rotation(rotations.slerp(Q, P, np.ones(200)), P)
    _same_rotation(rotations.slerp(Q, -P, fraction), got, atol=1e-10)


def test_normalize():
    np.testing.assert_allclose(
        np.linalg.norm(rotations.normalize(Q * 3.0), axis=-1), 1.0, atol=1e-15
    )
    np.testing.assert_allclose(rotations.normalize(Q * 3.0), Q, atol=1e-15)


def test_mean_of_rotations_spread_evenly_about_one_is_that_one():
    centre = rotations.from_euler(np.array([0.3, -0.7, 1.1]), "ZYX")
    axes = np.eye(3)
    spread = np.concatenate([rotations.exp(0.4 * axes), rotations.exp(-0.4 * axes)])
    turned = rotations.multiply(centre, spread) * np.array([[1.0], [-1.0]] * 3)  # q and -q alike
    mean = rotations.mean(turned)
    assert rotations.angle_between(mean, centre) < 1e-9  # rad
    assert mean[0] >= 0.0
