# Paper Section 6.3 on the Panda arm in MuJoCo: a convex cylinder of radius 0.25 m, 5 N for 10 s at 30 mm/s.
#
# The sensor chain and the arm side are those of panda-6.1-flat (see its header): differential IK and a
# joint PD with gravity compensation at 2 kHz, penalty contact at the disc centre with a grinding friction,
# the 8.542 N tool and Table 2's drift compensated by a GravityCompensator identified on the arm, a 20 Hz
# sensor low-pass (the wrist's ~200 Hz joint-loop resonance must not reach the controller).
# - The surface is paper-6.3-curvature's: a convex arc of radius 0.25 m with its apex in the middle of
#   the 0.3 m path, so the tool axis turns with the normal from -34 to +34 degrees.
# - The feed runs along +y (feed_heading_deg: 90, the cylinder's axis along x), from (0.5, -0.15, 0.3):
#   the tool then rolls about x, which the wrist does near the ready posture. Fed along +x from
#   (0.4, 0, 0.2) instead (try --set plant.panda.feed_heading_deg=0 --set plant.panda.path_start=[0.4,0,0.2])
#   DPAVIC peaks at 12.8 N (155 % overshoot): tilting the tool's tip 34 degrees away from the base puts
#   joints 4 and 6 at -3.03 and 3.45 rad, next to their limits, and the path's end stretches the arm to
#   0.77 m; there the wrist's joint-loop resonance (~200 Hz) grows until the joint torques saturate
#   (t = 9.5 s). The calibration poses around that start are clipped by joint 6's limit, so the identified
#   weight (8.649 N against 8.542 N) leaves a tilt-dependent error of up to 0.2 N in the compensated force.
# The stability check before a run judges the nominal 1-D loop (plant.robot: ideal) on this contact.
name: panda-6.3-curvature
description: >-
  Section 6.3 on the Panda arm (MuJoCo): 5 N for 10 s over a convex cylinder of radius 0.25 m fed at
  30 mm/s along y, the tool axis turning with the normal by +-34 degrees; the paper's CIC, AVIC and DPAVIC sets.
duration: 10.0
sample_time: 0.001
seed: 63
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
  cutoff_hz: 20.0
  delay_samples: 1
  gravity:
    enabled: true
    compensation: identified
    calibration_poses: 10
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
  dpavic_tuned:                # the set above with kp 0.8 and r 10, adapting from contact: tuned by hand on the arm
    law: dpavic
    m: 1.0
    b: 5.0
    k: 0.0
    sigma: 0.01
    kp: 0.8
    kd: 0.05
    ki: 0.001
    r: 10.0
    h: 0.01
    adapt_from_contact: true
    contact_threshold: 0.1
