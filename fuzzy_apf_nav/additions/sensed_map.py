"""The planner's local obstacle map: what the three range sensors have seen, in ``odom``.

The planner knows only the goal and its own range returns (paper, section VII: "the APF is
re-invoked every time the environment map is updated"). Each tick, for each of the three cones:

1. **Clear** (free space carving): every stored point that lies inside the cone (seen from the
   sensor's position on the rim, within half the cone width of its axis) and closer than the
   reading minus ``clear_margin`` is removed: the cone's nearest return says nothing is there.
   A reading of ``+inf`` (nothing within ``max_range``) clears the cone up to ``max_range``;
   ``-inf`` and NaN clear nothing.
2. **Insert**: a finite reading (``-inf`` as 0, on the rim) adds one point at the reading's
   distance from the sensor, merged with a stored point of the same ``cell`` if any (the
   merged point takes the new position and time and counts one more hit). A cone's reading
   says how far the nearest surface is, not where across the cone; the ray the point is put
   on is chosen by :func:`return_offsets` (``placement``):

   - ``edges`` (default): when a neighbouring cone (one whose axis is a cone width away)
     reads no more than ``edge_tolerance`` farther, the surface most likely runs on across
     the shared edge, so the point goes on that edge (toward the nearer of two such
     neighbours). Otherwise, a cone with an unobserved side (the side cones' rear edges) puts
     it on that outer edge: the nearest part of a surface beside the robot, a wall it drives
     along. Otherwise (the front cone with both neighbours reading farther) on the axis.
   - ``axis``: always on the cone's axis (``kinematics.range_to_point``).

   Why: on the axis, the side cones' returns from a wall alongside land ahead of the robot
   (up to 30 degrees forward), and the front cone's return from the two walls of a corridor
   lands in its middle; their repulsion then pushes the robot back from a free way.

Points not seen again for ``ttl`` seconds expire, and at most ``max_points`` are kept (the
oldest go first), so memory is bounded. A moving obstacle leaves no lasting trail: the ray
clears its old points as soon as a cone looks through them, and unseen ones expire. A static
obstacle is confirmed by every new return from it (its points' time is renewed), so it stays
while it is in view and for ``ttl`` seconds after (long enough to remember a trap's walls
while leaving it).

**Unconfirmed points.** A point whose cell fewer than ``confirm_hits`` returns fell in expires
after ``brief_ttl`` (if shorter than ``ttl``). A moving obstacle drags its returns along its
track, a hit or two per cell, and leaves that trail where no cone looks through it again;
and a return misplaced across its cone is seldom repeated by the next look. A surface in
view is hit again and again. So the trails and most wrong guesses go within seconds, while
what the cones keep seeing stays (docs/navigation.md, "Unconfirmed points").

**Seen space.** :attr:`ObstacleMap.seen` (a :class:`~fuzzy_apf_nav.additions.free_space.FreeSpace`)
keeps the last time each cell lay inside a cone closer than its reading less ``clear_margin``
(to ``max_range`` for ``+inf``), or under the robot: the free space the cones have seen. The
escape prices a path through the cells outside it higher (``additions/escape.py``).

**Scans** (:meth:`ObstacleMap.update_scan`): a laser scan's returns need no placement, each
is where its ray hit. Per scan: a stored point inside a ray's own sector (half the angle
increment either side of the ray, as seen from the scan's origin) and closer than the ray's
return (``range_max`` for ``+inf``) less ``clear_margin`` is cleared, as a cone clears; the
cells each such ray crosses short of that (their centre's distance along it) are seen
empty (:attr:`ObstacleMap.seen`, and the free-space memory if on), and the robot's
footprint; then each cell the returns fall in holds the return nearest the scan's origin and
counts one hit per scan (however many rays hit it), with the cones' ``confirm_hits``,
``brief_ttl``, ``ttl`` and ``max_points``. ``-inf`` and NaN rays add and clear nothing
(``robot/scan.py``). A scan is taken once: the scan taken last, given again (the same object,
as a scan held over the ticks until the next comes, ``ros.node_tools.StampedInputs``), changes
nothing, so it is placed with the pose of its first tick and counts one hit.

``version`` increases each time the set of points changes (the planner re-plans on it).
"""

