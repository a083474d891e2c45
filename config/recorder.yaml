# Recorder (fuzzy_apf_nav/nodes/recorder.py): topics default to the whole graph; `output` (the
# bag folder) is given per run. Bag options as `ros2 bag record` has them.
recorder:
  ros__parameters:
    topics_regex: ''          # e.g. '.*' records every topic of the graph instead of `topics`
    compression: none         # none or zstd (MCAP chunk compression)
    max_bag_size: 0           # bytes per MCAP file before a new one starts; 0 never splits
    max_bag_duration: 0.0     # seconds per MCAP file before a new one starts; 0 never splits
    queue_depth: 1000
