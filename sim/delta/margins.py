"""Gain and phase margins of the delta wing's four control loops, linearised at a trim.

The loops are the SVD-decoupled PIDs of seed 001 Sec. 5.1 (:mod:`sim.delta.design`) as the
compiled controller runs them (:func:`sim.delta.closed_loop.control_step`), in discrete
time at the control rate ``T = 1 / 500 s``, with no approximation of the sampling:

- **plant**: the central-difference Jacobians (A, B, C) of the 12-state model (2.63)-(2.66)
  at the trim (:func:`sim.delta.design.linearise`; outputs ``y = (y_4, roll, pitch, yaw)``
  of listing A.4), discretised with the zero-order hold of the controller (the inputs are
  held over each control period; the 1 kHz RK4 physics integrates the same ODE):
  ``Ad = exp(A T)``, ``Bd = int_0^T exp(A s) ds B``;
- **controller**, per channel ``i`` on the error ``e = -y``: ``v = K_P e + I + D`` with the
  integrator ``I_k = I_{k-1} + K_I T e_k`` and the real derivative (5.9) as coded,
  ``D_k = (T_L D_{k-1} + K_D (e_k - e_{k-1})) / (T_L + T)``; the raw inputs
  ``u = K_raw v`` (the decoupler of listing A.4 in the input basis (5.1)-(5.4)).

So ``L(z) = PID(z) G(z)`` with ``G(z) = C (z I - Ad)^-1 Bd K_raw`` (4 x 4), the loop
transfer matrix broken at the four decoupled commands ``v``. Each loop is broken at its own
command with the other three closed (the loop-at-a-time margins):
``l_i = L_ii - L_ir (I + L_rr)^-1 L_ri`` (``r`` the other channels), evaluated on
``z = exp(j w T)`` up to the Nyquist frequency and read by
:func:`sim.loop_margins.margins_from_response`. Gains as flown: the missions re-tune the
hover pitch PID for half the crossover (:data:`sim.delta.mission.
HOVER_PITCH_CROSSOVER_SCALE`, :func:`sim.delta.plan.retune_pitch`) and, with the twin's
controller, the thrust PID for a fifth of it (:data:`sim.delta.mission.
THRUST_CROSSOVER_SCALE`); the thesis's own manoeuvres with ``--controller thesis`` fly the
design's gains.

The closed loop of all four channels is also checked directly: the spectral radius of its
24-state transition matrix (plant, integrators, derivative filters, previous errors) over
the modes the four loops act on. The horizontal translation in hover and the along-track
position in cruise are left to the outer position loop (:mod:`sim.delta.mission`), so their
neutral modes (``|z| = 1`` up to the aerodynamic damping) are reported apart.
Small-signal only: the elevon deflection and rate limits and the propeller range are not
in the linear loop.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import expm

from sim.delta.design import Design, design
from sim.delta.mission import HOVER_PITCH_CROSSOVER_SCALE, THRUST_CROSSOVER_SCALE
from sim.delta.model import pack
from sim.delta.params import DeltaParams
from sim.delta.plan import CONTROL_RATE_HZ, retune_factors
from sim.delta.trim import solve_hover, solve_level
from sim.loop_margins import OperatingPointMargins, margins_from_response

A = NDArray[np.float64]
C128 = NDArray[np.complex128]

CHANNELS: tuple[str, ...] = ("thrust", "roll", "pitch", "yaw")
"""The four decoupled channels, in the order of listing A.4 (``y_4`` first: hover, the
position along the nose axis; cruise, the airspeed)."""
NEUTRAL_TOL = 1e-3
"""A closed-loop pole with ``| |z| - 1 | <`` this is counted as a neutral mode, not as
unstable (the position the outer loop holds)."""


def discretise(Ac: A, Bc: A, T_s: float) -> tuple[A, A]:
    """Zero-order-hold discretisation ``(Ad, Bd)`` of ``dx/dt = Ac x + Bc u`` (block
    exponential ``exp([[Ac, Bc], [0, 0]] T)``)."""
    n, m = Bc.shape
    blk = np.zeros((n + m, n + m))
    blk[:n, :n] = Ac
    blk[:n, n:] = Bc
    E = expm(blk * T_s)
    return E[:n, :n], E[:n, n:]


def pid_response(kp: float, ki: float, kd: float, T_L: float, T_s: float, z: C128) -> C128:
    """Transfer ``v / e`` of the controller's discrete PID (module docstring) at ``z``."""
    zi = 1.0 / z
    return kp + ki * T_s / (1.0 - zi) + kd * (1.0 - zi) / ((T_L + T_s) - T_L * zi)


