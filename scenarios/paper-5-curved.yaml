# Paper Section 5: force tracking on a curved surface (simulation, Figure 9).
# Table 3's plant: a 2000 N/m spring, m = 1 kg, b = 50 N s/m, k = 0, ts = 1 ms, and an ideal position
# loop with an ideal sensor (the simplest stand-in for the paper's Simulink Panda model).
# The surface shape of Figure 9a is not given; it is taken here as a sinusoid of 5 mm amplitude and
# 0.2 m wavelength fed at 30 mm/s, so the surface moves along the pressing axis at up to 4.7 mm/s.
# The tool starts 1 mm above the surface. The paper gives parameters only for DPAVIC; CIC and AVIC use
# the same impedance, and AVIC the same update rate sigma = 0.01 (stable: sigma < ts*b/m = 0.05).
# Reproduction: CIC overshoots 9.83 % (paper 52.34 %) and DPAVIC 0.66 % (paper 8.3 %).
# A grid over the gap (1-8 mm), the contact damping (0-20 N s/m) and DPAVIC's contact gate found
# no plant of this family near the paper's: CIC's overshoot rises with the gap only to 14.2 % (8 mm),
# and any contact damping makes DPAVIC's kd = 0.4 s act on the damping force's derivative (240 % and
# more at 5 N s/m). The paper's figure likely comes from its Simulink Panda model, whose lag and
# delay this ideal stand-in leaves out; the plant above is kept as the paper's Table 3 states it.
name: paper-5-curved
description: >-
  Section 5, curved surface: 5 N for 10 s over a 5 mm, 0.2 m sinusoid at 30 mm/s on a 2000 N/m spring.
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
      profile: sinusoid
      amplitude: 0.005
      wavelength: 0.2
      feed_speed: 0.03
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
    paper: {overshoot_pct: 52.34}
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
    paper: {overshoot_pct: 8.3, error_N: 0.2}  # "within +-0.2 N"
