# grindforce run / sim-server on this machine: paper-6.1-flat with DPAVIC over loopback UDP.
# (configs/cell.yaml: the same with the law in the config's `control:` section, as a real cell.)
# (configs/panda-loopback.yaml: the Panda arm behind the sim-server, full poses, weight compensation.)
# `run` binds the two `local` endpoints; `sim-server` plays the sensor and the robot on the two
# `remote` ones (see docs/runtime.md). Everything binds to loopback unless an address is named.
scenario: paper-6.1-flat
controller: dpavic
duration: 10.0
output: out/run
startup_timeout: 5.0
sensor:
  protocol: grindforce          # grindforce (wrench stream) | ati-rdt (ATI Net F/T RDT, port 49152 on a real sensor)
  local: 127.0.0.1:49200        # where `run` receives the wrench
  remote: 127.0.0.1:49201       # the sensor; the socket is connected to it (the kernel drops anything else)
  counts_per_force: 1000000     # ati-rdt: the sensor's counts per N
  counts_per_torque: 1000000    # ati-rdt: counts per N*m
  pressing_sign: -1             # pressing force = pressing_sign * Fz in the sensor's frame
  tare_ms: 0                    # the mean force at x_start over this long: the bias removed [ms]; 0 off
robot:
  protocol: grindforce          # grindforce (position commands, state back) | kuka-rsi (RSI XML, the robot sends first)
  command: axis                 # axis (position along the force axis) | pose (the full TCP pose; arm scenarios)
  local: 127.0.0.1:49202        # where `run` receives the robot's state
  remote: 127.0.0.1:49203       # the robot (kuka-rsi: its address; a KR C4 sends from a port of its own)
  rsi_axis: [0, 0, -1]          # kuka-rsi: the pressing direction in RKorr's frame
  rsi_source_port: 0            # kuka-rsi: the robot's source port; 0 = any port of the remote's address
  rsi_sen_type: ImFree          # kuka-rsi: the answer's <Sen Type>, the SENTYPE of the robot's RSI config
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
