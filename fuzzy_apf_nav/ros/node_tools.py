"""What every node of the package shares: QoS profiles, parameters, stamps and the entry point.

The safety pieces live here too, so that every node fails the same way (docs/safety.md):
:class:`InputWatchdog` (inputs older than a timeout on simulated time),
:class:`EmergencyStop` (the latched ``emergency_stop`` topic), :class:`CommandGuard` (both, plus
one stop command per tick while they hold), :func:`rep117_range`, :func:`finite`,
:func:`odometry_is_finite` and :func:`goal_refusal`; :func:`run` refuses parameter overrides
that the node does not declare. The reading of a sensor_msgs/LaserScan (:class:`ScanReader`,
which refuses what :func:`laser_scan_refusal` names) is here as well.
"""

from collections import deque
import math
import sys

import numpy as np
import rclpy
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rcl_interfaces.msg import SetParametersResult
from rclpy.executors import ExternalShutdownException
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.exceptions import ParameterException
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from sensor_msgs.msg import LaserScan, Range
from std_msgs.msg import Bool

from fuzzy_apf_nav.basics.kinematics import yaw_from_quaternion
from fuzzy_apf_nav.basics.schema import Schema
from fuzzy_apf_nav.ros.executor import spin_until_shutdown
from fuzzy_apf_nav.ros.node_signals import interrupt_once, quiet_signals, settle_before_exit
from fuzzy_apf_nav.robot.scan import layout_refusal, Scan, scan_refusal

#: Range sensors: best effort, keep last 5 (the sensor-data profile of rclpy).
SENSOR_QOS = qos_profile_sensor_data
#: Commands and state: reliable, keep last 10.
RELIABLE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
#: The goal: reliable and latched, so a late subscriber still gets the last goal.
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)


def import_tf_message():
    """Return the ``tf2_msgs.msg.TFMessage`` class, or None where it cannot be imported.

    ``tf2_msgs`` comes with a full ROS install, not with the wheels: the simulator publishes
    TF live where it exists, and the recorder writes TF into the bag where it does not.
    """
    try:
        from tf2_msgs.msg import TFMessage
    except ImportError:
        return None
    return TFMessage


def weakened_qos(current, offered):
    """Return ``current`` weakened so that every publisher QoS in ``offered`` serves it.

    A best-effort publisher makes the reliability best effort, a volatile one the durability
    volatile; history and depth stay. None when ``current`` needs no change.
    """
    reliability, durability = current.reliability, current.durability
    if any(p.reliability == ReliabilityPolicy.BEST_EFFORT for p in offered):
        reliability = ReliabilityPolicy.BEST_EFFORT
    if any(p.durability == DurabilityPolicy.VOLATILE for p in offered):
        durability = DurabilityPolicy.VOLATILE
    if (reliability, durability) == (current.reliability, current.durability):
        return None
    return QoSProfile(history=current.history, depth=current.depth, reliability=reliability,
                      durability=durability)


def subscribe_any_durability(node, msg_type, topic, callback):
    """Subscribe ``topic``: volatile and transient-local publishers alike reach ``callback``.

    For a latched state that a node starting late must still learn (the emergency stop). Two
    reliable subscriptions: a volatile one (depth 10), which matches every reliable publisher
    (``ros2 topic pub``, RViz, Foxglove: volatile), and a transient-local one (depth 1), which
    also hands over the last sample a latched publisher holds. A latched publisher's live
    sample reaches ``callback`` twice, once from each: ``callback`` must take a state, not an
    event (``EmergencyStop`` acts on a change only). The events executor (``ros.executor``)
    runs them in the order they arrived, each sample's two copies one after the other, so the
    second copy never follows a newer sample; and each subscription's last sample is the
    newest, so the state after the last arrival is the newest sample's. (Telling the copies
    apart needs the message info, which rclpy 7.1's events executor cannot hand a callback.)
    The transient-local subscription's incompatible-QoS event for a volatile publisher is
    expected and not logged here; a volatile publisher does log it on its side (its samples
    reach the volatile subscription all the same). Returns the two subscriptions.
    """
    quiet = SubscriptionEventCallbacks(incompatible_qos=lambda event: None)
    return (node.create_subscription(msg_type, topic, callback, RELIABLE_QOS),
            node.create_subscription(msg_type, topic, callback, LATCHED_QOS,
                                     event_callbacks=quiet))


