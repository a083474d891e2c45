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

The laser scan (``ScanParams``, when enabled): its rays leave the mount point
``(x, y) + Rot(yaw) (mount_x, mount_y)`` at the world angles ``yaw + mount_angle +
scan_angles(scan)`` (``robot.scan``) and are cast by the same :class:`RayScene` as the cones,
each ray its own reading, measured from the mount point; REP 117 as the cones', as a float32
array (:func:`scan_rep117`). Noise: one Gaussian draw per ray, all from one generator seeded
with ``(seed, step, SCAN_NOISE_STREAM)``, added to the finite returns (:func:`noisy_scan`).
"""

from functools import lru_cache
import math

import numpy as np

from fuzzy_apf_nav.robot.scan import scan_angles
from sim_world import geometry

#: The last entry of the scan's noise seed sequence ``(seed, step, SCAN_NOISE_STREAM)``: not a
#: cone's index, so the scan's draws are independent of the cones'.
SCAN_NOISE_STREAM = 1_000_003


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


@lru_cache(maxsize=64)
def _scan_offsets(scan):
    """Return the scan's ray angles relative to its mount (``scan_angles``), read-only."""
    angles = np.asarray(scan_angles(scan), dtype=float)
    angles.setflags(write=False)
    return angles


def scan_ray_angles(scan, yaw):
    """Return the world-frame angles of the scan's rays for a robot heading ``yaw``."""
    return yaw + scan.mount_angle + _scan_offsets(scan)


