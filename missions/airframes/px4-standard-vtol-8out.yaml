# A user vehicle (not one of the twin's airframes): the PX4 standard VTOL of the real ULog
# ../shared/data/real-logs/sample_log_small.ulg (PX4/pyulog test data, BSD-3-Clause,
# Copyright (c) PX4 Development Team; see that directory's README.md).
#
# From the log's parameters: MAV_TYPE 22 (VTOL), VT_TYPE 2 (standard VTOL: quad lift rotors +
# pusher + control surfaces), SYS_AUTOSTART 13014 (PX4 airframe "BabyShark VTOL"), 6S battery
# (BAT_N_CELLS 6), MPC_THR_HOVER 0.45, PWM_MIN 950, MAIN3 disarmed at 1000 us
# (PWM_MAIN_DIS3: the pusher's ESC). This PX4 version uses mixer files, not CA_* geometry
# parameters, so the geometry is not in the log.
# From the log's data (actuator_outputs, 8 outputs): outputs 0, 1, 3 sit around 1500 us and
# move +-150 us (servos: ailerons, elevator, rudder), output 2 stays at 950-1000 us (the pusher,
# idle), outputs 4-7 go 900 us (disarmed) -> 1200-1400 us (the four lift motors). The importer
# scales every output as (pwm - PWM_MIN) / (PWM_MAX - PWM_MIN) = (pwm - 950) / 1050 (the log's
# params), so this file has 8 outputs: the servos with k_N = 0 (no thrust), the pusher along
# +x, the lift motors along +z.
# Lift-motor order and spin: PX4 quad_x on MAIN5-8 (ASSUMED: motor 1 front-right CCW, 2
# rear-left CCW, 3 front-left CW, 4 rear-right CW; spin +1 = CCW seen from above = +z FLU).
# ESTIMATES (not in the log): mass 10 kg and inertia of a 2.5 m-span BabyShark-class VTOL,
# lift-motor booms at x = +-0.50 m, y = +-0.45 m, 15 in propellers (R = 0.19 m), pusher
# 0.6 m behind the c.o.m.; torque ratio k_m = 0.02 m.
# THE VEHICLE NEVER FLIES IN THIS LOG: its land detector (vehicle_land_detected) says landed
# except 0.6 s of spin-up at t_boot 22.7-23.3 s, the specific force stays at 9.6 m/s^2 and the
# lift commands below 0.4; the "1.2 m hop" of vehicle_local_position.z is estimator drift.
# So `twin diagnose` refuses it (too little airborne time) and k_N cannot be calibrated on a
# hover: k_N = 10 kg * 9.81 / (4 * 0.45^2) = 121 N from MPC_THR_HOVER = 0.45 taken as the
# hover command (a rough estimate).
format: twin-airframe
version: 1
kind: multirotor
name: px4-standard-vtol-8out
mass_kg: 10.0
J_B_kgm2: [1.0, 0.6, 1.5]
rotor_radius_m: 0.19
rotors:
  - {position_B_m: [0.0, 0.0, 0.0], axis_B: [1, 0, 0], spin: 1, k_N: 0.0}     # 0: servo
  - {position_B_m: [0.0, 0.0, 0.0], axis_B: [1, 0, 0], spin: 1, k_N: 0.0}     # 1: servo
  - {position_B_m: [-0.6, 0.0, 0.0], axis_B: [1, 0, 0], spin: 1}              # 2: pusher
  - {position_B_m: [0.0, 0.0, 0.0], axis_B: [1, 0, 0], spin: 1, k_N: 0.0}     # 3: servo
  - {position_B_m: [0.50, -0.45, 0.0], axis_B: [0, 0, 1], spin: 1}            # 4: motor 1 FR
  - {position_B_m: [-0.50, 0.45, 0.0], axis_B: [0, 0, 1], spin: 1}            # 5: motor 2 RL
  - {position_B_m: [0.50, 0.45, 0.0], axis_B: [0, 0, 1], spin: -1}            # 6: motor 3 FL
  - {position_B_m: [-0.50, -0.45, 0.0], axis_B: [0, 0, 1], spin: -1}          # 7: motor 4 RR
thrust: {input: rotor_cmd, k_N: 121.0, exponent: 2.0}
torque: {k_m: 0.02}
