"""The robot's description as node parameters: one set of names for the simulator and the nodes.

The simulator declares every constant of the robot (``robot.*``, ``motor.*``,
``sensors.<name>.*``, and its own ``physics_dt`` and ``noise_seed``). Each navigation node
declares, under the same names and with the same defaults, the ones it uses:

- planner: ``robot.radius``; ``sensors.<name>.mount_angle``, ``.fov`` and ``.max_range``;
- fuzzy_controller: ``robot.radius``, ``robot.max_speed``, ``robot.wheel_separation``;
  ``sensors.<name>.mount_angle`` and ``.fov``;
- planner and fuzzy_controller: ``sensors.scan.frame_id``, ``.mount_x``, ``.mount_y`` and
  ``.mount_angle``, where the scan frame is in ``base_link`` (:func:`declare_scan_mount`);
- pid_controller: ``robot.wheel_radius``, ``robot.wheel_separation``, ``motor.gain``,
  ``motor.max_voltage``.

So the nodes run on another robot with their params files changed, and the launcher passes a
``--set simulator.KEY=VALUE`` of the description (``KEY`` starting ``robot.``, ``motor.`` or
``sensors.``: ``harness.parameter_overrides.DESCRIPTION_PREFIXES``) on to every node that
declares ``KEY``. The navigation takes one width and one range for the three cones (the map's
placement rules pair cones of one width): values that differ are refused at start, naming the
three parameters.

Names, defaults, ranges and descriptions are the schemas of ``RobotParams``,
``RangeSensorParams`` and ``ScanParams`` (``robot/body.py``, ``robot/sensors.py``); this module
only groups them (:func:`robot_group`, :func:`cone_group`, :func:`scan_group`) for
``ParameterSet.declare_group`` and for the nodes' ``PARAMETERS`` tuples.
"""

from rclpy.exceptions import ParameterException

from fuzzy_apf_nav.basics.schema import Group, schemas
from fuzzy_apf_nav.robot.body import RobotParams
from fuzzy_apf_nav.robot.geometry import RobotGeometry
from fuzzy_apf_nav.robot.sensors import default_sensors, RangeSensorParams, ScanParams
from fuzzy_apf_nav.ros.node_tools import ScanReader

#: Name prefixes of the description the nodes share (``physics_dt`` and ``noise_seed`` are the
#: simulator's own).
SHARED_PREFIXES = ('robot.', 'motor.')
#: ``{parameter name: RobotParams field}`` of the shared ``robot.*`` / ``motor.*`` parameters.
ROBOT_FIELDS = {name: field_name for name, (field_name, _) in schemas(RobotParams).items()
                if name.startswith(SHARED_PREFIXES)}
#: ``{key: RangeSensorParams field}`` of a cone's parameters ``sensors.<name>.<key>``.
CONE_FIELDS = {key: field_name for key, (field_name, _) in schemas(RangeSensorParams).items()}


def robot_group(names=None):
    """Return the ``Group`` of the ``RobotParams`` parameters ``names`` (None: all of them)."""
    return Group(RobotParams, only=None if names is None else tuple(names))


def cone_group(cone, keys=None):
    """Return the ``Group`` of ``sensors.<name>.<key>`` of ``cone`` for ``keys`` (None: all).

    The defaults are the cone's own values (its mount angle, say).
    """
    prefix = f'sensors.{cone.name}.'
    only = None if keys is None else tuple(prefix + key for key in keys)
    return Group(RangeSensorParams, prefix, only=only, base=cone)


def cone_groups(keys=None):
    """Return the groups of ``keys`` (None: all) of the three default cones, in their order."""
    return tuple(cone_group(cone, keys) for cone in default_sensors())


#: The scan's parameters the navigation nodes declare: its frame and where that frame is.
SCAN_MOUNT_KEYS = ('frame_id', 'mount_x', 'mount_y', 'mount_angle')
#: The prefix of the scan's parameters (the simulator's ``sensors.scan.*``).
SCAN_PREFIX = 'sensors.scan.'


def scan_group(keys=None):
    """Return the ``Group`` of ``sensors.scan.<key>`` for ``keys`` (None: all of them)."""
    only = None if keys is None else tuple(SCAN_PREFIX + key for key in keys)
    return Group(ScanParams, SCAN_PREFIX, only=only)


def declare_scan_mount(params):
    """Declare ``sensors.scan.<key>`` of :data:`SCAN_MOUNT_KEYS` (read-only); their reader.

    Returns the ``ros.node_tools.ScanReader`` of scans in ``frame_id`` mounted at
    ``(mount_x, mount_y, mount_angle)`` in ``base_link``. A value ``ScanParams`` refuses (an
    empty frame) raises ParameterException naming the parameters.
    """
    scan = params.declare_group(scan_group(SCAN_MOUNT_KEYS))
    return ScanReader(scan.frame_id, (scan.mount_x, scan.mount_y, scan.mount_angle))


def declare_robot(params, names):
    """Declare the ``robot.*`` / ``motor.*`` parameters ``names`` (read-only); their values.

    Returns ``{field: value}`` with the ``RobotParams`` fields of ``names``, the defaults those
    of ``RobotParams``.
    """
    group = robot_group(names)
    robot = params.declare_group(group)
    return {field_name: getattr(robot, field_name)
            for field_name, _ in group.parameters().values()}


def declare_sensor(params, sensor, keys=None):
    """Declare ``sensors.<name>.<key>`` of ``sensor`` for ``keys`` (None: all); return it.

    Read-only, the sensor's own values the defaults. A combination ``RangeSensorParams``
    refuses (``min_range`` >= ``max_range``) raises ParameterException naming the cone's
    parameters.
    """
    return params.declare_group(cone_group(sensor, keys))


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
