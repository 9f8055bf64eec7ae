"""The full control cascade of seed 000 Section 3 (Figure 10), one 500 Hz step.

position PID (36) -> outer allocation (37)-(43) for the command and, with a_ref, for the
reference attitude (3.4) -> feedforward body rates and accelerations by backward
differencing of R_ref (3.4) -> tilt-prioritised attitude law (48) -> inner allocation
(Algorithm 1, or the hover solution (61)) -> motor PI + feedforward (69).

Controller memory lives in a flat float array ``cs`` (layout below) so the step is a pure
function of (estimate, reference, memory, parameters, dt); nothing reads a clock.
On the ground before take-off and after landing (phases GROUND / LANDED) the motors are
off and the memory is reset.
"""

from __future__ import annotations

import math

from sim.annular.allocation_inner import inner_allocation
from sim.annular.allocation_outer import outer_allocation
from sim.annular.attitude import attitude_law
from sim.annular.gust import (
    ground_clearance_attitude,
    hover_accel_limits,
    landing_descent_floor,
    landing_horizontal_reference,
    landing_tilt_bound,
    landing_vertical_reference,
    takeoff_tilt_limit,
    takeoff_vertical_reference,
    vertical_first_clamp,
)
from sim.annular.model import CONTROLLER_TWIN
from sim.annular.motor import motor_control
from sim.annular.wind_observer import wind_observer_step
from sim.jit import kernel
from sim.rotations import (
    attitude_from_k_and_twist_t,
    quat_conj_t,
    quat_mul_t,
    quat_rotate_inv_t,
    quat_to_rotvec_t,
)

# controller-memory layout
CS_INT = 0  # 0:3 integral of the position error (m s)
CS_QREF = 3  # 3:7 previous reference attitude
CS_WREF = 7  # 7:10 previous reference body rate (rad/s)
CS_TCMD = 10  # warm start of (42) for the command: T, alpha
CS_TREF = 12  # warm start of (42) for the reference: T, alpha
CS_NREF = 14  # number of reference attitudes seen (0, 1, >= 2)
CS_WIND = 15  # 15:26 wind observer memory (sim.annular.wind_observer): w_hat_W first
CS_OMEGA = 26  # 26:26+n Algorithm 1 warm start, then 26+n:26+2n motor PI integrators
N_CS_BASE = 26

# controller-log layout (what a recording carries about the controller)
CL_QCMD = 0  # 0:4
CL_TCMD = 4
CL_TAU = 5  # 5:8
CL_ALPHA = 8
CL_RES = 9  # outer allocation residual (N)
CL_ITERS = 10  # Algorithm 1 iterations
CL_NSAT = 11  # saturated motor outputs
CL_OMCMD = 12  # 12:12+n
N_CL_BASE = 12

PHASE_GROUND = 0
PHASE_TAKEOFF = 1
PHASE_LANDING = 5
PHASE_LANDED = 6


def controller_memory_size(n_rotors: int) -> int:
    return N_CS_BASE + 2 * n_rotors


def controller_log_size(n_rotors: int) -> int:
    return N_CL_BASE + n_rotors


@kernel
def reset_memory(cs, n: int) -> None:
    for j in range(cs.shape[0]):
        cs[j] = 0.0
    cs[CS_QREF] = 1.0
    cs[CS_TCMD] = -1.0
    cs[CS_TREF] = -1.0


@kernel
def _pid_axis(G, cs, k: int, e: float, e_dot: float, dt: float) -> float:
    """One axis of the position PID (36), the integral clamped at ``G.int_lim``."""
    e_int = cs[CS_INT + k] + e * dt
    if e_int > G.int_lim:
        e_int = G.int_lim
    elif e_int < -G.int_lim:
        e_int = -G.int_lim
    cs[CS_INT + k] = e_int
    return G.k_pp * e + G.k_pi * e_int + G.k_pd * e_dot


