# Paper Section 5 (curved surface, Figure 9) on the Panda arm in MuJoCo: 5 N for 10 s at 30 mm/s.
#
# The sensor chain and the arm side are those of panda-6.1-flat (see its header): differential IK and a
# joint PD with gravity compensation at 2 kHz, penalty contact at the disc centre with a grinding friction,
# the 8.542 N tool and Table 2's drift compensated by a GravityCompensator identified on the arm, a 20 Hz
# sensor low-pass (the wrist's ~200 Hz joint-loop resonance must not reach the controller).
# - Table 3's contact and parameter sets (paper-5-curved): a 2000 N/m spring without damping, m = 1 kg,
#   b = 50 N s/m. The paper's Figure 9 surface is not given; the 1-D plant's sinusoid has no arm
#   counterpart (the arm's workpieces are planes and convex cylinders), so the curve is a convex
#   cylinder of radius 0.5 m with its apex mid-path: the normal turns by +-17 degrees over the 0.3 m.
# - Fed along +y (feed_heading_deg: 90) from (0.5, -0.15, 0.3), as panda-6.3-curvature and for its reasons.
# - DPAVIC's kd and r differ from Table 3 (0.1 and 100 instead of 0.4 and 500): with Table 3's kd = 0.4
#   the derivative of the force error, taken through the 20 Hz sensor and the arm's position lag, drives
#   the joints into torque saturation (try --set controllers.dpavic.kd=0.4 --set controllers.dpavic.r=500).
# The stability check before a run judges the nominal 1-D loop (plant.robot: ideal) on this contact.
name: panda-5-curved
description: >-
  Section 5, curved surface, on the Panda arm (MuJoCo): 5 N for 10 s over a convex cylinder of radius
  0.5 m on a 2000 N/m spring fed at 30 mm/s; Table 3's parameter sets.
duration: 10.0
sample_time: 0.001
seed: 5
force:
  desired: 5.0
plant:
  model: panda
  gap: 0.002
  panda:
    path_start: [0.5, -0.15, 0.3]
    feed_heading_deg: 90.0
    friction_ratio: 0.3
    physics_substeps: 2
  environment:
    stiffness: 2000.0
    damping: 0.0
    surface:
      profile: arc
      radius: 0.5
      center: 0.15
      convex: true
      feed_speed: 0.03
sensor:
  model: realistic
  noise_std: 0.03
  bias: 0.0
  bits: 16
  range: 200.0
  cutoff_hz: 20.0
  delay_samples: 1
  gravity:
    enabled: true
    compensation: identified
    calibration_poses: 10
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
    kd: 0.1
    ki: 0.01
    r: 100.0
    h: 0.01
    paper: {overshoot_pct: 8.3, error_N: 0.2}  # "within +-0.2 N"
  dpavic_tuned:                # the set above with kp 0.8 and r 10, adapting from contact: tuned by hand on the arm
    law: dpavic
    m: 1.0
    b: 50.0
    k: 0.0
    sigma: 0.01
    kp: 0.8
    kd: 0.1
    ki: 0.01
    r: 10.0
    h: 0.01
    adapt_from_contact: true
    contact_threshold: 0.1
