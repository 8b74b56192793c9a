# Paper Section 2: the nonlinear tracking differentiator against a step in the desired force
# (simulation, Figure 4). CIC with m = 1 kg, b = 50 N s/m, k = 50 N/m on a 2000 N/m spring, with and
# without the NTD (r = 500, h = 0.01); the desired force is 3 N for 0-2 s, then 5 N for 2-4 s.
# The plant is the paper's simulation stand-in: an ideal position loop, an ideal sensor, the tool
# starting on the surface. With k = 50 CIC keeps a steady error of k/(k + k_e) = 2.4 % of f_d.
# Reproduction: on this plant, with overshoot relative to the step (the spec's and the
# report's definition), CIC gives 9.28 % and 5.63 % (paper 18.57 and 5.0) and CIC with the NTD
# 0.57 % and 0.00 % (paper 0.25 and 0.2). Relative to each step's final force,
# (peak - f_final)/f_final, the same runs give 12.02, 4.81, 3.08 and 1.79 %. No plant of the family
# searched reproduces all four within 20 % under either definition: tools/fit_section2_plant.cpp
# (contact damping 0-80 N s/m, gap 0-5 mm, a second-order position loop of 5-500 Hz with damping
# ratio 0.2-1.5 and 0-2 samples of delay, NLopt CRS2 then subplex, relative to the final force) ends
# at 13.56, 5.41, 0.28 and 0.16 % (c_e 28.8 N s/m, a 21 Hz loop at the search's lowest damping
# ratio 0.2, 2 samples of delay): the NTD's two figures and CIC's second need about 28 N s/m of
# contact damping, which leaves CIC's first step 27 % short of the paper's. The plant above is kept:
# it is the paper's stated simulation stand-in.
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
