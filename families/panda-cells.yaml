# The arm's cell class: the Panda in MuJoCo (panda-6.1-flat: 5 N for 10 s on a flat plate, the tool's
# weight and the sensor's drift compensated) with the contact and the sensor drawn per cell: a contact
# of 150-3000 N/m with 1-30 N*s/m of damping, the tool 0.5-5 mm above the plate, a sensor low-pass of
# 10-60 Hz behind 0-2 samples of delay. The arm's own joint loop is not drawn (the MuJoCo model's).
name: panda-cells
description: >-
  The Panda arm's cell class: contact 150-3000 N/m and 1-30 N*s/m, gap 0.5-5 mm, sensor cutoff 10-60 Hz
  with 0-2 samples of delay.
base: panda-6.1-flat
controllers:
  admittance:
    m: 1.0
    b: 10.0
    k: 0.0
    feedforward_compliance: 0.0033333
    r: 100.0
    h: 0.01
parameters:
  plant.environment.stiffness: {distribution: log_uniform, lo: 150.0, hi: 3000.0}
  plant.environment.damping: {distribution: uniform, lo: 1.0, hi: 30.0}
  plant.gap: {distribution: uniform, lo: 0.0005, hi: 0.005}
  sensor.cutoff_hz: {distribution: log_uniform, lo: 10.0, hi: 60.0}
  sensor.delay_samples: {distribution: integer, lo: 0, hi: 2}