def scan_origin(scan, robot_pose):
    """Return the scan's mount point in the world: ``(mount_x, mount_y)`` turned by the yaw."""
    x, y, yaw = robot_pose
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([x + c * scan.mount_x - s * scan.mount_y,
                     y + s * scan.mount_x + c * scan.mount_y])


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
        circles, segments, normals = [], [], []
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
                        normals.append(side)
            else:
                points = np.asarray(obstacle.points, dtype=float)
                turn = 1.0 if geometry.polygon_signed_area(points) > 0.0 else -1.0
                for start, end in zip(points, np.roll(points, -1, axis=0)):
                    segments.append((owner, *start, *end))
                    normals.append((turn * (end[1] - start[1]), turn * (start[0] - end[0])))
        circles = np.array(circles, dtype=float).reshape(-1, 4)
        segments = np.array(segments, dtype=float).reshape(-1, 5)
        self._circle_owner = circles[:, 0].astype(int)
        self._circles = circles[:, 1:]
        self._segment_owner = segments[:, 0].astype(int)
        self._segments = segments[:, 1:]
        # for the fan: outward normals (a side facing away from the origin is never the first
        # hit), and each segment's midpoint and half length (its bounding circle)
        self._segment_normal = np.array(normals, dtype=float).reshape(-1, 2)
        ends = self._segments.reshape(-1, 2, 2)
        self._segment_middle = ends.mean(axis=1)
        self._segment_reach = 0.5 * np.hypot(*(ends[:, 1] - ends[:, 0]).T)

    def nearest(self, origins, directions, max_ranges, offsets, bounds, snapshot):
        """Return, per sensor, the nearest hit over its rays (m, ``inf`` when none).

        ``origins`` (S, 2) are the sensors' positions, ``directions`` (S, R, 2) their unit
        rays, ``max_ranges`` (S,) their ranges; ``offsets`` = ``(dx, dy)`` arrays of each
        obstacle's displacement now, ``bounds`` its bounding circles now ``(x, y, r)`` and
        ``snapshot`` the obstacles as they stand now (for the exact inside test). All sensors
        are cast in one array operation per primitive kind.
        """
        distances = self.ray_distances(origins, directions, max_ranges, offsets, bounds,
                                       snapshot)
        return [float(row.min()) for row in distances]

    def ray_distances(self, origins, directions, max_ranges, offsets, bounds, snapshot):
        """Return the (S, R) array of every ray's nearest hit (m, ``inf`` when none).

        Arguments as :meth:`nearest`; every ray is cast against every primitive of the
        obstacles in range. A sensor whose origin is inside an obstacle reads 0 on every ray.
        A ray hitting only obstacles whose bounding circle is farther than the sensor's range
        from its origin reads ``inf`` (they are not cast).
        """
        origins = np.asarray(origins, dtype=float).reshape(-1, 2)
        d = np.asarray(directions, dtype=float).reshape(len(origins), -1, 2)
        ox, oy = origins[:, :1], origins[:, 1:]
        near, inside = self._broad_phase(origins, max_ranges, bounds, snapshot)
        nearest = np.full(d.shape[:2], math.inf)                    # (S, R)
        dxr, dyr = d[:, :, :1], d[:, :, 1:]                         # (S, R, 1)
        keep = near[:, self._circle_owner]
        used = np.any(keep, axis=0)
        if np.any(used):
            mx, my, c = self._circles_seen(ox, oy, used, offsets)   # (S, P)
            t = circle_ray_t(mx[:, None, :], my[:, None, :], c[:, None, :], dxr, dyr)
            t = np.where(keep[:, None, used], t, np.inf)
            nearest = np.minimum(nearest, np.min(t, axis=2))
        keep = near[:, self._segment_owner]
        used = np.any(keep, axis=0)
        if np.any(used):
            wx, wy, ex, ey = self._segments_seen(ox, oy, used, offsets)
            t = segment_ray_t(wx[:, None, :], wy[:, None, :], ex, ey, dxr, dyr)
            t = np.where(keep[:, None, used], t, np.inf)
            nearest = np.minimum(nearest, np.min(t, axis=2))
        nearest[inside] = 0.0
        return nearest

    def fan_distances(self, origin, angles, max_range, offsets, bounds, snapshot):
        """Return the (R,) nearest hits of a fan of rays from one ``origin`` (a laser scan).

        ``angles`` (R,) are the rays' world angles, evenly spaced and increasing (a scan's
        layout); the other arguments as :meth:`nearest` for one sensor (``offsets`` None: no
        obstacle has moved). The same numbers as :meth:`ray_distances` within ``max_range``
        (the same intersection arithmetic per ray and primitive; a test holds the two equal),
        but cast only where a hit within ``max_range`` can come from: primitives farther than
        ``max_range`` and polygon and wall sides facing away from the origin (a ray from
        outside meets a side facing it first) are left out, and each primitive is cast only
        along the rays inside the angle it subtends (widened by one ray each side). So the
        cost grows with the rays that can hit, not with rays times primitives; rays whose
        hits all lie beyond ``max_range`` may read ``inf``.
        """
        ox, oy = (float(v) for v in np.asarray(origin, dtype=float).reshape(2))
        angles = np.asarray(angles, dtype=float)
        step = (angles[-1] - angles[0]) / (len(angles) - 1) if len(angles) > 1 else 0.0
        dx, dy = np.cos(angles), np.sin(angles)
        if offsets is None:
            offsets = (np.zeros(len(self.obstacles)), np.zeros(len(self.obstacles)))
            moved = False
        else:
            moved = True
        if not step > 1e-9:
            return self.ray_distances([(ox, oy)], [np.column_stack([dx, dy])], [max_range],
                                      offsets, bounds, snapshot)[0]
        if _origin_inside(ox, oy, bounds, snapshot):
            return np.zeros(len(angles))
        mx, my, c, radius = self._fan_circles(ox, oy, max_range, offsets if moved else None)
        wx, wy, ex, ey = self._fan_segments(ox, oy, max_range, offsets if moved else None)
        middle, half = _subtended(mx, my, c, radius, wx, wy, ex, ey)
        # a full circle: the ray after the last is the first again
        fan = (angles[0], step, len(angles), step * len(angles) >= 2.0 * math.pi - 1e-9)
        primitive, ray, ends = _fan_pairs(middle, half, fan)
        split = int(ends[len(mx) - 1]) if len(mx) else 0
        nearest = np.full(len(angles), math.inf)
        rx, ry = dx[ray], dy[ray]
        p = primitive[:split]
        np.minimum.at(nearest, ray[:split],
                      circle_ray_t(mx[p], my[p], c[p], rx[:split], ry[:split]))
        p = primitive[split:] - len(mx)
        np.minimum.at(nearest, ray[split:], segment_ray_t(wx[p], wy[p], ex[p], ey[p],
                                                          rx[split:], ry[split:]))
        return nearest

    def _fan_circles(self, ox, oy, max_range, offsets):
        """Return m = origin - centre, c = |m|^2 - r^2 and r of the circles within range."""
        cx, cy, r = self._circles.T
        if offsets is not None:
            cx = cx + offsets[0][self._circle_owner]
            cy = cy + offsets[1][self._circle_owner]
        mx, my = ox - cx, oy - cy
        seen = np.flatnonzero(np.hypot(mx, my) - r <= max_range)
        mx, my, r = mx[seen], my[seen], r[seen]
        return mx, my, mx * mx + my * my - r * r, r

    def _fan_segments(self, ox, oy, max_range, offsets):
        """Return w = start - origin and the edge of the segments in range facing the origin."""
        ax, ay, bx, by = self._segments.T
        middle_x, middle_y = self._segment_middle.T
        if offsets is not None:
            shift_x = offsets[0][self._segment_owner]
            shift_y = offsets[1][self._segment_owner]
            ax, ay, bx, by = ax + shift_x, ay + shift_y, bx + shift_x, by + shift_y
            middle_x, middle_y = middle_x + shift_x, middle_y + shift_y
        wx, wy = ax - ox, ay - oy
        nx, ny = self._segment_normal.T
        seen = np.flatnonzero((np.hypot(middle_x - ox, middle_y - oy) - self._segment_reach
                               <= max_range) & (wx * nx + wy * ny <= 0.0))
        return wx[seen], wy[seen], (bx - ax)[seen], (by - ay)[seen]

    def _broad_phase(self, origins, max_ranges, bounds, snapshot):
        """Return ``near`` (S, obstacles): in range of each sensor, and ``inside`` (S,)."""
        ox, oy = origins[:, :1], origins[:, 1:]
        bx, by, br = bounds
        gap = np.hypot(ox - bx, oy - by) - br                      # (S, obstacles)
        inside = np.zeros(len(origins), dtype=bool)
        for k, owner in zip(*np.nonzero(gap <= 0.0)):
            if not inside[k] and geometry.signed_distance(
                    (float(origins[k, 0]), float(origins[k, 1])), snapshot[owner]) <= 0.0:
                inside[k] = True
        return gap <= np.asarray(max_ranges, dtype=float).reshape(-1, 1), inside

    def _circles_seen(self, ox, oy, used, offsets):
        """Return ``origin - centre`` (mx, my) and ``|m|^2 - r^2`` of the used circles now."""
        dx, dy = offsets
        owner = self._circle_owner[used]
        cx, cy, r = self._circles[used].T
        mx, my = ox - (cx + dx[owner]), oy - (cy + dy[owner])       # (S, P)
        return mx, my, mx * mx + my * my - r * r

    def _segments_seen(self, ox, oy, used, offsets):
        """Return ``start - origin`` (wx, wy) (S, P) and the edges (ex, ey) of used segments."""
        dx, dy = offsets
        owner = self._segment_owner[used]
        ax, ay, ex, ey = self._segments[used].T
        ax, ay = ax + dx[owner], ay + dy[owner]
        ex, ey = ex + dx[owner] - ax, ey + dy[owner] - ay
        return ax - ox, ay - oy, ex, ey


