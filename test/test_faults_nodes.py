"""Faults fed to the node classes in-process: garbage, stale inputs, emergency stop, bad goals.

Each node is created in this process (its own rclpy context, ``use_sim_time`` so that its clock
is simulated time) and its callbacks are called with real messages; what it publishes is caught
by wrapping its publisher. Hypothesis feeds every subscriber random and adversarial messages
(NaN, infinities, huge values, empty or mismatched arrays, wrong joint names): no node may
raise, and every number it publishes must be finite.
"""

import math
import time

from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from hypothesis import given, HealthCheck, settings, strategies as st
import pytest
import rclpy
from rclpy.exceptions import ParameterException
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool

from fuzzy_apf_nav.ros.node_tools import ParameterSet, rep117_range
from fuzzy_apf_nav.nodes.fuzzy_controller import FuzzyController
from fuzzy_apf_nav.nodes.pid_controller import PidController, WHEEL_JOINTS
from fuzzy_apf_nav.nodes.planner import Planner
from fuzzy_apf_nav.pipeline.wheel_step import WheelControlStep
from ros_helpers import release_domain_id, reserve_domain_id
from tick_messages import desired, joints, odom, range_msg, set_stamp, TICK, twist
from sim_world.simulator_node import Simulator

SENSORS = ('front', 'left', 'right')
FUZZ = settings(max_examples=60, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])
ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True)
ANY_FLOAT32 = st.floats(allow_nan=True, allow_infinity=True, width=32)
STAMP = st.tuples(st.integers(0, 2**31 - 1), st.integers(0, 999_999_999))


@pytest.fixture(scope='module', autouse=True)
def ros_context():
    """Initialise rclpy's default context once for the module, on a domain of its own."""
    domain = reserve_domain_id()
    rclpy.init(args=['--ros-args', '-p', 'use_sim_time:=true'], domain_id=domain,
               signal_handler_options=SignalHandlerOptions.NO)
    try:
        yield
    finally:
        rclpy.try_shutdown()
        release_domain_id(domain)


class Caught:
    """Node under test with its publisher wrapped: ``sent`` holds every message published."""

    def __init__(self, node, attribute='pub'):
        """Wrap ``node.<attribute>.publish``."""
        self.node = node
        self.sent = []
        publisher = getattr(node, attribute)
        original = publisher.publish

        def publish(msg):
            self.sent.append(msg)
            original(msg)
        publisher.publish = publish

    def __enter__(self):
        """Return self."""
        return self

    def __exit__(self, *exc):
        """Destroy the node."""
        self.node.destroy_node()
        return False


def feed_fuzzy(node, t_ns, skip=(), setpoint=(0.5, 0.0)):
    """Give the fuzzy controller one tick of inputs, except the ones named in ``skip``."""
    if 'desired' not in skip:
        node.on_input('desired', desired(t_ns, *setpoint))
    if 'odom' not in skip:
        node.on_input('odom', odom(t_ns))
    for name in SENSORS:
        if name not in skip:
            node.on_input(name, range_msg(t_ns))


def is_zero(msg):
    """Tell whether a Twist commands no motion."""
    return msg.linear.x == 0.0 and msg.angular.z == 0.0


def numbers(msg):
    """Return every float of a published message."""
    if isinstance(msg, Twist):
        return [msg.linear.x, msg.linear.y, msg.linear.z,
                msg.angular.x, msg.angular.y, msg.angular.z]
    if isinstance(msg, JointState):
        return list(msg.effort) + list(msg.velocity) + list(msg.position)
    return [msg.vector.x, msg.vector.y, msg.vector.z]


def assert_finite(messages):
    """Every number of every message is finite."""
    for msg in messages:
        assert all(math.isfinite(x) for x in numbers(msg)), msg


# --- REP 117 -----------------------------------------------------------------------------------

