"""Range sensors: three cones on the robot's rim read by ray casting (REP 117 values).

The paper's robot carries three infrared range sensors, front, left and right, whose readings
feed both the potential field and the fuzzy controller (Fig. 8, Fig. 9). Here each sensor is a
cone of half-angle ``fov / 2`` mounted on the rim of the disc at ``mount_angle`` in ``base_link``;
its origin is the rim point ``(x, y) + R (cos(yaw + a), sin(yaw + a))``. ``rays`` rays spread
evenly across the cone (both edges included) are cast against every obstacle and the nearest
return is the reading, measured from the rim. REP 117: ``+inf`` when nothing lies within
``max_range``, ``-inf`` when the return is closer than ``min_range``. The value is rounded to
float32, the wire type of ``sensor_msgs/Range``.

Noise (optional, ``noise`` > 0): a Gaussian draw of standard deviation ``noise`` (m) is added to
a finite return before the REP 117 limits apply. The draw of sensor ``i`` at physics step ``k``
comes from a generator seeded with ``(seed, k, i)``, so it does not depend on how often or in what
order readings are asked for. ``publish_every`` = k makes the simulator node publish the sensor
on every k-th control tick only (the readings themselves exist at every tick).
"""

from functools import lru_cache
import math

import numpy as np

from sim_world import geometry


@lru_cache(maxsize=64)
def _ray_offsets(sensor):
    """Return the rays' angles relative to the cone's axis: evenly spread, edges included."""
    if sensor.rays == 1:
        return np.zeros(1)
    return np.linspace(-0.5 * sensor.fov, 0.5 * sensor.fov, sensor.rays)


def ray_angles(sensor, yaw):
    """Return the world-frame angles of the sensor's rays for a robot heading ``yaw``."""
    return yaw + sensor.mount_angle + _ray_offsets(sensor)


def sensor_origin(sensor, robot_pose, robot_radius):
    """Return the sensor's position: the rim point of the disc in its mount direction."""
    x, y, yaw = robot_pose
    heading = yaw + sensor.mount_angle
    return np.array([x + robot_radius * math.cos(heading), y + robot_radius * math.sin(heading)])


def nearest_return(sensor, robot_pose, robot_radius, obstacles_now, bounds=None):
    """Return the raw nearest ray distance (m, ``inf`` when every ray misses).

    Obstacles whose bounding circle lies farther from the sensor than ``max_range`` cannot give
    a reading and are not ray cast (a return beyond ``max_range`` reads ``+inf`` either way).
    ``bounds`` = arrays ``(x, y, r)`` of those circles, when the caller holds them already.
    """
    origin = sensor_origin(sensor, robot_pose, robot_radius)
    angles = ray_angles(sensor, robot_pose[2])
    directions = np.column_stack([np.cos(angles), np.sin(angles)])
    if bounds is None:
        bounds = np.array([geometry.bounding_circle(o) for o in obstacles_now],
                          dtype=float).reshape(-1, 3).T
    bx, by, b_radius = bounds
    near = np.hypot(origin[0] - bx, origin[1] - by) - b_radius <= sensor.max_range
    nearest = math.inf
    for index in np.flatnonzero(near).tolist():
        distances = geometry.ray_distances(origin, directions, obstacles_now[index])
        nearest = min(nearest, float(np.min(distances)))
    return nearest


