"""The PID controller node: the velocity and angle loops of Fig. 6, cmd_vel -> wheel voltages.

Subscribes ``cmd_vel`` and ``joint_states`` (wheel speeds); publishes ``wheel_command``
(sensor_msgs/JointState, ``effort`` = wheel voltages) stamped with the joint states' tick, once per
``cmd_vel``.

The six gains (``velocity_kp`` ... ``angle_kd``) are parameters that may be changed while the
node runs (``ros2 param set``, a ``SetParameters`` call, or ``--params-file
config/pid_gains.yaml`` at start, as written by ``fuzzy-apf-nav tune-pid``). A value outside
its range is refused with the reason; an accepted one takes effect from the next command on
(bumpless for the integral term, ``core.pid.PID.set_gains``). Parameter callbacks run on the
node's executor between messages, so the one-command-per-tick lockstep is unchanged.
"""

from geometry_msgs.msg import Twist
from rclpy.node import Node
from sensor_msgs.msg import JointState

from fuzzy_apf_nav.core.navigation import WheelControlStep
from fuzzy_apf_nav.core.pid import DEFAULT_ANGLE_GAINS, DEFAULT_VELOCITY_GAINS
from fuzzy_apf_nav.nodes.common import ParameterSet, RELIABLE_QOS, run, stamp_ns

WHEEL_JOINTS = ['left_wheel_joint', 'right_wheel_joint']
LOOPS = ('velocity', 'angle')
TERMS = ('kp', 'ki', 'kd')


class PidController(Node):
    """Two PID loops (eq. 13) with gains from parameters."""

    def __init__(self):
        """Declare gains and wire the topics."""
        super().__init__('pid_controller')
        params = ParameterSet(self)
        gains = {}
        for loop, default in zip(LOOPS, (DEFAULT_VELOCITY_GAINS, DEFAULT_ANGLE_GAINS)):
            gains[loop] = tuple(
                params.declare(f'{loop}_{term}', float(value),
                               f'{term} gain of the {loop} loop (eq. 13), changeable live',
                               low=0.0, high=1e4)
                for term, value in zip(TERMS, default))
        period = params.declare('control_period', 0.05, 'seconds between commands',
                                low=0.001, high=1.0, read_only=True)
        max_voltage = params.declare('max_voltage', 12.0, 'wheel voltage limit (V)',
                                     low=0.1, high=100.0, read_only=True)
        self.step = WheelControlStep(period, gains['velocity'], gains['angle'],
                                     max_voltage=max_voltage)
        self.add_post_set_parameters_callback(self.on_parameters_set)
        self.get_logger().info(f"gains velocity {gains['velocity']}, angle {gains['angle']}")
        self.cmd = None
        self.joints = None
        self.answered = -1
        self.pub = self.create_publisher(JointState, 'wheel_command', RELIABLE_QOS)
        self.create_subscription(Twist, 'cmd_vel', self.on_cmd, RELIABLE_QOS)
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

    def on_cmd(self, msg):
        """Take a velocity command; answer it with the current tick's wheel speeds."""
        self.cmd = (msg.linear.x, msg.angular.z)
        self.answer()

    def on_joints(self, msg):
        """Take the wheel speeds of a tick."""
        self.joints = msg
        self.answer()

    def answer(self):
        """Publish one wheel command per tick, once both a command and new wheel speeds are in."""
        if self.cmd is None or self.joints is None:
            return
        stamp = stamp_ns(self.joints.header)
        if stamp <= self.answered:
            return
        speeds = dict(zip(self.joints.name, self.joints.velocity))
        try:
            wheel_speeds = (speeds[WHEEL_JOINTS[0]], speeds[WHEEL_JOINTS[1]])
        except KeyError:
            self.get_logger().warn('joint_states without both wheels: ignored')
            return
        u_left, u_right = self.step(self.cmd, wheel_speeds)
        out = JointState()
        out.header.stamp = self.joints.header.stamp
        out.name = list(WHEEL_JOINTS)
        out.effort = [u_left, u_right]
        self.pub.publish(out)
        self.answered = stamp
        self.cmd = None


def main(args=None):
    """Run the pid controller node."""
    return run(PidController, args)


if __name__ == '__main__':
    raise SystemExit(main())
