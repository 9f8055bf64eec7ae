"""Layout of the plant-effect vector the compiled dynamics read (``Model.fx``).

Every concealable plant effect has one canonical parameterisation, shared by the twin (which
flies with it, :mod:`sim.effects.kernel`) and by the diagnosis catalogue (which fits it,
:mod:`sim.diagnosis.catalogue`), so a fitted value can be compared with the concealed one:

=========================  ===========================  =======================================
effect id                  parameter(s)                 plant change
=========================  ===========================  =======================================
mass_error                 delta (-)                    true mass m (1 + delta)
inertia_error              delta_x, delta_y, delta_z    true J_ii (1 + delta_i)
thrust_coefficient_error   delta (-)                    thrust (28) x (1 + delta)
torque_coefficient_error   delta (-)                    drag torque (33) x (1 + delta)
rotor_h_force              delta (-)                    H-force (29) x (1 + delta)
rotor_rolling_moment       delta (-)                    M_PR (31) x (1 + delta)
rotor_pitching_moment      delta (-)                    M_PP (32) x (1 + delta)
wing_lift_error            delta (-)                    C_WL (19) x (1 + delta)
wing_drag_error            delta (-)                    C_WD (20) x (1 + delta)
wing_moment_error          d_c_p_alpha (-)              C_WP (22) + d_c_p_alpha sin(alpha)
rotor_drag                 k (N s / (m rad))            F_i = k |Omega_i| v_A/P_i,xy (in B)
body_drag                  CdA (m^2)                    F = rho/2 CdA |v_A/B| v_A/B
com_offset                 r_x, r_y, r_z (m)            M += F_aero x r (c.o.m. at r in B)
ground_effect              k (-)                        T_i x (1 + k (R / 4 h)^2), h >= R
motor_lag                  tau_s (s)                    thrust and torque follow the shaft speed
                                                        of the nominal motor model through
                                                        Omega_a' = (Omega - Omega_a) / tau
battery_sag                R_int_ohm (ohm)              ESC output u_i V / V_0 with terminal
                                                        voltage V = V_0 - R_int I_batt
aero_hysteresis            tau_s (s)                    C_WL(alpha_e), alpha_e' = (alpha -
                                                        alpha_e) / tau (dynamic-stall lag)
slipstream_on_wing         k (-)                        wing gains dq = k T / (n pi R^2) b(V)
                                                        of dynamic pressure: dF = dq S (C_WD
                                                        i_A + C_WL k_A), b = V^2 / (V^2 + 4)
bent_rotor_axis            tilt_rad, rotor (-)          rotor ``rotor``'s thrust tilted by
                                                        ``tilt_rad`` about body y (T sin along x)
=========================  ===========================  =======================================

The four dynamic effects and their physics:

- ``motor_lag``: the rotor's aerodynamic speed ``Omega_a`` lags the shaft speed ``Omega`` of
  the nominal motor (9) and its speed loop (69) by a first-order lag (a slower ESC/motor, or
  the inflow build-up of dynamic inflow, Pitt & Peters 1981); thrust (28) and torque (33)
  are evaluated at ``Omega_a``, outside the speed loop, so the controller cannot undo it.
  Visible only when the log has commanded, not measured, rotor speeds.
- ``battery_sag``: internal resistance ``R_int`` of the pack, ``V = V_0 - R_int I_batt``
  with ``I_batt = sum_i d_i i_i / eta`` (duty ``d_i = u_i / V_0`` of the voltage the
  controller asked for, ``eta`` the ESC efficiency of params.py); solved in closed form
  ``V = (V_0 + c sum d_i K_m Omega_i) / (1 + c sum d_i^2)``, ``c = R_int / (eta R_m)``.
  The speed loop compensates (it raises the duty), so the sag shows in logs that record
  the duty command, as most flight-controller logs do.
- ``aero_hysteresis``: first-order lag of the effective angle of attack, the linear
  limit of the Goman-Khrabrov dynamic-stall model (Goman & Khrabrov 1994, J. Aircraft
  31(5)): ``tau alpha_e' + alpha_e = alpha``; lift (19) is evaluated at ``alpha_e``.
- ``slipstream_on_wing``: momentum theory (actuator disc, e.g. Leishman, Principles of
  Helicopter Aerodynamics, ch. 2): the far-wake total-pressure rise equals the disc
  loading ``T / A``; the wing part bathed in the slipstream sees it as extra dynamic
  pressure, ``k`` the fraction of the disc loading that reaches the wing.

``motor_lag`` and ``aero_hysteresis`` carry states ``Omega_a`` (one per rotor) and
``alpha_e``: they live after the three aeroelastic-noise entries of the closed loop's
``eta`` array (:func:`state_size`), advanced once per physics step like the noise.

``bent_rotor_axis`` is deliberately *not* in the diagnosis catalogue: it is the proof that an
effect the catalogue does not know is reported as unexplained, not misattributed.
"""