class ParameterSet:
    """Declares a node's parameters with descriptors and refuses values outside their range."""

    def __init__(self, node):
        """Attach to ``node`` and register the on-change validator."""
        self._node = node
        self._checks = {}
        self._relations = []
        node.add_on_set_parameters_callback(self._validate)

    def relate(self, names, holds, text):
        """Require ``holds(*values of names)`` on declaration and on every change.

        ``text`` states the relation (e.g. ``'min_range < max_range'``); a change that breaks
        it is refused with that text, and :meth:`check_relations` raises at start-up.
        """
        self._relations.append((tuple(names), holds, text))
        self.check_relations()

    def check_relations(self, proposed=None):
        """Raise ParameterException when a relation fails for the current (or proposed) values."""
        reason = self._relation_reason(proposed or {})
        if reason:
            raise ParameterException(reason, [])

    def _relation_reason(self, proposed):
        for names, holds, text in self._relations:
            if not all(n in proposed or self._node.has_parameter(n) for n in names):
                continue
            values = [proposed[n] if n in proposed else self._node.get_parameter(n).value
                      for n in names]
            if not holds(*values):
                shown = ', '.join(f'{n}={v!r}' for n, v in zip(names, values))
                return f'parameters: expected {text}, got {shown}'
        return ''

    def declare(self, name, default, description, low=None, high=None, read_only=False,
                choices=None):
        """Declare ``name`` with a range or a set of choices; return its current value."""
        descriptor = ParameterDescriptor(name=name, description=description, read_only=read_only)
        if low is not None or high is not None:
            if isinstance(default, bool) or not isinstance(default, (int, float)):
                raise TypeError(f'{name}: a range needs a numeric parameter')
            lo = -math.inf if low is None else low
            hi = math.inf if high is None else high
            if isinstance(default, int):
                descriptor.integer_range = [IntegerRange(
                    from_value=int(max(lo, -2**62)), to_value=int(min(hi, 2**62)), step=0)]
            else:
                descriptor.floating_point_range = [FloatingPointRange(
                    from_value=float(lo), to_value=float(hi), step=0.0)]
            descriptor.additional_constraints = f'in [{lo}, {hi}]'
        if choices is not None:
            descriptor.additional_constraints = 'one of: ' + ', '.join(choices)
        self._checks[name] = Schema(default, description, low=low, high=high,
                                    choices=None if choices is None else tuple(choices))
        self._node.declare_parameter(name, default, descriptor)
        value = self._node.get_parameter(name).value
        reason = self._reason(name, value)
        if reason:
            raise ParameterException(reason, [name])
        return value

    def declare_group(self, group):
        """Declare every parameter of ``group`` (``basics.schema.Group``); return its settings.

        Name, default, description (with the unit), range or choices and read-only come from
        the group's schemas (``basics/schema.py``), so nothing is restated here. A combination
        the settings class refuses raises ParameterException naming the group's parameters.
        """
        values = {}
        for name, (_, schema) in group.parameters().items():
            text = f'{schema.description} ({schema.unit})' if schema.unit else schema.description
            values[name] = self.declare(name, schema.default, text, low=schema.low,
                                        high=schema.high, read_only=schema.read_only,
                                        choices=schema.choices)
        try:
            return group.build(values)
        except ValueError as error:
            raise ParameterException(f"{group.prefix.rstrip('._') or group.cls.__name__}: {error}",
                                     list(values)) from None

    def _reason(self, name, value):
        """Return why ``value`` of ``name`` is refused, by its schema (``Schema.reason``)."""
        reason = self._checks[name].reason(value)
        return f'parameter {name}: {reason}' if reason else ''

    def _validate(self, parameters):
        for parameter in parameters:
            if parameter.name in self._checks:
                reason = self._reason(parameter.name, parameter.value)
                if reason:
                    return SetParametersResult(successful=False, reason=reason)
        reason = self._relation_reason({p.name: p.value for p in parameters})
        if reason:
            return SetParametersResult(successful=False, reason=reason)
        return SetParametersResult(successful=True)


def undeclared_overrides(node):
    """Return the names of parameter overrides (params files, ``-p``) the node never declared.

    rclpy silently keeps overrides of undeclared parameters; a misspelt key in a params file
    would then change nothing. :func:`run` refuses to start with any.
    """
    return sorted(name for name in node._parameter_overrides if not node.has_parameter(name))