def test_rep117_reading_of_ranges():
    """+inf, -inf and NaN keep their meaning; out-of-limit readings and bad limits are mapped."""
    assert rep117_range(range_msg(0, math.inf)) == math.inf
    assert rep117_range(range_msg(0, -math.inf)) == -math.inf
    assert math.isnan(rep117_range(range_msg(0, math.nan)))
    assert rep117_range(range_msg(0, 0.01)) == -math.inf      # below min_range: too close
    assert rep117_range(range_msg(0, 7.0)) == math.inf        # beyond max_range: nothing
    assert rep117_range(range_msg(0, 1.5)) == 1.5
    assert math.isnan(rep117_range(range_msg(0, 1.0, low=2.0, high=1.0)))
    assert math.isnan(rep117_range(range_msg(0, 1.0, low=math.nan)))


# --- fuzzy controller --------------------------------------------------------------------------

def test_fuzzy_controller_stops_on_a_stale_setpoint_and_resumes():
    """The setpoint stops coming: zero cmd_vel once per tick after 0.5 s; motion when it returns.

    The fault is logged once on entering and once on leaving (the episode log).
    """
    with Caught(FuzzyController()) as caught:
        node = caught.node
        for k in range(5):
            feed_fuzzy(node, k * TICK)
        assert len(caught.sent) == 5 and not is_zero(caught.sent[-1])
        caught.sent.clear()
        for k in range(5, 25):                           # planner silent from t = 0.25 s
            feed_fuzzy(node, k * TICK, skip=('desired',))
        # ages 0.05 .. 0.5 s: no tick completes, nothing sent; beyond 0.5 s one stop per tick
        assert len(caught.sent) == 25 - 15 and all(is_zero(m) for m in caught.sent)
        assert list(node.guard.log.active) == ['inputs']
        caught.sent.clear()
        for k in range(25, 28):
            feed_fuzzy(node, k * TICK)
        assert len(caught.sent) == 3 and not is_zero(caught.sent[-1])
        assert not node.guard.log.active


def test_fuzzy_controller_takes_tracker_parameters_live_and_refuses_bad_ones():
    """heading_gain, max_omega and turn_speed apply from the next tick; out of range: refused."""
    with Caught(FuzzyController()) as caught:
        node = caught.node
        step = node.step
        assert (step.tracker.heading_gain, step.tracker.max_omega, step.hand_over.turn_speed) == \
            (3.0, 4.0, 0.2)
        feed_fuzzy(node, 0, setpoint=(0.0, 0.5))        # setpoint 90 degrees left: turn
        assert caught.sent[-1].angular.z == pytest.approx(4.0)      # 3 x pi/2, capped at 4
        ok = node.set_parameters([rclpy.parameter.Parameter('max_omega', value=2.5)])[0]
        assert ok.successful and node.step.tracker.max_omega == 2.5
        feed_fuzzy(node, TICK, setpoint=(0.0, 0.5))
        assert caught.sent[-1].angular.z == pytest.approx(2.5)
        for name in ('heading_gain', 'max_omega', 'turn_speed'):
            result = node.set_parameters([rclpy.parameter.Parameter(name, value=0.0)])[0]
            assert not result.successful and 'out of range' in result.reason
        assert (node.step.tracker.heading_gain, node.step.hand_over.turn_speed) == (3.0, 0.2)
        # The membership parameters are compiled at start: a change is refused, not ignored.
        result = node.set_parameters([rclpy.parameter.Parameter('possible_zero', value=0.8)])[0]
        assert not result.successful


def test_fuzzy_controller_refuses_non_finite_odometry_and_setpoint():
    """A NaN pose or setpoint gives a zero command for that tick, never a computed one."""
    with Caught(FuzzyController()) as caught:
        node = caught.node
        bad = odom(0)
        bad.pose.pose.position.x = math.nan
        node.on_input('odom', bad)
        feed_fuzzy(node, 0, skip=('odom',))
        assert [is_zero(m) for m in caught.sent] == [True]
        node.on_input('desired', desired(TICK, math.inf, 0.0))
        feed_fuzzy(node, TICK, skip=('desired',))
        assert [is_zero(m) for m in caught.sent] == [True, True]


def test_fuzzy_controller_emergency_stop_overrides_and_releases():
    """E-stop: an immediate zero command, then zero every tick; release: motion again."""
    with Caught(FuzzyController()) as caught:
        node = caught.node
        feed_fuzzy(node, 0)
        node.guard.estop._on_message(Bool(data=True))
        feed_fuzzy(node, TICK)
        feed_fuzzy(node, 2 * TICK)
        assert [is_zero(m) for m in caught.sent] == [False, True, True, True]
        node.guard.estop._on_message(Bool(data=False))
        feed_fuzzy(node, 3 * TICK)
        assert not is_zero(caught.sent[-1])


