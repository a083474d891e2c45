# PID wheel control defaults (fuzzy_apf_nav/nodes/pid_controller.py): eq. 13, hand-set gains.
# The launcher layers config/pid_gains.yaml (written by `fuzzy-apf-nav tune-pid`) over this file
# when it exists; see docs/pid_tuning.md.
pid_controller:
  ros__parameters:
    control_period: 0.05
    cmd_vel_stamped: false       # true: take cmd_vel as TwistStamped
    input_timeout: 0.5          # cmd_vel older than this (simulated s) brakes the wheels
    # The robot's description (fuzzy_apf_nav/ros/robot_parameters.py): the simulator's
    # names and defaults.
    robot.wheel_radius: 0.05
    robot.wheel_separation: 0.3
    motor.gain: 2.0             # rad/s per V, the voltage feed-forward's model
    motor.max_voltage: 12.0     # V, the wheel voltage limit
