# The paper's cell class on the 1-D plant: the Section 6 platform (paper-6.1-flat: 5 N for 10 s on a
# flat plate) with the contact, the position loop and the sensor drawn per cell over what grinding
# cells of this class have: a contact of 150-3000 N/m (a compliant pad to a stiff backing) with
# 0-30 N*s/m of damping, the tool 0.5-10 mm above the plate, a position loop of 30-250 Hz with a
# damping ratio of 0.4-1 behind 0-3 samples of command delay, and a sensor low-pass of 30-300 Hz.
# The paper's own cell (298 N/m, 196 Hz, 0.524, 1 sample, 90 Hz) lies inside. The admittance law,
# which the paper does not have, gets CIC's m and b with its feed-forward at the paper cell's 1/k_e.
name: paper-cells
description: >-
  The paper's cell class (Section 6's 1-D platform): contact 150-3000 N/m and 0-30 N*s/m, gap 0.5-10 mm,
  position loop 30-250 Hz with damping ratio 0.4-1 and 0-3 samples of delay, sensor cutoff 30-300 Hz.
base: paper-6.1-flat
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
  plant.environment.damping: {distribution: uniform, lo: 0.0, hi: 30.0}
  plant.gap: {distribution: uniform, lo: 0.0005, hi: 0.01}
  plant.robot.natural_frequency_hz: {distribution: log_uniform, lo: 30.0, hi: 250.0}
  plant.robot.damping_ratio: {distribution: uniform, lo: 0.4, hi: 1.0}
  plant.robot.delay_samples: {distribution: integer, lo: 0, hi: 3}
  sensor.cutoff_hz: {distribution: log_uniform, lo: 30.0, hi: 300.0}
