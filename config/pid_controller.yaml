# PID wheel control defaults (fuzzy_apf_nav/nodes/pid_controller.py): eq. 13, hand-set gains.
pid_controller:
  ros__parameters:
    control_period: 0.05
    max_voltage: 12.0
