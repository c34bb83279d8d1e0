# yaml-language-server: $schema=../docs/scenario.schema.json
name: payload-pickup
description: >
  Hover on datasheet sensors (controller on its sensors) and pick up a 0.05 kg point payload at t = 10 s: the mass
  goes from 0.25 to 0.30 kg, a1 = 1/m from 4.0 to 3.333. The thrust block is excited by gravity alone, so this is
  about memory, not excitation. The paper's law (ℓ = 1 /s: P and Q forget with a 1 s time constant) re-converges to
  5 % ≈1 s after the pick-up and to 1 % in ≈2.4 s; RLS with forgetting 0.999 per 5 ms sample (a 5 s memory) takes
  ≈4.7 s to 5 %; batch LS never forgets and ends 7.5 % off, averaging the two masses. Fed the commanded inputs the
  estimate is 0.5–1 % low (commanded thrust exceeds the thrust made, see hover); fed the applied inputs it is within
  0.4 % before the pick-up. The altitude sags by up to ≈0.19 m after the pick-up until the controller's integrator
  catches up (RMS tracking error 58 mm).
seed: 6
duration_s: 20
initial:
  position_m: [0.0, 0.0, 1.0]
  in_air: true
controller:
  feedback: sensors
sensors:
  preset: datasheet
events:
  - {kind: payload, time_s: 10.0, mass_change_kg: 0.05}
estimators:
  - name: adaptive
    law: {kind: adaptive, gain: 10, forgetting_per_s: 1}
  - name: adaptive_applied
    law: {kind: adaptive, gain: 10, forgetting_per_s: 1}
    inputs: applied
  - name: rls
    law: {kind: rls}
  - name: batch_ls
    law: {kind: batch_ls}
expect:
  - kind: no_crash
  # Right before the pick-up ...
  - {kind: converges, estimator: adaptive, param: a1, tolerance_percent: 2, by_s: 1, until_s: 9.99}
  - {kind: converges, estimator: adaptive_applied, param: a1, tolerance_percent: 1.5, by_s: 1, until_s: 9.99}
  - {kind: converges, estimator: rls, param: a1, tolerance_percent: 3, by_s: 1, until_s: 9.99}
  - {kind: converges, estimator: batch_ls, param: a1, tolerance_percent: 3, by_s: 1, until_s: 9.99}
  # ... and right after it.
  - {kind: converges, estimator: adaptive, param: a1, tolerance_percent: 5, by_s: 11.5}
  - {kind: converges, estimator: adaptive, param: a1, tolerance_percent: 2, by_s: 12.5}
  - {kind: converges, estimator: adaptive_applied, param: a1, tolerance_percent: 1, by_s: 14}
  - {kind: converges, estimator: rls, param: a1, tolerance_percent: 5, by_s: 16.5}
  - {kind: biased, estimator: batch_ls, param: a1, min_percent: 4}
