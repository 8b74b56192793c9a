# Paper Section 6.3: constant-force control on a large-curvature surface (experiment, Figure 15).
#
# The plant and sensor are those of paper-6.1-flat (see its header for the reasons). The surface:
# a convex circular arc of radius 0.25 m with its apex in the middle of the 0.3 m path, fed at
# 30 mm/s. Along the pressing axis the surface first approaches the tool at up to 22.5 mm/s, stops
# at the apex and then recedes; its acceleration along the axis is v^2 R^2/(R^2 - u^2)^(3/2) at a
# distance u from the apex: 3.6 mm/s^2 at the apex, 7.0 mm/s^2 at the path's ends. The 1-D plant
# keeps the pressing axis vertical; the arm issue tilts it along the normal (up to 37 deg here).
# The contact transition and AVIC on f_r, as in paper-6.1-flat. On this plant they bring AVIC to
# 15.36 % (paper 7.25 %) and DPAVIC to 9.96 % (paper 1.51 %); CIC's 47.23 % (paper 10.26 %) is the
# plant's: the surface rises toward the arriving tool at up to 22.5 mm/s. No plant shared with 6.1
# and 6.2 that reproduces all three of this section's overshoots has been found yet (issue 12).
name: paper-6.3-curvature
description: >-
  Section 6.3, large curvature: 5 N for 10 s over a convex arc of radius 0.25 m fed at 30 mm/s; the paper's CIC, AVIC and DPAVIC sets.
duration: 10.0
sample_time: 0.001
seed: 63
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
      profile: arc
      radius: 0.25
      center: 0.15
      convex: true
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
    paper: {overshoot_pct: 10.26, error_N: 0.336}
  avic:
    m: 1.0
    b: 8.0
    k: 0.0
    sigma: 0.003
    ntd: true                  # on f_r (Eq. 17)
    r: 100.0                   # with DPAVIC's NTD
    h: 0.01                    # (the same r and h)
    adapt_from_contact: true   # the contact transition
    contact_threshold: 0.1
    paper: {overshoot_pct: 7.25, error_N: 0.252}
  dpavic:
    m: 1.0
    b: 5.0
    k: 0.0
    sigma: 0.01
    kp: 0.2
    kd: 0.05
    ki: 0.001
    r: 100.0
    h: 0.01
    adapt_from_contact: true   # the contact transition
    contact_threshold: 0.1
    paper: {overshoot_pct: 1.51, error_N: 0.2}  # "within +-0.2 N"
