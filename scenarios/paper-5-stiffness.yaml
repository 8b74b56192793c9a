# Paper Section 5: force tracking under a stiffness disturbance (simulation, Figure 10).
# Table 3's plant (see paper-5-curved) on a flat surface. The disturbance of Figure 10a is not given;
# it is taken here as the workpiece stiffness varying by +-1000 N/m (half its nominal 2000 N/m) at
# 0.5 Hz from t = 3 s, as a part of varying wall thickness would under the tool.
name: paper-5-stiffness
description: >-
  Section 5, stiffness disturbance: 5 N for 10 s on a flat 2000 N/m spring whose stiffness varies by +-1000 N/m at 0.5 Hz from 3 s.
duration: 10.0
sample_time: 0.001
seed: 5
force:
  desired: 5.0
plant:
  gap: 0.001
  robot:
    model: ideal
  environment:
    stiffness: 2000.0
    damping: 0.0
    surface:
      profile: flat
    disturbance:
      kind: sinusoid
      start: 3.0
      amplitude: 1000.0
      frequency_hz: 0.5
sensor:
  model: ideal
metrics:
  band: 0.2
  steady_after: 2.0
controllers:
  cic:
    m: 1.0
    b: 50.0
    k: 0.0
  avic:
    m: 1.0
    b: 50.0
    k: 0.0
    sigma: 0.01
  dpavic:
    m: 1.0
    b: 50.0
    k: 0.0
    sigma: 0.01
    kp: 0.6
    kd: 0.4
    ki: 0.01
    r: 500.0
    h: 0.01
    paper: {error_N: 0.2}  # "stable within the range of +-0.2 N"