from __future__ import annotations

FX_MASS = 0
FX_INERTIA = 1  # 1, 2, 3
FX_THRUST = 4
FX_TORQUE = 5
FX_HFORCE = 6
FX_ROLL = 7
FX_PITCH = 8
FX_LIFT = 9
FX_DRAG = 10
FX_CP = 11
FX_ROTOR_DRAG = 12
FX_BODY_DRAG = 13
FX_COM = 14  # 14, 15, 16
FX_GROUND = 17
FX_TILT = 18  # 18: tilt angle (rad), 19: index of the bent rotor
FX_MOTOR_LAG = 20
FX_BATTERY = 21
FX_HYST = 22
FX_SLIP = 23
NFX = 24

N_ETA_NOISE = 3
"""Aeroelastic-noise entries at the start of the closed loop's ``eta`` array."""


def state_size(n_rotors: int) -> int:
    """Length of the closed loop's ``eta`` array: 3 noise entries, ``Omega_a`` per rotor
    (``motor_lag``) and ``alpha_e`` (``aero_hysteresis``)."""
    return N_ETA_NOISE + n_rotors + 1


PLANT_EFFECTS: dict[str, tuple[int, tuple[str, ...]]] = {
    "mass_error": (FX_MASS, ("delta",)),
    "inertia_error": (FX_INERTIA, ("delta_x", "delta_y", "delta_z")),
    "thrust_coefficient_error": (FX_THRUST, ("delta",)),
    "torque_coefficient_error": (FX_TORQUE, ("delta",)),
    "rotor_h_force": (FX_HFORCE, ("delta",)),
    "rotor_rolling_moment": (FX_ROLL, ("delta",)),
    "rotor_pitching_moment": (FX_PITCH, ("delta",)),
    "wing_lift_error": (FX_LIFT, ("delta",)),
    "wing_drag_error": (FX_DRAG, ("delta",)),
    "wing_moment_error": (FX_CP, ("d_c_p_alpha",)),
    "rotor_drag": (FX_ROTOR_DRAG, ("k_Ns_per_m_rad",)),
    "body_drag": (FX_BODY_DRAG, ("CdA_m2",)),
    "com_offset": (FX_COM, ("r_x_m", "r_y_m", "r_z_m")),
    "ground_effect": (FX_GROUND, ("k",)),
    "motor_lag": (FX_MOTOR_LAG, ("tau_s",)),
    "battery_sag": (FX_BATTERY, ("R_int_ohm",)),
    "aero_hysteresis": (FX_HYST, ("tau_s",)),
    "slipstream_on_wing": (FX_SLIP, ("k",)),
    "bent_rotor_axis": (FX_TILT, ("tilt_rad", "rotor")),
}
"""Effect id -> (first index in ``fx``, parameter names in order)."""

RECORDING_EFFECTS: dict[str, tuple[str, ...]] = {
    "imu_bias": ("b_x_mps2", "b_y_mps2", "b_z_mps2"),
    "imu_bias_x": ("b_x_mps2",),  # one body axis each: what the catalogue fits (per-axis
    "imu_bias_y": ("b_y_mps2",),  # plausibility); the same offset as imu_bias
    "imu_bias_z": ("b_z_mps2",),
    "sensor_latency": ("tau_s",),
    "steady_wind": ("v_x_mps", "v_y_mps", "v_z_mps"),
    "thrust_axis_misalignment": ("roll_rad", "pitch_rad"),
}
"""Effects applied to what is recorded (or to the air the vehicle flies in, unrecorded).

``thrust_axis_misalignment``: the logging board (IMU and attitude estimate) is mounted
rotated from the thrust-axis body frame B by ``R_BL = R_x(roll_rad) R_y(pitch_rad)``; the
log carries the board frame L: ``q_WL = q_WB (x) q_BL``, ``w_L = R_BL^T w_B``,
``f_L = R_BL^T f_B`` (:func:`sim.effects.recording.apply_recording_effects`)."""