def _origin_inside(ox, oy, bounds, snapshot):
    """Return True when ``(ox, oy)`` is inside or on an obstacle of ``snapshot``.

    Exact (``geometry.signed_distance`` <= 0) for the obstacles whose bounding circle holds
    the point, as :meth:`RayScene.ray_distances` tests it; a segment whose line lies farther
    than its half thickness from the point (a lower bound of its distance) is passed over.
    """
    bx, by, br = bounds
    for owner in np.flatnonzero(np.hypot(ox - bx, oy - by) - br <= 0.0).tolist():
        obstacle = snapshot[owner]
        if geometry.is_segment(obstacle):
            (ax, ay), (ex, ey) = obstacle.start, obstacle.end
            ex, ey = ex - ax, ey - ay
            length = math.hypot(ex, ey)
            if (length > 0.0 and abs((ox - ax) * ey - (oy - ay) * ex) / length
                    > 0.5 * obstacle.thickness + 1e-9):
                continue
        if geometry.signed_distance((ox, oy), obstacle) <= 0.0:
            return True
    return False


def circle_ray_t(mx, my, c, dx, dy):
    """Return the distance along unit rays ``(dx, dy)`` to circles (``inf``: a miss).

    ``m = origin - centre``, ``c = |m|^2 - r^2`` (arrays broadcast together): the smaller root
    ``-b - sqrt(b^2 - c)`` of ``t^2 + 2 b t + c = 0``, ``b = m . d``, kept when real and
    ``>= 0``; an origin inside or on the circle (``c <= 0``) gives 0.
    """
    b = dx * mx + dy * my
    discriminant = b * b - c
    with np.errstate(invalid='ignore'):
        t_near = -b - np.sqrt(discriminant)
    hit = (discriminant >= 0.0) & (t_near >= 0.0)
    return np.where(c <= 0.0, 0.0, np.where(hit, t_near, np.inf))


def segment_ray_t(wx, wy, ex, ey, dx, dy):
    """Return the distance along unit rays ``(dx, dy)`` to segments (``inf``: a miss).

    ``w = start - origin``, ``e`` the edge (arrays broadcast together): ``t d - s e = w`` gives
    ``t = (w x e) / (d x e)`` and ``s = (w x d) / (d x e)``, a hit when ``t >= 0`` and ``s`` in
    [0, 1]; a ray parallel to the edge misses.
    """
    denominator = dx * ey - dy * ex
    parallel = np.abs(denominator) < 1e-15
    safe = np.where(parallel, 1.0, denominator)
    t = (wx * ey - wy * ex) / safe
    s = (wx * dy - wy * dx) / safe
    return np.where(~parallel & (t >= 0.0) & (s >= 0.0) & (s <= 1.0), t, np.inf)