def test_fuzzy_controller_answers_a_repeated_tick_again_only_to_a_late_subscriber():
    """A tick published again gets its cmd_vel again only if a subscriber matched since.

    A plain Twist carries no tick: a subscriber that had the first copy would take a second
    one as the next tick's command. One that matched after the first did not get it.
    """
    with Caught(FuzzyController()) as caught:
        feed_fuzzy(caught.node, 0)
        feed_fuzzy(caught.node, 0)
        assert len(caught.sent) == 1
        late = rclpy.create_node('late_subscriber')
        try:
            late.create_subscription(Twist, 'cmd_vel', lambda msg: None, 10)
            publisher = caught.node.pub.publisher
            deadline = time.monotonic() + 30.0
            while publisher.get_subscription_count() < 1 and time.monotonic() < deadline:
                time.sleep(0.01)
            feed_fuzzy(caught.node, 0)
            assert len(caught.sent) == 2 and caught.sent[0] is caught.sent[1]
            feed_fuzzy(caught.node, 0)
            assert len(caught.sent) == 2
        finally:
            late.destroy_node()


@FUZZ
@given(name=st.sampled_from(('desired', 'odom') + SENSORS), stamp=STAMP,
       values=st.lists(ANY_FLOAT, min_size=7, max_size=7),
       reading=st.tuples(ANY_FLOAT32, ANY_FLOAT32, ANY_FLOAT32))
def test_fuzz_fuzzy_controller(name, stamp, values, reading):
    """Random inputs between valid ticks: no exception, every published command finite."""
    with Caught(FuzzyController()) as caught:
        node = caught.node
        t = stamp[0] * 1_000_000_000 + stamp[1]
        feed_fuzzy(node, t)
        if name == 'desired':
            msg = desired(t + TICK, values[0], values[1])
            msg.vector.z = values[2]
        elif name == 'odom':
            msg = odom(t + TICK)
            p, o = msg.pose.pose.position, msg.pose.pose.orientation
            p.x, p.y, o.x, o.y, o.z, o.w, msg.twist.twist.linear.x = values
        else:
            msg = range_msg(t + TICK, *reading)
        node.on_input(name, msg)
        feed_fuzzy(node, t + TICK, skip=(name,))
        assert caught.sent
        assert_finite(caught.sent)


# --- pid controller ----------------------------------------------------------------------------

def test_pid_stops_the_wheels_on_stale_cmd_vel_and_resumes():
    """cmd_vel stops: every tick is still answered; after 0.5 s with the stop command (0, 0).

    Wheels turning forward get braking voltages (negative), and the next command resumes.
    """
    with Caught(PidController()) as caught:
        node = caught.node
        for k in range(3):
            node.on_joints(joints(k * TICK, 10.0, 10.0))
            node.on_cmd(twist(0.5, 0.0))
        assert len(caught.sent) == 3
        caught.sent.clear()
        for k in range(3, 20):                      # no cmd_vel from t = 0.15 s on
            node.on_joints(joints(k * TICK, 10.0, 10.0))
        stopped = list(caught.sent)
        assert len(stopped) == 20 - 13              # ticks older than 0.5 s after t = 0.1 s
        assert all(m.effort[0] < 0.0 and m.effort[1] < 0.0 for m in stopped)
        assert 'stale' in node.faults.active
        for k in range(20, 25):
            node.on_joints(joints(k * TICK, 0.0, 0.0))
            node.on_cmd(twist(0.5, 0.0))
        assert len(caught.sent) == len(stopped) + 5 and 'stale' not in node.faults.active
        assert caught.sent[-1].effort[0] > 0.0