def stamp_ns(header):
    """Return a header's stamp in integer nanoseconds."""
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


#: A held input is due again this long before ``stamp + period`` (ns): stamps rounded to ns.
DUE_TOLERANCE_NS = 1_000_000
#: Messages of a held input kept to choose from.
HELD_DEPTH = 8


class StampedInputs:
    """Latest message of each named input; ready once all carry the same, not yet used stamp.

    This is what makes the graph deterministic in lockstep: a node computes tick k only from
    inputs stamped with tick k's time, whatever order the topics arrive in.

    A tick computed already never is again; when every input arrives once more with that
    tick's stamp (the lockstep simulator publishes a tick again when its answer got lost),
    ``on_repeat(stamp)`` is called, e.g. :meth:`RepeatablePublisher.repeat`, so the lost answer
    is sent again instead of the chain stalling for good.

    ``held`` names inputs that may come at a lower rate than the tick (a laser scan): tick
    ``t`` (the stamp the other inputs share) takes the newest held message stamped at or
    before ``t``, once no newer one stamped by ``t`` can still come. That is so when it is
    stamped ``t``, when a message stamped after ``t`` has arrived already (one topic keeps its
    order), or when the newest one, stamped ``s``, says the next is not due yet:
    ``t < s + period`` (the message's ``period`` attribute in s, e.g.
    ``robot.scan.Scan.period``; 0 or none: due at every tick, as an input that is not held).
    Otherwise the tick waits for it. A tick before the first held message is never computed.
    Held inputs take no part in noticing a repeated tick.
    """

    def __init__(self, names, on_repeat=None, held=()):
        """Track the inputs in ``names`` (``held`` among them); ``on_repeat(stamp)`` as above."""
        self._latest = {name: None for name in names if name not in held}
        self._stamps = dict.fromkeys(self._latest)
        self._held = {name: deque(maxlen=HELD_DEPTH) for name in names if name in held}
        self._done = -1
        self._on_repeat = on_repeat
        self._repeated = set()

    def put(self, name, msg, stamp):
        """Store ``msg`` of input ``name`` stamped ``stamp`` (ns)."""
        if name in self._held:
            kept = self._held[name]
            while kept and kept[-1][0] >= stamp:        # published again, or out of order
                kept.pop()
            kept.append((stamp, msg))
            return
        self._latest[name] = msg
        self._stamps[name] = stamp
        if self._on_repeat is not None and stamp == self._done:
            self._repeated.add(name)
            if len(self._repeated) == len(self._latest):
                self._repeated.clear()
                self._on_repeat(stamp)

    def _held_message(self, name, stamp):
        """Return ``(True, message)`` of held input ``name`` for tick ``stamp``, else False."""
        kept = self._held[name]
        older = [entry for entry in kept if entry[0] <= stamp]
        if not older:
            return False, None
        last_stamp, message = older[-1]
        period = float(getattr(message, 'period', 0.0) or 0.0)
        final = (len(older) < len(kept) or last_stamp == stamp
                 or (period > 0.0
                     and stamp < last_stamp + round(period * 1e9) - DUE_TOLERANCE_NS))
        return final, message

    def take(self):
        """Return (stamp, {name: msg}) when every input shares a new stamp, else None."""
        stamps = set(self._stamps.values())
        if len(stamps) != 1:
            return None
        stamp = stamps.pop()
        if stamp is None or stamp <= self._done:
            return None
        chosen = {}
        for name in self._held:
            final, chosen[name] = self._held_message(name, stamp)
            if not final:
                return None
        self._done = stamp
        self._repeated.clear()
        return stamp, {**self._latest, **chosen}


