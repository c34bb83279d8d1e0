# yaml-language-server: $schema=../docs/scenario.schema.json
name: mc-mpu6050-noise
description: >
  How the estimators hold up under MPU-6050 noise and part-to-part spread: every run draws a new unit (turn-on
  bias, scale factor, cross-axis from the datasheet tolerances, from the run seed) and a white-noise level from
  0.35× to 2.9× the datasheet density (log-normal, median 1×). Figure-8 with injected multisines on U2, U3, U4;
  controller on its sensors; the paper's adaptive law (Γ = 10) beside RLS.
seed: 21
duration_s: 12
controller: {feedback: sensors}
excitation:
  reference:
    - {kind: figure8, centre_world_m: [0, 0, 1.5], amplitude_x_m: 1.0, amplitude_y_m: 0.5, period_s: 8, ramp_s: 3}
  signals:
    - {kind: multisine, channel: u2, start_s: 1, stop_s: 12, taper_s: 0.5, frequencies_hz: [0.7, 1.3, 2.3], amplitudes_n: [0.08, 0.08, 0.08], phases: {kind: schroeder}}
    - {kind: multisine, channel: u3, start_s: 1, stop_s: 12, taper_s: 0.5, frequencies_hz: [0.9, 1.7, 2.9], amplitudes_n: [0.08, 0.08, 0.08], phases: {kind: schroeder}}
estimators:
  - {name: adaptive, law: {kind: adaptive, gain: 10, forgetting_per_s: 1}}
  - {name: rls, law: {kind: rls}}
expect:
  - kind: no_crash
monte_carlo:
  runs: 64
  vary:
    sensors.noise_scale: {log_normal: [1.0, 0.6]}
  # Measured (64 runs, `quadest mc studies/mc-mpu6050-noise.yaml`): every run completes; a1 final error median
  # 5.3 % (rls and adaptive alike: fed the commanded thrust, which the 15 ms motor lag makes differ from the thrust made; with applied inputs a1 is within 0.2 % on the same sensors, see docs/scenarios.md), p95 10 %; the
  # rotational gains a2/a4 stay 30–100 % off — see docs/monte-carlo.md.
  expect:
    - {kind: max_failure_share, max_share: 0.0}
    - {kind: median_error_below, estimator: rls, param: a1, percent: 8}
    - {kind: share_within, estimator: rls, param: a1, tolerance_percent: 12, min_share: 0.8}
    - {kind: median_error_below, estimator: adaptive, param: a1, percent: 8}