def test_pid_takes_a_stamped_copy_of_an_answered_tick_never_as_the_next_command():
    """A TwistStamped of a tick answered already (a copy for a tick published again) is
    dropped: the next tick waits for its own command and gets the in-process voltages."""
    with Caught(PidController()) as caught:
        node = caught.node
        loops = node.step.controller
        expected = WheelControlStep(loops.dt, *loops.gains(), geometry=node.step.geometry,
                                    max_voltage=loops.max_voltage, motor_gain=loops.motor_gain)
        node.on_joints(joints(0, 1.0, 1.0))
        node.on_cmd(TwistStamped(header=joints(0).header, twist=twist(0.3, 0.1)))
        node.on_joints(joints(0, 1.0, 1.0))                    # the tick published again
        node.on_cmd(TwistStamped(header=joints(0).header, twist=twist(0.3, 0.1)))
        node.on_joints(joints(TICK, 2.0, 1.5))
        assert len(caught.sent) == 2 and caught.sent[0] is caught.sent[1]
        node.on_cmd(TwistStamped(header=joints(TICK).header, twist=twist(0.0, 0.0)))
        assert [list(m.effort) for m in caught.sent] == [
            list(expected((0.3, 0.1), (1.0, 1.0)))] * 2 + [
            list(expected((0.0, 0.0), (2.0, 1.5)))]


def test_pid_emergency_stop_is_zero_voltage_every_tick():
    """E-stop: zero volts at once and on every tick without waiting for a command; dropped
    commands; release: commands work again."""
    with Caught(PidController()) as caught:
        node = caught.node
        node.on_joints(joints(0, 10.0, 10.0))
        node.on_cmd(twist(0.5, 0.0))
        node.estop._on_message(Bool(data=True))
        for k in range(1, 4):
            node.on_joints(joints(k * TICK, 10.0, 10.0))
            node.on_cmd(twist(1.0, 0.0))
        assert [list(m.effort) for m in caught.sent[1:]] == [[0.0, 0.0]] * 4
        node.estop._on_message(Bool(data=False))
        node.on_joints(joints(4 * TICK, 0.0, 0.0))
        node.on_cmd(twist(0.5, 0.0))
        assert caught.sent[-1].effort[0] > 0.0


def test_pid_answers_bad_joint_states_with_zero_volts():
    """Wrong joint names or NaN speeds: the tick is answered (lockstep goes on) with 0 V."""
    with Caught(PidController()) as caught:
        node = caught.node
        msg = joints(0)
        msg.name = ['left', 'right']
        node.on_cmd(twist(0.5, 0.0))
        node.on_joints(msg)
        node.on_cmd(twist(0.5, 0.0))
        node.on_joints(joints(TICK, math.nan, 1.0))
        assert [list(m.effort) for m in caught.sent] == [[0.0, 0.0]] * 2


@FUZZ
@given(v=ANY_FLOAT, omega=ANY_FLOAT, stamp=STAMP,
       names=st.lists(st.sampled_from(WHEEL_JOINTS + ['', 'caster', 'left_wheel_joint']),
                      max_size=4),
       speeds=st.lists(ANY_FLOAT, max_size=4))
def test_fuzz_pid_controller(v, omega, stamp, names, speeds):
    """Random commands and joint states: no exception, every voltage finite and bounded."""
    with Caught(PidController()) as caught:
        node = caught.node
        t = stamp[0] * 1_000_000_000 + stamp[1]
        msg = set_stamp(JointState(), t)
        msg.name, msg.velocity = names, speeds
        node.on_cmd(twist(v, omega))
        node.on_joints(msg)
        node.on_joints(joints(t + TICK, *(speeds + [0.0, 0.0])[:2]))
        node.on_cmd(twist(v, omega))
        assert caught.sent
        assert_finite(caught.sent)
        assert all(abs(u) <= 12.0 for m in caught.sent for u in m.effort)


# --- planner -----------------------------------------------------------------------------------

def goal(x, y, frame='odom'):
    """Return a goal pose."""
    msg = PoseStamped()
    msg.header.frame_id = frame
    msg.pose.position.x, msg.pose.position.y = x, y
    msg.pose.orientation.w = 1.0
    return msg


def feed_planner(node, t_ns, front=math.inf, pose=(0.0, 0.0, 0.0)):
    """Give the planner one tick."""
    node.on_odom(odom(t_ns, *pose))
    node.on_input('front', range_msg(t_ns, front))
    node.on_input('left', range_msg(t_ns))
    node.on_input('right', range_msg(t_ns))