def _subtended(mx, my, c, radius, wx, wy, ex, ey):
    """Return the middle and half width (rad) of the angle each primitive subtends.

    Circles (``m = origin - centre``, ``c = |m|^2 - r^2``) first, then segments (``w = start -
    origin``, edge ``e``), for an origin outside every obstacle (so on no segment). A circle
    holding the origin (``c <= 0``, only by rounding) gets half width pi: every ray.
    """
    n, m = len(mx), len(wx)
    directions = np.arctan2(np.concatenate([-my, wy, wy + ey]),
                            np.concatenate([-mx, wx, wx + ex]))
    start = directions[n:n + m]
    span = (directions[n + m:] - start + math.pi) % (2.0 * math.pi) - math.pi
    with np.errstate(divide='ignore'):
        circle_half = np.arcsin(np.minimum(1.0, radius / np.hypot(mx, my)))
    middle = np.concatenate([directions[:n], start + 0.5 * span])
    half = np.concatenate([np.where(c <= 0.0, math.pi, circle_half), 0.5 * np.abs(span)])
    return middle, half


def _fan_pairs(middle, half, fan):
    """Return (primitive, ray) index arrays of every ray within ``half`` of ``middle``.

    ``fan`` = (first angle, step, rays, full circle) of evenly spaced rays; ``middle`` and
    ``half`` (P,) the angle (rad, half <= pi) each primitive subtends. The interval is widened
    by one ray each side. A full circle wraps the ray indices round; a narrower fan tries the
    interval at its angle and at its angle -+ 2 pi, each copy clipped to the fan. The pairs
    come in primitive order; ``ends[i]`` (third array) is the end of primitive ``i``'s.
    """
    first, step, rays, full = fan
    if not len(middle):
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty, empty
    relative = (middle - first) % (2.0 * math.pi)
    if full:
        low = np.ceil((relative - half) / step - 1.0).astype(np.int64)
        high = np.floor((relative + half) / step + 1.0).astype(np.int64)
        counts = np.minimum(high - low + 1, rays)
        ends = np.cumsum(counts)
        ray = (np.repeat(low - ends + counts, counts) + np.arange(int(ends[-1]))) % rays
        return np.repeat(np.arange(len(middle)), counts), ray, ends
    turns = np.array([-2.0 * math.pi, 0.0, 2.0 * math.pi])
    relative, half = relative[:, None], half[:, None]
    low = np.maximum(np.ceil((relative + turns - half) / step - 1.0), 0.0).astype(np.int64)
    high = np.minimum(np.floor((relative + turns + half) / step + 1.0), rays - 1.0)
    counts = np.maximum(high.astype(np.int64) - low + 1, 0).ravel()
    ends = np.cumsum(counts)
    ray = np.repeat(low.ravel() - ends + counts, counts) + np.arange(int(ends[-1]))
    primitive = np.repeat(np.arange(len(middle)), counts.reshape(-1, 3).sum(axis=1))
    return primitive, ray, ends[2::3]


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


def scan_rep117(distances, scan):
    """Map raw ray distances to REP 117 readings as a float32 array (see :func:`to_rep117`)."""
    distances = np.asarray(distances, dtype=float)
    readings = np.where(distances < scan.min_range, -np.inf,
                        np.where(distances > scan.max_range, np.inf, distances))
    return readings.astype(np.float32)


def noisy_scan(distances, scan, seed_sequence):
    """Return ``distances`` plus one Gaussian draw per ray on the finite ones.

    All ``len(distances)`` draws come from one generator seeded with ``seed_sequence``,
    whichever rays are finite; ``noise`` 0 returns ``distances`` unchanged.
    """
    distances = np.asarray(distances, dtype=float)
    if scan.noise <= 0.0:
        return distances
    draws = np.random.default_rng(seed_sequence).normal(0.0, scan.noise, len(distances))
    return np.where(np.isfinite(distances), distances + draws, distances)


def read_range(sensor, robot_pose, robot_radius, obstacles_now, seed_sequence=None, bounds=None):
    """Return the sensor's reading for the robot at ``robot_pose`` among ``obstacles_now``.

    ``seed_sequence`` (e.g. ``(seed, step, index)``) seeds the noise of a noisy sensor;
    ``bounds`` are the obstacles' bounding circles (see :func:`nearest_return`).
    """
    distance = nearest_return(sensor, robot_pose, robot_radius, obstacles_now, bounds)
    if seed_sequence is not None:
        distance = noisy(distance, sensor, seed_sequence)
    return to_rep117(distance, sensor)
