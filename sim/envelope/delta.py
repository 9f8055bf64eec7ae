"""Steady trims of the delta wing (seed 001) in wind, for the envelope.

Hover in a steady wind: the vehicle at rest (body velocity and rates zero) nose up in a
wind ``wind_I`` (NED) holds position when f(x, u) of (2.63)-(2.66) (listing A.2 loads, with
the wind as :mod:`sim.delta.model` adds it) has zero velocity and rate derivatives. Unknowns:
the tilt of the hover attitude (4.4) by a rotation vector about the two horizontal NED axes
and the four inputs ``(delta_el, delta_er, w_l, w_r)`` (2.2), six unknowns for six equations;
solved with scipy ``least_squares``.

Limits (:class:`sim.envelope.limits.Usage`): elevon deflection ``elevon_max_rad``,
propeller command ``prop_cmd_max`` (and ``prop_cmd_min``), tilt
:data:`sim.envelope.limits.TILT_LIMIT_RAD`. The elevon rate ``elevon_rate_radps`` bounds
gust rejection (:mod:`sim.envelope.gust`).

Control authority left (:func:`tilt_authority_radps2`): largest angular acceleration about
a body axis the inputs give at the trim with the thrust-axis force held, inputs inside
their limits; a linear programme on the Jacobian of f at the trim (scipy ``linprog``).
Level flight (:func:`cruise_usage`) is :func:`sim.delta.trim.solve_level`.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares, linprog
from scipy.spatial.transform import Rotation

from sim.delta.model import f, pack
from sim.delta.mrp import dcm, mrp_from_dcm
from sim.delta.params import DeltaParams
from sim.delta.trim import hover_prop_cmd, hover_state, solve_level
from sim.envelope.limits import TILT_LIMIT_RAD, HoverTrim, Usage
from sim.envelope.model import AirframeModel

HOVER_DIRECTIONS_B: dict[str, tuple[float, float, float]] = {
    "broadside": (0.0, 0.0, -1.0),
    "edge_on": (0.0, -1.0, 0.0),
    "head": (-1.0, 0.0, 0.0),
    "tail": (1.0, 0.0, 0.0),
}
"""Direction the air moves, unit vector in the hover body frame (x_B nose up, z_B belly
facing north): broadside onto the belly (normal to the wing, alpha = 90 deg), edge_on along
the span from the right tip, head a downdraft onto the nose, tail an updraft onto the tail."""

_R_NB_HOVER = dcm(hover_state()[6:9]).T  # body to NED at the hover attitude (4.4)


def hover_wind_W(direction: str, wind_mps: float) -> np.ndarray:
    """Wind vector (m/s) in NED of ``wind_mps`` along a named hover direction."""
    return wind_mps * (_R_NB_HOVER @ np.asarray(HOVER_DIRECTIONS_B[direction]))


def _state(z: np.ndarray) -> np.ndarray:
    R_nb = Rotation.from_rotvec([z[0], z[1], 0.0]).as_matrix() @ _R_NB_HOVER
    x = hover_state()
    x[6:9] = mrp_from_dcm(R_nb.T)
    return x


def _accels(M, z: np.ndarray, wind_I: np.ndarray) -> np.ndarray:
    d = f(M, _state(z), z[2:6], (float(wind_I[0]), float(wind_I[1]), float(wind_I[2])))
    return np.concatenate([d[3:6], d[9:12]])


def usage(p: DeltaParams, u: np.ndarray, tilt: float) -> Usage:
    """Fraction of each limit used by inputs ``u`` = (d_el, d_er (rad), w_l, w_r) and tilt."""
    return Usage(
        {
            "elevon": float(np.max(np.abs(u[:2])) / p.elevon_max_rad),
            "prop_cmd": float(np.max(u[2:]) / p.prop_cmd_max),
            "prop_min": 0.0
            if np.min(u[2:]) > p.prop_cmd_min
            else 1.0 + p.prop_cmd_min - float(np.min(u[2:])),
            "tilt": float(abs(tilt) / TILT_LIMIT_RAD),
        }
    )


def hover_trim(
    p: DeltaParams, wind_I: np.ndarray, guess: np.ndarray | None = None
) -> HoverTrim | None:
    """Steady hover of the plant in the wind ``wind_I`` (m/s, NED); None if no solution."""
    M = pack(p)
    if guess is None:
        w = hover_prop_cmd(p)
        guess = np.array([0.0, 0.0, 0.0, 0.0, w, w])
    lo = np.array([-0.5 * math.pi, -0.5 * math.pi, -3.0, -3.0, 0.0, 0.0])
    hi = np.array([0.5 * math.pi, 0.5 * math.pi, 3.0, 3.0, 5.0, 5.0])
    sol = least_squares(
        lambda z: _accels(M, z, wind_I), np.clip(guess, lo + 1e-9, hi - 1e-9), bounds=(lo, hi),
        xtol=1e-13, ftol=1e-13, gtol=1e-13,
    )  # fmt: skip
    res = float(np.linalg.norm(_accels(M, sol.x, wind_I)))
    if not math.isfinite(res) or res > 1e-6:
        return None
    R_nb = dcm(_state(sol.x)[6:9]).T
    nose_up = -R_nb[2, 0]  # x_B . up
    tilt = math.acos(max(-1.0, min(1.0, nose_up)))
    u = sol.x[2:6]
    return HoverTrim(
        wind_mps=float(np.linalg.norm(wind_I)),
        z=sol.x.copy(),
        tilt_rad=tilt,
        actuators={"elevon_rad": u[:2].tolist(), "prop_cmd": u[2:].tolist()},
        usage=usage(p, u, tilt),
        residual=res,
    )


def tilt_authority_radps2(
    p: DeltaParams, trim: HoverTrim, wind_I: np.ndarray, axis_B: np.ndarray
) -> float:
    """Largest angular acceleration (rad/s^2) about ``axis_B`` (both senses, the smaller)
    the four inputs give at ``trim`` with the force along x_B held, inputs inside their
    limits (linearised, see module doc)."""
    M = pack(p)
    a = np.asarray(axis_B, dtype=float) / np.linalg.norm(axis_B)
    z0 = trim.z
    J = np.zeros((4, 4))
    for j in range(4):
        h = 1e-4
        zp, zm = z0.copy(), z0.copy()
        zp[2 + j] += h
        zm[2 + j] -= h
        d = (_accels(M, zp, wind_I) - _accels(M, zm, wind_I)) / (2 * h)
        J[0, j] = d[0]
        J[1:, j] = d[3:]
    u = z0[2:6]
    de = p.elevon_max_rad
    bounds = [(-de - u[0], de - u[0]), (-de - u[1], de - u[1]),
              (p.prop_cmd_min - u[2], p.prop_cmd_max - u[2]),
              (p.prop_cmd_min - u[3], p.prop_cmd_max - u[3])]  # fmt: skip
    best = math.inf
    for sgn in (1.0, -1.0):
        r = linprog(-sgn * (a @ J[1:]), A_eq=J[:1], b_eq=[0.0], bounds=bounds)
        best = min(best, float(-r.fun) if r.success else 0.0)
    return max(best, 0.0)


def cruise_usage(p: DeltaParams, airspeed_mps: float) -> tuple[Usage, float]:
    """Limits used by steady level flight at ``airspeed_mps``, and the trim's residual;
    no trim (stall, or outside the solver's envelope): every usage infinite."""
    try:
        t = solve_level(p, airspeed_mps)
    except ValueError:
        return Usage(
            {"elevon": math.inf, "prop_cmd": math.inf, "prop_min": 0.0, "tilt": 0.0}
        ), math.inf
    return usage(p, t.u, 0.0), t.residual  # wing-borne: the hover tilt bound does not apply


def airframe_model(params: DeltaParams) -> AirframeModel:
    """The envelope's view of the delta wing with ``params``: hover directions and trims of
    this module, level-flight cruise trims at 10-30 m/s above the stall fold and within its
    top speed, the elevon deflection (and its rate) and the propeller command as limits."""
    from sim.delta.trim import stall_speed

    vs = stall_speed(params)
    speeds = tuple(
        float(v) for v in (10.0, 15.0, 20.0, 25.0, 30.0) if vs <= v <= params.max_speed_mps
    )
    return AirframeModel(
        params.airframe_id, params, HOVER_DIRECTIONS_B, (1.0, 0.0, 0.0), hover_wind_W,
        hover_trim, tilt_authority_radps2, cruise_usage, speeds,
        {"elevon_rad": params.elevon_rate_radps},
        {"elevon_rad": params.elevon_max_rad, "prop_cmd": params.prop_cmd_max},
        {"broadside": (0, 180), "edge_on": (90, 270)},
    )  # fmt: skip
