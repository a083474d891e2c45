"""ROS-free simulator of ``fuzzy_apf_nav``: worlds, robot dynamics, range sensors, the loop.

``simulator_node`` wraps ``simulation.Simulation`` for the ROS graph; every other module here
is plain Python and numpy.
"""
