# grindforce run / sim-server on this machine: paper-6.1-flat with DPAVIC over loopback UDP
scenario: paper-6.1-flat
controller: dpavic
duration: 10.0
output: out/run
startup_timeout: 5.0
network:
  controller: 127.0.0.1:49200   # where `run` binds; `sim-server` sends wrench and state here
  server: 127.0.0.1:49201       # where `sim-server` binds; `run` sends commands here
realtime:
  enabled: true     # try SCHED_FIFO and mlockall; warn and go on when not permitted
  require: false    # true: refuse to run without them
  priority: 80
sim_server:
  idle_timeout: 1.0     # stop this long after the last command [s]
  max_duration: 600.0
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