class RayScene:
    """Every obstacle of a world as ray-cast primitives in arrays: all rays of a cone at once.

    The same distances as :func:`nearest_return` (the per-obstacle reference; a test holds the
    two equal), but one array operation per primitive kind instead of one call per obstacle:
    circles and the end discs of walls are circles; polygon edges and the two sides of walls
    are segments. Each primitive keeps the index of its obstacle (its *owner*), so a moving
    obstacle's primitives move by its offset, and the reference's broad phase (obstacles
    whose bounding circle is out of range are not cast) applies per owner. An origin inside
    an obstacle reads 0, as in the reference (checked exactly, for the owners whose bounding
    circle holds the origin).
    """

    def __init__(self, obstacles):
        """Split ``obstacles`` (at their t = 0 positions) into the primitive arrays."""
        self.obstacles = tuple(obstacles)
        circles, segments = [], []
        for owner, obstacle in enumerate(self.obstacles):
            if geometry.is_circle(obstacle):
                circles.append((owner, obstacle.center[0], obstacle.center[1], obstacle.radius))
            elif geometry.is_segment(obstacle):
                a = np.asarray(obstacle.start, dtype=float)
                b = np.asarray(obstacle.end, dtype=float)
                half = 0.5 * obstacle.thickness
                circles += [(owner, a[0], a[1], half), (owner, b[0], b[1], half)]
                edge = b - a
                length = math.hypot(edge[0], edge[1])
                if length > 0.0:
                    offset = half * np.array([-edge[1], edge[0]]) / length
                    for side in (offset, -offset):
                        segments.append((owner, *(a + side), *(b + side)))
            else:
                points = np.asarray(obstacle.points, dtype=float)
                for start, end in zip(points, np.roll(points, -1, axis=0)):
                    segments.append((owner, *start, *end))
        circles = np.array(circles, dtype=float).reshape(-1, 4)
        segments = np.array(segments, dtype=float).reshape(-1, 5)
        self._circle_owner = circles[:, 0].astype(int)
        self._circles = circles[:, 1:]
        self._segment_owner = segments[:, 0].astype(int)
        self._segments = segments[:, 1:]

    def nearest(self, origins, directions, max_ranges, offsets, bounds, snapshot):
        """Return, per sensor, the nearest hit over its rays (m, ``inf`` when none).

        ``origins`` (S, 2) are the sensors' positions, ``directions`` (S, R, 2) their unit
        rays, ``max_ranges`` (S,) their ranges; ``offsets`` = ``(dx, dy)`` arrays of each
        obstacle's displacement now, ``bounds`` its bounding circles now ``(x, y, r)`` and
        ``snapshot`` the obstacles as they stand now (for the exact inside test). All sensors
        are cast in one array operation per primitive kind.
        """
        origins = np.asarray(origins, dtype=float).reshape(-1, 2)
        d = np.asarray(directions, dtype=float).reshape(len(origins), -1, 2)
        ox, oy = origins[:, :1], origins[:, 1:]
        bx, by, br = bounds
        gap = np.hypot(ox - bx, oy - by) - br                      # (S, obstacles)
        nearest = np.full(len(origins), math.inf)
        inside = np.zeros(len(origins), dtype=bool)
        for k, owner in zip(*np.nonzero(gap <= 0.0)):
            if not inside[k] and geometry.signed_distance(
                    (float(origins[k, 0]), float(origins[k, 1])), snapshot[owner]) <= 0.0:
                inside[k] = True
        near = gap <= np.asarray(max_ranges, dtype=float).reshape(-1, 1)
        dx, dy = offsets
        dxr, dyr = d[:, :, :1], d[:, :, 1:]                         # (S, R, 1)
        keep = near[:, self._circle_owner]
        used = np.any(keep, axis=0)
        if np.any(used):
            owner = self._circle_owner[used]
            cx, cy, r = self._circles[used].T
            mx, my = ox - (cx + dx[owner]), oy - (cy + dy[owner])   # (S, P)
            c = mx * mx + my * my - r * r
            b = dxr * mx[:, None, :] + dyr * my[:, None, :]         # (S, R, P)
            discriminant = b * b - c[:, None, :]
            with np.errstate(invalid='ignore'):
                t_near = -b - np.sqrt(discriminant)
            hit = (discriminant >= 0.0) & (t_near >= 0.0)
            t = np.where(c[:, None, :] <= 0.0, 0.0, np.where(hit, t_near, np.inf))
            t = np.where(keep[:, None, used], t, np.inf)
            nearest = np.minimum(nearest, np.min(t, axis=(1, 2)))
        keep = near[:, self._segment_owner]
        used = np.any(keep, axis=0)
        if np.any(used):
            owner = self._segment_owner[used]
            ax, ay, ex, ey = self._segments[used].T
            ax, ay = ax + dx[owner], ay + dy[owner]
            ex, ey = ex + dx[owner] - ax, ey + dy[owner] - ay
            wx, wy = (ax - ox)[:, None, :], (ay - oy)[:, None, :]    # (S, 1, P)
            denominator = dxr * ey - dyr * ex
            parallel = np.abs(denominator) < 1e-15
            safe = np.where(parallel, 1.0, denominator)
            t = (wx * ey - wy * ex) / safe
            s = (wx * dyr - wy * dxr) / safe
            valid = ~parallel & (t >= 0.0) & (s >= 0.0) & (s <= 1.0) & keep[:, None, used]
            nearest = np.minimum(nearest, np.min(np.where(valid, t, np.inf), axis=(1, 2)))
        return [0.0 if inside[k] else float(nearest[k]) for k in range(len(origins))]


def to_rep117(distance, sensor):
    """Map a raw distance to the REP 117 reading, rounded to float32."""
    if distance < sensor.min_range:
        return -math.inf
    if distance > sensor.max_range:
        return math.inf
    return float(np.float32(distance))


def noisy(distance, sensor, seed_sequence):
    """Return ``distance`` plus the sensor's Gaussian noise drawn from ``seed_sequence``."""
    if sensor.noise <= 0.0 or not math.isfinite(distance):
        return distance
    return distance + float(np.random.default_rng(seed_sequence).normal(0.0, sensor.noise))


def read_range(sensor, robot_pose, robot_radius, obstacles_now, seed_sequence=None, bounds=None):
    """Return the sensor's reading for the robot at ``robot_pose`` among ``obstacles_now``.

    ``seed_sequence`` (e.g. ``(seed, step, index)``) seeds the noise of a noisy sensor;
    ``bounds`` are the obstacles' bounding circles (see :func:`nearest_return`).
    """
    distance = nearest_return(sensor, robot_pose, robot_radius, obstacles_now, bounds)
    if seed_sequence is not None:
        distance = noisy(distance, sensor, seed_sequence)
    return to_rep117(distance, sensor)
