"""The PID controller node: the velocity and angle loops of Fig. 6, cmd_vel -> wheel voltages.

Subscribes ``cmd_vel`` and ``joint_states`` (wheel speeds); publishes ``wheel_command``
(sensor_msgs/JointState, ``effort`` = wheel voltages) stamped with the joint states' tick, once per
``cmd_vel``.

The six gains (``velocity_kp`` ... ``angle_kd``) are parameters that may be changed while the
node runs (``ros2 param set``, a ``SetParameters`` call, or ``--params-file
config/pid_gains.yaml`` at start, as written by ``fuzzy-apf-nav tune-pid``). A value outside
its range is refused with the reason; an accepted one takes effect from the next command on
(bumpless for the integral term, ``method.pid.PID.set_gains``). Parameter callbacks run on the
node's executor between messages, so the one-command-per-tick lockstep is unchanged.

Fail safe (docs/safety.md): every tick is answered, so a lockstep
simulator never waits on this node for a reason other than a missing ``cmd_vel``.

- ``cmd_vel`` older than ``input_timeout`` simulated seconds (a command takes the simulated time
  it arrived at): the tick is answered with the command (0, 0) through the loops, an active
  stop of the wheels; the node resumes with the next command. Logged once per episode.
- A non-finite ``cmd_vel`` counts as (0, 0); ``joint_states`` without both finite wheel speeds,
  or loops that give a non-finite voltage, answer the tick with zero volts and reset the loops.
- ``emergency_stop`` (std_msgs/Bool, latched) True: zero volts on every tick, commands are
  dropped and the loops reset, until False; the wheels then coast down through the motor lag.

The wheels, the motor model of the feed-forward and the voltage limit (``robot.wheel_radius``,
``robot.wheel_separation``, ``motor.gain``, ``motor.max_voltage``) are parameters of the
simulator's names (``ros/robot_parameters.py``).
"""

from dataclasses import dataclass
import math

from geometry_msgs.msg import Twist, TwistStamped
from sensor_msgs.msg import JointState

from fuzzy_apf_nav.basics.schema import check_settings, Group, setting
from fuzzy_apf_nav.method.pid import WheelGains
from fuzzy_apf_nav.pipeline.wheel_step import WheelControlStep
from fuzzy_apf_nav.robot.geometry import RobotGeometry
from fuzzy_apf_nav.ros.lean_node import LeanNode
from fuzzy_apf_nav.ros.node_tools import (EmergencyStop, EpisodeLog, finite, INPUT_TIMEOUT,
                                          InputWatchdog, ParameterSet, RELIABLE_QOS, run, stamp_ns)
from fuzzy_apf_nav.ros.robot_parameters import declare_robot, robot_group

WHEEL_JOINTS = ['left_wheel_joint', 'right_wheel_joint']
LOOPS = ('velocity', 'angle')
TERMS = ('kp', 'ki', 'kd')


@dataclass(frozen=True)
class PidControllerSettings:
    """The node's own parameters: the control period, the input timeout, the cmd_vel type."""

    control_period: float = setting(0.05, 'seconds between commands', 's', low=0.001, high=1.0,
                                    read_only=True)
    input_timeout: float = setting(INPUT_TIMEOUT, 'cmd_vel older than this stops the wheels',
                                   'simulated s', low=0.01, high=60.0)
    cmd_vel_stamped: bool = setting(
        False, 'take cmd_vel as geometry_msgs/TwistStamped instead of Twist (set the '
        'fuzzy_controller alike)', read_only=True)

    def __post_init__(self):
        """Refuse a value its schema refuses, naming the field."""
        check_settings(self)


#: The robot's parameters the node declares (``ros/robot_parameters.py``).
ROBOT_NAMES = ('robot.wheel_radius', 'robot.wheel_separation', 'motor.gain', 'motor.max_voltage')
#: The node's parameters: the gains (taken live), its own and the robot's description.
PARAMETERS = (Group(WheelGains), Group(PidControllerSettings), robot_group(ROBOT_NAMES))


