"""The catalogue of named physical effects: regressors, equations, engineer's sentences.

Each effect maps its parameter vector theta to an additive load residual
``r(t) ~ Phi(t) theta`` (N, 6 axes) derived from the physics it names; with the twin's
own parameterisation (:mod:`sim.effects.layout`) ``theta`` is the concealed magnitude.
Sign convention: residual = implied - nominal (what the model misses).

An effect returns None when the recording cannot show it (e.g. wing effects on a vehicle
without a wing, ``battery_sag`` without duty commands and the battery current, ``motor_lag``
when rotor speeds are measured rather than commanded).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sim.diagnosis import components as cm
from sim.diagnosis.context import Context

Regressor = Callable[[Context], NDArray[np.float64] | None]


@dataclass(frozen=True)
class Effect:
    id: str
    params: tuple[str, ...]
    units: tuple[str, ...]
    equation: str
    sentence: str
    separate_by: str
    regressor: Regressor
    to_canonical: Callable[[NDArray[np.float64]], NDArray[np.float64]] = lambda th: th
    bound: float = 0.5
    """Largest plausible |parameter| (in its unit): a fit beyond it is not this effect."""


def _one(x: NDArray[np.float64]) -> NDArray[np.float64]:
    return x[:, :, None]


def _force_only(F: NDArray[np.float64]) -> NDArray[np.float64]:
    out = np.zeros((F.shape[0], 6))
    out[:, :3] = F
    return out


def _mass(ctx: Context):
    return _one(-_force_only(ctx.pred[:, :3]))


def _inertia(ctx: Context):
    N = ctx.n
    X = np.zeros((N, 6, 3))
    for i in range(3):
        e = np.zeros(3)
        e[i] = 1.0
        X[:, 3 + i, i] = -ctx.J_B[i] * ctx.dw_B[:, i]
        X[:, 3:, i] += -ctx.J_B[i] * ctx.w_B[:, i : i + 1] * np.cross(ctx.w_B, e)
    return X


def _comp(c: int, need_wing: bool = False, need_h: bool = False) -> Regressor:
    def f(ctx: Context):
        if need_wing and not ctx.has_wing:
            return None
        if need_h and not ctx.has_hforce:
            return None
        x = ctx.comp(c)
        return None if not np.any(x) else _one(x)

    return f


def _rotor_drag(ctx: Context):
    if ctx.has_hforce:  # identical regressor to rotor_h_force on this model (eq. (29))
        return None
    return _one(ctx.comp(cm.C_ROTOR_DRAG_UNIT))


def _com(ctx: Context):
    F = ctx.pred[:, :3]
    X = np.zeros((ctx.n, 6, 3))
    for j in range(3):
        e = np.zeros(3)
        e[j] = 1.0
        X[:, 3:, j] = np.cross(F, e)
    return X


def _imu_bias(ctx: Context):
    X = np.zeros((ctx.n, 6, 3))
    for j in range(3):
        X[:, j, j] = ctx.mass_kg
    return X


def _latency(ctx: Context):
    if ctx.rotor_source != "rotor_radps":
        return None  # with commanded speeds this is motor_lag (same regressor)
    return _one(ctx.rotor_rate_term)


def _motor_lag(ctx: Context):
    if ctx.rotor_source == "rotor_radps":
        return None
    return _one(ctx.rotor_rate_term)


def _hysteresis(ctx: Context):
    if not ctx.has_wing:
        return None
    return _one(-ctx.alpha_dot[:, None] * ctx.comp(cm.C_LIFT_SLOPE))


def _battery(ctx: Context):
    # only duty commands (rotor_cmd) carry the sag: a speed loop (commanded or measured
    # speeds) compensates it; needs the battery current and the nominal voltage
    if ctx.rotor_source != "rotor_cmd" or ctx.battery_A is None or not ctx.battery_V_ref:
        return None
    # dOmega / Omega ~ du / u = -R_int I / V_0: loads ~ Omega^2 (thrust, torque) change by
    # twice that, loads ~ Omega v (H-force, in-plane moments) by once
    k = (-ctx.battery_A / ctx.battery_V_ref)[:, None]
    quad = ctx.comp(cm.C_THRUST) + ctx.comp(cm.C_TORQUE)
    lin = ctx.comp(cm.C_HFORCE) + ctx.comp(cm.C_ROLL) + ctx.comp(cm.C_PITCH)
    return _one(k * (2.0 * quad + lin))


def _wind(ctx: Context):
    return ctx.dpred_dwind


def _mass_canon(th):
    return th / (1.0 - th)


CATALOGUE: tuple[Effect, ...] = (
    Effect("rotor_h_force", ("delta",), ("-",), "H_i = k c_PH,mu v_h Omega R i_R (29) x (1+delta)",
           "The rotors' in-plane drag force (H-force) in edgewise flow is larger or smaller than "
           "the wind-tunnel map says.", "fly fast level legs in both directions and at two speeds",
           _comp(cm.C_HFORCE, need_h=True)),
    Effect("rotor_rolling_moment", ("delta",), ("-",), "M_PR = k c_PR,mu v_h Omega R^2 i_R (31)",
           "The rotor rolling moment from advancing/retreating blade asymmetry is mis-scaled.",
           "edgewise flight with a yaw sweep (the moment turns with i_R)",
           _comp(cm.C_ROLL)),
    Effect("rotor_pitching_moment", ("delta",), ("-",), "M_PP = k c_PP,mu v_h Omega R^2 j_R (32)",
           "The rotor pitching moment in edgewise flow is mis-scaled.",
           "edgewise flight with a yaw sweep", _comp(cm.C_PITCH)),
    Effect("rotor_drag", ("k_Ns_per_m_rad",), ("N s/(m rad)",),
           "F = -k sum_i |Omega_i| v_perp,B (blade-flapping / induced drag, linear in speed)",
           "Spinning rotors drag the vehicle in proportion to rotor speed times the in-plane "
           "airspeed.", "translate at constant height at different speeds and rotor speeds",
           _rotor_drag),
    Effect("body_drag", ("CdA_m2",), ("m^2",), "F = 1/2 rho CdA |v_a| v_a (quadratic parasite drag)",  # noqa: E501
           "The airframe has parasite drag the model leaves out.",
           "fly the same leg at two speeds (quadratic vs linear in speed)",
           _comp(cm.C_BODY_DRAG_UNIT)),
    Effect("steady_wind", ("v_x_mps", "v_y_mps", "v_z_mps"), ("m/s",) * 3,
           "v_A/B = R^T (w_W - v_W) (1) with an unmodelled constant w_W",
           "A steady wind nobody measured changes the airspeed the wing and rotors see.",
           "fly out and back along and across the suspected wind", _wind),
    Effect("mass_error", ("delta",), ("-",), "m_true = m (1 + delta): residual = -delta/(1+delta) F",  # noqa: E501
           "The vehicle is heavier or lighter than its parameter file.",
           "hover, then accelerate (a mass error scales every force, a thrust error only thrust)",
           _mass, _mass_canon),
    Effect("inertia_error", ("delta_x", "delta_y", "delta_z"), ("-",) * 3,
           "J_true = J (1 + delta): residual = -dJ dw/dt - w x dJ w (8)",
           "The moment of inertia is off: angular accelerations need more or less torque.",
           "rate doublets on each axis", _inertia),
    Effect("com_offset", ("r_x_m", "r_y_m", "r_z_m"), ("m",) * 3, "M = F x r (forces act at p - r)",
           "The centre of mass is not where the model puts it, so every force has a lever arm.",
           "hover and fast flight (thrust-only force constrains r_x, r_y; wing force r_z)",
           _com),
    Effect("thrust_coefficient_error", ("delta",), ("-",), "T_i = k c_PT(lambda_c, mu) W^2 (28) x (1+delta)",  # noqa: E501
           "The propellers make more or less thrust per rotor speed than the map (28).",
           "hover and fast forward flight (wing lift then carries weight, separating mass)",
           _comp(cm.C_THRUST)),
    Effect("torque_coefficient_error", ("delta",), ("-",), "Q_i (33) x (1+delta)",
           "The propellers' drag torque is off, which shows as a yaw residual.",
           "yaw manoeuvres and thrust changes", _comp(cm.C_TORQUE)),
    Effect("motor_lag", ("tau_s",), ("s",), "Omega_a = Omega_model / (1 + tau s): residual = -tau dF/dOmega dOmega/dt",  # noqa: E501
           "The motors follow their commands with a first-order lag the model does not have.",
           "thrust steps (the lag shows in the rise of the residual after each step)", _motor_lag),
    Effect("wing_lift_error", ("delta",), ("-",), "C_WL (19) x (1+delta)",
           "The wing makes more or less lift than the Table 2 map.",
           "level flight at several speeds / angles of attack", _comp(cm.C_WING_LIFT, True)),
    Effect("wing_drag_error", ("delta",), ("-",), "C_WD (20) x (1+delta)",
           "The wing has more or less drag than the Table 2 map.",
           "level flight at several speeds", _comp(cm.C_WING_DRAG, True)),
    Effect("wing_moment_error", ("d_c_p_alpha",), ("-",), "C_WP = (c_p,alpha + d) sin(alpha) (22)",
           "The wing's pitching moment slope differs from the assumed c_p,alpha.",
           "level flight at several angles of attack", _comp(cm.C_WING_MOMENT_UNIT, True)),
    Effect("aero_hysteresis", ("tau_s",), ("s",), "C_WL(alpha_e), tau alpha_e' + alpha_e = alpha (linear Goman-Khrabrov): ~ -tau alpha' dC_WL/dalpha",  # noqa: E501
           "Lift lags fast angle-of-attack changes (dynamic stall / unsteady aerodynamics).",
           "pitch doublets at speed", _hysteresis),
    Effect("ground_effect", ("k",), ("-",), "T_IGE = T (1 + k (R/4h)^2) (Cheeseman-Bennett)",
           "Near the ground the rotors make more thrust.",
           "hover at several heights below two rotor diameters", _comp(cm.C_GROUND_UNIT)),
    Effect("slipstream_on_wing", ("k",), ("-",), "dq = k T / A_disc V^2/(V^2 + V_b^2) on the wing: dF = dq S (C_D i_A + C_L k_A)",  # noqa: E501
           "The propeller slipstream blows over the wing and adds dynamic pressure.",
           "fly one speed at two thrust levels (climb vs descent)", _comp(cm.C_SLIPSTREAM_UNIT, True)),  # noqa: E501
    Effect("battery_sag", ("R_int_ohm",), ("ohm",), "V = V_0 - R_int I, Omega(d) ~ d V: residual = -R_int I / V_0 (2 (T, Q) + (H, M_PR, M_PP))",  # noqa: E501
           "The battery's internal resistance makes the voltage, and the thrust per command, "
           "fall under load.", "high-power bursts and a long flight (current varies)", _battery),
    Effect("imu_bias", ("b_x_mps2", "b_y_mps2", "b_z_mps2"), ("m/s^2",) * 3,
           "f_meas = f + b (constant accelerometer bias)",
           "The accelerometer reads a constant offset.",
           "attitude changes (a bias stays in the body while the loads rotate)", _imu_bias),
    Effect("sensor_latency", ("tau_s",), ("s",), "y_rec(t) = y(t - tau): residual = -tau dF/dOmega dOmega/dt",  # noqa: E501
           "The state and IMU signals lag the rotor signals in the log.",
           "sharp thrust changes", _latency),
)  # fmt: skip

_BOUNDS = {
    "rotor_drag": 1e-2, "body_drag": 0.2, "steady_wind": 15.0, "com_offset": 0.1,
    "motor_lag": 0.3, "aero_hysteresis": 0.3, "ground_effect": 3.0, "slipstream_on_wing": 2.0,
    "battery_sag": 1.0, "imu_bias": 1.5, "sensor_latency": 0.2,
}  # fmt: skip
"""Plausibility bounds other than the default 0.5 (relative errors up to +-50 %)."""

CATALOGUE = tuple(Effect(**{**e.__dict__, "bound": _BOUNDS.get(e.id, e.bound)}) for e in CATALOGUE)
BY_ID = {e.id: e for e in CATALOGUE}
