# Paper Section 6.1: constant-force control on a flat surface (experiment, Figure 13).
#
# The paper does not give its experimental plant, so this one is chosen and stated here; the same
# plant and sensor serve all three controllers and Sections 6.2 and 6.3.
# - Contact stiffness 300 N/m: the tool presses through a soft foam backing pad (about 17 mm of
#   compression at 5 N). It was inferred from one reported figure, CIC's 34.31 % overshoot with
#   m = 1 kg, b = 10 N s/m: with this plant CIC overshoots by about that much, and every other
#   figure is then a prediction. Stiffer contact makes the paper's low-damping CIC and AVIC settings
#   ring or diverge behind a lagging position loop (try --set plant.environment.stiffness=2000).
# - Contact damping 5 N s/m: the foam's losses.
# - Robot: a position loop of 50 Hz natural frequency and damping ratio 0.9 (a stiff
#   joint-position-controlled arm seen along one Cartesian axis) behind one sample of command delay.
# - Sensor: 0.03 N of transducer noise before a 100 Hz analog low-pass (0.017 N after it), 16 bits
#   over +-200 N (as the paper's analog chain), one sample of transport delay (UDP to the PC).
# - Gap: the tool starts 2 mm above the plate and approaches through free space.
# The contact transition (docs/control-law.md, "The contact transition"): the adaptive laws hold
# their adaptation at 0 until the measured force first exceeds 0.1 N (adapt_from_contact; the
# threshold is above the 0.03 N noise, which 0.05 N is not), and AVIC runs on the NTD-smoothed
# reference f_r with DPAVIC's r and h (Eq. 17 writes f_r). With these two readings this plant gives
# all three of the paper's 6.1 overshoots within 7 % (CIC 34.35 %, AVIC 12.81 %, DPAVIC 1.44 %).
# The spec's default reading, the adaptation from t = 0 and AVIC on f_d, is one override away
# (--set controllers.avic.adapt_from_contact=false --set controllers.avic.ntd=false
#  --set controllers.dpavic.adapt_from_contact=false): AVIC then overshoots 64.8 %, more than CIC,
# because every N*s the approach misses is repaid as overshoot.
name: paper-6.1-flat
description: >-
  Section 6.1, flat surface: 5 N for 10 s while feeding 0.3 m along x; the paper's CIC, AVIC and
  DPAVIC parameter sets on a compliant contact behind a 50 Hz position loop.
duration: 10.0
sample_time: 0.001
seed: 61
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
      profile: flat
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
    b: 10.0
    k: 0.0
    paper: {overshoot_pct: 34.31, error_N: 0.409}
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
    paper: {overshoot_pct: 13.54, error_N: 0.25}
  dpavic:
    m: 1.0
    b: 5.0
    k: 0.0
    sigma: 0.003
    kp: 0.4
    kd: 0.1
    ki: 0.001
    r: 100.0
    h: 0.01
    adapt_from_contact: true   # the contact transition
    contact_threshold: 0.1
    paper: {overshoot_pct: 1.35, error_N: 0.2}  # "within +-0.2 N"
