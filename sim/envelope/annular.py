"""Steady trims of the annular wing (seed 000) in wind, for the envelope.

Hover in a steady wind: the vehicle at rest (``v_WB_W = 0``, ``w_WB_B = 0``) in a wind
``wind_W`` holds position when the plant's accelerations vanish: the rigid-body equations
(6) and (8) with the wing loads (11)-(22) and the full rotor maps (26)-(33) (H-force and
in-plane moments included), each motor at the voltage that holds its speed,
``u = K_m Omega + R_m Q / K_m`` (steady (9), as :mod:`sim.annular.power`). Unknowns: the
tilt (a rotation vector about the two horizontal axes, yaw kept at zero) and the four rotor
speeds, six unknowns for the six equations; solved with scipy ``least_squares``.

Limits checked at each trim (:class:`sim.envelope.limits.Usage`): rotor speed
``rotor_max_radps`` and idle ``rotor_min_radps``, winding current ``esc_current_limit_A``
(SN20A), the battery voltage ``battery_V`` (the motor cannot be driven above it) and the
tilt bound :data:`sim.envelope.limits.TILT_LIMIT_RAD`.

Control authority left (:func:`tilt_authority_radps2`): the largest angular acceleration
about a body axis that changes of the four rotor speeds give with the thrust along k_B
held, the speeds, currents and voltages kept inside their limits; a linear programme on
the Jacobian of the plant at the trim (scipy ``linprog``).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares, linprog

from sim.annular.dynamics import N_BASE, derivative
from sim.annular.model import pack
from sim.annular.params import AnnularParams
from sim.annular.power import solve_trim
from sim.annular.rotor import rotor_loads_B
from sim.envelope.limits import TILT_LIMIT_RAD, HoverTrim, Usage
from sim.envelope.model import AirframeModel
from sim.rotations import quat_from_rotvec_t, quat_rotate_inv_t, quat_rotate_t

HOVER_DIRECTIONS_B: dict[str, tuple[float, float, float]] = {
    "broadside": (-1.0, 0.0, 0.0),
    "edge_on": (-math.sqrt(0.5), -math.sqrt(0.5), 0.0),
    "head": (0.0, 0.0, -1.0),
    "tail": (0.0, 0.0, 1.0),
}
"""Direction the air moves, unit vector in the hover body frame (k_B up, yaw 0).

broadside: horizontal, across the ring (the ring is seen side-on, alpha = 90 deg), between
two rotor arms; edge_on: horizontal along a rotor arm (45 deg from broadside; the ring is
axisymmetric, only the rotor layout differs); head: a downdraft onto the nose (air along
-k_B, a climb-like axial inflow); tail: an updraft onto the tail (air along +k_B)."""


def _state(p: AnnularParams, z: np.ndarray) -> np.ndarray:
    x = np.zeros(N_BASE + p.n_rotors)
    x[2] = 50.0
    x[6:10] = quat_from_rotvec_t((float(z[0]), float(z[1]), 0.0))
    x[N_BASE:] = z[2:]
    return x


def _electrics(M: np.record, x: np.ndarray, wind_W: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Holding voltages (V) and winding currents (A) of each rotor (steady (9))."""
    q = (x[6], x[7], x[8], x[9])
    v_air_B = quat_rotate_inv_t(q, (wind_W[0] - x[3], wind_W[1] - x[4], wind_W[2] - x[5]))
    n = M.rotor_pos.shape[0]
    u = np.empty(n)
    cur = np.empty(n)
    for i in range(n):
        _, _, _, Q = rotor_loads_B(M, v_air_B, x[N_BASE + i], M.spin[i])
        cur[i] = Q / M.K_m
        u[i] = M.K_m * x[N_BASE + i] + M.R_m * cur[i]
    return u, cur


def _accels(M: np.record, x: np.ndarray, wind_W: np.ndarray) -> np.ndarray:
    """(a_W (m/s^2), w'_B (rad/s^2)) of the plant at ``x`` with holding voltages."""
    u, _ = _electrics(M, x, wind_W)
    dx = np.zeros_like(x)
    derivative(M, x, u, wind_W, np.zeros(3), np.zeros(3), dx)
    return np.concatenate([dx[3:6], dx[10:13]])


def hover_wind_W(direction: str, wind_mps: float) -> np.ndarray:
    """Wind vector in W (m/s) of ``wind_mps`` along a named hover direction."""
    return wind_mps * np.asarray(HOVER_DIRECTIONS_B[direction])


def usage(
    p: AnnularParams, omega: np.ndarray, cur: np.ndarray, u: np.ndarray, tilt: float
) -> Usage:
    """Fraction of each limit used by rotor speeds ``omega`` (rad/s), currents ``cur`` (A),
    voltages ``u`` (V) and tilt ``tilt`` (rad)."""
    return Usage(
        {
            "rotor_speed": float(np.max(omega) / p.rotor_max_radps),
            "rotor_idle": float(p.rotor_min_radps / max(float(np.min(omega)), 1e-9)),
            "esc_current": float(np.max(np.abs(cur)) / p.esc_current_limit_A),
            "battery_voltage": float(np.max(u) / p.battery_V),
            "tilt": float(abs(tilt) / TILT_LIMIT_RAD),
        }
    )


