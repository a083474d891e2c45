# Recorder (fuzzy_apf_nav/nodes/recorder.py): topics default to the whole graph; `output` (the
# bag folder) is given per run, empty a rosbag2_<date>-<time> folder in the working directory
# (as `ros2 bag record`). Bag options as `ros2 bag record` has them.
recorder:
  ros__parameters:
    topics_regex: ''          # e.g. '.*' records every topic of the graph instead of `topics`
    compression: none         # none or zstd (MCAP chunk compression)
    max_bag_size: 0           # bytes per MCAP file before a new one starts; 0 never splits
    max_bag_duration: 0.0     # seconds per MCAP file before a new one starts; 0 never splits
    queue_depth: 1000
    tf: auto                  # /tf and /tf_static: auto, synthesize (the recorder) or record
    # The mounts of the synthesized /tf_static, under the simulator's names
    # (fuzzy_apf_nav/ros/robot_parameters.py); a simulator --set of them reaches the recorder.
    robot.radius: 0.2
    sensors.front.mount_angle: 0.0
    sensors.left.mount_angle: 1.0471975511965976    # +pi/3
    sensors.right.mount_angle: -1.0471975511965976  # -pi/3
    # The laser scan's frame, added to /tf_static when the scan is enabled.
    sensors.scan.enabled: false
    sensors.scan.mount_x: 0.0
    sensors.scan.mount_y: 0.0
    sensors.scan.mount_angle: 0.0
    sensors.scan.frame_id: scan
