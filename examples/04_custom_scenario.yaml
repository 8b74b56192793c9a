# Example 4's scenario: your own plant and controllers, in the keys of scenarios/*.yaml.
# A polishing pad of 800 N/m behind a 60 Hz position loop, 1 mm away; CIC against DPAVIC and the
# admittance baseline with a feed-forward compliance that assumes the pad's stiffness.
name: my-polishing-cell
description: >-
  A compliant polishing pad (800 N/m, 6 N*s/m) behind a 60 Hz, zeta 0.9 position loop with two
  samples of command delay and a 200 Hz sensor filter; 5 N desired, 1 mm gap.
duration: 4.0
sample_time: 0.001
seed: 1
force: {desired: 5.0}
plant:
  gap: 0.001
  robot: {model: second_order, natural_frequency_hz: 60.0, damping_ratio: 0.9, delay_samples: 2}
  environment: {stiffness: 800.0, damping: 6.0}
sensor: {model: realistic, noise_std: 0.02, bits: 16, range: 100.0, cutoff_hz: 200.0, delay_samples: 1}
metrics: {band: 0.2, steady_after: 2.0}
controllers:
  cic: {m: 1.0, b: 20.0}
  dpavic: {m: 1.0, b: 20.0, sigma: 0.003, kp: 0.4, kd: 0.05, ki: 0.001, r: 100.0, h: 0.01}
  admittance: {m: 1.0, b: 20.0, feedforward_compliance: 0.00125, r: 100.0, h: 0.01}