def hover_trim(
    p: AnnularParams, wind_W: np.ndarray, guess: np.ndarray | None = None
) -> HoverTrim | None:
    """Steady hover of the plant in the wind ``wind_W`` (m/s, in W); None if no solution.

    ``guess``: the ``z`` of a neighbouring trim (continuation); None starts from still-air
    hover thrust (``m g / 4`` per rotor from (28) with ``c_PT,0``)."""
    M = pack(p)
    n = p.n_rotors
    if guess is None:
        om_h = math.sqrt(
            p.mass_kg * p.g_mps2 / (n * p.rotor.c_PT_0 * M.k_rot * p.rotor_radius_m**2)
        )
        guess = np.concatenate([[0.0, 0.0], np.full(n, om_h)])
    lo = np.concatenate([[-0.5 * math.pi, -0.5 * math.pi], np.zeros(n)])
    hi = np.concatenate([[0.5 * math.pi, 0.5 * math.pi], np.full(n, 3.0 * p.rotor_max_radps)])
    g0 = np.clip(guess, lo + 1e-9, hi - 1e-9)
    sol = least_squares(
        lambda z: _accels(M, _state(p, z), wind_W), g0, bounds=(lo, hi),
        xtol=1e-13, ftol=1e-13, gtol=1e-13,
    )  # fmt: skip
    x = _state(p, sol.x)
    res = float(np.linalg.norm(_accels(M, x, wind_W)))
    if not math.isfinite(res) or res > 1e-6:
        return None
    u, cur = _electrics(M, x, wind_W)
    k_W = quat_rotate_t((x[6], x[7], x[8], x[9]), (0.0, 0.0, 1.0))
    tilt = math.acos(max(-1.0, min(1.0, k_W[2])))
    om = x[N_BASE:]
    return HoverTrim(
        wind_mps=float(np.linalg.norm(wind_W)),
        z=sol.x.copy(),
        tilt_rad=tilt,
        actuators={"rotor_radps": om.tolist(), "motor_A": cur.tolist(), "motor_V": u.tolist()},
        usage=usage(p, om, cur, u, tilt),
        residual=res,
    )


def tilt_authority_radps2(
    p: AnnularParams, trim: HoverTrim, wind_W: np.ndarray, axis_B: np.ndarray
) -> float:
    """Largest angular acceleration (rad/s^2) about ``axis_B`` (both senses, the smaller)
    that rotor-speed changes give at ``trim`` with the thrust along k_B held and every
    rotor inside its speed, current and voltage limits (linearised, see module doc)."""
    M = pack(p)
    n = p.n_rotors
    x0 = _state(p, trim.z)
    q = (x0[6], x0[7], x0[8], x0[9])
    k_W = np.asarray(quat_rotate_t(q, (0.0, 0.0, 1.0)))
    a = np.asarray(axis_B, dtype=float) / np.linalg.norm(axis_B)
    h = 0.5
    J = np.zeros((4, n))  # rows: specific force along k, angular acceleration (3)
    di = np.zeros(n)
    du = np.zeros(n)
    u0, i0 = _electrics(M, x0, wind_W)
    for j in range(n):
        xp, xm = x0.copy(), x0.copy()
        xp[N_BASE + j] += h
        xm[N_BASE + j] -= h
        ap, am = _accels(M, xp, wind_W), _accels(M, xm, wind_W)
        d = (ap - am) / (2 * h)
        J[0, j] = k_W @ d[:3]
        J[1:, j] = d[3:]
        up, ip = _electrics(M, xp, wind_W)
        um, im = _electrics(M, xm, wind_W)
        di[j] = (ip[j] - im[j]) / (2 * h)
        du[j] = (up[j] - um[j]) / (2 * h)
    om = x0[N_BASE:]
    bounds = [(p.rotor_min_radps - om[j], p.rotor_max_radps - om[j]) for j in range(n)]
    A_ub = np.vstack([np.diag(di), np.diag(du)])
    b_ub = np.concatenate([p.esc_current_limit_A - i0, p.battery_V - u0])
    best = math.inf
    for sgn in (1.0, -1.0):
        c = -sgn * (a @ J[1:])
        r = linprog(c, A_ub=A_ub, b_ub=np.maximum(b_ub, 0.0), A_eq=J[:1], b_eq=[0.0], bounds=bounds)
        best = min(best, float(-r.fun) if r.success else 0.0)
    return max(best, 0.0)


def cruise_usage(p: AnnularParams, airspeed_mps: float) -> tuple[Usage, float]:
    """Limits used by steady level flight at ``airspeed_mps`` (:func:`power.solve_trim`),
    and the trim's residual."""
    t = solve_trim(p, airspeed_mps)
    # wing-borne: the hover tilt bound does not apply
    return usage(p, t.omega_radps, t.motor_A, t.motor_V, 0.0), t.residual


def airframe_model(params: AnnularParams) -> AirframeModel:
    """The envelope's view of an annular airframe with ``params``: hover directions and
    trims of this module, level-flight cruise trims every 2 m/s up to its top speed, the
    rotor speed and ESC current as saturation limits."""
    speeds = tuple(float(v) for v in np.arange(2.0, params.max_speed_mps + 1e-9, 2.0))
    return AirframeModel(
        params.airframe_id, params, HOVER_DIRECTIONS_B, (0.0, 0.0, 1.0), hover_wind_W,
        hover_trim, tilt_authority_radps2, cruise_usage, speeds, {},
        {"rotor_radps": params.rotor_max_radps, "motor_A": params.esc_current_limit_A},
        {"broadside": (0, 90, 180, 270), "edge_on": (45, 135, 225, 315)},
    )  # fmt: skip
