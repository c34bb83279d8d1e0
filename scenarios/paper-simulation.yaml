# yaml-language-server: $schema=../docs/scenario.schema.json
name: paper-simulation
description: >
  The paper's simulation (Zhao et al., section 3): Table 1 vehicle (m 0.25 kg, l 0.25 m, Jx = Jy = 0.033, Jz = 0.061
  kg·m², g 9.8), filter k = 0.001 s, forgetting ℓ = 1, gain Γ = 10, estimator sampled every 5 ms, ideal sensors,
  applied inputs. The paper does not say how it excited the vehicle; here a figure-8 (x 0.35 Hz, y 0.70 Hz) with a
  vertical component and a ±0.3 rad, 8 s yaw oscillation, ramped in over 3 s (a 0.5 s ramp saturates the rotors at
  the start), tracked to 3.5 mm RMS. With Γ = 10 only part of the paper's ~3 s claim holds on this vehicle: a1 is
  within 5 % after 0.35 s (1 % after 0.44 s); a2 and a4 reach 5 % after 2.3 s and 4.2 s (1 % after 4.4 s and 7.0 s);
  a5 reaches 5 % after 5.8 s; a3 is still 13 % off at 20 s; a6 and a7 are not identified (a6 = 1.14 of 16.39: the
  yaw block's λmin stays ≈4e-4, so Γλmin ≈ 0.004 /s). The yaw torque saturates for 9 of the 20 s: rotor drag gives
  at most 0.039 N·m, less than holding the heading under combined roll and pitch needs. A diagonal Γ scaled to each
  block's λmin (`adaptive_tuned`) or RLS is the remedy: a2, a4 within 1 % after 1.7 s and 2.4 s (RLS 1.2 s and 0.7
  s), a6 within 5 % after 3.6 s (RLS 2.4 s). a3, the worst-excited parameter, stays 11–17 % off for every law, batch
  LS included: the estimator samples at 200 Hz inputs that the 1 kHz rate loop changes within each sample, and that
  regression error lands on the small q·r column (at a 1 kHz estimator rate batch LS gets a3 to 0.04 %). See
  docs/scenarios.md and docs/paper-notes.md §8.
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
    # A 1:2 Lissajous (figure-8) with a vertical component: peak tilt ≈ 25°, peak speed 2 m/s. The roll and pitch
    # inputs scale with amplitude × frequency⁴, so the y axis at twice the x frequency balances the two blocks.
    - kind: lissajous
      centre_world_m: [0.0, 0.0, 1.0]
      amplitudes_m: [0.8, 0.2, 0.2]
      frequencies_hz: [0.35, 0.7, 0.25]
      ramp_s: 3.0
      yaw:
        kind: oscillation
        amplitude_rad: 0.3
        period_s: 8.0
estimators:
  # The paper's law and gains.
  - name: adaptive
    law: {kind: adaptive, gain: 10, forgetting_per_s: 1}
    rate_hz: 200
    filter_time_constant_s: 0.001
    inputs: applied
  # The remedy: Γ per parameter, scaled so that γ·λ is a few per second in every block (λ of the U2/U3 directions
  # ≈ 0.05–0.1, of the q·r/p·r directions ≈ 0.01–0.02, of the yaw block ≈ 5e-4).
  - name: adaptive_tuned
    law: {kind: adaptive, gain: [10, 100, 1000, 100, 1000, 5000, 5000], forgetting_per_s: 1}
    rate_hz: 200
    filter_time_constant_s: 0.001
    inputs: applied
  # Recursive least squares (forgetting 0.999 per 5 ms sample, i.e. a 5 s memory) on the same data.
  - name: rls
    law: {kind: rls}
    rate_hz: 200
    filter_time_constant_s: 0.001
    inputs: applied
expect:
  - kind: no_crash
  # The paper's law: what Γ = 10 reaches on this flight.
  - {kind: converges, estimator: adaptive, param: a1, tolerance_percent: 1, by_s: 1}
  - {kind: converges, estimator: adaptive, param: a2, tolerance_percent: 5, by_s: 3.5}
  - {kind: converges, estimator: adaptive, param: a4, tolerance_percent: 5, by_s: 6}
  - {kind: converges, estimator: adaptive, param: a2, tolerance_percent: 1, by_s: 7}
  - {kind: converges, estimator: adaptive, param: a4, tolerance_percent: 1, by_s: 9.5}
  - {kind: converges, estimator: adaptive, param: a5, tolerance_percent: 5, by_s: 8}
  - {kind: biased, estimator: adaptive, param: a3, min_percent: 4}
  - {kind: biased, estimator: adaptive, param: a6, min_percent: 60}
  - {kind: excitation, estimator: adaptive, block: a1, excited: true}
  - {kind: excitation, estimator: adaptive, block: a2_a3, excited: true}
  - {kind: excitation, estimator: adaptive, block: a4_a5, excited: true}
  - {kind: excitation, estimator: adaptive, block: a6_a7, excited: false}
  # The remedies.
  - {kind: converges, estimator: adaptive_tuned, param: a2, tolerance_percent: 1, by_s: 2.5}
  - {kind: converges, estimator: adaptive_tuned, param: a4, tolerance_percent: 1, by_s: 3.5}
  - {kind: converges, estimator: adaptive_tuned, param: a6, tolerance_percent: 5, by_s: 5}
  - {kind: converges, estimator: adaptive_tuned, param: a7, tolerance_percent: 5, by_s: 5}
  - {kind: converges, estimator: rls, param: a2, tolerance_percent: 1, by_s: 2}
  - {kind: converges, estimator: rls, param: a4, tolerance_percent: 1, by_s: 1.5}
  - {kind: converges, estimator: rls, param: a5, tolerance_percent: 5, by_s: 5}
  - {kind: converges, estimator: rls, param: a6, tolerance_percent: 5, by_s: 3.5}
  - {kind: biased, estimator: rls, param: a3, min_percent: 4}
