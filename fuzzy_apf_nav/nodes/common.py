"""What every node of the package shares: QoS profiles, parameters, stamps and the entry point."""

import math
import sys

import rclpy
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rcl_interfaces.msg import SetParametersResult
from rclpy.executors import ExternalShutdownException
from rclpy.exceptions import ParameterException
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

#: Range sensors: best effort, keep last 5 (the sensor-data profile of rclpy).
SENSOR_QOS = qos_profile_sensor_data
#: Commands and state: reliable, keep last 10.
RELIABLE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
#: The goal: reliable and latched, so a late subscriber still gets the last goal.
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)


class ParameterSet:
    """Declares a node's parameters with descriptors and refuses values outside their range."""

    def __init__(self, node):
        """Attach to ``node`` and register the on-change validator."""
        self._node = node
        self._checks = {}
        node.add_on_set_parameters_callback(self._validate)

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
        self._checks[name] = (low, high, choices)
        self._node.declare_parameter(name, default, descriptor)
        value = self._node.get_parameter(name).value
        reason = self._reason(name, value)
        if reason:
            raise ParameterException(reason, [name])
        return value

    def _reason(self, name, value):
        low, high, choices = self._checks[name]
        if isinstance(value, float) and not math.isfinite(value):
            return f'parameter {name}: expected a finite number, got {value}'
        if low is not None and value < low:
            return f'parameter {name}: expected >= {low}, got {value}'
        if high is not None and value > high:
            return f'parameter {name}: expected <= {high}, got {value}'
        if choices is not None and value not in choices:
            return f'parameter {name}: expected one of {list(choices)}, got {value!r}'
        return ''

    def _validate(self, parameters):
        for parameter in parameters:
            if parameter.name in self._checks:
                reason = self._reason(parameter.name, parameter.value)
                if reason:
                    return SetParametersResult(successful=False, reason=reason)
        return SetParametersResult(successful=True)


def stamp_ns(header):
    """Return a header's stamp in integer nanoseconds."""
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


class StampedInputs:
    """Latest message of each named input; ready once all carry the same, not yet used stamp.

    This is what makes the graph deterministic in lockstep: a node computes tick k only from
    inputs stamped with tick k's time, whatever order the topics arrive in.
    """

    def __init__(self, names):
        """Track the inputs in ``names``."""
        self._latest = dict.fromkeys(names)
        self._stamps = dict.fromkeys(names)
        self._done = -1

    def put(self, name, msg, stamp):
        """Store ``msg`` of input ``name`` stamped ``stamp`` (ns)."""
        self._latest[name] = msg
        self._stamps[name] = stamp

    def take(self):
        """Return (stamp, {name: msg}) when every input shares a new stamp, else None."""
        stamps = set(self._stamps.values())
        if len(stamps) != 1:
            return None
        stamp = stamps.pop()
        if stamp is None or stamp <= self._done:
            return None
        self._done = stamp
        return stamp, dict(self._latest)


def run(node_class, args=None):
    """Entry point of a node: init, spin until Ctrl-C or SIGTERM, then shut down cleanly.

    A parameter refused at start-up ends the process with exit code 2 and the reason.
    """
    rclpy.init(args=args)
    node = None
    code = 0
    try:
        node = node_class()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ParameterException as error:
        print(f'{node_class.__name__}: refused: {error}', file=sys.stderr)
        code = 2
    finally:
        if node is not None:
            close = getattr(node, 'close', None)
            if close is not None:
                close()
            node.destroy_node()
        rclpy.try_shutdown()
    return code
