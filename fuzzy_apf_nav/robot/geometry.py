"""What the navigation knows of the robot: its body and the geometry of its three cones.

``RobotGeometry`` is the part of the robot's description (``robot/body.py``,
``robot/sensors.py``) that the planner and the controllers use: radius, wheels, speed limit
and the cones' mounts, with one width and one range for the three cones. Its defaults are
those of ``RobotParams`` and ``default_sensors`` (written there only).
"""

from dataclasses import dataclass, field

from fuzzy_apf_nav.robot.body import RobotParams
from fuzzy_apf_nav.robot.sensors import default_sensors, SENSOR_NAMES

#: The default cones (``default_sensors``); the first gives the one width and range.
_CONES = default_sensors()


def default_mounts():
    """Return the default cones' mount angles in base_link (rad): ``{name: angle}``."""
    return {cone.name: cone.mount_angle for cone in default_sensors()}


@dataclass
class RobotGeometry:
    """What the controllers know of the robot's body and sensors."""

    radius: float = RobotParams.radius
    wheel_radius: float = RobotParams.wheel_radius
    wheel_separation: float = RobotParams.wheel_separation
    max_speed: float = RobotParams.max_speed
    max_range: float = _CONES[0].max_range
    fov: float = _CONES[0].fov
    mounts: dict = field(default_factory=default_mounts)

    @classmethod
    def of_robot(cls, robot, sensors=None):
        """Return the geometry of a robot (``robot.body.RobotParams``).

        ``sensors`` (``robot.sensors.RangeSensorParams``, one per name of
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
