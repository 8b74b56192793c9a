# Paper Section 6.2 on the Panda arm in MuJoCo: a 10 degree inclined plane, 5 N for 10 s at 30 mm/s.
#
# The contact, the sensor chain and the controllers' parameter sets are those of paper-6.1-flat (see
# its header for the reasons); here the robot is the simulated arm instead of a 1-D position loop:
# - The force controller's command x_c = x_r + dx*n goes through damped-least-squares differential
#   IK to joint targets, tracked by a joint PD with gravity compensation at 2 kHz (two physics steps
#   per 1 ms control sample).
# - The contact is a penalty spring-damper along the plate's normal (300 N/m, 5 N s/m) at the
#   Ø50 mm disc's centre, plus a grinding friction of 0.3 times the normal force against the feed.
# - The F/T sensor between flange and tool feels the 8.542 N tool and the paper's zero drift
#   (Table 2); the controller sees the reading compensated by a GravityCompensator identified from
#   10 static wrist poses of the simulated arm. The sensor chain low-passes at 20 Hz (not 100 Hz as
#   in paper-6.1-flat): at 100 Hz the tool's inertial force at the wrist's ~200 Hz joint-loop
#   resonance reaches the controller and closes an unstable loop (try --set sensor.cutoff_hz=100).
# - The plane descends 10 degrees along x from 0.2 m above the base at x = 0.4 m; the tool follows its normal.
# The stability check before a run judges the nominal 1-D loop (plant.robot: ideal) on this contact.
name: panda-6.2-slope
description: >-
  Section 6.2 on the Panda arm (MuJoCo): 5 N for 10 s on a 10 degree inclined plane fed at 30 mm/s;
  the paper's CIC, AVIC and DPAVIC sets, differential IK and joint PD, penalty contact with friction,
  the tool's weight and the sensor's drift compensated.
duration: 10.0
sample_time: 0.001
seed: 62
force:
  desired: 5.0
plant:
  model: panda
  gap: 0.002
  panda:
    path_start: [0.4, 0.0, 0.2]
    friction_ratio: 0.3
    physics_substeps: 2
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
  dpavic_tuned:                # the set above with kp 0.8 and r 10, adapting from contact: tuned by hand on the arm
    law: dpavic
    m: 1.0
    b: 5.0
    k: 0.0
    sigma: 0.005
    kp: 0.8
    kd: 0.05
    ki: 0.001
    r: 10.0
    h: 0.01
    adapt_from_contact: true
    contact_threshold: 0.1
