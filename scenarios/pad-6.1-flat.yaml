# Section 6.1's flat surface on the tool-pad plant (plant.model: pad, pad_plant.hpp).
#
# paper-6.1-flat fits one Kelvin-Voigt contact of 298.15 N/m and 3.454 N*s/m, which it reads as a
# compliant backing pad (17 mm of compression at 5 N). Here that contact is what such a cell is: a
# pad of 299.04 N/m and 3.454 N*s/m with a 20 g face, pressed onto a plate of 1e5 N/m and
# 50 N*s/m, so the two in series are 298.15 N/m again; the sensor, between the tool and the pad,
# reads the force in the pad, the metrics the force on the plate. The platform (the 196.46 Hz
# position loop behind one sample of delay, the realistic sensor) and the three controllers are
# paper-6.1-flat's. The pad's face rings at about 356 Hz (damping ratio about 0.6), far above the
# loop, so the runs come close to paper-6.1-flat's; `grindforce stability` analyses the loop at the
# series stiffness and damping (the face's mass left out). The paper's figures are not repeated:
# this is not the plant the paper measured.
name: pad-6.1-flat
description: >-
  Section 6.1's flat-surface run with its compliant contact split into what it likely was: a
  compliant tool pad (299 N/m, a 20 g face) pressed onto a stiff plate (1e5 N/m), the sensor
  reading the force in the pad; the platform and the three controllers are paper-6.1-flat's.
duration: 10.0
sample_time: 0.001
seed: 61
force:
  desired: 5.0
plant:
  model: pad
  gap: 0.002371
  pad:
    stiffness: 299.04        # in series with the plate: 298.15 N/m, paper-6.1-flat's contact
    damping: 3.454
    mass: 0.02
    substeps: 20
  robot:
    model: second_order
    natural_frequency_hz: 196.46
    damping_ratio: 0.524
    delay_samples: 1
  environment:
    stiffness: 1.0e5         # the plate under the pad
    damping: 50.0
    surface:
      profile: flat
      feed_speed: 0.03
sensor:
  model: realistic
  noise_std: 0.03
  bias: 0.0
  bits: 16
  range: 200.0
  cutoff_hz: 90.2
  delay_samples: 1
metrics:
  band: 0.2
  steady_after: 3.0
controllers:
  cic:
    m: 1.0
    b: 10.0
    k: 0.0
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