@kernel
def control_step(
    M, G, xhat, ref_p, ref_v, ref_a, psi_ref: float, phase: int, mode: int, cs, u_out, clog, scratch
) -> None:
    """One control period: estimate ``xhat`` (state layout of dynamics) -> voltages ``u_out``."""
    n = u_out.shape[0]
    dt = G.dt
    if phase == PHASE_GROUND or phase == PHASE_LANDED:
        reset_memory(cs, n)
        for i in range(n):
            u_out[i] = 0.0
            clog[CL_OMCMD + i] = 0.0
        clog[CL_QCMD] = xhat[6]
        clog[CL_QCMD + 1] = xhat[7]
        clog[CL_QCMD + 2] = xhat[8]
        clog[CL_QCMD + 3] = xhat[9]
        for j in range(CL_TCMD, CL_OMCMD):
            clog[j] = 0.0
        return
    q_hat = (xhat[6], xhat[7], xhat[8], xhat[9])
    w_hat = (xhat[10], xhat[11], xhat[12])
    if G.wo_on:
        wind_observer_step(M, G, xhat, cs[CS_WIND : CS_WIND + 11], xhat[2] < G.wo_min_h, dt)
    rx, ry, rz, rvz = ref_p[0], ref_p[1], ref_p[2], ref_v[2]
    landing = G.ctrl == CONTROLLER_TWIN and phase == PHASE_LANDING
    if landing:  # wait out gusts, land where it is (gust.py)
        wh = math.hypot(cs[CS_WIND], cs[CS_WIND + 1])
        rz, rvz = landing_vertical_reference(M, G, xhat[2], rz, rvz, wh)
        rx, ry = landing_horizontal_reference(G, xhat[0], xhat[1], xhat[2], rx, ry)
    takeoff = G.ctrl == CONTROLLER_TWIN and phase == PHASE_TAKEOFF
    if takeoff:  # no descent toward the ground while taking off (gust.py)
        rz, rvz = takeoff_vertical_reference(M, xhat[2], rz, rvz)
    # (36) position PID
    ax = _pid_axis(G, cs, 0, rx - xhat[0], ref_v[0] - xhat[3], dt)
    ay = _pid_axis(G, cs, 1, ry - xhat[1], ref_v[1] - xhat[4], dt)
    az = _pid_axis(G, cs, 2, rz - xhat[2], rvz - xhat[5], dt)
    if landing:
        az = landing_descent_floor(G, az, xhat[5])
    # limit the feedback part of (36) (not in the paper): far from the reference the PID
    # would otherwise ask for hundreds of m/s^2 and saturate every rotor
    sp = math.sqrt(ref_v[0] ** 2 + ref_v[1] ** 2 + ref_v[2] ** 2)
    if takeoff:  # the same clamp, the vertical channel served first (gust.py)
        ax, ay, az = vertical_first_clamp(ax, ay, az, G.a_fb_max)
    a_fb = math.sqrt(ax**2 + ay**2 + az**2)
    if a_fb > G.a_fb_max:
        s = G.a_fb_max / a_fb
        ax *= s
        ay *= s
        az *= s
    ax += ref_a[0]
    ay += ref_a[1]
    az += ref_a[2]
    # never command the total force m (a + g) to point down (not in the paper): it would
    # turn the vehicle upside down to descend faster than free fall
    if az < G.az_min:
        az = G.az_min
    if G.ctrl == CONTROLLER_TWIN:  # vertical before horizontal in hover (sim.annular.gust)
        wh = math.hypot(cs[CS_WIND], cs[CS_WIND + 1])
        ax, ay, az = hover_accel_limits(M, G, ax, ay, az, sp, wh)
    if takeoff:  # the ring clear of the ground before any sideways correction (gust.py)
        ax, ay, az = takeoff_tilt_limit(M, G, xhat[2], xhat[5], ax, ay, az)
    # air velocity of the reference: v_ref in still air (Sec. 3.3), v_ref - w_hat otherwise,
    # blended in with the reference speed (paper: in hover the no-wing solution is kept);
    # the twin blends with the estimated airspeed |v_ref - w_hat|, so a hover in a steady
    # wind allocates the wing's force instead of leaving it to the clamped PID (36)
    # (docs/controller.md, item 5: the turbine inspection drifted 46 m downwind)
    sp_blend = sp
    if G.ctrl == CONTROLLER_TWIN:
        sp_blend = math.sqrt(
            (ref_v[0] - cs[CS_WIND]) ** 2
            + (ref_v[1] - cs[CS_WIND + 1]) ** 2
            + (ref_v[2] - cs[CS_WIND + 2]) ** 2
        )
    sw = min(max((sp_blend - G.wo_v0) / (G.wo_v1 - G.wo_v0), 0.0), 1.0)
    v_ref = (
        ref_v[0] - sw * cs[CS_WIND],
        ref_v[1] - sw * cs[CS_WIND + 1],
        ref_v[2] - sw * cs[CS_WIND + 2],
    )
    v_still = (ref_v[0], ref_v[1], ref_v[2])
    # (37)-(43) for the command
    T_cmd, k_cmd, alpha_cmd, res = outer_allocation(
        M,
        (ax, ay, az),
        v_ref,
        cs[CS_TCMD],
        cs[CS_TCMD + 1],
        G.outer_iters,
        G.outer_tol,
    )
    cs[CS_TCMD] = T_cmd
    cs[CS_TCMD + 1] = alpha_cmd
    if takeoff:  # the ring's attitude clear of the ground (gust.py)
        k_cmd = ground_clearance_attitude(M, xhat[2], xhat[5], k_cmd)
    if landing:  # no more tilt than the hover bound in the last metres (gust.py)
        wh = math.hypot(cs[CS_WIND], cs[CS_WIND + 1])
        k_cmd = landing_tilt_bound(M, G, xhat[2], wh, k_cmd)
    q_cmd = attitude_from_k_and_twist_t(k_cmd, psi_ref)
    # Section 3.4: reference attitude from a_ref, rates by backward differencing
    T_ref, k_ref, alpha_ref, _res_ref = outer_allocation(
        M,
        (ref_a[0], ref_a[1], ref_a[2]),
        v_still,
        cs[CS_TREF],
        cs[CS_TREF + 1],
        G.outer_iters,
        G.outer_tol,
    )
    cs[CS_TREF] = T_ref
    cs[CS_TREF + 1] = alpha_ref
    q_ref = attitude_from_k_and_twist_t(k_ref, psi_ref)
    nref = cs[CS_NREF]
    if nref >= 1.0:
        q_prev = (cs[CS_QREF], cs[CS_QREF + 1], cs[CS_QREF + 2], cs[CS_QREF + 3])
        dq = quat_mul_t(quat_conj_t(q_prev), q_ref)
        rv = quat_to_rotvec_t(dq)
        w_ref = (rv[0] / dt, rv[1] / dt, rv[2] / dt)
    else:
        w_ref = (0.0, 0.0, 0.0)
    if nref >= 2.0:
        dw_ref = (
            (w_ref[0] - cs[CS_WREF]) / dt,
            (w_ref[1] - cs[CS_WREF + 1]) / dt,
            (w_ref[2] - cs[CS_WREF + 2]) / dt,
        )
    else:
        dw_ref = (0.0, 0.0, 0.0)
    cs[CS_QREF] = q_ref[0]
    cs[CS_QREF + 1] = q_ref[1]
    cs[CS_QREF + 2] = q_ref[2]
    cs[CS_QREF + 3] = q_ref[3]
    cs[CS_WREF] = w_ref[0]
    cs[CS_WREF + 1] = w_ref[1]
    cs[CS_WREF + 2] = w_ref[2]
    cs[CS_NREF] = min(nref + 1.0, 2.0)
    # (48)
    tau = attitude_law(G, M, q_hat, w_hat, q_cmd, q_ref, w_ref, dw_ref)
    # Algorithm 1 / (61)
    omega_cmd = cs[CS_OMEGA : CS_OMEGA + n]
    if omega_cmd[0] <= 0.0:  # cold start: begin from the hover solution
        for i in range(n):
            omega_cmd[i] = max(
                math.sqrt(max(T_cmd, 0.0) / (n * M.cT0 * M.k_rot * M.R * M.R)), M.om_min
            )
    iters = inner_allocation(
        M, tau, T_cmd, v_ref, q_cmd, mode, G.inner_iters, G.inner_tol, omega_cmd, scratch
    )
    # (69)
    v_air_B = quat_rotate_inv_t(q_cmd, (-v_ref[0], -v_ref[1], -v_ref[2]))
    omega_hat = xhat[13 : 13 + n]
    integ = cs[CS_OMEGA + n : CS_OMEGA + 2 * n]
    n_sat = motor_control(M, G, omega_cmd, omega_hat, v_air_B, integ, u_out, dt)
    clog[CL_QCMD] = q_cmd[0]
    clog[CL_QCMD + 1] = q_cmd[1]
    clog[CL_QCMD + 2] = q_cmd[2]
    clog[CL_QCMD + 3] = q_cmd[3]
    clog[CL_TCMD] = T_cmd
    clog[CL_TAU] = tau[0]
    clog[CL_TAU + 1] = tau[1]
    clog[CL_TAU + 2] = tau[2]
    clog[CL_ALPHA] = alpha_cmd
    clog[CL_RES] = res
    clog[CL_ITERS] = iters
    clog[CL_NSAT] = n_sat
    for i in range(n):
        clog[CL_OMCMD + i] = omega_cmd[i]
