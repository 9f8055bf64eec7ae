# A user multirotor (not one of the twin's airframes): ArduCopter QUAD/X as in the real
# dataflash log ../shared/data/real-logs/00000081.BIN. Rotor order and spin follow
# ArduPilot's QUAD/X table (motor 1 front-right CCW, 2 rear-left CCW, 3 front-left CW,
# 4 rear-right CW; spin +1 = CCW seen from above = about +z of body FLU).
# Mass, inertia and arm length are ESTIMATES for a ~1.5 kg 450-class quad. k_N: commands are
# (PWM - MOT_PWM_MIN) / (MOT_PWM_MAX - MOT_PWM_MIN) = (PWM - 1100) / 800 (the log's params);
# over the airborne samples (the log's own land state, EV 28 NOT_LANDED .. EV 17) the mean sum
# of squared commands is 0.992 and the mean body-z specific force 9.70 m/s^2, so
# k = 1.5 * 9.70 / 0.992 = 14.7 N (the file is then right in hover on average).
# twin diagnose will report what this file gets wrong (e.g. thrust_coefficient_error).
format: twin-airframe
version: 1
kind: multirotor
name: arducopter-quad-x
mass_kg: 1.5
J_B_kgm2: [0.015, 0.015, 0.028]
rotor_radius_m: 0.127
rotors:
  - {position_B_m: [0.159, -0.159, 0.0], axis_B: [0, 0, 1], spin: 1}
  - {position_B_m: [-0.159, 0.159, 0.0], axis_B: [0, 0, 1], spin: 1}
  - {position_B_m: [0.159, 0.159, 0.0], axis_B: [0, 0, 1], spin: -1}
  - {position_B_m: [-0.159, -0.159, 0.0], axis_B: [0, 0, 1], spin: -1}
thrust: {input: rotor_cmd, k_N: 14.7, exponent: 2.0}
torque: {k_m: 0.016}
