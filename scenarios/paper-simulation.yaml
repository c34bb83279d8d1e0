# yaml-language-server: $schema=../docs/scenario.schema.json
name: paper-simulation
description: >
  The paper's simulation (Zhao et al., section 3): Table 1 vehicle (m 0.25 kg, l 0.25 m, Jx = Jy = 0.033,
  Jz = 0.061 kg·m², g 9.8), filter k = 0.001 s, forgetting ℓ = 1, gain Γ = 10, estimator sampled every 5 ms.
  The paper does not say how it excited the vehicle; here a figure-8 with a vertical component and a yaw
  oscillation. The thrust block {a1} converges in well under the paper's ~3 s; the rotational blocks, whose
  regressors (U2, U3, U4 and the rate products) are small for this heavy-inertia vehicle, converge far slower
  with Γ = 10 — see docs/paper-notes.md.
seed: 1
duration_s: 20
physics:
  rate_hz: 1000
  gravity_m_s2: 9.8
vehicle:
  mass_kg: 0.25
  arm_length_m: 0.25
  inertia_kg_m2: [0.033, 0.033, 0.061]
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
    - kind: lissajous
      centre_world_m: [0.0, 0.0, 1.0]
      amplitudes_m: [1.0, 0.5, 0.3]
      frequencies_hz: [0.25, 0.5, 0.4]
      ramp_s: 0.5
      yaw:
        kind: oscillation
        amplitude_rad: 0.3
        period_s: 6.0
estimators:
  - name: adaptive
    law: {kind: adaptive, gain: 10, forgetting_per_s: 1}
    rate_hz: 200
    filter_time_constant_s: 0.001
    inputs: applied
expect:
  - kind: no_crash
  - {kind: converges, estimator: adaptive, param: a1, tolerance_percent: 5, by_s: 3}
  - {kind: excitation, estimator: adaptive, block: a1, excited: true}