class RepeatablePublisher:
    """A publisher that keeps its last message to publish it again for a repeated tick.

    ``stamped``: the message carries the tick it answers (a header stamp), so a subscriber
    takes a copy of it as that tick's again and never as the next tick's (``StampedInputs``,
    the simulator's wheel command). An unstamped message (a plain ``cmd_vel`` Twist) cannot be
    told from the next tick's: :meth:`repeat` then publishes it again only when a subscriber
    matched after it was sent. A subscriber matched at :meth:`publish` time gets it (reliable
    QoS; the history of depth 10 is never outrun in lockstep, one message per tick), so a
    copy could only reach it as a second command, which its consumer would pair with the
    next tick (the graph then leaves the in-process loop: docs/experiments.md, parity).
    """

    def __init__(self, publisher, stamped=True):
        """Wrap an rclpy publisher; ``stamped`` as above."""
        self.publisher = publisher
        self.stamped = stamped
        self.last = None
        self.matched = 0

    def publish(self, msg):
        """Publish ``msg`` and keep it, with the number of subscribers it reaches."""
        self.last = msg
        self.matched = self.publisher.get_subscription_count()
        self.publisher.publish(msg)

    def repeat(self, stamp=None):
        """Publish the last message again for a repeated tick (``stamp`` is not used).

        An unstamped message only when a subscriber matched since it was sent (see above).
        """
        if self.last is None:
            return
        if self.stamped or self.publisher.get_subscription_count() > self.matched:
            self.publish(self.last)


#: Inputs older than this (simulated seconds) stop the robot (Nav2's ``source_timeout``).
INPUT_TIMEOUT = 0.5


def finite(*values):
    """Tell whether every value is a finite real number."""
    try:
        return all(math.isfinite(v) for v in values)
    except TypeError:
        return False


def rep117_range(msg):
    """Return a sensor_msgs/Range reading as REP 117 means it.

    ``+inf``: nothing within ``max_range``; ``-inf``: closer than ``min_range`` (collision
    imminent); NaN: invalid. A finite reading below ``min_range`` counts as ``-inf`` and one
    above ``max_range`` as ``+inf``. A message whose limits make no sense (not finite, or not
    ``0 <= min_range < max_range``) cannot be read: NaN, which the controllers treat as unsafe.
    """
    reading, low, high = float(msg.range), float(msg.min_range), float(msg.max_range)
    if not (finite(low, high) and 0.0 <= low < high):
        return math.nan
    if math.isfinite(reading):
        if reading < low:
            return -math.inf
        if reading > high:
            return math.inf
    return reading


def odometry_fault(msg):
    """Return why a nav_msgs/Odometry cannot be used ('' when its pose and twist are finite)."""
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    t = msg.twist.twist
    if not finite(p.x, p.y, p.z, o.x, o.y, o.z, o.w):
        return 'odometry pose not finite'
    if not finite(t.linear.x, t.linear.y, t.angular.z):
        return 'odometry twist not finite'
    if o.x * o.x + o.y * o.y + o.z * o.z + o.w * o.w < 1e-12:
        return 'odometry orientation is a zero quaternion'
    return ''


def message_fault(msg):
    """Return why an input message cannot be used ('' when it can).

    Odometry and vectors must be finite; a range reading may be anything (REP 117 gives every
    value a meaning, :func:`rep117_range`).
    """
    if hasattr(msg, 'pose') and hasattr(msg, 'twist'):
        return odometry_fault(msg)
    if hasattr(msg, 'vector'):
        v = msg.vector
        return '' if finite(v.x, v.y, v.z) else 'setpoint not finite'
    return ''


def keep_at_start(params, name, value):
    """Refuse every change of the declared parameter ``name`` (now ``value``) on the running node.

    For a choice the node wires itself by at start (its subscriptions: ``sensor_input``), which
    a change could not reach: the change is refused with that reason instead of being taken
    and ignored. ``params`` is the node's :class:`ParameterSet`.
    """
    params.relate((name,), lambda proposed: proposed == value,
                  f'{name} to stay {value!r} (it is read at start only)')


def laser_scan(msg, mount):
    """Return the ``robot.scan.Scan`` of a sensor_msgs/LaserScan mounted at ``mount``.

    ``mount`` is ``(x, y, yaw)`` of the scan frame in ``base_link``; the ranges become float64
    with their REP 117 values (+inf, -inf, NaN) kept; ``scan_time`` becomes the ``period``
    (0 when it is not a finite positive number). Nothing is checked here.
    """
    period = float(msg.scan_time)
    return Scan(angle_min=float(msg.angle_min), angle_increment=float(msg.angle_increment),
                ranges=np.array(msg.ranges, dtype=float), range_min=float(msg.range_min),
                range_max=float(msg.range_max), mount=tuple(mount),
                period=period if math.isfinite(period) and period > 0.0 else 0.0)


