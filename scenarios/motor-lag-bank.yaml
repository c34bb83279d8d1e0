# yaml-language-server: $schema=../docs/scenario.schema.json
name: motor-lag-bank
description: >
  The motor time constant from the data (issue 12): the mpu6050-datasheet-noise flight on a vehicle whose motors
  lag with τ_m = 22 ms, which the estimators do not know. A bank of ten batch-LS estimators fed the mixer's
  commands through their own motor model, each with another candidate τ_m (10–35 ms), and the gyro-DLPF alignment.
  The right τ_m leaves the smallest residual: the relative standard error of the monitor's least-squares solution
  (the scale-free verdict's measure, over a 20 s memory) is smallest for the candidates next to the truth, and so
  are the estimates' errors. tests/it/scenarios.rs checks that the bank picks a candidate within 2.5 ms of 22 ms and
  that its a2, a4 are within 3 %. Tenths of milliseconds in the names: tau_225 is 22.5 ms.
seed: 7
duration_s: 30
initial:
  position_m: [0.0, 0.0, 1.0]
  in_air: true
controller:
  feedback: sensors
sensors:
  preset: datasheet
  rpm: {}                  # ESC rotor-speed telemetry (bidirectional DShot, 14-pole motors, 1 µs period resolution)
excitation:
  reference:
    - kind: figure8
      centre_world_m: [0.0, 0.0, 1.0]
      amplitude_x_m: 1.0
      amplitude_y_m: 0.5
      period_s: 8.0
      ramp_s: 4.0
      yaw: {kind: constant_rate, yaw_rate_rad_s: 1.0}
  signals:
    - kind: multisine
      channel: u2
      start_s: 2.0
      stop_s: 30.0
      taper_s: 1.0
      frequencies_hz: [0.7, 1.3, 2.9, 5.3, 8.9]
      amplitudes_n: [0.2, 0.2, 0.2, 0.2, 0.2]
    - kind: multisine
      channel: u3
      start_s: 2.0
      stop_s: 30.0
      taper_s: 1.0
      frequencies_hz: [0.9, 1.7, 3.1, 6.1, 9.7]
      amplitudes_n: [0.2, 0.2, 0.2, 0.2, 0.2]
    - kind: multisine
      channel: u4
      start_s: 2.0
      stop_s: 30.0
      taper_s: 1.0
      frequencies_hz: [0.5, 1.1, 2.3, 4.7]
      amplitudes_n_m: [0.008, 0.008, 0.008, 0.008]
rotors: {motor_time_constant_s: 0.022}
estimators:
  # The bank: one batch-LS estimator per candidate τ_m, each with the gyro-DLPF alignment and a 20 s monitor memory.
  - {name: tau_100, law: {kind: batch_ls}, inputs: motor_model, rotor_model: {thrust_coefficient_n_per_rad2_s2: 3.0e-6, drag_coefficient_nm_per_rad2_s2: 4.8e-8, motor_time_constant_s: 0.01}, input_alignment: {gyro_dlpf_cfg: 3}, excitation: {forgetting_per_s: 0.05}}
  - {name: tau_125, law: {kind: batch_ls}, inputs: motor_model, rotor_model: {thrust_coefficient_n_per_rad2_s2: 3.0e-6, drag_coefficient_nm_per_rad2_s2: 4.8e-8, motor_time_constant_s: 0.0125}, input_alignment: {gyro_dlpf_cfg: 3}, excitation: {forgetting_per_s: 0.05}}
  - {name: tau_150, law: {kind: batch_ls}, inputs: motor_model, rotor_model: {thrust_coefficient_n_per_rad2_s2: 3.0e-6, drag_coefficient_nm_per_rad2_s2: 4.8e-8, motor_time_constant_s: 0.015}, input_alignment: {gyro_dlpf_cfg: 3}, excitation: {forgetting_per_s: 0.05}}
  - {name: tau_175, law: {kind: batch_ls}, inputs: motor_model, rotor_model: {thrust_coefficient_n_per_rad2_s2: 3.0e-6, drag_coefficient_nm_per_rad2_s2: 4.8e-8, motor_time_constant_s: 0.0175}, input_alignment: {gyro_dlpf_cfg: 3}, excitation: {forgetting_per_s: 0.05}}
  - {name: tau_200, law: {kind: batch_ls}, inputs: motor_model, rotor_model: {thrust_coefficient_n_per_rad2_s2: 3.0e-6, drag_coefficient_nm_per_rad2_s2: 4.8e-8, motor_time_constant_s: 0.02}, input_alignment: {gyro_dlpf_cfg: 3}, excitation: {forgetting_per_s: 0.05}}
  - {name: tau_225, law: {kind: batch_ls}, inputs: motor_model, rotor_model: {thrust_coefficient_n_per_rad2_s2: 3.0e-6, drag_coefficient_nm_per_rad2_s2: 4.8e-8, motor_time_constant_s: 0.0225}, input_alignment: {gyro_dlpf_cfg: 3}, excitation: {forgetting_per_s: 0.05}}
  - {name: tau_250, law: {kind: batch_ls}, inputs: motor_model, rotor_model: {thrust_coefficient_n_per_rad2_s2: 3.0e-6, drag_coefficient_nm_per_rad2_s2: 4.8e-8, motor_time_constant_s: 0.025}, input_alignment: {gyro_dlpf_cfg: 3}, excitation: {forgetting_per_s: 0.05}}
  - {name: tau_275, law: {kind: batch_ls}, inputs: motor_model, rotor_model: {thrust_coefficient_n_per_rad2_s2: 3.0e-6, drag_coefficient_nm_per_rad2_s2: 4.8e-8, motor_time_constant_s: 0.0275}, input_alignment: {gyro_dlpf_cfg: 3}, excitation: {forgetting_per_s: 0.05}}
  - {name: tau_300, law: {kind: batch_ls}, inputs: motor_model, rotor_model: {thrust_coefficient_n_per_rad2_s2: 3.0e-6, drag_coefficient_nm_per_rad2_s2: 4.8e-8, motor_time_constant_s: 0.03}, input_alignment: {gyro_dlpf_cfg: 3}, excitation: {forgetting_per_s: 0.05}}
  - {name: tau_350, law: {kind: batch_ls}, inputs: motor_model, rotor_model: {thrust_coefficient_n_per_rad2_s2: 3.0e-6, drag_coefficient_nm_per_rad2_s2: 4.8e-8, motor_time_constant_s: 0.035}, input_alignment: {gyro_dlpf_cfg: 3}, excitation: {forgetting_per_s: 0.05}}
expect:
  - kind: no_crash
