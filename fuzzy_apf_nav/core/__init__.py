"""ROS-free algorithms of fuzzy_apf_nav (no rclpy import anywhere below this package)."""
