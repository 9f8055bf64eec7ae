# paper-outdoor (seed 000's outdoor conditions: ~2 m/s mean wind, gusts up to 5 m/s) with
# the GPS lost for 10 s in cruise (issue 10). The wind blocks are those of paper-outdoor.yaml.
# Timing from the compiled reference of missions/line.json on airframe white (500 Hz):
# ground 0-1 s, takeoff 1-7.95 s, hover 7.95-10.95 s, move 10.95-15.28 s, first cruise at
# 10 m/s 15.28-16.95 s, move (braking) 16.95-21.28 s, hover at the far end 21.28-24.28 s,
# move back 24.28-28.62 s, ... So the outage starts at 15.5 s, 0.2 s into the first cruise,
# and lasts to 25.5 s: the EKF dead-reckons on IMU, barometer and magnetometer through the
# braking, the far hover and the start of the flight back, and the fixes return at 25.5 s.
# The fault acts on flights on the EKF (--estimator ekf); with --estimator truth the
# sensors are not simulated.
version: 1
name: paper-outdoor-gps-loss
description: "paper-outdoor wind; GPS dropout 15.5-25.5 s (10 s from the line's first cruise)"
mean:
  speed_mps: 2.0
  toward_deg: 90.0
  reference_height_m: 10.0
  profile: power
  shear_exponent: 0.143
turbulence:
  model: dryden-mil-f-8785c
  w20_kt: 4.0
random_gusts:
  count: 3
  amplitude_mps: [1.0, 3.0]
  length_m: [10.0, 40.0]
  azimuth_deg: [45.0, 135.0]
  elevation_deg: [0.0, 0.0]
  start_s: [8.0, 45.0]
sensors:
  gps_mode: rtk
  faults:
    - sensor: gps
      kind: dropout
      start_s: 15.5
      duration_s: 10.0
