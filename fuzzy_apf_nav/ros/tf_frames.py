"""The robot's TF tree as plain numbers: sensor mounts and odometry poses to transforms.

Frames (REP 105): ``odom`` (world-fixed) -> ``base_link`` (the robot body, x forward, y left)
-> ``range_<name>`` (one per range cone, the frame its ``sensor_msgs/Range`` is stamped in)
and, with a laser scan, ``base_link`` -> its ``frame_id`` (the frame of its
``sensor_msgs/LaserScan``).

- :func:`mount_transforms`: the static transforms ``base_link`` -> ``range_<name>``. A cone
  mounted at angle ``a`` on a disc of radius ``R`` has its origin on the rim,
  ``(R cos a, R sin a)`` in ``base_link`` (``sim_world.range_sensing.sensor_origin`` for the robot
  at
  the origin), and its x axis along the cone's axis: yaw ``a``.
- :func:`scan_transform`: the static ``base_link`` -> ``frame_id`` of a scan (``ScanParams``):
  origin ``(mount_x, mount_y)``, yaw ``mount_angle``.
- :func:`pose_transform`: the transform of a pose (position, unit quaternion), e.g. the
  ``odom`` -> ``base_link`` of a ``nav_msgs/Odometry``, with the pose's numbers unchanged
  (the quaternion is normalized only when its norm is off by more than 1e-9).

A :class:`Transform` maps points of its ``child`` frame into its ``parent`` frame. Input that
no transform can be made of (a non-finite number, a zero quaternion, a missing frame name)
raises ``ValueError`` naming it. No ROS import: callers turn a :class:`Transform` into a
``geometry_msgs/TransformStamped`` of their own message library.
"""

from dataclasses import dataclass
import math

from fuzzy_apf_nav.basics.kinematics import quaternion_from_yaw, yaw_from_quaternion

ODOM_FRAME = 'odom'
BASE_FRAME = 'base_link'


def sensor_frame(name):
    """Return the frame of range cone ``name`` (``range_<name>``)."""
    return f'range_{name}'


@dataclass(frozen=True)
class Transform:
    """``parent`` <- ``child``: translation (x, y, z) in m, rotation as a unit (x, y, z, w)."""

    parent: str
    child: str
    translation: tuple = (0.0, 0.0, 0.0)
    rotation: tuple = (0.0, 0.0, 0.0, 1.0)

    def __post_init__(self):
        """Refuse empty frames, non-finite numbers and a rotation that is not a quaternion."""
        for role in ('parent', 'child'):
            if not isinstance(getattr(self, role), str) or not getattr(self, role):
                raise ValueError(f'Transform.{role}: expected a frame name, got '
                                 f'{getattr(self, role)!r}')
        translation = tuple(float(c) for c in self.translation)
        rotation = tuple(float(c) for c in self.rotation)
        if len(translation) != 3 or len(rotation) != 4:
            raise ValueError('Transform: expected 3 translation and 4 rotation components')
        if not all(math.isfinite(c) for c in translation + rotation):
            raise ValueError(f'Transform {self.parent} -> {self.child}: non-finite component '
                             f'in {translation + rotation}')
        norm = math.sqrt(sum(c * c for c in rotation))
        if norm < 1e-6:
            raise ValueError(f'Transform {self.parent} -> {self.child}: zero quaternion')
        if abs(norm - 1.0) > 1e-9:
            rotation = tuple(c / norm for c in rotation)
        object.__setattr__(self, 'translation', translation)
        object.__setattr__(self, 'rotation', rotation)

    @property
    def yaw(self):
        """Return the rotation's yaw about z (rad, in (-pi, pi])."""
        return yaw_from_quaternion(*self.rotation)

    def apply(self, x, y):
        """Return the point (x, y) of the child frame in the parent frame (planar: z = 0)."""
        yaw = self.yaw
        tx, ty, _ = self.translation
        return (tx + math.cos(yaw) * x - math.sin(yaw) * y,
                ty + math.sin(yaw) * x + math.cos(yaw) * y)


def planar_transform(parent, child, x, y, yaw):
    """Return the transform of a planar pose ``(x, y, yaw)`` of ``child`` in ``parent``."""
    return Transform(parent, child, (x, y, 0.0), quaternion_from_yaw(float(yaw)))


def pose_transform(parent, child, position, orientation):
    """Return the transform of pose (``position`` (x, y, z), ``orientation`` (x, y, z, w))."""
    return Transform(parent, child, tuple(position), tuple(orientation))


def mount_transforms(radius, mounts, base_frame=BASE_FRAME):
    """Return ``base_frame`` -> ``range_<name>`` for ``mounts`` ``{name: mount_angle}``.

    One transform per cone, in the order given: origin on the rim of the disc of ``radius``
    in the mount direction, yaw the mount angle.
    """
    radius = float(radius)
    if not (math.isfinite(radius) and radius >= 0.0):
        raise ValueError(f'mount_transforms: radius expected finite and >= 0, got {radius!r}')
    return [planar_transform(base_frame, sensor_frame(name), radius * math.cos(angle),
                             radius * math.sin(angle), angle)
            for name, angle in ((name, float(angle)) for name, angle in mounts.items())]


def scan_transform(scan, base_frame=BASE_FRAME):
    """Return ``base_frame`` -> ``scan.frame_id`` at the scan's mount.

    ``scan`` has ``frame_id``, ``mount_x``, ``mount_y`` (m) and ``mount_angle`` (rad), as
    ``robot.sensors.ScanParams``: origin ``(mount_x, mount_y)``, yaw ``mount_angle``.
    """
    return planar_transform(base_frame, scan.frame_id, float(scan.mount_x),
                            float(scan.mount_y), float(scan.mount_angle))
