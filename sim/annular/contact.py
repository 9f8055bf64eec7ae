"""Ground contact: penalty springs at the wing's leading and trailing edges.

Flat ground at ``z_W = 0``. Each contact point ``r_c`` (in B) that is below the ground
gets a normal force ``N = max(0, k d - c v_z)`` (``d`` the penetration) and a regularised
Coulomb friction ``F_t = -mu N v_t / sqrt(|v_t|^2 + v_slip^2)``. The vehicle stands on its
trailing edge (the tail, DESIGN.md §4); a vehicle that tips over rests on the ring.
Not in seed 000 (which has no ground model); stiffness and damping are chosen so that
the stiffest mode (about 180 rad/s standing) is well inside RK4's stability region at 1 kHz.
"""

from __future__ import annotations

import math

from sim.jit import kernel
from sim.rotations import Quat, Vec3, cross_t, quat_rotate_inv_t, quat_rotate_t


@kernel
def contact_loads(M, p_W: Vec3, v_W: Vec3, q_WB: Quat, w_B: Vec3):
    """Total ground force in W (N), moment in B (N m), and the count of touching points."""
    Fx = 0.0
    Fy = 0.0
    Fz = 0.0
    Mx = 0.0
    My = 0.0
    Mz = 0.0
    n_touch = 0
    if p_W[2] > M.contact_radius:  # every point is above the ground
        return (Fx, Fy, Fz), (Mx, My, Mz), n_touch
    for j in range(M.contact_pts.shape[0]):
        r_B = (M.contact_pts[j, 0], M.contact_pts[j, 1], M.contact_pts[j, 2])
        r_W = quat_rotate_t(q_WB, r_B)
        z = p_W[2] + r_W[2]
        if z >= 0.0:
            continue
        n_touch += 1
        vr = quat_rotate_t(q_WB, cross_t(w_B, r_B))
        vcx = v_W[0] + vr[0]
        vcy = v_W[1] + vr[1]
        vcz = v_W[2] + vr[2]
        N = M.k_c * (-z) - M.c_c * vcz
        if N < 0.0:
            N = 0.0
        s = math.sqrt(vcx * vcx + vcy * vcy + M.v_slip * M.v_slip)
        fx = -M.mu_c * N * vcx / s
        fy = -M.mu_c * N * vcy / s
        Fx += fx
        Fy += fy
        Fz += N
        f_B = quat_rotate_inv_t(q_WB, (fx, fy, N))
        m = cross_t(r_B, f_B)
        Mx += m[0]
        My += m[1]
        Mz += m[2]
    return (Fx, Fy, Fz), (Mx, My, Mz), n_touch
