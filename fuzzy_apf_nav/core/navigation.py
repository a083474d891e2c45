"""One control tick of each part of the navigation graph, in the form its messages carry.

The nodes and the in-process closed loop call exactly these steps, so both produce the same
trajectory. Each step takes and returns the values its topics carry (a yaw recovered from a
quaternion, the setpoint as a velocity vector), so that no rounding differs between the two.

- ``PlannerStep``: odometry and ranges -> desired velocity vector (heading and speed, eq. 1-12).
- ``CollisionAvoidanceStep``: desired velocity, odometry and ranges -> ``cmd_vel`` (section VII).
- ``WheelControlStep``: ``cmd_vel`` and wheel speeds -> wheel voltages (section V, eq. 13).
"""

from dataclasses import dataclass, field
import math

import numpy as np

from fuzzy_apf_nav.core.apf import APFParams, APFPlanner
from fuzzy_apf_nav.core.fuzzy import FuzzyCollisionController, FuzzyParams
from fuzzy_apf_nav.core.kinematics import range_to_point, wheels_to_body, wrap_angle
from fuzzy_apf_nav.core.pid import (DEFAULT_ANGLE_GAINS, DEFAULT_VELOCITY_GAINS,
                                    WheelVelocityController)

SENSOR_NAMES = ('front', 'left', 'right')
#: Mount angles of the three cones in base_link (rad), as the simulator's defaults.
DEFAULT_MOUNTS = {'front': 0.0, 'left': math.pi / 3, 'right': -math.pi / 3}


@dataclass
class RobotGeometry:
    """What the controllers know of the robot's body and sensors."""

    radius: float = 0.2
    wheel_radius: float = 0.05
    wheel_separation: float = 0.3
    max_speed: float = 1.0
    max_range: float = 3.0
    mounts: dict = field(default_factory=lambda: dict(DEFAULT_MOUNTS))


def sensed_points(pose, ranges, geometry):
    """Obstacle points (N, 2) in odom from the finite range returns of this tick.

    A return of -inf (closer than min range) is placed on the rim; +inf and NaN give no point.
    """
    points = []
    for name in SENSOR_NAMES:
        distance = ranges[name]
        if math.isnan(distance) or distance == math.inf:
            continue
        distance = max(0.0, min(distance, geometry.max_range))
        points.append(range_to_point(pose, geometry.mounts[name], geometry.radius, distance))
    return np.array(points, dtype=float).reshape(-1, 2)


class PlannerStep:
    """The APF planner of one tick: a desired velocity vector toward the goal."""

    def __init__(self, apf_params=None, geometry=None):
        """Set up with APF parameters (``APFParams``) and the robot geometry."""
        self.geometry = geometry or RobotGeometry()
        self.planner = APFPlanner(apf_params or APFParams())
        self.last = None

    def __call__(self, pose, ranges, goal):
        """Return the desired velocity (vx, vy) in odom; zero without a goal.

        ``pose`` is (x, y, yaw), ``goal`` (x, y, tolerance) or None.
        """
        if goal is None:
            self.last = None
            return 0.0, 0.0
        points = sensed_points(pose, ranges, self.geometry)
        self.last = self.planner.plan(pose, goal, points)
        speed, heading = self.last.speed, self.last.heading
        return speed * math.cos(heading), speed * math.sin(heading)


class CollisionAvoidanceStep:
    """The fuzzy collision controller of one tick: follow the setpoint unless a collision looms."""

    def __init__(self, fuzzy_params=None, geometry=None):
        """Set up with membership parameters (``FuzzyParams``) and the robot geometry."""
        self.geometry = geometry or RobotGeometry()
        self.controller = FuzzyCollisionController(
            fuzzy_params or FuzzyParams(), max_speed=self.geometry.max_speed,
            wheel_separation=self.geometry.wheel_separation)
        self.info = None

    def __call__(self, desired, yaw, ranges):
        """Return ``cmd_vel`` (v, omega) from the desired velocity vector and the robot's yaw."""
        speed = math.hypot(desired[0], desired[1])
        if speed <= 0.0:
            self.info = None
            return 0.0, 0.0
        angle_error = wrap_angle(math.atan2(desired[1], desired[0]) - yaw)
        demand = min(1.0, speed / self.geometry.max_speed)
        v, omega, self.info = self.controller.command(ranges, angle_error, demand)
        return float(v), float(omega)


class WheelControlStep:
    """The two PID loops of Fig. 6 of one tick: cmd_vel -> wheel voltages."""

    def __init__(self, control_period=0.05, velocity_gains=DEFAULT_VELOCITY_GAINS,
                 angle_gains=DEFAULT_ANGLE_GAINS, geometry=None, max_voltage=12.0,
                 motor_gain=2.0):
        """Set up both loops with gains (kp, ki, kd) for the control period."""
        self.geometry = geometry or RobotGeometry()
        self.controller = WheelVelocityController(
            velocity_gains, angle_gains, control_period, max_voltage=max_voltage,
            wheel_radius=self.geometry.wheel_radius,
            wheel_separation=self.geometry.wheel_separation, motor_gain=motor_gain)

    def __call__(self, cmd, wheel_speeds):
        """Return (u_left, u_right) in volts for ``cmd`` (v, omega) and wheel speeds (rad/s)."""
        v_meas, omega_meas = wheels_to_body(wheel_speeds[0], wheel_speeds[1],
                                            self.geometry.wheel_radius,
                                            self.geometry.wheel_separation)
        u_left, u_right = self.controller.update(cmd[0], cmd[1], v_meas, omega_meas)
        return float(u_left), float(u_right)
