"""The fuzzy collision controller node: follows the APF setpoint, overrides it near obstacles.

Subscribes ``apf/desired_velocity``, ``odom`` and ``range/{front,left,right}`` and/or ``scan``
(``sensor_input``: ``ranges``, ``scan`` or ``both``); publishes ``cmd_vel``
(geometry_msgs/Twist) once per tick, from inputs all stamped with that tick. The scan
(sensor_msgs/LaserScan, sensor-data QoS) is read by ``ros.node_tools.ScanReader``; the three
inputs of the rule base then come from its sectors of the cones' geometry.

Fail safe (``ros.node_tools.CommandGuard``): zero ``cmd_vel`` for a tick when an input is older
than ``input_timeout`` simulated seconds, a setpoint or odometry is not finite, or
``emergency_stop`` is engaged; ranges are read per REP 117 (``ros.node_tools.rep117_range``).
A scan refused (another frame than ``sensors.scan.frame_id``, malformed:
``ros.node_tools.laser_scan_refusal``) is logged once per episode and gives a zero ``cmd_vel``
for its tick.

The robot's description it uses (``robot.radius``, ``robot.max_speed``,
``robot.wheel_separation``, ``sensors.<name>.mount_angle``, ``.fov``, and where the scan frame
is: ``sensors.scan.frame_id``, ``.mount_x``, ``.mount_y``, ``.mount_angle``) are parameters of
the simulator's names (``ros/robot_parameters.py``).
"""

from dataclasses import dataclass, replace

from geometry_msgs.msg import Twist, TwistStamped, Vector3Stamped
from nav_msgs.msg import Odometry

from fuzzy_apf_nav.basics.schema import check_settings, Group, setting
from fuzzy_apf_nav.method.fuzzy import FuzzyParams
from fuzzy_apf_nav.pipeline.avoidance_step import (AVOIDANCE_GROUPS, CollisionAvoidanceStep,
                                                   MODES)
from fuzzy_apf_nav.robot.geometry import RobotGeometry
from fuzzy_apf_nav.robot.scan import sensor_topics, SensorInputSettings
from fuzzy_apf_nav.robot.sensors import SENSOR_NAMES
from fuzzy_apf_nav.ros.lean_node import LeanNode
from fuzzy_apf_nav.ros.node_tools import ParameterSet, RELIABLE_QOS, run, stamp_ns
from fuzzy_apf_nav.ros.node_tools import (CommandGuard, finite, INPUT_TIMEOUT, rep117_range,
                                          RepeatablePublisher, StampedInputs)
from fuzzy_apf_nav.ros.node_tools import keep_at_start, pose_from_odometry, subscribe_sensors
from fuzzy_apf_nav.ros.robot_parameters import (ConeCheck, cone_groups, declare_cones,
                                                declare_robot, declare_scan_mount, robot_group,
                                                SCAN_MOUNT_KEYS, scan_group)


@dataclass(frozen=True)
class FuzzyControllerSettings:
    """The node's own parameters: the mode, the cmd_vel type and the input timeout."""

    mode: str = setting('fuzzy', 'fuzzy: the 72-rule collision controller of section VII; '
                        'follow: a plain heading/speed tracker (baselines)', choices=MODES)
    cmd_vel_stamped: bool = setting(
        False, 'publish cmd_vel as geometry_msgs/TwistStamped (frame base_link) instead of '
        'Twist; the pid_controller must be set alike', read_only=True)
    input_timeout: float = setting(INPUT_TIMEOUT, 'an input older than this stops the robot',
                                   'simulated s', low=0.01, high=60.0)

    def __post_init__(self):
        """Refuse a value its schema refuses, naming the field."""
        check_settings(self)


#: The robot's parameters the node declares (``ros/robot_parameters.py``).
ROBOT_NAMES = ('robot.radius', 'robot.max_speed', 'robot.wheel_separation')
CONE_KEYS = ('mount_angle', 'fov')
#: The node's parameters: its own, its range input, the membership functions (read-only: the
#: fuzzy system is compiled once at start), the collision avoidance's
#: (``pipeline/avoidance_step.py``; taken live) and the robot's description.
PARAMETERS = ((Group(FuzzyControllerSettings), Group(SensorInputSettings), Group(FuzzyParams))
              + tuple(AVOIDANCE_GROUPS.values())
              + (robot_group(ROBOT_NAMES),) + cone_groups(CONE_KEYS)
              + (scan_group(SCAN_MOUNT_KEYS),))