def laser_scan_refusal(msg, frame_id, scan=None):
    """Return why a sensor_msgs/LaserScan cannot be read ('' when it can).

    Refused: a frame other than ``frame_id`` (the scan frame whose mount in ``base_link`` the
    node's ``sensors.scan.*`` parameters give), angles that do not fit the number of ranges
    (``robot.scan.layout_refusal``: non-finite, ``angle_max < angle_min``, a count off by more
    than one ray), and what ``robot.scan.scan_refusal`` refuses of its ``Scan`` (``scan``, made
    by :func:`laser_scan` when None): no ranges, ``angle_increment <= 0`` with several rays,
    more than a full turn, range limits not ``0 <= range_min < range_max``. The ranges
    themselves are never refused: every value has its REP 117 meaning.
    """
    if msg.header.frame_id != frame_id:
        return f"frame '{msg.header.frame_id}', expected '{frame_id}' (sensors.scan.frame_id)"
    if scan is None:
        scan = laser_scan(msg, (0.0, 0.0, 0.0))
    return (layout_refusal(float(msg.angle_min), float(msg.angle_max),
                           float(msg.angle_increment), len(msg.ranges))
            or scan_refusal(scan))


def subscribe_sensors(node, names, on_input, on_scan):
    """Subscribe ``node`` to its sensors (sensor-data QoS), one subscription per name.

    ``names`` are ``robot.scan.sensor_topics``' names: ``scan`` (sensor_msgs/LaserScan on
    ``scan``) calls ``on_scan(msg)``, a cone's name (sensor_msgs/Range on ``range/<name>``)
    ``on_input(name, msg)``.
    """
    for name in names:
        if name == 'scan':
            node.create_subscription(LaserScan, 'scan', on_scan, SENSOR_QOS)
        else:
            node.create_subscription(Range, f'range/{name}',
                                     lambda msg, n=name: on_input(n, msg), SENSOR_QOS)


class ScanReader:
    """Read one scanner's sensor_msgs/LaserScan messages as ``robot.scan.Scan``.

    ``frame_id`` is the scan frame the node is configured for, ``mount`` its pose ``(x, y,
    yaw)`` in ``base_link`` (the ``sensors.scan.*`` parameters).
    """

    def __init__(self, frame_id, mount):
        """Read scans of frame ``frame_id`` mounted at ``mount`` (m, m, rad) in base_link."""
        self.frame_id = frame_id
        self.mount = tuple(float(value) for value in mount)

    def __call__(self, msg):
        """Return ``(Scan, '')``, or ``(None, why)`` when :func:`laser_scan_refusal` refuses it."""
        scan = laser_scan(msg, self.mount)
        reason = laser_scan_refusal(msg, self.frame_id, scan)
        return (None, reason) if reason else (scan, '')


def goal_refusal(x, y, frame, expected_frame, obstacle_points=(), clearance=0.0):
    """Return why a goal is refused ('' when it is accepted).

    Refused: a non-finite position, a frame other than ``expected_frame`` (an empty frame
    means ``expected_frame``), and a goal closer than ``clearance`` (the robot's radius) to a
    sensed obstacle point: the robot could never stand there. The planner only knows the
    obstacles it has sensed, so a goal inside an obstacle not yet seen is accepted.
    """
    if not finite(x, y):
        return f'position ({x}, {y}) not finite'
    if frame not in ('', expected_frame):
        return f"frame '{frame}', expected '{expected_frame}'"
    for point in obstacle_points:
        gap = math.hypot(point[0] - x, point[1] - y)
        if gap < clearance:
            return (f'({x:.2f}, {y:.2f}) lies {gap:.2f} m from a sensed obstacle, closer than '
                    f'the robot radius {clearance:.2f} m')
    return ''


class EpisodeLog:
    """Log a fault once when it starts and once when it ends, not on every cycle (like Nav2)."""

    def __init__(self, logger):
        """Log through ``logger``."""
        self.logger = logger
        self.active = {}

    def report(self, key, reason):
        """Note that fault ``key`` holds (with ``reason``); log only when it starts."""
        if key not in self.active:
            self.logger.warning(f'{reason}: stopping')
        self.active[key] = reason

    def clear(self, key, text='resuming'):
        """Note that fault ``key`` is over; log only when it was active."""
        if self.active.pop(key, None) is not None:
            self.logger.info(f'{key}: fault over, {text}')