def loop_at_a_time(L: C128, i: int) -> C128:
    """``l_i`` of the module docstring for the stack ``L`` of 4 x 4 loop matrices (nw, 4, 4),
    negative feedback ``v = -L v`` in every channel but ``i``."""
    r = [j for j in range(L.shape[1]) if j != i]
    Lii = L[:, i, i]
    Lir = L[:, i, :][:, r]
    Lri = L[:, :, i][:, r]
    Lrr = L[:, r][:, :, r]
    eye = np.eye(len(r))
    sol = np.linalg.solve(eye[None] + Lrr, Lri[..., None])[..., 0]
    return np.asarray(Lii - np.einsum("wj,wj->w", Lir, sol))


def closed_loop_matrix(d: Design, kp: A, ki: A, kd: A, T_s: float) -> A:
    """Transition matrix of plant and controller on ``(x, I, D, e_prev)`` (12 + 3 x 4)."""
    Ad, Bd = discretise(d.A, d.B, T_s)
    a = d.T_L / (d.T_L + T_s)
    b = kd / (d.T_L + T_s)
    n = Ad.shape[0]
    # e_k = -C x_k; v_k = (kp + ki T + b) e_k + I_{k-1} + a D_{k-1} - b e_{k-1}
    Ce = -d.C
    g = kp + ki * T_s + b
    V = np.hstack([np.diag(g) @ Ce, np.eye(4), a * np.eye(4), -np.diag(b)])  # v_k in the state
    BK = Bd @ d.K_raw
    top = np.hstack([Ad, np.zeros((n, 12))]) + BK @ V
    I_row = np.hstack([np.diag(ki * T_s) @ Ce, np.eye(4), np.zeros((4, 8))])
    D_row = np.hstack([np.diag(b) @ Ce, np.zeros((4, 4)), a * np.eye(4), -np.diag(b)])
    E_row = np.hstack([Ce, np.zeros((4, 12))])
    return np.vstack([top, I_row, D_row, E_row])


def operating_point_margins(
    d: Design,
    name: str,
    pitch_crossover_scale: float = 1.0,
    T_s: float = 1.0 / CONTROL_RATE_HZ,
    thrust_crossover_scale: float = 1.0,
) -> OperatingPointMargins:
    """Margins of the four loops of design ``d`` (module docstring), the pitch and thrust
    PIDs re-tuned for ``pitch_crossover_scale`` and ``thrust_crossover_scale`` of their
    crossovers as the plans do (:func:`sim.delta.plan.retune_channel`)."""
    kp, ki, kd = d.kp.copy(), d.ki.copy(), d.kd.copy()
    for ch, scale in ((2, pitch_crossover_scale), (0, thrust_crossover_scale)):
        fp, fi, fd = retune_factors(scale)
        kp[ch] *= fp
        ki[ch] *= fi
        kd[ch] *= fd
    Ad, Bd = discretise(d.A, d.B, T_s)
    w = np.logspace(-2, math.log10(0.999 * math.pi / T_s), 6000)
    z = np.exp(1j * w * T_s)
    n = Ad.shape[0]
    G = np.stack([d.C @ np.linalg.solve(zk * np.eye(n) - Ad, Bd @ d.K_raw) for zk in z])
    pid = np.stack([pid_response(kp[i], ki[i], kd[i], d.T_L, T_s, z) for i in range(4)], 1)
    L = pid[:, :, None] * G  # row i of L is channel i's PID times row i of G
    loops = {ch: margins_from_response(w, loop_at_a_time(L, i)) for i, ch in enumerate(CHANNELS)}
    eig = np.abs(np.linalg.eigvals(closed_loop_matrix(d, kp, ki, kd, T_s)))
    neutral = np.abs(eig - 1.0) < NEUTRAL_TOL
    rho = float(eig[~neutral].max()) if (~neutral).any() else 0.0
    return OperatingPointMargins(name, loops, rho, int(neutral.sum()))


def delta_margins(p: DeltaParams, cruise_mps: float = 20.0) -> list[OperatingPointMargins]:
    """The four loops in still-air hover and in level cruise at ``cruise_mps`` (the turbine
    transit speed), each with the gains the twin's missions fly (pitch re-tuned in hover,
    thrust re-tuned everywhere) and with the design's own."""
    M = pack(p)
    hov = solve_hover(p)
    dh = design(M, hov.x, hov.u, 1.0, 0.0)
    cru = solve_level(p, cruise_mps)
    dc = design(M, cru.x, cru.u, 1.0, 0.0)  # the missions' cruise channel: along-x_B position
    th = THRUST_CROSSOVER_SCALE
    cruise = f"cruise {cruise_mps:g} m/s"
    return [
        operating_point_margins(
            dh, "hover, missions' gains", HOVER_PITCH_CROSSOVER_SCALE, thrust_crossover_scale=th
        ),
        operating_point_margins(dh, "hover, design gains (thesis manoeuvres)"),
        operating_point_margins(dc, f"{cruise}, missions' gains", thrust_crossover_scale=th),
        operating_point_margins(dc, f"{cruise}, design gains"),
    ]
