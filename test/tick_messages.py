"""Messages of one simulated tick, for tests that feed a node by hand.

Stamps are in nanoseconds of simulated time; :data:`TICK` is the graph's 20 Hz period, well
inside the nodes' input timeout (ticks a second apart would make every input look stale).
"""

import math

from geometry_msgs.msg import Twist, Vector3Stamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState, Range

from fuzzy_apf_nav.nodes.pid_controller import WHEEL_JOINTS

TICK = 50_000_000  # ns


def tick_of(msg):
    """Return the tick index of a message stamped at a multiple of :data:`TICK`."""
    return (msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec) // TICK


def set_stamp(msg, t_ns):
    """Stamp ``msg`` with ``t_ns`` nanoseconds."""
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(int(t_ns), 1_000_000_000)
    return msg


def odom(t_ns, x=0.0, y=0.0, yaw=0.0):
    """Return an Odometry at (x, y, yaw)."""
    msg = set_stamp(Odometry(), t_ns)
    msg.header.frame_id = 'odom'
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return msg


def range_msg(t_ns, value=math.inf, low=0.02, high=3.0, fov=math.pi / 3):
    """Return a Range reading of a cone ``fov`` wide (the simulator's by default)."""
    msg = set_stamp(Range(), t_ns)
    msg.range, msg.min_range, msg.max_range = value, low, high
    msg.field_of_view = fov
    return msg


def desired(t_ns, vx=0.5, vy=0.0):
    """Return an APF setpoint."""
    msg = set_stamp(Vector3Stamped(), t_ns)
    msg.header.frame_id = 'odom'
    msg.vector.x, msg.vector.y = vx, vy
    return msg


def joints(t_ns, left=0.0, right=0.0):
    """Return wheel speeds."""
    msg = set_stamp(JointState(), t_ns)
    msg.name = list(WHEEL_JOINTS)
    msg.velocity = [left, right]
    return msg


def twist(v, omega):
    """Return a cmd_vel."""
    msg = Twist()
    msg.linear.x, msg.angular.z = v, omega
    return msg
