# yaml-language-server: $schema=../docs/scenario.schema.json
name: paper-form-bias
description: >
  The paper writes the rotational dynamics in Euler-angle rates (φ̈ = a2 U2 + a3 θ̇ψ̇, …) where Euler's equations
  use body rates. The dropped kinematic terms are not small away from hover attitude only: φ̈ = ṗ + cθ·θ̇ψ̇ + sθ·ψ̈
  (and similarly for θ̈, ψ̈), and cθ ≈ 1, so whenever two axes rotate at once the Euler-rate form identifies ≈ a3 +
  1, a5 − 1, a7 + 1 instead of a3, a5, a7. Ideal sensors, applied inputs, RLS and batch LS so that the comparison is
  of the regressor alone. A fast figure-8 (1.0 × 0.5 m in 5 s, peak tilt ≈ 20°, 1.8 m/s) flown while turning at 1
  rad/s, plus U2/U3/U4 multisines; tracked to 10 mm RMS. Body rates (RLS): a2, a4 within 1 % in ≈2.2–2.9 s, a3, a5
  within 5 % in ≈2.8 s, a6 within 3 %, a7 within ±0.015. Euler rates on the same samples: a3 = +0.20 (truth −0.85),
  a5 = −0.21 (truth +0.85), a7 = +0.91 (truth 0), a6 10 % low, a2 2 % high — and batch LS agrees, so it is the
  model, not the law.
seed: 8
duration_s: 20
initial:
  position_m: [0.0, 0.0, 1.0]
  in_air: true
controller:
  feedback: truth
sensors:
  preset: ideal
  mocap: {rate_hz: 1000, latency_s: 0, position_noise_m: 0, attitude_noise_rad: 0, velocity: {kind: direct}}
excitation:
  reference:
    - kind: figure8
      centre_world_m: [0.0, 0.0, 1.0]
      amplitude_x_m: 1.0
      amplitude_y_m: 0.5
      period_s: 5.0
      ramp_s: 3.0
      yaw: {kind: constant_rate, yaw_rate_rad_s: 1.0}
  signals:
    - kind: multisine
      channel: u2
      start_s: 2.0
      stop_s: 20.0
      taper_s: 1.0
      frequencies_hz: [0.7, 1.3, 2.9, 5.3, 8.9]
      amplitudes_n: [0.2, 0.2, 0.2, 0.2, 0.2]
    - kind: multisine
      channel: u3
      start_s: 2.0
      stop_s: 20.0
      taper_s: 1.0
      frequencies_hz: [0.9, 1.7, 3.1, 6.1, 9.7]
      amplitudes_n: [0.2, 0.2, 0.2, 0.2, 0.2]
    - kind: multisine
      channel: u4
      start_s: 2.0
      stop_s: 20.0
      taper_s: 1.0
      frequencies_hz: [0.5, 1.1, 2.3, 4.7]
      amplitudes_n_m: [0.006, 0.006, 0.006, 0.006]
estimators:
  - name: body_rates
    law: {kind: rls}
    inputs: applied
    regressor: body_rates
  - name: euler_rates
    law: {kind: rls}
    inputs: applied
    regressor: euler_rates
  - name: batch_ls_body_rates
    law: {kind: batch_ls}
    inputs: applied
    regressor: body_rates
  - name: batch_ls_euler_rates
    law: {kind: batch_ls}
    inputs: applied
    regressor: euler_rates
expect:
  - kind: no_crash
  # Body-rate regressor (Euler's equations, exact): a2…a6 identified.
  - {kind: converges, estimator: body_rates, param: a2, tolerance_percent: 1, by_s: 3.5}
  - {kind: converges, estimator: body_rates, param: a4, tolerance_percent: 1, by_s: 4}
  - {kind: converges, estimator: body_rates, param: a3, tolerance_percent: 5, by_s: 4}
  - {kind: converges, estimator: body_rates, param: a5, tolerance_percent: 5, by_s: 4}
  - {kind: converges, estimator: body_rates, param: a6, tolerance_percent: 3, by_s: 3.5}
  - {kind: converges, estimator: body_rates, param: a7, tolerance_percent: 1, absolute_floor: 0.03, by_s: 3.5}
  - {kind: converges, estimator: batch_ls_body_rates, param: a2, tolerance_percent: 1, by_s: 3.5}
  - {kind: converges, estimator: batch_ls_body_rates, param: a4, tolerance_percent: 1, by_s: 4}
  - {kind: converges, estimator: batch_ls_body_rates, param: a3, tolerance_percent: 5, by_s: 4}
  - {kind: converges, estimator: batch_ls_body_rates, param: a5, tolerance_percent: 5, by_s: 4}
  # The paper's Euler-angle-rate regressor on the same data: it identifies a3 + 1, a5 − 1 and a7 + 1 (the dropped
  # kinematic terms ≈ ±θ̇ψ̇, ∓φ̇ψ̇, ±φ̇θ̇ have coefficient ≈ 1), so a3 and a5 come out with the wrong sign. a7
  # (truth 0, estimate ≈ 0.9) cannot be written as a `biased` check: that check is relative to |truth|.
  - {kind: biased, estimator: euler_rates, param: a3, min_percent: 50}
  - {kind: biased, estimator: euler_rates, param: a5, min_percent: 50}
  - {kind: biased, estimator: euler_rates, param: a6, min_percent: 4}
  - {kind: biased, estimator: euler_rates, param: a2, min_percent: 1}
  - {kind: biased, estimator: batch_ls_euler_rates, param: a3, min_percent: 50}
  - {kind: biased, estimator: batch_ls_euler_rates, param: a5, min_percent: 50}
  - {kind: biased, estimator: batch_ls_euler_rates, param: a2, min_percent: 1}
