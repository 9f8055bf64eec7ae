"""The compiled closed loop: 500 Hz cascade + RK4 physics, one call per stretch of flight.

``run_segment`` advances a flight from control step ``k0`` to ``k1`` in place: for each
control period it runs :func:`~sim.annular.controller.control_step` on the state (or the
EKF's estimate), holds the motor voltages for ``substeps`` RK4 steps of the physics,
advances the aeroelastic noise (17) at its own period ``T_s`` = 1 ms of (23) from pre-drawn
standard normals (drawn by the caller from a seeded ``numpy.random.Generator``; a physics
step sees the noise of the tick it ends in), records a row every ``rec_every`` control
steps, and stops early on a crash. The same kernel serves the offline ``twin fly`` (one
call) and the real-time server (one call per tick).
"""

from __future__ import annotations

import math

import numpy as np

from sim.annular.contact import contact_loads
from sim.annular.controller import CS_WIND, control_step
from sim.annular.dynamics import N_BASE, outputs, rk4_step
from sim.annular.model import CONTROLLER_TWIN
from sim.annular.wing import eta_step
from sim.effects.kernel import advance_states
from sim.estimation.loop import estimator_step, record_estimate
from sim.jit import kernel
from sim.wind.kernel import wind_at

# flags layout
FL_CRASHED = 0
FL_CRASH_T = 1
FL_CRASH_CODE = 2  # 1 non-finite state, 2 hard impact, 3 ground contact while tilted, 4 diverged
FL_MAX_IMPACT = 3
FL_STEPS = 4  # control steps completed
FL_PREV_TOUCH = 5
FL_TOUCHDOWN = 6  # land detector latched: the vehicle touched the ground while landing
N_FLAGS = 7

PHASE_LANDING = 5
PHASE_LANDED = 6

CRASH_NONFINITE = 1
CRASH_IMPACT = 2
CRASH_TILTED_CONTACT = 3
CRASH_DIVERGED = 4

IMPACT_LIMIT_MPS = 2.5  # touching down faster than this breaks a foam ring
TILTED_CONTACT_RAD = math.radians(45.0)  # on the ground this tilted: it has fallen over
DIVERGED_M = 50.0  # position error at which the flight is declared lost


def record_width(n_rotors: int) -> int:
    """Columns of a record row, see :func:`record_layout`."""
    return sum(w for _, w in record_layout(n_rotors))


def record_layout(n_rotors: int) -> list[tuple[str, int]]:
    """(group, width) of the record row written by ``run_segment``, in order."""
    n = n_rotors
    return [
        ("t_s", 1), ("p_W_m", 3), ("v_W_mps", 3), ("q_WB", 4), ("w_B_radps", 3),
        ("rotor_radps", n), ("motor_V", n), ("p_ref_W_m", 3), ("v_ref_W_mps", 3),
        ("a_ref_W_mps2", 3), ("psi_ref_rad", 1), ("phase", 1), ("q_cmd_WB", 4),
        ("thrust_cmd_N", 1), ("tau_cmd_B_Nm", 3), ("alpha_cmd_rad", 1),
        ("outer_residual_N", 1), ("alloc_iters", 1), ("motor_saturated", 1),
        ("rotor_cmd_radps", n), ("acc_B_mps2", 3), ("airspeed_mps", 1), ("alpha_rad", 1),
        ("power_W", 1), ("contact", 1), ("motor_A", n), ("wind_W_mps", 3), ("eta_wing", 3),
        ("wind_hat_W_mps", 3),
    ]  # fmt: skip


@kernel
def noise_ticks_per_control_step(M, G) -> int:
    """Ticks of the aeroelastic noise sequence (period ``T_s``, (23)) per control period."""
    return max(1, round(G.dt / M.eta_Ts))


