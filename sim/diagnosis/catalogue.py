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
    # on the annular model this is the H-force (29)'s regressor: find_aliases lists it as
    # rotor_h_force's equivalent
    x = ctx.comp(cm.C_ROTOR_DRAG_UNIT)
    return None if not np.any(x) else _one(x)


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


def _imu_bias_axis(j: int) -> Regressor:
    """A constant accelerometer offset on body axis ``j`` alone (its own plausibility test:
    a thrust-axis part that is collinear with a thrust error does not sink the others)."""

    def f(ctx: Context):
        X = np.zeros((ctx.n, 6, 1))
        X[:, j, 0] = ctx.mass_kg
        return X

    return f


def _rotor_thrust(ctx: Context):
    """Per-rotor thrust error: rotor i's own thrust loads (force, moment, reaction torque)
    as column i (user multirotor files only; columns of absent rotors are zero)."""
    X = np.ascontiguousarray(
        np.moveaxis(ctx.C[:, cm.C_ROTOR_THRUST_0 : cm.C_ROTOR_THRUST_0 + cm.MAX_ROTORS, :], 1, 2)
    )
    return X if np.any(X) else None


def _rotor_drag_axes(ctx: Context):
    X = np.stack([ctx.comp(cm.C_ROTOR_DRAG_X_UNIT), ctx.comp(cm.C_ROTOR_DRAG_Y_UNIT)], axis=2)
    return X if np.any(X) else None


