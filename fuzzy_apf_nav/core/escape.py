"""Local-minimum escape: follow a path through the sensed map when the APF stops making progress.

A potential field with three range sensors can settle in a local minimum (a U-shaped obstacle,
paper section IV case 3) or circle in front of one. This behaviour watches the progress toward
the goal and, when it stalls, replaces the goal of the attraction by a *sub-goal* (a carrot)
on the shortest path to the goal through the planner's own obstacle map (unknown space counted
free, the map's points inflated by the robot radius plus a margin). The APF forces, the speed
law and the fuzzy controller are unchanged; only the point that attracts moves.

Rules (``t`` the tick time, ``rho`` the distance to the goal):

- **Entry** (state ``apf`` -> ``escape``), while ``rho`` is beyond ``near_goal``: the best
  ``rho`` seen has not improved by ``progress`` metres for ``stall_time`` seconds (a stall),
  or, with ``detour`` on, the straight line to the goal is blocked in the inflated map
  (checked every ``replan_period``): the robot then follows the path round what it has seen
  instead of first driving into the field's dead end in front of it. The ``rho`` at entry
  is remembered.
- **In escape**: every ``replan_period`` seconds (and on entry) the path is checked on the
  current map and searched again only when the rest of it is blocked (so the carrot does not
  jump between routes of nearly equal length as the map grows); the carrot is the first path
  vertex at least ``lookahead`` metres away along the path (the last vertex if the path is
  shorter). No path (the map encloses the goal): the previous path stays, or without one the
  carrot is the goal itself.
- A goal farther than ``plan_reach`` (50 m) is planned toward through the point that far
  along the straight line, so the grid stays bounded.
- **Exit** (``escape`` -> ``apf``): the straight line to the goal is free in the inflated map
  *and*, after a stall entry, ``rho`` is at least ``exit_gain`` metres below the entry
  ``rho``. The progress record
  restarts, so entry needs a fresh ``stall_time`` without progress: the two rules cannot
  alternate tick by tick (no chattering). ``max_escape_time`` bounds one escape; after it the
  state returns to ``apf`` with a fresh record.
"""

from dataclasses import dataclass
import math

import numpy as np
from scipy import ndimage

from fuzzy_apf_nav.core.shortest_path import astar, Grid, smooth


@dataclass(frozen=True)
class EscapeParams:
    """Parameters of :class:`Escape` (metres and seconds); ``enabled`` False: never escape."""

    enabled: bool = True
    detour: bool = True
    stall_time: float = 3.0
    progress: float = 0.25
    near_goal: float = 0.6
    exit_gain: float = 0.3
    lookahead: float = 1.0
    replan_period: float = 0.5
    inflation: float = 0.3
    cell: float = 0.1
    window: float = 4.0
    max_escape_time: float = 60.0
    plan_reach: float = 50.0

    def __post_init__(self):
        """Refuse values outside their ranges, with a reason."""
        for name in ('stall_time', 'progress', 'near_goal', 'exit_gain', 'lookahead',
                     'replan_period', 'inflation', 'cell', 'window', 'max_escape_time',
                     'plan_reach'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'EscapeParams.{name} must be finite and > 0, got {value!r}')


def map_grid(points, robot_xy, goal_xy, inflation, cell, window):
    """Return a :class:`Grid` around robot and goal, blocked within ``inflation`` of a point."""
    corners = np.array([robot_xy, goal_xy], dtype=float)
    low = corners.min(axis=0) - window
    high = corners.max(axis=0) + window
    shape = (int(math.ceil((high[1] - low[1]) / cell)) + 1,
             int(math.ceil((high[0] - low[0]) / cell)) + 1)
    occupied = np.zeros(shape, dtype=bool)
    if len(points):
        i = np.round((points[:, 0] - low[0]) / cell).astype(int)
        j = np.round((points[:, 1] - low[1]) / cell).astype(int)
        inside = (i >= 0) & (i < shape[1]) & (j >= 0) & (j < shape[0])
        occupied[j[inside], i[inside]] = True
    if occupied.any():
        free = ndimage.distance_transform_edt(~occupied) * cell > inflation
    else:
        free = np.ones(shape, dtype=bool)
    return Grid(free, low[0], low[1], cell)