class FuzzyController(LeanNode):
    """Mamdani fuzzy controller of section VII (rules in docs/fuzzy_rules.md)."""

    def __init__(self):
        """Declare the parameters (``PARAMETERS``) and wire the topics."""
        super().__init__('fuzzy_controller')
        params = ParameterSet(self)
        own = params.declare_group(PARAMETERS[0])
        sensor_input = params.declare_group(PARAMETERS[1]).sensor_input
        fuzzy = params.declare_group(PARAMETERS[2])
        settings = {key: params.declare_group(group) for key, group in AVOIDANCE_GROUPS.items()}
        geometry = RobotGeometry(**declare_robot(params, ROBOT_NAMES),
                                 **declare_cones(params, CONE_KEYS))
        self.step = CollisionAvoidanceStep(fuzzy, geometry, own.mode, **settings,
                                           sensor_input=sensor_input)
        self.check_cone = ConeCheck(self.get_logger(), geometry, ('fov',))
        self.read_scan = declare_scan_mount(params)
        keep_at_start(params, 'sensor_input', sensor_input)
        self.add_post_set_parameters_callback(self.on_parameters_set)
        names = ('desired', 'odom') + sensor_topics(sensor_input)
        self.inputs = StampedInputs(names, on_repeat=lambda stamp: self.pub.repeat(),
                                    held=('scan',))
        self.stamped = own.cmd_vel_stamped
        self.pub = RepeatablePublisher(self.create_publisher(
            TwistStamped if self.stamped else Twist, 'cmd_vel', RELIABLE_QOS),
            stamped=self.stamped)
        self.guard = CommandGuard(self, names,
                                  lambda: self.pub.publish(self.command(0.0, 0.0)),
                                  own.input_timeout, timer_period=0.1)
        self.create_subscription(Vector3Stamped, 'apf/desired_velocity',
                                 lambda msg: self.on_input('desired', msg), RELIABLE_QOS)
        self.create_subscription(Odometry, 'odom',
                                 lambda msg: self.on_input('odom', msg), RELIABLE_QOS)
        subscribe_sensors(self, names[2:], self.on_input, self.on_scan)

    def on_parameters_set(self, parameters):
        """Apply accepted changes of the collision avoidance's settings from the next tick."""
        for parameter in parameters:
            for key, group in AVOIDANCE_GROUPS.items():
                table = group.parameters()
                if parameter.name in table:
                    field_name, schema = table[parameter.name]
                    value = schema.convert(parameter.value)
                    setattr(self.step, key, replace(getattr(self.step, key),
                                                    **{field_name: value}))
                    self.get_logger().info(f'{parameter.name} now {parameter.value}')

    def on_scan(self, msg):
        """Take the scan of a tick as its ``Scan``; a refused one stops the robot (logged once)."""
        scan, reason = self.read_scan(msg)
        self.on_input('scan', msg, scan, reason)

    def on_input(self, name, msg, value=None, fault=None):
        """Store one input; command when all inputs of one tick are in.

        ``value`` is what is kept of ``msg`` (None: ``msg``), ``fault`` why it was refused
        (None: ``CommandGuard`` checks ``msg``).
        """
        if name in SENSOR_NAMES:
            self.check_cone(name, msg)
        if self.guard.hold(name, msg if value is None else value, stamp_ns(msg.header),
                           self.inputs, fault):
            return
        ready = self.inputs.take()
        if ready is None:
            return
        stamp, latest = ready
        ranges = {n: rep117_range(latest[n]) for n in SENSOR_NAMES if n in latest}
        desired = (latest['desired'].vector.x, latest['desired'].vector.y)
        pose = pose_from_odometry(latest['odom'])
        v, omega = self.step(desired, pose[2], ranges, stamp * 1e-9, scan=latest.get('scan'),
                             pose=pose)
        if not finite(v, omega):
            self.guard.log.report('output', f'non-finite command ({v}, {omega})')
            v, omega = 0.0, 0.0
        else:
            self.guard.log.clear('output')
        self.pub.publish(self.command(v, omega, latest['odom'].header.stamp))

    def command(self, v, omega, stamp=None):
        """Return ``cmd_vel`` (v, omega) as Twist, or TwistStamped when so configured."""
        twist = Twist()
        twist.linear.x, twist.angular.z = float(v), float(omega)
        if not self.stamped:
            return twist
        msg = TwistStamped(twist=twist)
        msg.header.frame_id = 'base_link'
        if stamp is not None:
            msg.header.stamp = stamp
        else:
            msg.header.stamp = self.get_clock().now().to_msg()
        return msg


def main(args=None):
    """Run the fuzzy controller node."""
    return run(FuzzyController, args)


if __name__ == '__main__':
    raise SystemExit(main())
