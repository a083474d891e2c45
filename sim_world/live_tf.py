"""The simulator's live TF: ``/tf_static`` once and ``/tf`` at every tick, where tf2_msgs exists.

Part of the simulator node (``sim_world/simulator_node.py`` constructs a :class:`LiveTF` and
hands it each tick's odometry); the transform math is ``fuzzy_apf_nav.ros.tf_frames``.

- Where ``tf2_msgs`` is importable (a full ROS install): ``/tf_static`` (reliable, transient
  local, depth 1, so a late subscriber still gets it) is published once at construction with
  ``base_link`` -> ``range_<name>`` at each cone's mount (and, with a laser scan,
  ``base_link`` -> its ``frame_id`` at its mount), stamped 0 (static); ``/tf``
  (reliable, depth 100, tf2's profiles) gets one ``tf2_msgs/TFMessage`` per
  :meth:`LiveTF.publish`: the odometry's header frame -> its ``child_frame_id`` at its pose
  and stamp. An odometry that gives no transform
  (non-finite pose, empty frame) is skipped, with one warning.
- Where it is not: nothing is published, and one info line at construction says so and that
  the recorder writes both topics into the bag (``fuzzy_apf_nav/nodes/recorder.py``, ``tf``).
"""

from builtin_interfaces.msg import Time
from geometry_msgs.msg import TransformStamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from fuzzy_apf_nav.ros.node_tools import import_tf_message
from fuzzy_apf_nav.ros.tf_frames import (BASE_FRAME, mount_transforms, pose_transform,
                                         scan_transform)

TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
TF_STATIC_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL)


def transform_msg(transform, stamp):
    """Return ``tf_frames.Transform`` ``transform`` as a TransformStamped at ``stamp``."""
    msg = TransformStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = transform.parent
    msg.child_frame_id = transform.child
    t, r = msg.transform.translation, msg.transform.rotation
    t.x, t.y, t.z = transform.translation
    r.x, r.y, r.z, r.w = transform.rotation
    return msg


class LiveTF:
    """Publish the robot's transforms on ``node`` (see the module docstring)."""

    def __init__(self, node, radius, sensors, base_frame=BASE_FRAME, tf_message=None,
                 scan=None):
        """Publish ``/tf_static`` for ``sensors`` on a disc of ``radius``, or say why not.

        ``tf_message`` is the TFMessage class (default: :func:`import_tf_message`); ``scan``
        a ``ScanParams`` whose mount is added when it is enabled (None: no scan).
        """
        self.logger = node.get_logger()
        self.tf_message = tf_message if tf_message is not None else import_tf_message()
        self.warned = False
        self.pub_tf = None
        if self.tf_message is None:
            self.logger.info('tf2_msgs is not importable: /tf and /tf_static are not published '
                             'live; the recorder writes them into the bag')
            return
        self.pub_tf = node.create_publisher(self.tf_message, '/tf', TF_QOS)
        self.pub_static = node.create_publisher(self.tf_message, '/tf_static', TF_STATIC_QOS)
        mounts = mount_transforms(radius, {s.name: s.mount_angle for s in sensors}, base_frame)
        if scan is not None and scan.enabled:
            mounts.append(scan_transform(scan, base_frame))
        self.pub_static.publish(self.tf_message(
            transforms=[transform_msg(t, Time()) for t in mounts]))

    def publish(self, odometry):
        """Publish the /tf of one nav_msgs/Odometry (nothing where tf2_msgs is missing)."""
        if self.pub_tf is None:
            return
        p, q = odometry.pose.pose.position, odometry.pose.pose.orientation
        try:
            transform = pose_transform(odometry.header.frame_id, odometry.child_frame_id,
                                       (p.x, p.y, p.z), (q.x, q.y, q.z, q.w))
        except ValueError as error:
            if not self.warned:
                self.warned = True
                self.logger.warning(f'no /tf for an odometry ({error}); later ones are '
                                    'skipped silently')
            return
        self.pub_tf.publish(self.tf_message(
            transforms=[transform_msg(transform, odometry.header.stamp)]))
