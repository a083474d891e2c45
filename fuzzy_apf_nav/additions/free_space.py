"""Space the range cones have seen empty: the last time each cell of a window was seen free.

A cone whose nearest return lies at range ``r`` says that nothing is closer than ``r`` anywhere
across the cone. :class:`FreeSpace` keeps, for each cell of a square window of ``size`` metres
around the robot (cells of ``cell`` metres), the last time a cone held it closer than its reach
(the reading, less a margin chosen by the caller). A cell no cone has held reads ``-inf``: it
is unknown (never looked at, or only ever behind a surface).

The window follows the robot: when a cone's sensor comes within a quarter of the window of its
edge, the window is re-centred on the sensor and the cells that fall outside are forgotten, so
memory stays bounded on a run of any length. A pose farther than ``MAP_REACH`` from the origin
(or not finite) marks nothing. Used by the obstacle map (``additions/sensed_map.py``)
for its free-space memory and for the escape's price of unknown cells (``additions/escape.py``).
"""

from functools import lru_cache
import math

import numpy as np

#: Positions farther than this from the origin (m) mark nothing: their cell index overflows.
MAP_REACH = 1e9


@lru_cache(maxsize=64)
def _spread(half, count):
    """Return ``np.linspace(-half, half, count)``, read-only (a cone's ray angles off its axis)."""
    angles = np.linspace(-half, half, count)
    angles.flags.writeable = False
    return angles


def within_reach(x, y):
    """Return True if ``(x, y)`` is finite and within ``MAP_REACH`` of the origin."""
    return abs(x) < MAP_REACH and abs(y) < MAP_REACH


