"""The robot's description as node parameters: one set of names for the simulator and the nodes.

The simulator declares every constant of the robot (``robot.*``, ``motor.*``,
``sensors.<name>.*``). Each navigation node declares, under the same names and with the same
defaults, the ones it uses:

- planner: ``robot.radius``; ``sensors.<name>.mount_angle``, ``.fov`` and ``.max_range``;
- fuzzy_controller: ``robot.radius``, ``robot.max_speed``, ``robot.wheel_separation``;
  ``sensors.<name>.mount_angle`` and ``.fov``;
- pid_controller: ``robot.wheel_radius``, ``robot.wheel_separation``, ``motor.gain``,
  ``motor.max_voltage``.

So the nodes run on another robot with their params files changed, and the launcher passes a
``--set simulator.KEY=VALUE`` of the description (``KEY`` starting ``robot.``, ``motor.`` or
``sensors.``: ``node_settings.DESCRIPTION_PREFIXES``) on to every node that declares ``KEY``. The
navigation takes one width and one range for the three cones (the map's placement rules pair
cones of one width): values that differ are refused at start, naming the three parameters.
"""

from dataclasses import replace
import math

from rclpy.exceptions import ParameterException

from fuzzy_apf_nav.robot.geometry import RobotGeometry
from fuzzy_apf_nav.robot.body import RobotParams
from fuzzy_apf_nav.robot.sensors import default_sensors

#: Robot and motor parameters: name -> (field, description, low, high); the field is the
#: ``sim_world.dynamics.RobotParams`` one (and the ``RobotGeometry`` one where it has it).
ROBOT_PARAMETERS = {
    'robot.radius': ('radius', 'radius of the robot disc (m)', 0.01, 5.0),
    'robot.wheel_radius': ('wheel_radius', 'wheel radius (m)', 0.001, 1.0),
    'robot.wheel_separation': ('wheel_separation', 'distance between the wheels (m)', 0.01, 5.0),
    'robot.max_speed': ('max_speed', 'speed limit of the navigation (m/s), not enforced by '
                        'the physics', 0.01, 10.0),
    'motor.gain': ('motor_gain', 'motor gain K: steady wheel speed per volt (rad/s/V)',
                   0.001, 1000.0),
    'motor.time_constant': ('motor_time_constant', 'motor lag tau (s)', 1e-4, 10.0),
    'motor.max_voltage': ('max_voltage', 'voltage saturation +- (V)', 0.01, 1000.0),
    'motor.voltage_noise': ('voltage_noise', 'std of Gaussian noise added to each wheel voltage '
                            'each physics step (V), 0 = none', 0.0, 100.0),
}
#: Sensor parameters (``sensors.<name>.KEY``): KEY -> (field of
#: ``sim_world.range_sensing.RangeSensorParams``, description, low, high).
SENSOR_PARAMETERS = {
    'mount_angle': ('mount_angle', 'direction of the cone in base_link (rad)', -math.pi, math.pi),
    'fov': ('fov', 'width of the cone (rad)', 0.0, 2.0 * math.pi),
    'min_range': ('min_range', 'below this the reading is -inf (m)', 0.0, 100.0),
    'max_range': ('max_range', 'beyond this the reading is +inf (m)', 0.001, 100.0),
    'rays': ('rays', 'rays cast across the cone', 1, 1000),
    'noise': ('noise', 'std of Gaussian noise on a finite return (m), 0 = none', 0.0, 10.0),
    'publish_every': ('publish_every', 'publish on every k-th tick', 1, 1000),
}


def sensor_description(name, key):
    """Return the description of ``sensors.<name>.<key>``."""
    return f'{name} range sensor: {SENSOR_PARAMETERS[key][1]}'


