"""The fuzzy collision controller node: follows the APF setpoint, overrides it near obstacles.

Subscribes ``apf/desired_velocity``, ``odom`` and ``range/{front,left,right}``; publishes
``cmd_vel`` (geometry_msgs/Twist) once per tick, from inputs all stamped with that tick.

Fail safe (``nodes.common.CommandGuard``): zero ``cmd_vel`` for a tick when an input is older
than ``input_timeout`` simulated seconds, a setpoint or odometry is not finite, or
``emergency_stop`` is engaged; ranges are read per REP 117 (``nodes.common.rep117_range``).

The robot's description it uses (``robot.radius``, ``robot.max_speed``,
``robot.wheel_separation``, ``sensors.<name>.mount_angle``, ``.fov``) are parameters of the
simulator's names (``ros/robot_parameters.py``).
"""

from geometry_msgs.msg import Twist, TwistStamped, Vector3Stamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import Range

from rclpy.exceptions import ParameterException

from fuzzy_apf_nav.method.fuzzy import FuzzyParams
from fuzzy_apf_nav.pipeline.navigation import (APPROACH_HOLD, APPROACH_MARGIN, APPROACH_SPEED,
                                               CollisionAvoidanceStep, CONTACT_MARGIN, FLOOR_GAP,
                                               HEADING_GAIN, MAX_OMEGA, MODES, TIME_GAP,
                                               TURN_SPEED)
from fuzzy_apf_nav.robot.geometry import RobotGeometry
from fuzzy_apf_nav.robot.sensors import SENSOR_NAMES
from fuzzy_apf_nav.ros.node_tools import ParameterSet, RELIABLE_QOS, run, SENSOR_QOS, stamp_ns
from fuzzy_apf_nav.ros.node_tools import (CommandGuard, finite, INPUT_TIMEOUT, rep117_range,
                                          RepeatablePublisher, StampedInputs)
from fuzzy_apf_nav.ros.node_tools import pose_from_odometry
from fuzzy_apf_nav.ros.robot_parameters import ConeCheck, declare_cones, declare_robot


#: The CollisionAvoidanceStep keywords declared as node parameters of the same name:
#: (default, description, low, high). A running node takes each on at once when set.
AVOIDANCE_PARAMETERS = {
    'heading_gain': (HEADING_GAIN, 'turn-rate gain of the setpoint tracker: omega = gain x '
                     'angle error (1/s)', 0.01, 100.0),
    'max_omega': (MAX_OMEGA, "the tracker's turn-rate limit (rad/s)", 0.01, 100.0),
    'turn_speed': (TURN_SPEED, 'fuzzy speed from which the fuzzy turn has its full share; a '
                   'robot the fuzzy rules (or the speed bound, the rules steering straight on) '
                   'stop turns toward the setpoint (m/s)', 0.001, 10.0),
    'time_gap': (TIME_GAP, 'mode fuzzy: forward speed at most range / time_gap toward what any '
                 'cone sees (s, 0: off)', 0.0, 10.0),
    'contact_margin': (CONTACT_MARGIN, 'mode fuzzy: the speed bound keeps this far from what a '
                       'cone reads (m)', 0.0, 1.0),
    'floor_gap': (FLOOR_GAP, 'mode fuzzy: while no cone reads within possible_full, the speed '
                  "stays at least the tracker's, up to range / floor_gap (s, 0: off)",
                  0.0, 10.0),
    'approach_speed': (APPROACH_SPEED, 'mode fuzzy: for approach_hold after a side reading fell '
                       'faster than the commanded motion explains, drive at least this fast, up '
                       'to the speed bound (m/s, 0: off)', 0.0, 10.0),
    'approach_margin': (APPROACH_MARGIN, "mode fuzzy: a side reading's fall beyond what the "
                        'commanded motion explains that raises the approach alarm (m)',
                        0.0, 3.0),
    'approach_hold': (APPROACH_HOLD, 'mode fuzzy: how long the approach alarm holds (s)',
                      0.0, 60.0),
}
#: Every FuzzyParams field: (description, low, high).
FUZZY_PARAMETERS = {
    'max_range': ('upper end of the distance universe, the sensors\' max range (m)', 0.1, 20.0),
    'possible_full': ('distance from the rim below which a collision is fully possible (m)',
                      0.01, 10.0),
    'possible_zero': ('distance from the rim above which a collision is not possible (m)',
                      0.02, 20.0),
    'angle_zero_width': ('half width of the angle error term Z (rad)', 0.01, 3.1),
    'distance_step': ('distance universe resolution (m)', 0.001, 0.25),
    'angle_step': ('angle universe resolution (rad)', 0.001, 0.25),
    'speed_step': ('speed-demand universe resolution', 0.001, 0.25),
    'output_step': ('wheel-output universe resolution', 0.001, 0.25),
}


