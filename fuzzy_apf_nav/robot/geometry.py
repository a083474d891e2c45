"""What the navigation knows of the robot: its body and the geometry of its three cones.

``RobotGeometry`` is the part of the robot's description (``robot/body.py``,
``robot/sensors.py``) that the planner and the controllers use: radius, wheels, speed limit
and the cones' mounts, with one width and one range for the three cones.
"""

from dataclasses import dataclass, field
import math

from fuzzy_apf_nav.robot.sensors import SENSOR_NAMES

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
    fov: float = math.pi / 3
    mounts: dict = field(default_factory=lambda: dict(DEFAULT_MOUNTS))

    @classmethod
    def of_robot(cls, robot, sensors=None):
        """Return the geometry of a simulated robot (``sim_world.dynamics.RobotParams``).

        ``sensors`` (``sim_world.range_sensing.RangeSensorParams``, one per name of
        ``SENSOR_NAMES``; None: the defaults) give the mounts, the width and the range; the
        three cones must have one width and one range (ValueError otherwise).
        """
        cones = {}
        if sensors is not None:
            by_name = {sensor.name: sensor for sensor in sensors}
            if sorted(by_name) != sorted(SENSOR_NAMES):
                raise ValueError(f'sensors: expected one each of {SENSOR_NAMES}, got '
                                 f'{tuple(by_name)}')
            for key in ('fov', 'max_range'):
                values = [float(getattr(by_name[name], key)) for name in SENSOR_NAMES]
                if max(values) - min(values) > 1e-9:
                    shown = ', '.join(f'sensors.{name}.{key}={value!r}'
                                      for name, value in zip(SENSOR_NAMES, values))
                    raise ValueError(f'expected one {key} for the three cones (the map pairs '
                                     f'cones of one width and range), got {shown}')
                cones[key] = values[0]
            cones['mounts'] = {name: float(by_name[name].mount_angle) for name in SENSOR_NAMES}
        return cls(radius=robot.radius, wheel_radius=robot.wheel_radius,
                   wheel_separation=robot.wheel_separation, max_speed=robot.max_speed, **cones)
