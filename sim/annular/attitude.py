"""Tilt-prioritised attitude control, seed 000 Section 3.5, eqs. (44)-(48), (A12).

``tau = -k_tilt q_tilt - k_psi q_err - K_D w_err + w_ref x J w_ref + J R w_ref'`` (48),
with ``q_err = q_{B^/Bcmd}`` (44), its tilt part ``q_tilt`` from (A12) (the minimal
rotation that aligns the k axes) and ``w_err = w_{B^/Bref}`` in B^.

The twin's default controller bounds the vector part of ``q_tilt``
(:func:`sim.annular.gust.bounded_tilt_error`); the paper's (48) is flown unchanged with
``--controller paper``.
"""

from __future__ import annotations

from sim.annular.gust import bounded_tilt_error
from sim.annular.model import CONTROLLER_TWIN
from sim.jit import kernel
from sim.rotations import (
    Quat,
    Vec3,
    cross_t,
    quat_conj_t,
    quat_mul_t,
    quat_rotate_inv_t,
    quat_rotate_t,
    tilt_of_error_t,
)


@kernel
def attitude_error(q_cmd: Quat, q_hat: Quat) -> Quat:
    """q_{B^/Bcmd} = conj(q_cmd) ⊗ q_hat (44), in the hemisphere w >= 0."""
    e = quat_mul_t(quat_conj_t(q_cmd), q_hat)
    if e[0] < 0.0:
        e = (-e[0], -e[1], -e[2], -e[3])
    return e


@kernel
def attitude_law(
    G, M, q_hat: Quat, w_hat_B: Vec3, q_cmd: Quat, q_ref: Quat, w_ref_R: Vec3, dw_ref_R: Vec3
) -> Vec3:
    """Eq. (48). ``w_ref_R``, ``dw_ref_R``: reference body rate and its derivative in B^ref."""
    e = attitude_error(q_cmd, q_hat)
    p = tilt_of_error_t(e)  # (A12)
    if G.ctrl == CONTROLLER_TWIN:  # bounded tilt error: a rate-limited approach (gust.py)
        p = bounded_tilt_error(p, G.tilt_p_max)
    # R_{Bref}^{B^}: B^ref coordinates -> B^ coordinates
    w_ref = quat_rotate_inv_t(q_hat, quat_rotate_t(q_ref, w_ref_R))
    dw_ref = quat_rotate_inv_t(q_hat, quat_rotate_t(q_ref, dw_ref_R))
    we = (w_hat_B[0] - w_ref[0], w_hat_B[1] - w_ref[1], w_hat_B[2] - w_ref[2])
    Jw = (M.Jxx * w_ref[0], M.Jyy * w_ref[1], M.Jzz * w_ref[2])
    gyro = cross_t(w_ref, Jw)
    tx = -G.k_tilt * p[1] - G.k_psi * e[1] - G.KDx * we[0] + gyro[0] + M.Jxx * dw_ref[0]
    ty = -G.k_tilt * p[2] - G.k_psi * e[2] - G.KDy * we[1] + gyro[1] + M.Jyy * dw_ref[1]
    tz = -G.k_tilt * p[3] - G.k_psi * e[3] - G.KDz * we[2] + gyro[2] + M.Jzz * dw_ref[2]
    return (tx, ty, tz)
