import json

import numpy as np

from bodiffusion.core.rotations import (axis_angle_to_matrix, euler_to_matrix, fit_rotation, geodesic_angle,
                                        matrix_to_6d, matrix_to_axis_angle, matrix_to_quat, quat_slerp,
                                        quat_to_matrix, rotation_between, sixd_to_matrix)

from conftest import FIXTURES

rng = np.random.default_rng(1)
MATS = euler_to_matrix(rng.uniform(-180, 180, (200, 3)), "ZXY")


def test_euler_order_is_intrinsic():
    # "ZX": R = Rz · Rx, so X-axis vectors are turned by Rx first (no-op), then by Rz.
    r = euler_to_matrix(np.array([90.0, 90.0]), "ZX")
    np.testing.assert_allclose(r @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(r @ [0, 1, 0], [0, 0, 1], atol=1e-12)


def test_6d_round_trip_and_gram_schmidt():
    np.testing.assert_allclose(sixd_to_matrix(matrix_to_6d(MATS)), MATS, atol=1e-12)
    noisy = sixd_to_matrix(matrix_to_6d(MATS) + rng.normal(0, 0.1, (200, 6)))
    np.testing.assert_allclose(noisy @ np.swapaxes(noisy, -1, -2), np.broadcast_to(np.eye(3), noisy.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(noisy), 1.0)


def test_degenerate_6d_still_gives_rotations():
    fx = json.loads((FIXTURES / "rotations.json").read_text())
    out = sixd_to_matrix(np.array(fx["degenerate_sixd"], dtype=np.float64))
    assert np.all(np.isfinite(out))
    np.testing.assert_allclose(np.linalg.det(out), 1.0)
    np.testing.assert_allclose(out, fx["degenerate_sixd_matrix"], atol=1e-8)


def test_quaternion_and_axis_angle_round_trips():
    q = matrix_to_quat(MATS)
    assert np.all(q[:, 3] >= 0)
    np.testing.assert_allclose(quat_to_matrix(q), MATS, atol=1e-12)
    np.testing.assert_allclose(axis_angle_to_matrix(matrix_to_axis_angle(MATS)), MATS, atol=1e-10)
    assert np.all(np.linalg.norm(matrix_to_axis_angle(MATS), axis=-1) <= np.pi + 1e-12)


def test_slerp_is_uniform_along_the_arc():
    q0, q1 = matrix_to_quat(MATS[:50]), matrix_to_quat(MATS[50:100])
    total = geodesic_angle(MATS[:50], MATS[50:100])
    mid = quat_to_matrix(quat_slerp(q0, q1, np.full(50, 0.25)))
    np.testing.assert_allclose(geodesic_angle(MATS[:50], mid), 0.25 * total, atol=1e-9)
    np.testing.assert_allclose(quat_slerp(q0, q1, np.zeros(50)), q0, atol=1e-12)


def test_rotation_between_and_kabsch():
    u, v = rng.normal(size=(100, 3)), rng.normal(size=(100, 3))
    u[0], v[0] = [1, 0, 0], [-1, 0, 0]  # antiparallel
    r = rotation_between(u, v)
    mapped = np.einsum("nij,nj->ni", r, u / np.linalg.norm(u, axis=-1, keepdims=True))
    np.testing.assert_allclose(mapped, v / np.linalg.norm(v, axis=-1, keepdims=True), atol=1e-9)
    pts = rng.normal(size=(7, 3))
    np.testing.assert_allclose(fit_rotation(pts, pts @ MATS[3].T), MATS[3], atol=1e-9)


def test_shared_rotation_vectors():
    fx = json.loads((FIXTURES / "rotations.json").read_text())
    for case in fx["euler"]:
        np.testing.assert_allclose(euler_to_matrix(np.array(case["deg"]), case["order"]), case["matrix"], atol=1e-8)
    mats = np.array(fx["matrices"])
    np.testing.assert_allclose(matrix_to_6d(mats), fx["sixd"], atol=1e-8)
    np.testing.assert_allclose(sixd_to_matrix(np.array(fx["noisy_sixd"])), fx["noisy_sixd_matrix"], atol=1e-8)
    np.testing.assert_allclose(matrix_to_quat(mats), fx["quat"], atol=1e-8)
    s = fx["slerp"]
    np.testing.assert_allclose(quat_slerp(np.array(s["q0"]), np.array(s["q1"]), np.array(s["t"])), s["out"], atol=1e-8)
    np.testing.assert_allclose(matrix_to_axis_angle(mats), fx["axis_angle"], atol=1e-8)