def declare_robot(params, names):
    """Declare the ``robot.*`` / ``motor.*`` parameters ``names`` (read-only); their values.

    Returns ``{field: value}`` with the fields of ``ROBOT_PARAMETERS``, the defaults those of
    the simulator's robot (``RobotParams``).
    """
    values = {}
    for name in names:
        field_name, text, low, high = ROBOT_PARAMETERS[name]
        values[field_name] = float(params.declare(name, float(getattr(RobotParams, field_name)),
                                                  text, low=low, high=high, read_only=True))
    return values


def declare_sensor(params, sensor, keys=tuple(SENSOR_PARAMETERS)):
    """Declare ``sensors.<name>.<key>`` of ``sensor`` for ``keys``; return it with their values.

    Read-only, the sensor's own values the defaults. A combination ``RangeSensorParams``
    refuses (``min_range`` >= ``max_range``) raises ParameterException naming
    ``sensors.<name>``.
    """
    values = {}
    for key in keys:
        field_name, _, low, high = SENSOR_PARAMETERS[key]
        default = getattr(sensor, field_name)
        values[field_name] = params.declare(
            f'sensors.{sensor.name}.{key}', default if isinstance(default, int) else
            float(default), sensor_description(sensor.name, key), low=low, high=high,
            read_only=True)
    try:
        return replace(sensor, **values)
    except ValueError as error:
        raise ParameterException(f'sensors.{sensor.name}: {error}',
                                 [f'sensors.{sensor.name}']) from None


def declare_cones(params, keys):
    """Declare ``sensors.<name>.<key>`` of the three cones for ``keys``; their geometry.

    ``keys`` among ``mount_angle``, ``fov`` and ``max_range`` (read-only), the defaults the
    simulator's cones. Returns the ``RobotGeometry`` fields of those keys (``mounts``, ``fov``,
    ``max_range``); cones the navigation cannot take (``RobotGeometry.of_robot``: two widths
    or two ranges) raise ParameterException naming them.
    """
    sensors = [declare_sensor(params, sensor, keys) for sensor in default_sensors()]
    try:
        geometry = RobotGeometry.of_robot(RobotParams(), sensors)
    except ValueError as error:
        raise ParameterException(str(error), [f'sensors.{sensor.name}.{key}' for key in keys
                                              for sensor in sensors]) from None
    fields = {'mount_angle': 'mounts', 'fov': 'fov', 'max_range': 'max_range'}
    return {fields[key]: getattr(geometry, fields[key]) for key in keys}


def description_mismatch(msg, geometry, keys=('fov', 'max_range')):
    """Return what a sensor_msgs/Range says of its cone that ``geometry`` does not, or ''.

    ``field_of_view`` and ``max_range`` of the message against the node's ``fov`` and
    ``max_range`` (those of ``keys``), to 1e-3: a node configured for another sensor places
    its returns wrongly, which it cannot see in the readings themselves.
    """
    found = []
    if 'fov' in keys and abs(float(msg.field_of_view) - geometry.fov) > 1e-3:
        found.append(f'field_of_view {float(msg.field_of_view):.4g} rad, the node\'s fov '
                     f'{geometry.fov:.4g}')
    if 'max_range' in keys and abs(float(msg.max_range) - geometry.max_range) > 1e-3:
        found.append(f'max_range {float(msg.max_range):.4g} m, the node\'s '
                     f'{geometry.max_range:.4g}')
    return '; '.join(found)


class ConeCheck:
    """Warn once per sensor when its Range messages describe another cone than the node's."""

    def __init__(self, logger, geometry, keys):
        """Compare ``keys`` (``fov``, ``max_range``) of each sensor's first message."""
        self.logger, self.geometry, self.keys = logger, geometry, tuple(keys)
        self.checked = set()

    def __call__(self, name, msg):
        """Check the first message of sensor ``name``; later ones are not looked at."""
        if name in self.checked:
            return
        self.checked.add(name)
        text = description_mismatch(msg, self.geometry, self.keys)
        if text:
            self.logger.warning(f'range/{name} describes another cone: {text} (set the '
                                f'sensors.{name}.* parameters to the sensor)')