class InputWatchdog:
    """Find the inputs older than ``timeout`` seconds of simulated time.

    :meth:`seen` records an input's stamp, :meth:`stale` returns the names of the stale ones at
    ``now``. An input never seen counts from the first stamp of any input, so start-up is no
    fault but an input that never comes is. A stamp older than the newest one by more than the
    timeout means the clock jumped back (a simulator reset): the watchdog starts over.
    """

    def __init__(self, names, timeout=INPUT_TIMEOUT):
        """Watch the inputs in ``names`` with ``timeout`` seconds."""
        self.timeout_ns = int(round(timeout * 1e9))
        self.names = tuple(names)
        self.restart()

    def restart(self):
        """Forget every stamp."""
        self.stamps = dict.fromkeys(self.names)
        self.origin = None
        self.newest = None

    def seen(self, name, stamp):
        """Record input ``name`` stamped ``stamp`` (ns)."""
        if self.newest is not None and stamp < self.newest - self.timeout_ns:
            self.restart()
        self.stamps[name] = stamp
        self.tick(stamp)

    def tick(self, stamp):
        """Note that simulated time reached ``stamp`` (ns) without marking any input seen."""
        if self.newest is not None and stamp < self.newest - self.timeout_ns:
            self.restart()
        if self.origin is None:
            self.origin = stamp
        self.newest = stamp if self.newest is None else max(self.newest, stamp)

    def stale(self, now=None):
        """Return ``{name: age in s}`` of the inputs older than the timeout at ``now`` (ns).

        ``now`` defaults to the newest stamp seen.
        """
        if self.origin is None:
            return {}
        now = self.newest if now is None else now
        ages = {name: (now - (self.origin if stamp is None else stamp)) * 1e-9
                for name, stamp in self.stamps.items()}
        return {name: age for name, age in ages.items() if age * 1e9 > self.timeout_ns}


class EmergencyStop:
    """The ``emergency_stop`` input (std_msgs/Bool, any durability): True stops every command."""

    def __init__(self, node, on_change=None):
        """Subscribe on ``node``; call ``on_change(engaged)`` when the state changes."""
        self.engaged = False
        self._logger = node.get_logger()
        self._on_change = on_change
        subscribe_any_durability(node, Bool, 'emergency_stop', self._on_message)

    def _on_message(self, msg):
        engaged = bool(msg.data)
        if engaged == self.engaged:
            return
        self.engaged = engaged
        if engaged:
            self._logger.error('emergency stop engaged: commanding a stop until released')
        else:
            self._logger.warning('emergency stop released: resuming')
        if self._on_change is not None:
            self._on_change(engaged)


class CommandGuard:
    """Hold a controller at a stop while an input is stale or invalid or the e-stop is engaged.

    Call :meth:`hold` on every input arrival before using the input. It returns True when the
    node must not compute from it; ``publish_stop()`` has then been called, once per tick
    (input stamp), so that a lockstep simulator still gets its answer, and that tick is not
    computed afterwards (one answer per tick, also when a late input completes it). Each
    fault is logged once when it starts and once when it ends (:class:`EpisodeLog`). With
    ``timer_period`` a timer on the node's clock (simulated time under ``use_sim_time``) also
    checks the inputs, for real-time mode, where the clock goes on while inputs may stop.
    """

    def __init__(self, node, names, publish_stop, timeout=INPUT_TIMEOUT, timer_period=None):
        """Guard inputs ``names`` of ``node``; ``publish_stop()`` publishes the stop command."""
        self.node = node
        self.watchdog = InputWatchdog(names, timeout)
        self.log = EpisodeLog(node.get_logger())
        self.estop = EmergencyStop(node, on_change=self._on_estop)
        self.publish_stop = publish_stop
        self.stopped = None
        if timer_period:
            node.create_timer(timer_period, self._on_timer)

    def _stop_once(self, stamp):
        if self.stopped is None or stamp > self.stopped:
            self.stopped = stamp
            self.publish_stop()

    def _on_estop(self, engaged):
        if engaged:
            self.publish_stop()

    def _check_stale(self, now=None):
        stale = self.watchdog.stale(now)
        if stale:
            self.log.report('inputs', 'stale inputs (simulated time): ' + ', '.join(
                f'{name} {age:.2f} s old' for name, age in sorted(stale.items())))
        else:
            self.log.clear('inputs')
        return bool(stale)

    def _on_timer(self):
        now = self.node.get_clock().now().nanoseconds
        if self.watchdog.newest is not None and now > self.watchdog.newest:
            if self._check_stale(now) or self.estop.engaged:
                self.publish_stop()

    def hold(self, name, msg, stamp, inputs, fault=None):
        """Check input ``name`` (``msg`` stamped ``stamp`` ns); return True to not compute.

        A usable message is put into ``inputs`` (a :class:`StampedInputs`) even while the
        guard holds, so that computing resumes with the first complete tick after the fault.
        ``fault``: why the caller refused ``msg`` ('' none: a scan read by :class:`ScanReader`,
        ``msg`` then the ``Scan``); None: :func:`message_fault` checks it.
        """
        fault = message_fault(msg) if fault is None else fault
        if fault:
            self.log.report(name, f'{name} refused: {fault}')
            self._stop_once(stamp)
            return True
        self.log.clear(name)
        inputs.put(name, msg, stamp)
        self.watchdog.seen(name, stamp)
        if self._check_stale() or self.estop.engaged:
            self._stop_once(self.watchdog.newest)
            return True
        return self.stopped is not None and stamp <= self.stopped