from dataclasses import dataclass
from functools import lru_cache
import math

import numpy as np

from fuzzy_apf_nav.additions.free_space import FreeSpace, MAP_REACH, within_reach
from fuzzy_apf_nav.basics.schema import check_settings, setting
from fuzzy_apf_nav.basics.kinematics import range_to_point
from fuzzy_apf_nav.robot.scan import ray_layout
from fuzzy_apf_nav.robot.sensors import SENSOR_NAMES

#: Where across its cone a reading's point is put (see the module text).
PLACEMENTS = ('edges', 'axis')


def _reading_distance(reading):
    """Return a REP 117 reading as a comparable distance (+inf for nothing, 0 for -inf)."""
    reading = float(reading)
    if math.isnan(reading):
        return math.inf
    return 0.0 if reading == -math.inf else reading


def return_offsets(readings, fov, tolerance):
    """Return, per reading, the angle from its cone's axis of the ray its point is put on.

    ``readings`` is a sequence of ``(mount_angle, range)``; a cone's neighbours are the cones
    whose mount differs by one cone width ``fov`` (to 1e-6 rad). Rules (module text,
    placement ``edges``): a neighbour reading at most ``tolerance`` farther puts the point on
    the edge shared with it (the nearer neighbour if two); else a side without a neighbour
    puts it on that outer edge; else the axis (offset 0).
    """
    half = 0.5 * fov
    mounts = [float(m) for m, _ in readings]
    distances = [_reading_distance(r) for _, r in readings]
    offsets = []
    for k, (mount, own) in enumerate(zip(mounts, distances)):
        neighbour = {}
        for side in (1.0, -1.0):
            for j, other in enumerate(mounts):
                gap = math.remainder(other - mount, 2.0 * math.pi)
                if j != k and abs(gap - side * fov) < 1e-6:
                    neighbour[side] = distances[j]
        near = [(d, side) for side, d in neighbour.items() if d <= own + tolerance]
        if near:
            offsets.append(min(near)[1] * half)
        elif len(neighbour) == 1:
            offsets.append(-next(iter(neighbour)) * half)
        else:
            offsets.append(0.0)
    return offsets


@dataclass(frozen=True)
class MapParams:
    """Parameters of :class:`ObstacleMap` (metres and seconds).

    ``free_memory`` > 0 turns on the free-space memory of :meth:`ObstacleMap._place`, over
    ``free_reach`` of each cone. ``free_window`` is the side of the windows of free space kept
    round the robot: that memory's, and :attr:`ObstacleMap.seen`, everything the cones have
    seen empty (0: none; the escape then prices every cell as seen). A point of fewer than
    ``confirm_hits`` returns expires after ``brief_ttl`` unseen (or ``ttl`` if shorter), the
    others after ``ttl`` (``confirm_hits`` 0 or 1: every point after ``ttl``).
    ``free_window``, ``free_reach`` and ``associate`` are not node parameters.
    """

    cell: float = setting(0.1, 'obstacle map cell size', 'm', low=0.01, high=1.0)
    ttl: float = setting(60.0, 'time an unseen map point is kept', 's', low=0.1, high=3600.0)
    max_points: int = setting(4000, 'most points kept in the obstacle map', low=1, high=100000)
    clear_margin: float = setting(0.1, 'points this much short of a reading are kept', 'm',
                                  low=0.0, high=1.0)
    placement: str = setting('edges', 'ray of a cone a return is put on: edges (rules of '
                             'docs/navigation.md) or axis', choices=PLACEMENTS)
    edge_tolerance: float = setting(
        0.05, 'a neighbour cone reading at most this much farther puts a return on the shared '
        'edge', 'm', low=0.0, high=3.0)
    free_memory: float = setting(0.0, 'time a cell seen empty refuses a return placed in it '
                                 '(0: off)', 's', low=0.0, high=3600.0)
    free_window: float = setting(40.0, 'side of the windows of free space kept round the robot '
                                 '(0: none)', 'm', low=0.0)
    free_reach: float = setting(1.5, 'reach of each cone kept by the free-space memory', 'm',
                                low=0.0)
    associate: float = setting(0.3, 'a return within this of a stored point is placed on it',
                               'm', low=0.0)
    confirm_hits: int = setting(3, 'returns in its cell that confirm a map point (0, 1: every '
                                'point is confirmed)', low=0, high=1000)
    brief_ttl: float = setting(5.0, 'time an unseen unconfirmed map point is kept', 's',
                               low=0.1, high=3600.0)

    def __post_init__(self):
        """Refuse a value its schema refuses, naming the field."""
        check_settings(self)


