"""Running the graph and the loop.

The node table, the Python launcher, the in-process closed loop, ROS domains, ``--set``
overrides and the ``world`` verb.
"""