def run(node_class, args=None):
    """Entry point of a node: init, spin until Ctrl-C or SIGTERM, then shut down cleanly.

    Ctrl-C or SIGTERM ends it with exit code 0 at any point, also when the context is shut down
    while the executor is taking a message. A parameter refused at start-up (by its range, a
    relation, or the ``ValueError`` of the algorithm's parameter class), or an override of a
    parameter the node does not declare (a misspelt key in a params file), ends the process
    with exit code 2 and the reason. A second Ctrl-C while it shuts down (pressed twice, or a
    launcher's SIGINT beside the terminal's) is ignored: it would end the process by SIGINT
    half-way through, which a launcher reports as a crash (exit code -2); only the first
    raises KeyboardInterrupt. Nor does a Ctrl-C taken during a string ``exec`` (while a module
    is imported, say) end a ``python -m`` run by SIGINT after it returned
    (:mod:`fuzzy_apf_nav.ros.node_signals`).
    """
    try:
        return _run_node(node_class, args)
    except KeyboardInterrupt:       # a second Ctrl-C, come while the first was being handled
        return 0
    finally:
        settle_before_exit()


def _run_node(node_class, args):
    """:func:`run` without its last guard: the exit code, or a KeyboardInterrupt."""
    interrupt_once()
    rclpy.init(args=args)
    node = None
    code = 0
    try:
        try:
            node = node_class()
        except ValueError as error:
            raise ParameterException(str(error), []) from error
        unknown = undeclared_overrides(node)
        if unknown:
            raise ParameterException(
                f"unknown parameter(s) {', '.join(unknown)} for node '{node.get_name()}' "
                '(misspelt key in a params file or -p?)', unknown)
        spin_until_shutdown(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:           # RCLError among them
        if rclpy.ok():
            raise
        # Ctrl-C or SIGTERM shut the context down under the executor: before spinning began
        # (RCLError), or while it took a message (rclpy's take raises a RuntimeError then).
    except ParameterException as error:
        print(f'{node_class.__name__}: refused: {error}', file=sys.stderr)
        code = 2
    finally:
        _shut_down(node)
    return code


def _shut_down(node):
    """Ignore Ctrl-C from now on, then destroy ``node`` (if any) and shut rclpy down.

    Signals are quieted first (:func:`~fuzzy_apf_nav.ros.node_signals.quiet_signals`; also
    when Ctrl-C came before the node spun). rclpy's signal thread may have shut the context
    down itself on a Ctrl-C: then ``try_shutdown`` finds it shut down already.
    """
    quiet_signals()
    if node is not None:
        close = getattr(node, 'close', None)
        if close is not None:
            close()
        node.destroy_node()
    try:
        rclpy.try_shutdown()
    except RuntimeError:
        if rclpy.ok():
            raise


def pose_from_odometry(msg):
    """(x, y, yaw) of a nav_msgs/Odometry."""
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    return p.x, p.y, yaw_from_quaternion(o.x, o.y, o.z, o.w)
