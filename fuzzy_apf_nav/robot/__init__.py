"""The robot's description: body, motors and range sensors.

Read by the simulator and by the nodes alike, with the navigation's view of them
(``RobotGeometry``).
"""
