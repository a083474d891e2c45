# Simulator defaults (sim_world/simulator_node.py; table with ranges in docs/parameters.md).
# Units SI.
simulator:
  ros__parameters:
    lockstep: true             # advance only on the wheel command of the current tick
    real_time_factor: 1.0      # real-time mode only: simulated s per wall s
    control_period: 0.05       # s between ticks (20 Hz)
    physics_dt: 0.005          # s, fixed integration step (10 per tick)
    step_timeout: 2.0          # lockstep: wall s before the tick is published again (reported)
    marker_every: 2            # /markers on every k-th tick (0: never)
    command_timeout: 0.5        # real time: a command stamped longer ago (simulated s) is 0 V
    start_paused: false
    noise_seed: 0              # seed of the motor and sensor noise
    robot.radius: 0.2
    robot.wheel_radius: 0.05
    robot.wheel_separation: 0.3
    robot.max_speed: 1.0
    motor.gain: 2.0            # rad/s per V
    motor.time_constant: 0.1   # s
    motor.max_voltage: 12.0    # V, saturation
    motor.voltage_noise: 0.0   # V std per physics step, 0 = noiseless
    sensors.front.mount_angle: 0.0
    sensors.left.mount_angle: 1.0471975511965976    # +pi/3
    sensors.right.mount_angle: -1.0471975511965976  # -pi/3
    # Laser scan (sensor_msgs/LaserScan on /scan), off by default; rays at -pi + k 2pi/rays
    # for a full circle, else evenly over fov, both ends included (fuzzy_apf_nav/robot/scan.py).
    sensors.scan.enabled: false
    sensors.scan.mount_x: 0.0        # m, scan frame in base_link
    sensors.scan.mount_y: 0.0
    sensors.scan.mount_angle: 0.0    # rad
    sensors.scan.fov: 6.283185307179586   # rad, 2 pi: a full circle
    sensors.scan.rays: 360
    sensors.scan.min_range: 0.05     # m, closer reads -inf
    sensors.scan.max_range: 3.5      # m, nothing within reads +inf
    sensors.scan.noise: 0.0          # m std on a finite return
    sensors.scan.publish_every: 1    # publish on every k-th tick
    sensors.scan.frame_id: scan
