# A cell's config: `run` takes the law, the desired force and the start position from `control:`
# and reads no scenario, as on a real cell (docs/runtime.md, "The config"). `scenario` here is only
# for `sim-server`, which simulates paper-6.1-flat's plant behind the same ports for a try on
# loopback: `grindforce sim-server configs/cell.yaml & grindforce run configs/cell.yaml`.
# `run` binds the two `local` endpoints; `sim-server` plays the sensor and the robot on the two
# `remote` ones (see docs/runtime.md). Everything binds to loopback unless an address is named.
scenario: paper-6.1-flat         # sim-server only
control:
  law: dpavic            # cic | avic | dpavic | admittance
  sample_time: 0.001     # the loop's period [s]
  m: 1.0                 # target mass [kg]
  b: 5.0                 # target damping [N*s/m]
  sigma: 0.003           # damping update rate [-]
  kp: 0.4                # PD drive and PID update gains
  kd: 0.1
  ki: 0.001
  r: 100.0               # NTD acceleration bound [N/s^2]
  h: 0.01                # NTD filter factor [s]
  adapt_from_contact: true  # the contact transition: adapt only once the force exceeds the threshold
  contact_threshold: 0.1    # [N]; above the sensor's noise
  force_limit: 50.0      # the sensor's range: a larger reading is a fault [N]
  x_start: -0.002371     # start position along the force axis, 0 on the surface [m]
  force: {desired: 5.0}  # [N]; optionally step_time [s] and step_value [N]
duration: 10.0
output: out/cell
startup_timeout: 5.0
sensor:
  protocol: grindforce          # grindforce (wrench stream) | ati-rdt (ATI Net F/T RDT, port 49152 on a real sensor)
  local: 127.0.0.1:49200        # where `run` receives the wrench
  remote: 127.0.0.1:49201       # the sensor; datagrams from anywhere else are dropped and counted
  counts_per_force: 1000000     # ati-rdt: the sensor's counts per N
  counts_per_torque: 1000000    # ati-rdt: counts per N*m
  pressing_sign: -1             # pressing force = pressing_sign * Fz in the sensor's frame
  tare_ms: 200                  # the mean force at x_start over this long: the bias removed [ms]; 0 off
robot:
  protocol: grindforce          # grindforce (position commands, state back) | kuka-rsi (RSI XML, the robot sends first)
  command: axis                 # axis (position along the force axis) | pose (the full TCP pose; arm scenarios)
  local: 127.0.0.1:49202        # where `run` receives the robot's state
  remote: 127.0.0.1:49203       # the robot
  rsi_axis: [0, 0, -1]          # kuka-rsi: the pressing direction in RKorr's frame
gravity:
  calibration: ""               # a `grindforce calibrate` YAML: remove the tool's weight and drift; "" = none
realtime:
  enabled: true     # try SCHED_FIFO and mlockall; warn and go on when not permitted
  require: false    # true: refuse to run without them
  priority: 80
  spin_us: 250      # sleep to 250 us before each deadline, then spin (cut the period's p99 here: docs/runtime.md)
  cpu: 1            # pin the loop's thread to CPU 1 (-1: not pinned); with the spin it steadied p99 under load
  writer_cpu: 0     # and the trace writer's thread to CPU 0
sim_server:
  idle_timeout: 1.0     # stop this long after the last command [s]
  max_duration: 600.0
  rsi_cycle_ms: 4       # kuka-rsi: the robot's cycle [ms]
  rsi_timeout_count: 10 # kuka-rsi: late answers in a row that stop the robot
  calibration_out: ""   # arm scenarios: write the sensor calibration run on the arm here
safety:
  force_limit: 50.0             # |f_m| above this retracts [N]; at most 200
  sensor_timeout_ms: 20.0       # silence longer than this latches sensor_timeout, holding
  hold_ms: 50.0                 # then retracts after this long
  robot_timeout_ms: 100.0       # no robot state for longer latches robot_timeout, holding
  max_sequence_gap: 10          # more wrench records lost at once latches sequence_gap, holding
  displacement_limit: 0.03      # |dx| [m]; paper-6.1-flat needs 0.019
  displacement_rate_limit: 0.1  # |d dx/dt| [m/s]
  command_rate_limit: 0.1       # command speed [m/s]
  retract_distance: 0.01        # [m]
  retract_speed: 0.02           # [m/s]
  contact_force: 0.5            # force that counts as contact [N]
  contact_loss_cycles: 50       # cycles below it after contact, while f_d is above it: a contact loss (reported)
  deadline_miss_budget: 50      # missed deadlines tolerated in a burst; a sustained miss rate above 10 % faults
  start_tolerance: 0.0005       # how far past the surface (x > 0) x_start may lie [m]
  start_move_limit: 0.02        # the robot's first report may be this far from x_start; the start-up moves it there [m]
identify:                       # `grindforce identify configs/cell.yaml`: the experiment's bounds (docs/identify.md)
  travel_limit: 0.025           # no command farther than this from x_start, either way [m]
  amplitude: 0.0005             # free-space PRBS step and largest excitation in contact [m]
  approach_speed: 0.005         # the guarded approach and the press [m/s]
  contact_force: 1.0            # the press in contact [N]
  force_limit: 0.0              # the supervisor's force limit while it runs [N]; 0: 3 f_d
  rest_time: 0.5                # the sensor at rest [s]
  free_time: 2.0                # free-space excitation [s]
  contact_time: 3.0             # excitation in contact [s]
