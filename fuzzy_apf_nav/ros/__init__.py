"""The ROS plumbing every node shares.

QoS, parameter declarations, fail-safe guards, message conversions, markers, TF and MCAP
bags.
"""
