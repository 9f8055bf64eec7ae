"""Rotations: Hamilton unit quaternions (scalar first, ``q_wxyz``) and rotation matrices.

Conventions (DESIGN.md §3, seed 000 Appendix B):

- ``q_WB`` is the attitude of body frame B in world frame W; ``R(q_WB) = R_WB`` maps
  B-coordinates to W-coordinates, eq. (A8) with the Hamilton product so that
  ``R(q ⊗ p) = R(q) R(p)`` (A9).
- The tilt/twist split of an attitude error ``q = p ⊗ q_z`` with ``p`` a pure tilt
  (vector part ``(*, *, 0)``) and ``q_z`` a pure twist about k, eq. (A12).

Two flavours of every function:

- ``*_t`` functions work on tuples and are compiled with numba; they allocate nothing
  and are what the 1 kHz physics and 500 Hz controller use.
- plain-named functions work on numpy arrays of shape ``(..., 4)`` / ``(..., 3)`` and are
  for analysis, reports and tests.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from sim.jit import kernel

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]

_EPS = 1e-12

# --------------------------------------------------------------------------- tuple kernels


@kernel(inline="always")
def dot_t(a: Vec3, b: Vec3) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@kernel(inline="always")
def cross_t(a: Vec3, b: Vec3) -> Vec3:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@kernel(inline="always")
def add_t(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@kernel(inline="always")
def sub_t(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@kernel(inline="always")
def scale_t(s: float, a: Vec3) -> Vec3:
    return (s * a[0], s * a[1], s * a[2])


@kernel(inline="always")
def norm_t(a: Vec3) -> float:
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


@kernel
def quat_mul_t(a: Quat, b: Quat) -> Quat:
    """Hamilton product ``a ⊗ b``."""
    return (
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    )


@kernel(inline="always")
def quat_conj_t(q: Quat) -> Quat:
    return (q[0], -q[1], -q[2], -q[3])


@kernel
def quat_normalize_t(q: Quat) -> Quat:
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if n < _EPS:
        return (1.0, 0.0, 0.0, 0.0)
    return (q[0] / n, q[1] / n, q[2] / n, q[3] / n)


@kernel
def quat_rotate_t(q: Quat, v: Vec3) -> Vec3:
    """``R(q) v``: rotate vector ``v`` by unit quaternion ``q`` (B-coords -> W-coords for q_WB)."""
    w, x, y, z = q
    # t = 2 q_vec x v ; v' = v + w t + q_vec x t
    tx = 2.0 * (y * v[2] - z * v[1])
    ty = 2.0 * (z * v[0] - x * v[2])
    tz = 2.0 * (x * v[1] - y * v[0])
    return (
        v[0] + w * tx + (y * tz - z * ty),
        v[1] + w * ty + (z * tx - x * tz),
        v[2] + w * tz + (x * ty - y * tx),
    )


@kernel
def quat_rotate_inv_t(q: Quat, v: Vec3) -> Vec3:
    """``R(q)^T v`` (W-coords -> B-coords for q_WB)."""
    return quat_rotate_t((q[0], -q[1], -q[2], -q[3]), v)


@kernel
def quat_from_rotvec_t(r: Vec3) -> Quat:
    """``exp`` map: rotation vector (rad) to unit quaternion."""
    th = norm_t(r)
    if th < 1e-9:
        return quat_normalize_t((1.0, 0.5 * r[0], 0.5 * r[1], 0.5 * r[2]))
    s = math.sin(0.5 * th) / th
    return (math.cos(0.5 * th), s * r[0], s * r[1], s * r[2])


@kernel
def quat_to_rotvec_t(q: Quat) -> Vec3:
    """``log`` map: unit quaternion to rotation vector (rad), shortest rotation."""
    w, x, y, z = q
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    s = math.sqrt(x * x + y * y + z * z)
    if s < 1e-12:
        return (2.0 * x, 2.0 * y, 2.0 * z)
    th = 2.0 * math.atan2(s, w)
    k = th / s
    return (k * x, k * y, k * z)


@kernel
def quat_from_two_unit_vectors_t(a: Vec3, b: Vec3) -> Quat:
    """Minimal rotation taking unit vector ``a`` to unit vector ``b``.

    Singular only for ``b = -a``; there a rotation of pi about an axis perpendicular
    to ``a`` is returned.
    """
    c = dot_t(a, b)
    ax = cross_t(a, b)
    if c < -1.0 + 1e-10:
        # pick any axis perpendicular to a
        if abs(a[0]) < 0.9:
            ax = cross_t(a, (1.0, 0.0, 0.0))
        else:
            ax = cross_t(a, (0.0, 1.0, 0.0))
        n = norm_t(ax)
        return (0.0, ax[0] / n, ax[1] / n, ax[2] / n)
    return quat_normalize_t((1.0 + c, ax[0], ax[1], ax[2]))


@kernel
def tilt_of_error_t(q: Quat) -> Quat:
    """Tilt part ``p`` of ``q = p ⊗ q_z`` (eq. A12): ``R(q) k = R(p) k``, ``p_3 = 0``.

    At the singular point ``q0 = q3 = 0`` (tilt error of pi) the law (48) is undefined
    (Appendix C); we return the pi-tilt about the x axis so callers never see NaN.
    """
    q0, q1, q2, q3 = q
    n2 = q0 * q0 + q3 * q3
    if n2 < 1e-18:
        return (0.0, 1.0, 0.0, 0.0)
    n = math.sqrt(n2)
    return (n2 / n, (q0 * q1 - q2 * q3) / n, (q0 * q2 + q1 * q3) / n, 0.0)


@kernel
def attitude_from_k_and_twist_t(k_W: Vec3, psi_rad: float) -> Quat:
    """Attitude ``q_WB`` whose body k axis is ``k_W`` with twist ``psi`` about it.

    ``q_WB = q_min(e_z -> k_W) ⊗ q_z(psi)``: the tilt-then-twist convention. It is
    smooth everywhere except ``k_W = -e_z`` (upside down), which the controller never
    commands; in hover ``psi`` is the heading of the body i axis.
    """
    q_tilt = quat_from_two_unit_vectors_t((0.0, 0.0, 1.0), k_W)
    q_twist = (math.cos(0.5 * psi_rad), 0.0, 0.0, math.sin(0.5 * psi_rad))
    return quat_mul_t(q_tilt, q_twist)


# --------------------------------------------------------------------------- numpy versions


def quat_to_rotmat(q_wxyz: NDArray[np.float64]) -> NDArray[np.float64]:
    """Eq. (A8): rotation matrices ``R(q)`` of shape ``(..., 3, 3)`` from ``(..., 4)``."""
    q = np.asarray(q_wxyz, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    R = np.empty((*q.shape[:-1], 3, 3))
    R[..., 0, 0] = w * w + x * x - y * y - z * z
    R[..., 0, 1] = 2 * (x * y - w * z)
    R[..., 0, 2] = 2 * (x * z + w * y)
    R[..., 1, 0] = 2 * (x * y + w * z)
    R[..., 1, 1] = w * w - x * x + y * y - z * z
    R[..., 1, 2] = 2 * (y * z - w * x)
    R[..., 2, 0] = 2 * (x * z - w * y)
    R[..., 2, 1] = 2 * (y * z + w * x)
    R[..., 2, 2] = w * w - x * x - y * y + z * z
    return R


def quat_mul(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Hamilton product of broadcastable ``(..., 4)`` arrays."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    a0, a1, a2, a3 = np.moveaxis(a, -1, 0)
    b0, b1, b2, b3 = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
            a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
            a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1,
            a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0,
        ],
        axis=-1,
    )


def tilt_angle_rad(q_WB_wxyz: NDArray[np.float64]) -> NDArray[np.float64]:
    """Eq. (71): ``arccos(R_22)``, the angle between body k and world up (rad)."""
    q = np.asarray(q_WB_wxyz, dtype=float)
    r22 = q[..., 0] ** 2 - q[..., 1] ** 2 - q[..., 2] ** 2 + q[..., 3] ** 2
    return np.arccos(np.clip(r22, -1.0, 1.0))


def body_k_axis_W(q_WB_wxyz: NDArray[np.float64]) -> NDArray[np.float64]:
    """Third column of ``R_WB``: the thrust/symmetry axis k_B in world coordinates."""
    return quat_to_rotmat(q_WB_wxyz)[..., :, 2]