def test_planner_refuses_bad_goals():
    """NaN, another frame, and a goal on a sensed obstacle are refused: zero setpoint."""
    with Caught(Planner()) as caught:
        node = caught.node
        feed_planner(node, 0, front=1.0)             # a return 1.2 m ahead of the centre
        for bad in (goal(math.nan, 1.0), goal(5.0, 0.0, frame='map'), goal(1.25, 0.0)):
            node.on_goal(bad)
            assert node.goal is None
        feed_planner(node, TICK, front=1.0)
        assert (caught.sent[-1].vector.x, caught.sent[-1].vector.y) == (0.0, 0.0)
        node.on_goal(goal(-5.0, 0.0))                # a free goal is taken
        feed_planner(node, 2 * TICK, front=1.0)
        assert caught.sent[-1].vector.x < 0.0


def test_planner_non_finite_odometry_gives_a_zero_setpoint():
    """A tick with NaN odometry: a zero setpoint, stamped with the tick."""
    with Caught(Planner()) as caught:
        node = caught.node
        node.on_goal(goal(5.0, 0.0))
        feed_planner(node, 0, pose=(math.nan, 0.0, 0.0))
        assert len(caught.sent) == 1 and caught.sent[0].vector.x == 0.0
        assert 'setpoint' in node.faults.active


@FUZZ
@given(stamp=STAMP, values=st.lists(ANY_FLOAT, min_size=5, max_size=5),
       reading=st.tuples(ANY_FLOAT32, ANY_FLOAT32, ANY_FLOAT32),
       frame=st.sampled_from(('', 'odom', 'map', 'base_link')))
def test_fuzz_planner(stamp, values, reading, frame):
    """Random goals, odometry and ranges: no exception, every setpoint finite."""
    with Caught(Planner()) as caught:
        node = caught.node
        t = stamp[0] * 1_000_000_000 + stamp[1]
        node.on_goal(goal(values[0], values[1], frame))
        feed_planner(node, t)
        msg = odom(t + TICK, values[2], values[3])
        msg.pose.pose.orientation.z = values[4]
        node.on_odom(msg)
        for name in SENSORS:
            node.on_input(name, range_msg(t + TICK, *reading))
        assert len(caught.sent) == 2
        assert_finite(caught.sent)


# --- simulator ---------------------------------------------------------------------------------

@FUZZ
@given(names=st.lists(st.sampled_from(WHEEL_JOINTS + ['x']), max_size=3),
       efforts=st.lists(ANY_FLOAT, max_size=3), stamp=STAMP)
def test_fuzz_simulator_wheel_command(names, efforts, stamp):
    """Random wheel commands: no exception; the held command is always finite."""
    node = Simulator()
    try:
        msg = set_stamp(JointState(), stamp[0] * 1_000_000_000 + stamp[1])
        msg.name, msg.effort = names, efforts
        node.on_wheel_command(msg)
        assert all(math.isfinite(u) for u in node.command)
    finally:
        node.destroy_node()


# --- parameters --------------------------------------------------------------------------------

def test_parameter_relation_checked_on_declaration_and_change():
    """A relation (min_range < max_range) refuses a change with the reason, and a start-up."""
    node = rclpy.create_node('relation_test')
    try:
        params = ParameterSet(node)
        params.declare('min_range', 0.02, 'lower limit', low=0.0)
        params.declare('max_range', 3.0, 'upper limit', low=0.0)
        params.relate(('min_range', 'max_range'), lambda lo, hi: lo < hi,
                      'min_range < max_range')
        result = node.set_parameters([rclpy.parameter.Parameter('min_range', value=5.0)])[0]
        assert not result.successful and 'min_range < max_range' in result.reason
        assert node.get_parameter('min_range').value == 0.02
        result = node.set_parameters([rclpy.parameter.Parameter('max_range', value=-1.0)])[0]
        assert not result.successful and 'out of range' in result.reason
        assert node.set_parameters([rclpy.parameter.Parameter('min_range', value=1.0)])[0] \
            .successful
        with pytest.raises(ParameterException, match='min_range < 0.5'):
            params.relate(('min_range',), lambda lo: lo < 0.5, 'min_range < 0.5')
    finally:
        node.destroy_node()