def _misalignment(ctx: Context):
    """Board (log frame L) rotated from the thrust frame B by small (roll, pitch) = theta.

    The log's loads are ``R_BL^T (F, M)_B ~ (F, M) + (F, M) x theta`` while the model,
    evaluated on the board's air velocity ``v_L ~ v_B - theta x v_B``, misses
    ``dpred/dv_B (theta x v_L)``; so column j is ``pred x e_j + dpred/dv_B (e_j x v_L)``.
    With ``F ~ T e_z`` the force part is ``T (theta_x e_y - theta_y e_x)``: it scales with
    thrust (a constant ``imu_bias`` does not) and acts on the force axes (``com_offset``
    is a moment)."""
    X = np.zeros((ctx.n, 6, 2))
    D_B = None
    if ctx.R_WB is not None and ctx.v_AB_B is not None:
        D_B = np.einsum("nak,nkl->nal", ctx.dpred_dwind, ctx.R_WB)  # dpred/dv_B = dpred/dw_W R
    for j in range(2):
        e = np.zeros(3)
        e[j] = 1.0
        X[:, :3, j] = np.cross(ctx.pred[:, :3], e)
        X[:, 3:, j] = np.cross(ctx.pred[:, 3:], e)
        if D_B is not None and ctx.v_AB_B is not None:
            X[:, :, j] += np.einsum("nal,nl->na", D_B, np.cross(e, ctx.v_AB_B))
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
    Effect("imu_bias_x", ("b_x_mps2",), ("m/s^2",),
           "f_meas,x = f_x + b_x (constant accelerometer bias on body x)",
           "The accelerometer reads a constant offset along body x.",
           "attitude changes (a bias stays in the body while the loads rotate)",
           _imu_bias_axis(0)),
    Effect("imu_bias_y", ("b_y_mps2",), ("m/s^2",),
           "f_meas,y = f_y + b_y (constant accelerometer bias on body y)",
           "The accelerometer reads a constant offset along body y.",
           "attitude changes (a bias stays in the body while the loads rotate)",
           _imu_bias_axis(1)),
    Effect("imu_bias_z", ("b_z_mps2",), ("m/s^2",),
           "f_meas,z = f_z + b_z (constant accelerometer bias on body z)",
           "The accelerometer reads a constant offset along body z.",
           "attitude changes (a bias stays in the body while the loads rotate)",
           _imu_bias_axis(2)),
    Effect("thrust_axis_misalignment", ("roll_rad", "pitch_rad"), ("rad", "rad"),
           "f_log = R_BL^T f_B, R_BL = R_x(roll) R_y(pitch): residual ~ T (roll e_y - pitch e_x) "
           "+ dF/dv_B (theta x v)",
           "The logging board (IMU, attitude) is mounted tilted from the thrust axis, so the "
           "thrust shows a sideways component in the log.",
           "hover at two thrust levels (climb and descend) and turn: the offset scales with "
           "thrust and stays fixed to the board", _misalignment),
    Effect("sensor_latency", ("tau_s",), ("s",), "y_rec(t) = y(t - tau): residual = -tau dF/dOmega dOmega/dt",  # noqa: E501
           "The state and IMU signals lag the rotor signals in the log.",
           "sharp thrust changes", _latency),
    # user multirotor files (sim.diagnosis.nominal_generic): geometry / parameter errors of
    # the file and loads the plain rotor model leaves out
    Effect("rotor_flapping_moment", ("k_f",), ("N m s/(m rad) or N m s/m per command",),
           "M = k_f sum_i |x_i| a_i x v_perp,i (blade flapping: disc tilts away from the "
           "edgewise flow)",
           "The rotors make a pitching/rolling moment proportional to rotor speed times the "
           "in-plane airspeed (blade flapping), which the file's model leaves out.",
           "translate at constant height in several directions and speeds",
           _comp(cm.C_FLAP_UNIT)),
    Effect("rotor_drag_per_axis", ("k_x", "k_y"), ("N s/(m rad) or N s/m per command",) * 2,
           "F_x = -k_x sum_i |x_i| v_x, F_y = -k_y sum_i |x_i| v_y (anisotropic rotor drag; "
           "k_x = k_y is rotor_drag)",
           "The rotor/airframe drag differs between body x and y (e.g. a wing edge-on one way "
           "and broadside the other).",
           "translate along body x and along body y at the same speed", _rotor_drag_axes),
    Effect("arm_length_error", ("delta",), ("-",), "p_i,true = p_i (1 + delta): residual = delta sum_i p_i x T_i a_i",  # noqa: E501
           "The rotor arms are longer or shorter than the file says: the thrust moments are "
           "mis-scaled.", "roll and pitch doublets (with inertia known from yaw) and hover",
           _comp(cm.C_ARM_UNIT)),
    Effect("thrust_exponent_error", ("d_exponent",), ("-",), "T_i = k x_i^(e + d): residual = d sum_i T_i ln(x_i / x_med)",  # noqa: E501
           "The thrust map's exponent is off: thrust grows differently with the input than "
           "the file's k x^e.", "climbs and descents (a wide range of thrust)",
           _comp(cm.C_THRUST_LOG_UNIT)),
    Effect("rotor_thrust_error", tuple(f"delta_{i}" for i in range(cm.MAX_ROTORS)),
           ("-",) * cm.MAX_ROTORS, "T_i,true = T_i (1 + delta_i) per rotor (force, moment p_i x T_i a_i, reaction -s_i k_m T_i a_i)",  # noqa: E501
           "The rotors do not all make the thrust the file says for their input (a worn or "
           "different propeller, a weak motor).", "hover and yaw turns (the moments of "
           "unequal rotors are fixed to the body)", _rotor_thrust),
    Effect("surface_effectiveness_error", ("delta",), ("-",), "F, M of the surfaces x (1 + delta)",
           "The control surfaces (elevons) make more or less force and moment per deflection "
           "than the file says.", "surface doublets in hover and at speed",
           _comp(cm.C_SURFACE)),
)  # fmt: skip

_BOUNDS = {
    "rotor_drag": 1e-2, "body_drag": 0.2, "steady_wind": 15.0, "com_offset": 0.1,
    "motor_lag": 0.3, "aero_hysteresis": 0.3, "ground_effect": 3.0, "slipstream_on_wing": 2.0,
    "battery_sag": 1.0, "imu_bias": 1.5, "imu_bias_x": 1.5, "imu_bias_y": 1.5, "imu_bias_z": 1.5,
    "sensor_latency": 0.2, "rotor_drag_per_axis": 10.0, "thrust_exponent_error": 1.0,
    "thrust_axis_misalignment": 0.25,
}  # fmt: skip
"""Plausibility bounds other than the default 0.5 (relative errors up to +-50 %)."""

CATALOGUE = tuple(Effect(**{**e.__dict__, "bound": _BOUNDS.get(e.id, e.bound)}) for e in CATALOGUE)
BY_ID = {e.id: e for e in CATALOGUE}