def carrot_on(path, lookahead):
    """Return the first vertex of ``path`` at least ``lookahead`` along it (else the last)."""
    travelled = 0.0
    for a, b in zip(path, path[1:]):
        travelled += math.hypot(b[0] - a[0], b[1] - a[1])
        if travelled >= lookahead:
            return b
    return path[-1]


class Escape:
    """The state machine of the module docstring: ``target()`` gives the point to attract to."""

    def __init__(self, params=None):
        """Start in state ``apf`` with ``params`` (an :class:`EscapeParams`)."""
        self.params = params or EscapeParams()
        self.reset()

    def reset(self):
        """Forget the progress record and leave escape."""
        self.state = 'apf'
        self.best = math.inf
        self.best_time = None
        self.entry_rho = None
        self.entry_time = None
        self.entry_reason = None
        self.path = None
        self.carrot = None
        self._planned_at = None
        self._checked_at = None

    def _aim(self, position, goal_xy, rho):
        """Return the point the map path is searched to.

        The goal, or, when it is farther than ``plan_reach``, the point that far toward it, so
        that the grid stays bounded however far the goal is.
        """
        reach = self.params.plan_reach
        if rho <= reach:
            return goal_xy
        scale = reach / rho
        return (position[0] + scale * (goal_xy[0] - position[0]),
                position[1] + scale * (goal_xy[1] - position[1]))

    def _path_still_free(self, grid, position):
        """Return True if the rest of the current path is still free in ``grid``.

        The rest starts at the path's vertex nearest the robot. A free path is kept, so that
        the carrot does not jump between routes of nearly equal length as the map grows.
        """
        if not self.path:
            return False
        rest = self._rest_of_path(position)
        return all(grid.segment_free(a, b) for a, b in zip(rest, rest[1:]))

    def _rest_of_path(self, position):
        """Return the robot's position followed by the path's vertices after the nearest one."""
        gaps = [math.hypot(v[0] - position[0], v[1] - position[1]) for v in self.path]
        return [tuple(position)] + [tuple(v) for v in self.path[int(np.argmin(gaps)) + 1:]]

    def _restart_record(self, rho, t):
        self.best, self.best_time = rho, t

    def target(self, position, goal_xy, points, t):
        """Return the point the attraction pulls to this tick (the goal, or the carrot)."""
        p = self.params
        if not p.enabled:
            return goal_xy
        rho = math.hypot(goal_xy[0] - position[0], goal_xy[1] - position[1])
        if self.best_time is None or rho < self.best - p.progress:
            self._restart_record(rho, t)
        if self.state == 'apf':
            reason = None
            if rho > p.near_goal and t - self.best_time >= p.stall_time:
                reason = 'stall'
            elif p.detour and rho > p.near_goal and len(points) and (
                    self._checked_at is None
                    or t - self._checked_at >= p.replan_period - 1e-9):
                self._checked_at = t
                aim = self._aim(position, goal_xy, rho)
                grid = map_grid(points, position, aim, p.inflation, p.cell, p.window)
                if not grid.segment_free(position, aim):
                    reason = 'detour'
            if reason is None:
                return goal_xy
            self.state = 'escape'
            self.entry_rho, self.entry_time, self.entry_reason = rho, t, reason
            self._planned_at = None
        if self._planned_at is None or t - self._planned_at >= p.replan_period - 1e-9:
            aim = self._aim(position, goal_xy, rho)
            grid = map_grid(points, position, aim, p.inflation, p.cell, p.window)
            if not self._path_still_free(grid, position):
                path = smooth(grid, astar(grid, position, aim))
                if path is not None or self.path is None:
                    self.path = path
            self._planned_at = t
            gained = self.entry_reason == 'detour' or rho <= self.entry_rho - p.exit_gain
            if gained and grid.segment_free(position, aim):
                self.reset()
                self._restart_record(rho, t)
                return goal_xy
        if t - self.entry_time > p.max_escape_time:
            self.reset()
            self._restart_record(rho, t)
            return goal_xy
        if self.path is None:
            self.carrot = tuple(goal_xy)
        else:
            path = self._rest_of_path(position)
            self.carrot = carrot_on(path, p.lookahead) if len(path) > 1 else tuple(goal_xy)
        return self.carrot