@kernel(nogil=True)
def run_segment(
    M,
    G,
    x,
    cs,
    ref_p,
    ref_v,
    ref_a,
    ref_psi,
    ref_phase,
    k0: int,
    k1: int,
    substeps: int,
    wind_mean,
    wind_seq,
    eta,
    eta_normals,
    noise_on: bool,
    mode: int,
    u,
    rec,
    rec_every: int,
    flags,
    est,
) -> int:
    """Advance control steps ``k0 .. k1-1``. Returns the next step index (``k1`` or the
    step after a crash). ``x``, ``cs``, ``eta``, ``u``, ``rec``, ``flags`` are updated in place.

    ``est`` (:class:`sim.estimation.loop.EstimatorArrays`): when ``est.on`` is set, the
    controller flies on the EKF estimate built from simulated sensors instead of the truth.

    A record row is written at the start of every ``rec_every``-th control period: the
    state at ``t_k``, the estimate and the commands computed from it at ``t_k`` (held over
    the period), so every column of a row refers to the same instant.

    Compiled ``nogil``: a server's other threads (REST, MAVLink, the console) run while
    the loop thread steps a fleet. The caller advances its step count after the return,
    so a reader of the rows up to that count never sees a row being written.
    """
    n = u.shape[0]
    nx = x.shape[0]
    h = G.dt / substeps
    work = np.empty((5, nx))
    scratch = np.empty((3, n))
    clog = np.empty(12 + n)
    aux = np.empty(7 + n)
    sd = math.sqrt(M.eta_u_var)
    n_eta = noise_ticks_per_control_step(M, G)
    for k in range(k0, k1):
        phase = ref_phase[k]
        # land detector: once the vehicle touches down while landing, the motors stop
        # (PX4's land detector disarms on a stalled descent; we latch on ground contact,
        # which also covers a tilted touchdown in crosswind)
        if flags[FL_TOUCHDOWN] != 0.0 and (phase == PHASE_LANDING or phase == PHASE_LANDED):
            phase = PHASE_LANDED
        elif phase == PHASE_LANDED and G.ctrl == CONTROLLER_TWIN:
            phase = PHASE_LANDING  # still waiting out a gust in the air: keep landing
        if est.on:
            estimator_step(est, x, k, k * G.dt, G.dt)
            xhat = est.xhat
        else:
            xhat = x
        # the reference as tuples: a row view would be reference-counted (sim.annular.model)
        p_ref = (ref_p[k, 0], ref_p[k, 1], ref_p[k, 2])
        v_ref = (ref_v[k, 0], ref_v[k, 1], ref_v[k, 2])
        a_ref = (ref_a[k, 0], ref_a[k, 1], ref_a[k, 2])
        control_step(M, G, xhat, p_ref, v_ref, a_ref, ref_psi[k], phase, mode, cs, u, clog, scratch)
        if est.on:
            for j in range(nx):
                est.x_prev[j] = x[j]
        if k % rec_every == 0:
            row = k // rec_every
            if row < rec.shape[0]:
                wind, wrot = wind_at(wind_mean, wind_seq, k * substeps, x[2])
                outputs(M, x, u, wind, wrot, eta, aux)
                c = 0
                rec[row, c] = k * G.dt
                c += 1
                for j in range(nx):
                    rec[row, c + j] = x[j]
                c += nx
                for i in range(n):
                    rec[row, c + i] = u[i]
                c += n
                for j in range(3):
                    rec[row, c + j] = ref_p[k, j]
                    rec[row, c + 3 + j] = ref_v[k, j]
                    rec[row, c + 6 + j] = ref_a[k, j]
                c += 9
                rec[row, c] = ref_psi[k]
                rec[row, c + 1] = phase
                c += 2
                for j in range(12 + n):
                    rec[row, c + j] = clog[j]
                c += 12 + n
                for j in range(3):
                    rec[row, c + j] = aux[j]
                rec[row, c + 3] = aux[3]
                rec[row, c + 4] = aux[4]
                rec[row, c + 5] = aux[5]
                rec[row, c + 6] = 1.0 if aux[6] > 0 else 0.0
                c += 7
                for i in range(n):
                    rec[row, c + i] = aux[7 + i]
                c += n
                for j in range(3):
                    rec[row, c + j] = wind[j]
                    rec[row, c + 3 + j] = eta[j]
                    rec[row, c + 6 + j] = cs[CS_WIND + j]
                if est.on:
                    record_estimate(est, x, row)
        for s in range(substeps):
            j = k * substeps + s
            wind, wrot = wind_at(wind_mean, wind_seq, j, x[2])
            if noise_on:
                # the noise sequence (17), (23) ticks at its own T_s (1 ms), whatever the
                # physics step: advance it to the tick this physics step ends in, hold it
                m1 = k * n_eta + ((s + 1) * n_eta) // substeps
                for m in range(k * n_eta + (s * n_eta) // substeps, m1):
                    for c in range(3):
                        eta[c] = eta_step(M, eta[c], sd * eta_normals[m, c], M.eta_Ts)
            if M.fx_on:  # states of concealed plant effects (sim.effects.kernel)
                advance_states(M, x, wind, eta, h)
            rk4_step(M, x, u, wind, wrot, eta, h, work)
        flags[FL_STEPS] = k + 1
        # crash detection
        t = (k + 1) * G.dt
        finite = True
        for j in range(nx):
            if not math.isfinite(x[j]):
                finite = False
        if not finite:
            flags[FL_CRASHED] = 1.0
            flags[FL_CRASH_T] = t
            flags[FL_CRASH_CODE] = CRASH_NONFINITE
            return k + 1
        q = (x[6], x[7], x[8], x[9])
        _Fc, _Mc, n_touch = contact_loads(
            M, (x[0], x[1], x[2]), (x[3], x[4], x[5]), q, (x[10], x[11], x[12])
        )
        if n_touch > 0 and flags[FL_PREV_TOUCH] == 0.0:
            sp = math.sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5])
            if sp > flags[FL_MAX_IMPACT]:
                flags[FL_MAX_IMPACT] = sp
            if sp > IMPACT_LIMIT_MPS:
                flags[FL_CRASHED] = 1.0
                flags[FL_CRASH_T] = t
                flags[FL_CRASH_CODE] = CRASH_IMPACT
                return k + 1
        flags[FL_PREV_TOUCH] = 1.0 if n_touch > 0 else 0.0
        landing = ref_phase[k] == PHASE_LANDING or (
            ref_phase[k] == PHASE_LANDED and G.ctrl == CONTROLLER_TWIN
        )
        if n_touch > 0 and landing:
            flags[FL_TOUCHDOWN] = 1.0
        if n_touch > 0:
            r22 = q[0] * q[0] - q[1] * q[1] - q[2] * q[2] + q[3] * q[3]
            if math.acos(max(-1.0, min(1.0, r22))) > TILTED_CONTACT_RAD:
                flags[FL_CRASHED] = 1.0
                flags[FL_CRASH_T] = t
                flags[FL_CRASH_CODE] = CRASH_TILTED_CONTACT
                return k + 1
        dxp = x[0] - ref_p[k, 0]
        dyp = x[1] - ref_p[k, 1]
        dzp = x[2] - ref_p[k, 2]
        if dxp * dxp + dyp * dyp + dzp * dzp > DIVERGED_M * DIVERGED_M:
            flags[FL_CRASHED] = 1.0
            flags[FL_CRASH_T] = t
            flags[FL_CRASH_CODE] = CRASH_DIVERGED
            return k + 1
    return k1


def initial_state(n_rotors: int, p_W_m: np.ndarray, q_WB: np.ndarray | None = None) -> np.ndarray:
    """State vector at rest: position, identity (k up) attitude, rotors stopped."""
    x = np.zeros(N_BASE + n_rotors)
    x[0:3] = p_W_m
    x[6:10] = (1.0, 0.0, 0.0, 0.0) if q_WB is None else q_WB
    return x
