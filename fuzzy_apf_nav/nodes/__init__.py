"""The rclpy nodes of the navigation graph; they hold no algorithm.

Planner, fuzzy controller, PID controller, recorder and live view.
"""
