"""Fixtures shared by the test modules: ROS domain isolation and managed node processes."""

from ros_helpers import ros_domain, ros_processes  # noqa: F401