class FreeSpace:
    """A window of cells, each holding the last time a cone saw it empty (``-inf``: never)."""

    def __init__(self, size, cell):
        """Cover ``size`` x ``size`` metres with cells of ``cell`` metres (placed on first use)."""
        self.cell = float(cell)
        self.count = max(4, int(math.ceil(size / cell)))
        self.times = np.full((self.count, self.count), -math.inf)
        self.origin = None      # (x, y) of the window's lower-left corner
        self._disc = None       # (radius, sample offsets) of the last mark_disc

    def _place_around(self, x, y):
        """Centre the window on ``(x, y)``; keep the cells that stay inside it."""
        n, cell = self.count, self.cell
        corner = np.array([x, y]) - 0.5 * n * cell
        if self.origin is None:
            self.origin = corner
            return
        shift = np.round((corner - self.origin) / cell).astype(int)    # whole cells
        moved = np.full_like(self.times, -math.inf)
        di, dj = int(shift[0]), int(shift[1])
        if abs(di) < n and abs(dj) < n:
            moved[max(0, -dj):n - max(0, dj), max(0, -di):n - max(0, di)] = \
                self.times[max(0, dj):n - max(0, -dj), max(0, di):n - max(0, -di)]
        self.times = moved
        self.origin = self.origin + shift * cell

    def _follow(self, x, y):
        """Re-centre when ``(x, y)`` is within a quarter of the window of its edge."""
        if self.origin is None:
            self._place_around(x, y)
            return
        span = self.count * self.cell
        u, v = (x - self.origin[0]) / span, (y - self.origin[1]) / span
        if not (0.25 <= u <= 0.75 and 0.25 <= v <= 0.75):
            self._place_around(x, y)

    def indices(self, xy):
        """Return the flat indices into ``times`` of the points ``xy`` (N, 2); -1 outside."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        if self.origin is None:
            return np.full(len(xy), -1)
        n = self.count
        with np.errstate(over='ignore', invalid='ignore'):     # far off (or NaN): outside
            cells = np.floor((xy - self.origin) / self.cell)
        inside = np.all((cells >= 0) & (cells < n), axis=1)
        ij = np.where(inside[:, None], cells, 0).astype(np.int64)
        return np.where(inside, ij[:, 1] * n + ij[:, 0], -1)

    def last_seen(self, xy):
        """Return, per point of ``xy`` (N, 2), the last time its cell was seen empty (-inf)."""
        index = self.indices(xy)
        return np.where(index >= 0, self.times.ravel()[np.maximum(index, 0)], -math.inf)

    def last_seen_grid(self, xs, ys):
        """Return ``last_seen`` of the points ``(xs[i], ys[j])`` as a ``(len(ys), len(xs))`` array.

        The same values as :meth:`last_seen` of the grid's points, found per axis (a window's
        cell is the product of a column and a row).
        """
        values = np.full((len(ys), len(xs)), -math.inf)
        if self.origin is None:
            return values
        n = self.count
        with np.errstate(over='ignore', invalid='ignore'):     # far off (or NaN): outside
            i = np.floor((np.asarray(xs, dtype=float) - self.origin[0]) / self.cell)
            j = np.floor((np.asarray(ys, dtype=float) - self.origin[1]) / self.cell)
        columns = np.flatnonzero((i >= 0) & (i < n))
        rows = np.flatnonzero((j >= 0) & (j < n))
        values[np.ix_(rows, columns)] = self.times[np.ix_(j[rows].astype(np.int64),
                                                          i[columns].astype(np.int64))]
        return values

    def mark(self, cones, half, t):
        """Note the time ``t`` in every cell of the cones closer than their reach.

        ``cones`` lists ``(origin, bearing, reach)`` (sensor position, axis direction in rad,
        metres); ``half`` is half the cone width (rad). The cones are sampled at half a cell
        along each ray and at rays no more than a cell apart at the reach, in one array
        operation.
        """
        cell = self.cell
        fans = []
        for origin, bearing, reach in cones:
            if reach <= cell or not within_reach(origin[0], origin[1]):
                continue
            self._follow(origin[0], origin[1])
            count = max(3, int(math.ceil(2.0 * half * reach / cell)) + 1)
            fans.append((origin, bearing + _spread(half, count),
                         np.arange(0.5 * cell, reach, 0.5 * cell)))
        if not fans:
            return
        # sampled once the window is placed for every cone
        xs = np.concatenate([(o[0] + np.multiply.outer(r, np.cos(a))).ravel() for o, a, r in fans])
        ys = np.concatenate([(o[1] + np.multiply.outer(r, np.sin(a))).ravel() for o, a, r in fans])
        self.times.ravel()[self._cells_inside(xs, ys)] = t

    def _cells_inside(self, xs, ys):
        """Return the flat indices into ``times`` of the points ``(xs, ys)`` inside the window.

        The cells :meth:`indices` gives, those outside (-1) left out. ``xs`` and ``ys`` (float
        arrays of one shape) are overwritten.
        """
        n = self.count
        with np.errstate(over='ignore', invalid='ignore'):     # far off (or NaN): outside
            for values, corner in ((xs, self.origin[0]), (ys, self.origin[1])):
                values -= corner
                values /= self.cell
                np.floor(values, out=values)
            inside = (xs >= 0) & (xs < n) & (ys >= 0) & (ys < n)
        return ys[inside].astype(np.int64) * n + xs[inside].astype(np.int64)

    def mark_disc(self, centre, radius, t):
        """Note the time ``t`` in the cells of the disc ``radius`` round ``centre`` (the robot)."""
        if not within_reach(centre[0], centre[1]):
            return
        self._follow(centre[0], centre[1])
        if self._disc is None or self._disc[0] != radius:
            step = 0.5 * self.cell
            offsets = np.arange(-radius, radius + 0.5 * step, step)
            dx, dy = np.meshgrid(offsets, offsets)
            inside = np.hypot(dx, dy) <= radius
            self._disc = (radius, np.column_stack([dx[inside], dy[inside]]))
        offsets = self._disc[1]
        self.times.ravel()[self._cells_inside(offsets[:, 0] + centre[0],
                                              offsets[:, 1] + centre[1])] = t
