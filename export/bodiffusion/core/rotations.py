"""Rotation conversions on numpy arrays of any batch shape (matrices act on column vectors).

The TypeScript twin is web/lib/kinematics/rotations.ts; tests/fixtures/rotations.json keeps
them equal.
"""
from __future__ import annotations

import numpy as np

_AXES = {"X": 0, "Y": 1, "Z": 2}


def axis_rotation(axis: str, angle_rad: np.ndarray) -> np.ndarray:
    """Rotation matrices about one principal axis, shape (..., 3, 3)."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    one, zero = np.ones_like(c), np.zeros_like(c)
    if axis == "X":
        rows = [[one, zero, zero], [zero, c, -s], [zero, s, c]]
    elif axis == "Y":
        rows = [[c, zero, s], [zero, one, zero], [-s, zero, c]]
    elif axis == "Z":
        rows = [[c, -s, zero], [s, c, zero], [zero, zero, one]]
    else:
        raise ValueError(f"unknown rotation axis {axis!r}")
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def euler_to_matrix(angles_deg: np.ndarray, order: str) -> np.ndarray:
    """Intrinsic Euler angles as BVH and ASF write them: order "ZXY" means R = Rz · Rx · Ry.

    angles_deg has shape (..., len(order)); the k-th column is the angle about order[k].
    """
    angles = np.deg2rad(np.asarray(angles_deg, dtype=np.float64))
    out = np.broadcast_to(np.eye(3), angles.shape[:-1] + (3, 3)).copy()
    for k, axis in enumerate(order):
        out = out @ axis_rotation(axis, angles[..., k])
    return out


def matrix_to_6d(m: np.ndarray) -> np.ndarray:
    """First two columns of the rotation matrix, as [m00, m10, m20, m01, m11, m21]."""
    return np.concatenate([m[..., :, 0], m[..., :, 1]], axis=-1)


def sixd_to_matrix(d6: np.ndarray) -> np.ndarray:
    """Gram–Schmidt back to a rotation matrix (Zhou et al. 2019).

    Degenerate input (a zero first column, or a second column parallel to it) still gives a
    rotation: the missing direction is taken from +X, then +Y or +Z, never a NaN.
    """
    a, b = d6[..., 0:3], d6[..., 3:6]
    eye = np.eye(3)
    a_norm = np.linalg.norm(a, axis=-1, keepdims=True)
    x = np.where(a_norm < _DEGENERATE, eye[0], a / np.maximum(a_norm, _DEGENERATE))
    y = _orthonormal_to(x, b)
    y = np.where(np.linalg.norm(y, axis=-1, keepdims=True) > 0, y, _orthonormal_to(x, np.broadcast_to(eye[1], x.shape)))
    y = np.where(np.linalg.norm(y, axis=-1, keepdims=True) > 0, y, _orthonormal_to(x, np.broadcast_to(eye[2], x.shape)))
    z = np.cross(x, y)
    return np.stack([x, y, z], axis=-1)


_DEGENERATE = 1e-8


def _orthonormal_to(x: np.ndarray, b: np.ndarray) -> np.ndarray:
    """b without its component along unit x, normalised; zero where nothing is left."""
    b = b - np.sum(x * b, axis=-1, keepdims=True) * x
    n = np.linalg.norm(b, axis=-1, keepdims=True)
    return np.where(n < _DEGENERATE, 0.0, b / np.maximum(n, _DEGENERATE))


def matrix_to_quat(m: np.ndarray) -> np.ndarray:
    """Unit quaternions [x, y, z, w] (three.js order) with w >= 0."""
    m = np.asarray(m, dtype=np.float64)
    trace = m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2]
    # Four candidate formulas; pick per element the numerically largest denominator.
    cand = np.stack([
        np.stack([m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1], 1 + trace], -1),
        np.stack([1 + m[..., 0, 0] - m[..., 1, 1] - m[..., 2, 2], m[..., 0, 1] + m[..., 1, 0], m[..., 0, 2] + m[..., 2, 0], m[..., 2, 1] - m[..., 1, 2]], -1),
        np.stack([m[..., 0, 1] + m[..., 1, 0], 1 - m[..., 0, 0] + m[..., 1, 1] - m[..., 2, 2], m[..., 1, 2] + m[..., 2, 1], m[..., 0, 2] - m[..., 2, 0]], -1),
        np.stack([m[..., 0, 2] + m[..., 2, 0], m[..., 1, 2] + m[..., 2, 1], 1 - m[..., 0, 0] - m[..., 1, 1] + m[..., 2, 2], m[..., 1, 0] - m[..., 0, 1]], -1),
    ], axis=-2)
    norms = np.linalg.norm(cand, axis=-1)
    best = np.argmax(norms, axis=-1)
    q = np.take_along_axis(cand, best[..., None, None], axis=-2)[..., 0, :]
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., 3:4] < 0, -q, q)


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], axis=-2)


def quat_slerp(q0: np.ndarray, q1: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Shortest-path spherical interpolation; t broadcasts against q[..., 0]."""
    t = np.asarray(t, dtype=np.float64)[..., None]
    dot = np.sum(q0 * q1, axis=-1, keepdims=True)
    q1 = np.where(dot < 0, -q1, q1)
    dot = np.abs(dot)
    theta = np.arccos(np.clip(dot, -1.0, 1.0))
    sin_theta = np.sin(theta)
    near = sin_theta < 1e-6
    safe = np.where(near, 1.0, sin_theta)
    w0 = np.where(near, 1 - t, np.sin((1 - t) * theta) / safe)
    w1 = np.where(near, t, np.sin(t * theta) / safe)
    q = w0 * q0 + w1 * q1
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def matrix_to_axis_angle(m: np.ndarray) -> np.ndarray:
    """Rotation vectors (axis × angle in radians), angle in [0, π]."""
    q = matrix_to_quat(m)
    vec = q[..., :3]
    sin_half = np.linalg.norm(vec, axis=-1, keepdims=True)
    angle = 2 * np.arctan2(sin_half, q[..., 3:4])
    scale = np.where(sin_half < 1e-12, 2.0, angle / np.where(sin_half < 1e-12, 1.0, sin_half))
    return vec * scale