def cone_points(pose, mount, offsets, robot_radius, distance):
    """Return the (K, 2) points ``distance`` from the sensor at ``mount``, ``offsets`` off axis.

    The sensor sits on the rim as in ``kinematics.range_to_point``.
    """
    x, y, yaw = pose[0], pose[1], pose[2]
    bearing = yaw + mount
    rays = bearing + np.asarray(offsets, dtype=float)
    points = np.empty((len(rays), 2))
    points[:, 0] = x + robot_radius * math.cos(bearing) + distance * np.cos(rays)
    points[:, 1] = y + robot_radius * math.sin(bearing) + distance * np.sin(rays)
    return points


@lru_cache(maxsize=8)
def _candidate_offsets(half):
    """Return the candidate rays' angles off a cone's axis: every 7.5 degrees, edges included."""
    return np.linspace(-half, half, max(2, int(round(2 * half / math.radians(7.5))) + 1))


@lru_cache(maxsize=32)
def _candidate_rays(half, preferred):
    """Return ``preferred`` then the candidate rays by angle from it (stable), read-only."""
    offsets = _candidate_offsets(half)
    rays = np.concatenate([[preferred], offsets[np.argsort(np.abs(offsets - preferred),
                                                           kind='stable')]])
    rays.flags.writeable = False
    return rays


