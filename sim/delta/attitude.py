"""Attitude helpers shared by the controller, its design and the metrics (numba).

- ``euler_zyx(R_bo)``: standard Euler angles (phi, theta, psi) of R_b^o = R_z R_y R_x (2.6);
- ``vertical_euler(R_bo)``: the vertical Euler angles of Sec. 3.4.1, R_b^o = R_y(pi/2) R_z(psi)
  R_y(theta) R_x(phi) (3.52);
- ``rot_log_body(R_bo, R_cmd_bo)``: rotation vector of ``R_bo^T R_cmd_bo`` (body axes), the
  attitude error the feedback uses: it has no singularity in hover or in forward flight,
  so one error definition serves the whole transition (the thesis uses Euler angles in
  forward flight and vertical Euler angles in hover; for small errors both coincide with
  this body-axis error to first order).
Matrices are row-major 9-tuples.
"""

from __future__ import annotations

import math

import numpy as np

from sim.jit import kernel


@kernel
def transpose9(R):
    return (R[0], R[3], R[6], R[1], R[4], R[7], R[2], R[5], R[8])


@kernel
def matmul9(A, B):
    return (
        A[0] * B[0] + A[1] * B[3] + A[2] * B[6],
        A[0] * B[1] + A[1] * B[4] + A[2] * B[7],
        A[0] * B[2] + A[1] * B[5] + A[2] * B[8],
        A[3] * B[0] + A[4] * B[3] + A[5] * B[6],
        A[3] * B[1] + A[4] * B[4] + A[5] * B[7],
        A[3] * B[2] + A[4] * B[5] + A[5] * B[8],
        A[6] * B[0] + A[7] * B[3] + A[8] * B[6],
        A[6] * B[1] + A[7] * B[4] + A[8] * B[7],
        A[6] * B[2] + A[7] * B[5] + A[8] * B[8],
    )


@kernel
def expm9(rx: float, ry: float, rz: float):
    """Rotation matrix of a rotation vector (Rodrigues)."""
    th = math.sqrt(rx * rx + ry * ry + rz * rz)
    if th < 1e-12:
        return (1.0, -rz, ry, rz, 1.0, -rx, -ry, rx, 1.0)
    kx, ky, kz = rx / th, ry / th, rz / th
    c, s = math.cos(th), math.sin(th)
    v = 1.0 - c
    return (
        c + kx * kx * v, kx * ky * v - kz * s, kx * kz * v + ky * s,
        ky * kx * v + kz * s, c + ky * ky * v, ky * kz * v - kx * s,
        kz * kx * v - ky * s, kz * ky * v + kx * s, c + kz * kz * v,
    )  # fmt: skip


@kernel
def log9(E):
    """Rotation vector of a rotation matrix."""
    tr = E[0] + E[4] + E[8]
    c = max(-1.0, min(1.0, 0.5 * (tr - 1.0)))
    th = math.acos(c)
    vx, vy, vz = E[7] - E[5], E[2] - E[6], E[3] - E[1]
    if th < 1e-9:
        return 0.5 * vx, 0.5 * vy, 0.5 * vz
    if th > math.pi - 1e-6:
        # near pi: axis from the diagonal
        kx = math.sqrt(max(0.0, (E[0] + 1.0) / 2.0))
        ky = math.sqrt(max(0.0, (E[4] + 1.0) / 2.0))
        kz = math.sqrt(max(0.0, (E[8] + 1.0) / 2.0))
        if E[1] < 0.0:
            ky = -ky
        if E[2] < 0.0:
            kz = -kz
        return th * kx, th * ky, th * kz
    f = th / (2.0 * math.sin(th))
    return f * vx, f * vy, f * vz


@kernel
def rot_log_body(R_bo, R_cmd_bo):
    """Rotation vector (body axes) taking the current attitude to the commanded one."""
    return log9(matmul9(transpose9(R_bo), R_cmd_bo))


@kernel
def euler_zyx(R):
    """(phi, theta, psi) with R = R_z(psi) R_y(theta) R_x(phi) (2.6)-(2.7)."""
    th = -math.asin(max(-1.0, min(1.0, R[6])))
    return math.atan2(R[7], R[8]), th, math.atan2(R[3], R[0])


@kernel
def vertical_euler(R):
    """(phi, theta, psi) with R = R_y(pi/2) R_z(psi) R_y(theta) R_x(phi) (3.52)."""
    # R_y(pi/2)^T R = rows (-R[6..8], R[3..5], R[0..2])
    M = (-R[6], -R[7], -R[8], R[3], R[4], R[5], R[0], R[1], R[2])
    return euler_zyx(M)


def euler_zyx_batch(R_bo: np.ndarray) -> np.ndarray:
    """(n, 3) standard Euler angles of (n, 3, 3) matrices."""
    return np.array([euler_zyx(tuple(r.ravel())) for r in R_bo])


def vertical_euler_batch(R_bo: np.ndarray) -> np.ndarray:
    """(n, 3) vertical Euler angles of (n, 3, 3) matrices."""
    return np.array([vertical_euler(tuple(r.ravel())) for r in R_bo])
