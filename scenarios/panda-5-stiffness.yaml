# Paper Section 5 (stiffness disturbance, Figure 10) on the Panda arm in MuJoCo: 5 N for 10 s.
#
# The sensor chain and the arm side are those of panda-6.1-flat (see its header): differential IK and a
# joint PD with gravity compensation at 2 kHz, penalty contact at the disc centre with a grinding friction,
# the 8.542 N tool and Table 2's drift compensated by a GravityCompensator identified on the arm, a 20 Hz
# sensor low-pass (the wrist's ~200 Hz joint-loop resonance must not reach the controller).
# - Table 3's contact and parameter sets (paper-5-stiffness): a 2000 N/m spring varying by +-1000 N/m at
#   0.5 Hz from t = 3 s, as a part of varying wall thickness would under the tool.
#   The same +1000 N/m met at a place, a patch of the path, is panda-5-patch.
# - DPAVIC stays at 0.29 N, outside +-0.2 N: the error peaks where the stiffness is lowest and at the
#   disturbance's onset at 3 s (it starts at its steepest slope); sigma = 0.02 halves the periodic error
#   but leaves the onset at 0.23 N (see README, the Panda section).
# - The plate is flat, 0.2 m above the base; the tool feeds 0.3 m along x from x = 0.4 m, as in panda-6.1-flat.
# - DPAVIC's kd and r differ from Table 3 (0.1 and 100 instead of 0.4 and 500): with Table 3's kd = 0.4
#   the derivative of the force error, taken through the 20 Hz sensor and the arm's position lag, drives
#   the joints into torque saturation (try --set controllers.dpavic.kd=0.4 --set controllers.dpavic.r=500).
# The stability check before a run judges the nominal 1-D loop (plant.robot: ideal) on this contact.
# dpavic_autotuned is what `grindforce tune panda-5-stiffness --controller dpavic_tuned
# --stiffness-range 2000:2000 --evaluations 900 --seed 1` found on the nominal contact (74 s, idle):
# 0.00 % overshoot at contact (dpavic_tuned 0.77 %), within +-0.2 N after settling (max 0.184 N,
# RMS 0.079 N; dpavic_tuned 0.251 N), and the disturbance's own peak, 3.68 % at its onset, inside the
# band. The overshoot is the contact's: the metrics take it before the disturbance starts and report
# the disturbance's peak apart (docs/control-law.md, "Metrics"). Like dpavic_tuned, it is tuned for
# this contact only: at 3 k_e (6000 +- 3000 N/m) both fail on the arm (the verdict's 1-D loop, an ideal
# robot, is stable up to 16753 N/m; the arm's joint loops are not).
name: panda-5-stiffness
description: >-
  Section 5, stiffness disturbance, on the Panda arm (MuJoCo): 5 N for 10 s on a flat 2000 N/m plate whose
  stiffness varies by +-1000 N/m at 0.5 Hz from 3 s, fed at 30 mm/s; Table 3's parameter sets.
duration: 10.0
sample_time: 0.001
seed: 5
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
    stiffness: 2000.0
    damping: 0.0
    surface:
      profile: flat
      feed_speed: 0.03
    disturbance:
      kind: sinusoid
      start: 3.0
      amplitude: 1000.0
      frequency_hz: 0.5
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
    paper: {error_N: 0.2}  # "stable within the range of +-0.2 N"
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
  dpavic_autotuned:            # `grindforce tune panda-5-stiffness --controller dpavic_tuned --stiffness-range 2000:2000` (see the header)
    law: dpavic
    m: 10.390983649806694
    b: 10.825837330550726
    k: 0.0
    sigma: 0.00039422592481520581
    kp: 0.22210975391393128
    kd: 0.62136142629769631
    ki: 0.025149012909831802
    r: 14.90875860024313
    h: 0.041364478279184345
    adapt_from_contact: true
    contact_threshold: 0.5412194124793307