class ObstacleMap:
    """A bounded set of obstacle points from range returns, cleared along the rays."""

    def __init__(self, params=None):
        """Start empty with ``params`` (a :class:`MapParams`, defaults if None)."""
        self.params = params or MapParams()
        self._cells = {}     # cell index -> [x, y, last_seen, hits]
        self._array = np.zeros((0, 2))
        self.version = 0
        self._scan = None    # the scan taken last (a held scan is not taken again)
        self._expiry = math.inf     # at or below the time the first point can expire
        # The free-space memory (within free_reach, only when on) and the whole seen space.
        self._free = (FreeSpace(self.params.free_window, self.params.cell)
                      if self.params.free_memory > 0.0 and self.params.free_window > 0.0
                      else None)
        self.seen = (FreeSpace(self.params.free_window, self.params.cell)
                     if self.params.free_window > 0.0 else None)

    def __len__(self):
        """Return the number of stored points."""
        return len(self._cells)

    def points(self):
        """Return the stored points as an (N, 2) array (do not modify it)."""
        return self._array

    def clear(self):
        """Forget every point."""
        if self._cells:
            self._cells.clear()
            self._changed()

    def _changed(self):
        self.version += 1
        self._array = np.array([(v[0], v[1]) for v in self._cells.values()],
                               dtype=float).reshape(-1, 2)

    def _key(self, point):
        cell = self.params.cell
        return (int(math.floor(point[0] / cell)), int(math.floor(point[1] / cell)))

    def _place(self, pose, mount, preferred, half, robot_radius, distance, t):
        """Return the point of a return, on one of the candidate rays across the cone.

        The candidates are ``preferred`` and rays every 7.5 degrees over the cone (edges
        included), in order of angle from ``preferred``; those whose cell the free-space memory
        holds as empty are dropped. Of the rest, the one within ``associate`` of a stored
        point (the nearest such) is taken: the same obstacle seen again, confirmed where it
        was mapped instead of smeared along the arc as the robot turns. Else the first; and
        ``preferred`` itself when every candidate was seen empty (a moving obstacle).
        """
        xy = cone_points(pose, mount, _candidate_rays(half, preferred), robot_radius, distance)
        if self._free is not None:
            xy = xy[~(t - self._free.last_seen(xy) <= self.params.free_memory)]
        if not len(xy):         # every ray seen empty (a moving obstacle): the preferred one
            if preferred == 0.0:
                return range_to_point(pose, mount, robot_radius, distance)
            return tuple(cone_points(pose, mount, [preferred], robot_radius, distance)[0].tolist())
        if len(self._array) and self.params.associate > 0.0:
            gaps = np.min(np.hypot(xy[:, None, 0] - self._array[None, :, 0],
                                   xy[:, None, 1] - self._array[None, :, 1]), axis=1)
            best = int(np.argmin(gaps))
            if gaps[best] <= self.params.associate:
                return (float(xy[best, 0]), float(xy[best, 1]))
        return (float(xy[0, 0]), float(xy[0, 1]))

    def update(self, pose, readings, t, robot_radius, fov, max_range):
        """Fold one tick of readings into the map; return True when the points changed.

        ``pose`` is (x, y, yaw) in odom, ``readings`` an iterable of ``(mount_angle, range)``
        (REP 117 values from the rim), ``t`` the tick's time (s), ``fov`` the cone width (rad).
        """
        p = self.params
        changed = False
        x, y, yaw = pose
        half = 0.5 * fov
        free_cones = []
        for mount, reading in readings:
            reading = float(reading)
            if math.isnan(reading) or reading == -math.inf:
                continue
            reach = max_range if reading == math.inf else min(reading, max_range)
            if reach - p.clear_margin <= 0.0:
                continue
            bearing = yaw + mount
            origin = (x + robot_radius * math.cos(bearing), y + robot_radius * math.sin(bearing))
            free_cones.append((origin, bearing, reach - p.clear_margin))
            if not self._cells:
                continue
            offsets = self._array - origin
            distances = np.hypot(offsets[:, 0], offsets[:, 1])
            angles = np.arctan2(offsets[:, 1], offsets[:, 0]) - bearing
            angles = (angles + math.pi) % (2.0 * math.pi) - math.pi
            free = (distances < reach - p.clear_margin) & (np.abs(angles) <= half)
            if np.any(free):
                for point in self._array[free]:
                    self._cells.pop(self._key(point), None)
                self._changed()
                changed = True
        if self._free is not None:
            self._free.mark([(o, b, min(r, p.free_reach)) for o, b, r in free_cones], half, t)
        if self.seen is not None:
            self.seen.mark(free_cones, half, t)
            self.seen.mark_disc((x, y), robot_radius, t)       # the robot's own footprint
        offsets = (return_offsets(readings, fov, p.edge_tolerance) if p.placement == 'edges'
                   else [0.0] * len(readings))
        for (mount, reading), offset in zip(readings, offsets):
            reading = float(reading)
            if math.isnan(reading) or reading == math.inf:
                continue
            distance = 0.0 if reading == -math.inf else min(reading, max_range)
            point = self._place(pose, mount, offset, half, robot_radius, distance, t)
            if not within_reach(point[0], point[1]):
                continue        # a pose so far out (or non-finite) that no cell can hold it
            key = self._key(point)
            entry = self._cells.get(key)
            hits = 1 if entry is None else entry[3] + 1
            self._cells[key] = [point[0], point[1], t, hits]
            changed = True
        changed |= self._forget(t)
        if changed:
            self._changed()
        return changed

    def update_inputs(self, pose, geometry, sensor_input, ranges, scan, t):
        """Fold one tick's readings in as ``sensor_input`` (``robot.scan.SENSOR_INPUTS``) says.

        The cones' ``ranges`` (``{name: reading}``; ``ranges`` and ``both``) by :meth:`update`
        with ``geometry``'s mounts, width and range (a ``robot.geometry.RobotGeometry``), and
        ``scan`` (``scan`` and ``both``; None: none this tick) by :meth:`update_scan`.
        """
        g = geometry
        if sensor_input != 'scan':
            readings = [(g.mounts[name], ranges[name]) for name in SENSOR_NAMES]
            self.update(pose, readings, t, g.radius, g.fov, g.max_range)
        if sensor_input != 'ranges' and scan is not None:
            self.update_scan(pose, scan, t, g.radius)

    def update_scan(self, pose, scan, t, robot_radius):
        """Fold one scan (``robot.scan.Scan``) into the map; return True when the points changed.

        ``pose`` is the robot's (x, y, yaw) in odom, ``t`` the scan's time (s),
        ``robot_radius`` the footprint's (m, marked seen); rules in the
        module text ("Scans"). ValueError (``robot.scan.scan_refusal``) for an unreadable scan.
        """
        if scan is self._scan:
            return False
        ranges, angles = ray_layout(scan)
        self._scan = scan
        x, y, yaw = (float(v) for v in pose)
        c, s = math.cos(yaw), math.sin(yaw)
        mx, my = float(scan.mount[0]), float(scan.mount[1])
        origin = (x + c * mx - s * my, y + s * mx + c * my)
        bearings = yaw + angles
        valid = ~np.isnan(ranges) & (ranges != -math.inf)
        reach = np.where(valid, np.minimum(ranges, float(scan.range_max)), 0.0)
        clear = reach - self.params.clear_margin
        changed = self._clear_rays(origin, bearings, clear, float(scan.angle_increment))
        self._mark_rays(origin, bearings, clear, (x, y), robot_radius, t)
        hit = np.isfinite(ranges)
        distance = ranges[hit]
        xy = np.column_stack([origin[0] + distance * np.cos(bearings[hit]),
                              origin[1] + distance * np.sin(bearings[hit])])
        keep = np.all(np.abs(xy) < MAP_REACH, axis=1)   # a pose so far out no cell holds it
        xy, distance = xy[keep], distance[keep]
        cells = np.floor(xy / self.params.cell).astype(np.int64)
        order = np.lexsort((distance, cells[:, 1], cells[:, 0]))   # nearest first per cell
        cells, xy = cells[order], xy[order]
        first = np.ones(len(cells), dtype=bool)
        first[1:] = np.any(cells[1:] != cells[:-1], axis=1)
        for (i, j), (px, py) in zip(cells[first].tolist(), xy[first].tolist()):
            entry = self._cells.get((i, j))
            self._cells[(i, j)] = [px, py, t, 1 if entry is None else entry[3] + 1]
            changed = True
        changed |= self._forget(t)
        if changed:
            self._changed()
        return changed

    @staticmethod
    def _rays_of(points, origin, bearings, increment):
        """Return, per point, ``(ray index, distance from origin, angle off that ray)``.

        A point's ray is the one nearest its bearing from ``origin`` (rays ``increment`` apart
        from ``bearings[0]``; a full turn wraps); index -1 past half an increment outside.
        """
        count = len(bearings)
        offsets = points - origin
        distances = np.hypot(offsets[:, 0], offsets[:, 1])
        relative = np.arctan2(offsets[:, 1], offsets[:, 0]) - bearings[0]
        if increment <= 0.0:        # one ray
            off = (relative + math.pi) % (2.0 * math.pi) - math.pi
            return np.zeros(len(points), dtype=int), distances, off
        relative = np.mod(relative + 0.5 * increment, 2.0 * math.pi) - 0.5 * increment
        index = np.round(relative / increment).astype(int)
        off = relative - index * increment
        if count * increment >= 2.0 * math.pi - 1e-6:      # a full turn: the last ray wraps
            index = np.mod(index, count)
        return np.where((index >= 0) & (index < count), index, -1), distances, off

    def _clear_rays(self, origin, bearings, clear, increment):
        """Drop the stored points in a ray's sector short of ``clear``; True if any went.

        The sector is half an ``increment`` either side of the ray (none for one ray). The
        points' array is rebuilt by the caller.
        """
        if not self._cells or not len(bearings) or increment <= 0.0:
            return False
        index, distances, _ = self._rays_of(self._array, origin, bearings, increment)
        free = (index >= 0) & (distances < clear[np.maximum(index, 0)])
        if not np.any(free):
            return False
        for point in self._array[free]:
            self._cells.pop(self._key(point), None)
        return True

    def _mark_rays(self, origin, bearings, clear, centre, robot_radius, t):
        """Note the cells along each ray short of ``clear`` as seen empty, at time ``t``.

        A cell is along a ray when the ray's line crosses it (touching counts), its centre is
        nearer to that ray than to any other and short of ``clear`` along it. In :attr:`seen`
        also the robot's footprint; in the free-space memory (if on) within ``free_reach`` of
        ``origin`` (and the cell under the centre, which places its window).
        """
        increment = float(bearings[1] - bearings[0]) if len(bearings) > 1 else 0.0
        for space, cap in ((self._free, self.params.free_reach), (self.seen, math.inf)):
            if space is None:
                continue
            space.mark_disc(centre, 0.0 if space is self._free else robot_radius, t)
            reach = min(float(np.max(clear, initial=0.0)), cap)
            if space.origin is None or reach <= 0.0:
                continue
            cell, n = space.cell, space.count
            low = np.floor((np.asarray(origin) - reach - space.origin) / cell).astype(int)
            high = np.ceil((np.asarray(origin) + reach - space.origin) / cell).astype(int)
            low, high = np.clip(low, 0, n), np.clip(high, 0, n)
            ii, jj = np.meshgrid(np.arange(low[0], high[0]), np.arange(low[1], high[1]))
            ii, jj = ii.ravel(), jj.ravel()
            centres = space.origin + (np.column_stack([ii, jj]) + 0.5) * cell
            index, distances, off = self._rays_of(centres, origin, bearings, increment)
            ray = np.maximum(index, 0)
            along = distances * np.cos(off)
            crosses = 0.5 * cell * (np.abs(np.cos(bearings[ray]))
                                    + np.abs(np.sin(bearings[ray]))) + 1e-9
            seen = ((index >= 0) & (np.abs(distances * np.sin(off)) <= crosses)
                    & (along > 0.0) & (along < np.minimum(clear[ray], cap)))
            space.times[jj[seen], ii[seen]] = t

    def _forget(self, t):
        """Drop expired points (unconfirmed ones after ``brief_ttl``) and surplus ones.

        Return True if any went. The points are looked through only when one may have expired:
        ``_expiry`` is kept at or below every point's ``last_seen + its ttl`` (a point
        taken at ``t`` counts ``t + brief``, the shorter), so a tick a microsecond or more
        before it drops nothing.
        """
        p = self.params
        brief = min(p.brief_ttl, p.ttl)
        self._expiry = min(self._expiry, t + brief)      # the points taken at t
        if len(self._cells) <= p.max_points and t <= self._expiry - 1e-6:
            return False
        stale, soonest = [], math.inf
        for key, (_, _, seen, hits) in self._cells.items():
            limit = p.ttl if hits >= p.confirm_hits else brief
            if t - seen > limit:
                stale.append(key)
            else:
                soonest = min(soonest, seen + limit)
        self._expiry = soonest
        for key in stale:
            del self._cells[key]
        surplus = len(self._cells) - p.max_points
        if surplus > 0:
            oldest = sorted(self._cells, key=lambda k: self._cells[k][2])[:surplus]
            for key in oldest:
                del self._cells[key]
        return bool(stale) or surplus > 0
