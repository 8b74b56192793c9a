# Paper Section 2: the nonlinear tracking differentiator against a step in the desired force
# (simulation, Figure 4). CIC with m = 1 kg, b = 50 N s/m, k = 50 N/m on a 2000 N/m spring, with and
# without the NTD (r = 500, h = 0.01); the desired force is 3 N for 0-2 s, then 5 N for 2-4 s.
# The plant is the paper's simulation stand-in: an ideal position loop, an ideal sensor, the tool
# starting on the surface. With k = 50 CIC keeps a steady error of k/(k + k_e) = 2.4 % of f_d.
name: paper-2-ntd
description: >-
  Section 2: CIC (k = 50 N/m) with and without the NTD on a 2000 N/m spring, f_d 3 N then 5 N at 2 s.
duration: 4.0
sample_time: 0.001
seed: 2
force:
  desired: 3.0
  step_time: 2.0
  step_value: 5.0
plant:
  gap: 0.0
  robot:
    model: ideal
  environment:
    stiffness: 2000.0
    damping: 0.0
    surface:
      profile: flat
sensor:
  model: ideal
metrics:
  band: 0.2
controllers:
  cic:
    m: 1.0
    b: 50.0
    k: 50.0
    paper: {overshoot_pct: [18.57, 5.0]}
  cic_ntd:
    law: cic
    m: 1.0
    b: 50.0
    k: 50.0
    ntd: true
    r: 500.0
    h: 0.01
    paper: {overshoot_pct: [0.25, 0.2]}
