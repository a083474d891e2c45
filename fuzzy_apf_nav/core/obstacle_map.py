"""The planner's local obstacle map: what the three range sensors have seen, in ``odom``.

The planner knows only the goal and its own range returns (paper, section VII: "the APF is
re-invoked every time the environment map is updated"). Each tick, for each of the three cones:

1. **Clear** (free space carving): every stored point that lies inside the cone (seen from the
   sensor's position on the rim, within half the cone width of its axis) and closer than the
   reading minus ``clear_margin`` is removed: the cone's nearest return says nothing is there.
   A reading of ``+inf`` (nothing within ``max_range``) clears the cone up to ``max_range``;
   ``-inf`` and NaN clear nothing.
2. **Insert**: a finite reading (``-inf`` as 0, on the rim) adds the point it hit on the cone's
   axis (``kinematics.range_to_point``), merged with a stored point of the same ``cell`` if any
   (the merged point takes the new position and time and counts one more hit).

Points not seen again for ``ttl`` seconds expire, and at most ``max_points`` are kept (the
oldest go first), so memory is bounded. A moving obstacle leaves no lasting trail: the ray
clears its old points as soon as a cone looks through them, and unseen ones expire. A static
obstacle is confirmed by every new return from it (its points' time is renewed), so it stays
while it is in view and for ``ttl`` seconds after (long enough to remember a trap's walls
while leaving it).

``version`` increases each time the set of points changes (the planner re-plans on it).
"""

from dataclasses import dataclass
import math

import numpy as np

from fuzzy_apf_nav.core.kinematics import range_to_point

#: Points farther than this from the origin (m) are not mapped: their cell index overflows.
MAP_REACH = 1e9


@dataclass(frozen=True)
class MapParams:
    """Parameters of :class:`ObstacleMap` (metres and seconds)."""

    cell: float = 0.1
    ttl: float = 60.0
    max_points: int = 4000
    clear_margin: float = 0.1

    def __post_init__(self):
        """Refuse values outside their ranges, with a reason."""
        for name in ('cell', 'ttl'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'MapParams.{name} must be finite and > 0, got {value!r}')
        if not (math.isfinite(self.clear_margin) and self.clear_margin >= 0.0):
            raise ValueError(f'MapParams.clear_margin must be >= 0, got {self.clear_margin!r}')
        if int(self.max_points) < 1:
            raise ValueError(f'MapParams.max_points must be >= 1, got {self.max_points!r}')


class ObstacleMap:
    """A bounded set of obstacle points from range returns, cleared along the rays."""

    def __init__(self, params=None):
        """Start empty with ``params`` (a :class:`MapParams`, defaults if None)."""
        self.params = params or MapParams()
        self._cells = {}     # cell index -> [x, y, last_seen, hits]
        self._array = np.zeros((0, 2))
        self.version = 0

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
        values = list(self._cells.values())
        self._array = np.array([v[:2] for v in values], dtype=float).reshape(-1, 2)

    def _key(self, point):
        cell = self.params.cell
        return (int(math.floor(point[0] / cell)), int(math.floor(point[1] / cell)))

    def update(self, pose, readings, t, robot_radius, fov, max_range):
        """Fold one tick of readings into the map; return True when the points changed.

        ``pose`` is (x, y, yaw) in odom, ``readings`` an iterable of ``(mount_angle, range)``
        (REP 117 values from the rim), ``t`` the tick's time (s), ``fov`` the cone width (rad).
        """
        p = self.params
        changed = False
        x, y, yaw = pose
        half = 0.5 * fov
        for mount, reading in readings:
            reading = float(reading)
            if math.isnan(reading) or reading == -math.inf:
                continue
            reach = max_range if reading == math.inf else min(reading, max_range)
            if reach - p.clear_margin <= 0.0 or not self._cells:
                continue
            bearing = yaw + mount
            origin = (x + robot_radius * math.cos(bearing), y + robot_radius * math.sin(bearing))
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
        for mount, reading in readings:
            reading = float(reading)
            if math.isnan(reading) or reading == math.inf:
                continue
            distance = 0.0 if reading == -math.inf else min(reading, max_range)
            point = range_to_point(pose, mount, robot_radius, distance)
            if not (abs(point[0]) < MAP_REACH and abs(point[1]) < MAP_REACH):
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

    def _forget(self, t):
        """Drop expired and surplus points; return True if any went."""
        p = self.params
        stale = [key for key, (_, _, seen, _) in self._cells.items() if t - seen > p.ttl]
        for key in stale:
            del self._cells[key]
        surplus = len(self._cells) - p.max_points
        if surplus > 0:
            oldest = sorted(self._cells, key=lambda k: self._cells[k][2])[:surplus]
            for key in oldest:
                del self._cells[key]
        return bool(stale) or surplus > 0