class PidController(LeanNode):
    """Two PID loops (eq. 13) with gains from parameters."""

    def __init__(self):
        """Declare the parameters (``PARAMETERS``) and wire the topics."""
        super().__init__('pid_controller')
        params = ParameterSet(self)
        gains = params.declare_group(PARAMETERS[0])
        own = params.declare_group(PARAMETERS[1])
        robot = declare_robot(params, ROBOT_NAMES)
        motor_gain, max_voltage = robot.pop('motor_gain'), robot.pop('max_voltage')
        self.step = WheelControlStep(own.control_period, gains.velocity, gains.angle,
                                     geometry=RobotGeometry(**robot), max_voltage=max_voltage,
                                     motor_gain=motor_gain)
        self.add_post_set_parameters_callback(self.on_parameters_set)
        self.get_logger().info(f'gains velocity {gains.velocity}, angle {gains.angle}')
        self.cmd = None
        self.joints = None
        self.answered = -1
        self.last_sent = None
        self.watchdog = InputWatchdog(('cmd_vel',), own.input_timeout)
        self.faults = EpisodeLog(self.get_logger())
        self.pub = self.create_publisher(JointState, 'wheel_command', RELIABLE_QOS)
        self.estop = EmergencyStop(self, on_change=self.on_emergency_stop)
        self.create_subscription(TwistStamped if own.cmd_vel_stamped else Twist, 'cmd_vel',
                                 self.on_cmd, RELIABLE_QOS)
        self.create_subscription(JointState, 'joint_states', self.on_joints, RELIABLE_QOS)

    def on_parameters_set(self, parameters):
        """Apply accepted gain changes to the running loops."""
        names = {p.name for p in parameters}
        current = self.step.controller.gains()._asdict()
        changed = {}
        for loop in LOOPS:
            if any(f'{loop}_{term}' in names for term in TERMS):
                changed[loop] = tuple(self.get_parameter(f'{loop}_{term}').value
                                      for term in TERMS)
        if changed:
            self.step.controller.set_gains(**changed)
            self.get_logger().info('gains now ' + ', '.join(
                f'{loop} {changed.get(loop, current[loop])}' for loop in LOOPS))

    def on_emergency_stop(self, engaged):
        """Cut the voltage at once on an emergency stop (real-time mode acts on it directly)."""
        self.step.controller.reset()
        self.cmd = None
        if engaged and self.joints is not None:
            self.send(self.joints.header.stamp, (0.0, 0.0))

    def now_ns(self):
        """Return the simulated time reached: the node's clock or the newest wheel speeds."""
        joints = -1 if self.joints is None else stamp_ns(self.joints.header)
        return max(self.get_clock().now().nanoseconds, joints)

    def on_cmd(self, msg):
        """Take a velocity command; answer it with the current tick's wheel speeds.

        A TwistStamped stamped with a tick answered already is a copy for a tick published
        again (the fuzzy controller answers such a tick again): dropped, so that it is never
        taken as the next tick's command. A plain Twist carries no tick; the fuzzy
        controller sends no copy of one (``ros.node_tools.RepeatablePublisher``).
        """
        if self.estop.engaged:
            return
        if hasattr(msg, 'header') and stamp_ns(msg.header) <= self.answered:
            return
        twist = getattr(msg, 'twist', msg)
        cmd = (twist.linear.x, twist.angular.z)
        if finite(*cmd):
            self.faults.clear('cmd_vel')
        else:
            self.faults.report('cmd_vel', 'cmd_vel refused: not finite, taken as (0, 0)')
            cmd = (0.0, 0.0)
        self.cmd = cmd
        self.watchdog.seen('cmd_vel', self.now_ns())
        self.answer()

    def on_joints(self, msg):
        """Take the wheel speeds of a tick; a tick published again gets its answer again."""
        self.joints = msg
        if stamp_ns(msg.header) == self.answered and self.last_sent is not None:
            self.pub.publish(self.last_sent)
            return
        self.answer()

    def answer(self):
        """Publish one wheel command per tick, once both a command and new wheel speeds are in.

        Without a command, the tick is answered only when ``cmd_vel`` is stale or the emergency
        stop is engaged (see the module text).
        """
        if self.joints is None:
            return
        stamp = stamp_ns(self.joints.header)
        if stamp <= self.answered:
            return
        self.watchdog.tick(stamp)
        if self.estop.engaged:
            self.send(self.joints.header.stamp, (0.0, 0.0))
            return
        wheel_speeds = self.wheel_speeds(self.joints)
        if wheel_speeds is None:
            self.step.controller.reset()
            self.send(self.joints.header.stamp, (0.0, 0.0))
            return
        cmd = self.cmd
        if cmd is None:
            stale = self.watchdog.stale(stamp)
            if not stale:
                return
            self.faults.report('stale', f"cmd_vel {stale['cmd_vel']:.2f} s old (simulated)")
            cmd = (0.0, 0.0)
        else:
            self.faults.clear('stale')
        voltages = self.step(cmd, wheel_speeds)
        if finite(*voltages):
            self.faults.clear('voltage')
        else:
            self.faults.report('voltage', 'non-finite wheel voltage from the loops: zero volts')
            self.step.controller.reset()
            voltages = (0.0, 0.0)
        self.send(self.joints.header.stamp, voltages)
        self.cmd = None

    def wheel_speeds(self, msg):
        """Return (left, right) wheel speeds of a joint state, or None (logged) when unusable."""
        if len(msg.velocity) == len(msg.name):
            speeds = dict(zip(msg.name, msg.velocity))
            pair = tuple(speeds.get(joint, math.nan) for joint in WHEEL_JOINTS)
            if finite(*pair):
                self.faults.clear('joint_states')
                return pair
        self.faults.report('joint_states', 'joint_states without both finite wheel speeds: '
                           'zero volts')
        return None

    def send(self, stamp, voltages):
        """Publish wheel voltages stamped ``stamp`` (the tick they answer)."""
        out = JointState()
        out.header.stamp = stamp
        out.name = list(WHEEL_JOINTS)
        out.effort = [float(voltages[0]), float(voltages[1])]
        self.pub.publish(out)
        self.last_sent = out
        self.answered = max(self.answered, stamp_ns(out.header))


def main(args=None):
    """Run the pid controller node."""
    return run(PidController, args)


if __name__ == '__main__':
    raise SystemExit(main())
