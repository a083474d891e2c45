"""Planar kinematics helpers: angles, quaternions, differential drive, range returns.

Conventions (docs/architecture.md): SI units, yaw counter-clockwise positive, angles wrapped
to (-pi, pi], frames ``odom`` (world) and ``base_link`` (x forward, y left).

Differential drive with wheel radius ``r`` and wheel separation ``L``::

    v     = r (w_r + w_l) / 2
    omega = r (w_r - w_l) / L

and its inverse::

    w_r = (v + omega L / 2) / r
    w_l = (v - omega L / 2) / r
"""

import math

import numpy as np

TWO_PI = 2.0 * math.pi


def wrap_angle(angle):
    """Wrap an angle (float or numpy array, radians) to the interval (-pi, pi].

    Angles already in (-pi, pi] are returned unchanged (bit for bit); others map to
    ``pi - mod(pi - a, 2 pi)``, which lies in (-pi, pi], with a rounding guard that turns a
    result of exactly -pi into +pi.
    """
    if np.ndim(angle) == 0:
        angle = float(angle)
        if -math.pi < angle <= math.pi:
            return angle
        wrapped = math.pi - (math.pi - angle) % TWO_PI
        return wrapped + TWO_PI if wrapped <= -math.pi else wrapped
    angles = np.asarray(angle, dtype=float)
    wrapped = math.pi - np.mod(math.pi - angles, TWO_PI)
    wrapped = np.where(wrapped <= -math.pi, wrapped + TWO_PI, wrapped)
    in_range = (angles > -math.pi) & (angles <= math.pi)
    return np.where(in_range, angles, wrapped)


def yaw_from_quaternion(x, y, z, w):
    """Return the yaw (rotation about z, radians in (-pi, pi]) of a unit quaternion.

    ``yaw = atan2(2 (w z + x y), 1 - 2 (y^2 + z^2))``, the z-y-x Euler yaw.
    """
    return wrap_angle(math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))


def quaternion_from_yaw(yaw):
    """Return the unit quaternion ``(x, y, z, w)`` of a pure rotation by ``yaw`` about z."""
    half = 0.5 * yaw
    return (0.0, 0.0, math.sin(half), math.cos(half))


def body_to_wheels(v, omega, wheel_radius, wheel_separation):
    """Map body velocities (v m/s, omega rad/s) to wheel speeds ``(w_left, w_right)`` rad/s."""
    half_track_rate = 0.5 * omega * wheel_separation
    w_left = (v - half_track_rate) / wheel_radius
    w_right = (v + half_track_rate) / wheel_radius
    return w_left, w_right


def wheels_to_body(w_left, w_right, wheel_radius, wheel_separation):
    """Map wheel speeds (rad/s) to body velocities ``(v, omega)``."""
    v = 0.5 * wheel_radius * (w_right + w_left)
    omega = wheel_radius * (w_right - w_left) / wheel_separation
    return v, omega


def range_to_point(pose, mount_angle, robot_radius, distance):
    """Convert one range return to the point it hit, in the ``odom`` frame.

    The sensor sits on the rim of the disc footprint at ``mount_angle`` (radians in
    ``base_link``) and looks radially outward, so with ``pose = (x, y, yaw)``::

        bearing = yaw + mount_angle
        point   = (x, y) + (robot_radius + distance) (cos bearing, sin bearing)

    ``distance`` is measured from the rim and must be finite (map REP 117 values first, or
    use :func:`range_readings_to_points`); a non-finite distance raises ``ValueError``.
    """
    if not math.isfinite(distance):
        raise ValueError(f'range_to_point needs a finite distance, got {distance!r}')
    x, y, yaw = pose[0], pose[1], pose[2]
    bearing = yaw + mount_angle
    reach = robot_radius + distance
    return (x + reach * math.cos(bearing), y + reach * math.sin(bearing))


def range_readings_to_points(pose, readings, robot_radius):
    """Convert REP 117 range readings to an ``(N, 2)`` array of obstacle points in ``odom``.

    ``readings`` is an iterable of ``(mount_angle, distance)``. Following REP 117, ``+inf``
    (nothing in range) and ``nan`` (invalid) give no point, and ``-inf`` (closer than the
    sensor's minimum range) is taken conservatively as a return at the rim (distance 0).
    """
    points = []
    for mount_angle, distance in readings:
        distance = float(distance)
        if math.isnan(distance) or distance == math.inf:
            continue
        if distance == -math.inf:
            distance = 0.0
        points.append(range_to_point(pose, mount_angle, robot_radius, distance))
    return np.array(points, dtype=float).reshape(-1, 2)