def geodesic_angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle in radians of the rotation aᵀ·b."""
    rel = np.swapaxes(a, -1, -2) @ b
    cos = (np.trace(rel, axis1=-2, axis2=-1) - 1) / 2
    return np.arccos(np.clip(cos, -1.0, 1.0))


def rotation_between(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Smallest rotation taking direction u onto direction v (both (..., 3), any length)."""
    u = u / np.linalg.norm(u, axis=-1, keepdims=True)
    v = v / np.linalg.norm(v, axis=-1, keepdims=True)
    axis = np.cross(u, v)
    cos = np.sum(u * v, axis=-1)
    # Antiparallel: rotate by π about any axis perpendicular to u.
    helper = np.where(np.abs(u[..., :1]) < 0.9, np.array([1.0, 0, 0]), np.array([0, 1.0, 0]))
    perp = np.cross(u, helper)
    perp = perp / np.linalg.norm(perp, axis=-1, keepdims=True)
    flipped = cos < -1 + 1e-9
    axis = np.where(flipped[..., None], perp, axis)
    sin = np.linalg.norm(axis, axis=-1)
    axis = axis / np.where(sin < 1e-12, 1.0, sin)[..., None]
    angle = np.arctan2(sin, cos)
    angle = np.where(flipped, np.pi, angle)
    return axis_angle_to_matrix(axis * angle[..., None])


def axis_angle_to_matrix(rotvec: np.ndarray) -> np.ndarray:
    angle = np.linalg.norm(rotvec, axis=-1, keepdims=True)
    axis = rotvec / np.where(angle < 1e-12, 1.0, angle)
    half = angle / 2
    q = np.concatenate([axis * np.sin(half), np.cos(half)], axis=-1)
    return quat_to_matrix(q)


def fit_rotation(src: np.ndarray, dst: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
    """Kabsch: rotation R minimising Σ w‖R·src_i − dst_i‖², src/dst of shape (..., N, 3)."""
    if weights is None:
        weights = np.ones(src.shape[-2])
    h = np.einsum("...ni,...nj,n->...ij", dst, src, weights)
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(u @ vt))
    fix = np.broadcast_to(np.eye(3), h.shape).copy()
    fix[..., 2, 2] = d
    return u @ fix @ vt


def yaw_rotation(angle_rad: np.ndarray) -> np.ndarray:
    """Rotation about +Y (up)."""
    return axis_rotation("Y", np.asarray(angle_rad, dtype=np.float64))