class FuzzyController(Node):
    """Mamdani fuzzy controller of section VII (rules in docs/fuzzy_rules.md)."""

    def __init__(self):
        """Declare the membership parameters and wire the topics."""
        super().__init__('fuzzy_controller')
        params = ParameterSet(self)
        mode = params.declare('mode', 'fuzzy', 'fuzzy: the 72-rule collision controller of '
                              'section VII; follow: a plain heading/speed tracker (baselines)',
                              choices=MODES)
        # The fuzzy system is compiled once at start: its parameters are read-only.
        values = {name: params.declare(name, getattr(FuzzyParams, name), text, low=low, high=high,
                                       read_only=True)
                  for name, (text, low, high) in FUZZY_PARAMETERS.items()}
        try:
            fuzzy = FuzzyParams(**values)
        except ValueError as error:
            raise ParameterException(str(error), list(values)) from error
        options = {name: params.declare(name, default, text, low=low, high=high)
                   for name, (default, text, low, high) in AVOIDANCE_PARAMETERS.items()}
        geometry = RobotGeometry(**declare_robot(params, ('robot.radius', 'robot.max_speed',
                                                          'robot.wheel_separation')),
                                 **declare_cones(params, ('mount_angle', 'fov')))
        self.step = CollisionAvoidanceStep(fuzzy, geometry, mode=mode, **options)
        self.check_cone = ConeCheck(self.get_logger(), geometry, ('fov',))
        self.add_post_set_parameters_callback(self.on_parameters_set)
        self.inputs = StampedInputs(('desired', 'odom') + SENSOR_NAMES,
                                    on_repeat=lambda stamp: self.pub.repeat())
        self.stamped = params.declare(
            'cmd_vel_stamped', False, 'publish cmd_vel as geometry_msgs/TwistStamped (frame '
            'base_link) instead of Twist; the pid_controller must be set alike', read_only=True)
        self.pub = RepeatablePublisher(self.create_publisher(
            TwistStamped if self.stamped else Twist, 'cmd_vel', RELIABLE_QOS))
        timeout = params.declare('input_timeout', INPUT_TIMEOUT, 'an input older than this '
                                 '(simulated s) stops the robot', low=0.01, high=60.0)
        self.guard = CommandGuard(self, ('desired', 'odom') + SENSOR_NAMES,
                                  lambda: self.pub.publish(self.command(0.0, 0.0)), timeout,
                                  timer_period=0.1)
        self.create_subscription(Vector3Stamped, 'apf/desired_velocity',
                                 lambda msg: self.on_input('desired', msg), RELIABLE_QOS)
        self.create_subscription(Odometry, 'odom',
                                 lambda msg: self.on_input('odom', msg), RELIABLE_QOS)
        for name in SENSOR_NAMES:
            self.create_subscription(Range, f'range/{name}',
                                     lambda msg, n=name: self.on_input(n, msg), SENSOR_QOS)

    def on_parameters_set(self, parameters):
        """Apply accepted changes of the tracker and hand-over parameters from the next tick."""
        for parameter in parameters:
            if parameter.name in AVOIDANCE_PARAMETERS:
                setattr(self.step, parameter.name, float(parameter.value))
                self.get_logger().info(f'{parameter.name} now {parameter.value}')

    def on_input(self, name, msg):
        """Store one input; command when setpoint, odometry and ranges of one tick are in."""
        if name in SENSOR_NAMES:
            self.check_cone(name, msg)
        if self.guard.hold(name, msg, stamp_ns(msg.header), self.inputs):
            return
        ready = self.inputs.take()
        if ready is None:
            return
        stamp, latest = ready
        ranges = {n: rep117_range(latest[n]) for n in SENSOR_NAMES}
        desired = (latest['desired'].vector.x, latest['desired'].vector.y)
        yaw = pose_from_odometry(latest['odom'])[2]
        v, omega = self.step(desired, yaw, ranges, stamp * 1e-9)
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
