# Paper Section 6.2: constant-force control on a slope (experiment, Figure 14).
#
# The plant and sensor are those of paper-6.1-flat (see its header for the reasons). The slope:
# 10 degrees, fed at 30 mm/s, so the surface recedes from the tool along the pressing axis at
# 30 mm/s * tan(10 deg) = 5.3 mm/s and the path, planned flat at the start height, must be
# corrected by the controller. With k = 0, CIC keeps a steady error of b * 5.3 mm/s (0.042 N for
# b = 8); the adaptive laws integrate it away.
# The contact transition and AVIC on f_r, as in paper-6.1-flat. On this plant they bring AVIC to
# 13.71 % (paper 12.45 %) and DPAVIC to 6.83 % (paper 1.02 %; 12.79 % under the spec's default
# reading); CIC's 41.66 % (paper 29.46 %) is the plant's. No plant shared with 6.1 and 6.3 that
# reproduces all three of this section's overshoots has been found yet (issue 12 stays open).
name: paper-6.2-slope
description: >-
  Section 6.2, slope: 5 N for 10 s on a 10 degree slope fed at 30 mm/s; the paper's CIC, AVIC and DPAVIC sets.
duration: 10.0
sample_time: 0.001
seed: 62
force:
  desired: 5.0
plant:
  gap: 0.002
  robot:
    model: second_order
    natural_frequency_hz: 50.0
    damping_ratio: 0.9
    delay_samples: 1
  environment:
    stiffness: 300.0
    damping: 5.0
    surface:
      profile: slope
      angle_deg: 10.0
      feed_speed: 0.03
sensor:
  model: realistic
  noise_std: 0.03
  bias: 0.0
  bits: 16
  range: 200.0
  cutoff_hz: 100.0
  delay_samples: 1
metrics:
  band: 0.2
  steady_after: 3.0
controllers:
  cic:
    m: 1.0
    b: 8.0
    k: 0.0
    paper: {overshoot_pct: 29.46, error_N: 0.331}
  avic:
    m: 1.0
    b: 5.0
    k: 0.0
    sigma: 0.003
    ntd: true                  # on f_r (Eq. 17)
    r: 100.0                   # with DPAVIC's NTD
    h: 0.01                    # (the same r and h)
    adapt_from_contact: true   # the contact transition
    contact_threshold: 0.1
    paper: {overshoot_pct: 12.45, error_N: 0.247}
  dpavic:
    m: 1.0
    b: 5.0
    k: 0.0
    sigma: 0.005
    kp: 0.4
    kd: 0.05
    ki: 0.001
    r: 100.0
    h: 0.01
    adapt_from_contact: true   # the contact transition
    contact_threshold: 0.1
    paper: {overshoot_pct: 1.02, error_N: 0.2}  # "less than 1.02 %", "within +-0.2 N"
