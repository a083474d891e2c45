"""Local-minimum escape: follow a path through the sensed map when the APF stops making progress.

A potential field with three range sensors can settle in a local minimum (a U-shaped obstacle,
paper section IV case 3) or circle in front of one. This behaviour watches the progress toward
the goal and, when it stalls, replaces the goal of the attraction by a *sub-goal* (a carrot)
on a path to the goal through the planner's own obstacle map (unknown space counted free,
but priced higher).
The APF forces, the speed law and the fuzzy controller are unchanged; only the point that
attracts moves.

The path (``d`` a cell's distance to the nearest map point): cells with ``d <= squeeze``
(0.22 m, the robot's radius and 2 cm; each distance moves with the robot's radius,
:meth:`EscapeParams.for_radius`) are closed; the others cost, per metre,
``1 + proximity_weight ((comfort - d) / (comfort - squeeze))^2`` below ``comfort`` (0.6 m)
and 1 beyond (:func:`proximity_cost`); the cheapest path (Dijkstra, 8-connected) is string
pulled without cutting closer to a point than the stretch it replaces. So the path keeps to
the middle of a gap, and takes a gap narrower than ``comfort`` only when the way round is
longer by more than the squeeze costs: in a cluttered field the narrow gap is often the way.
A cell that no cone has seen empty (``seen``, the map's ``FreeSpace``) costs ``unknown_cost``
(2) times as much: of two ways round, the path takes the one through space the robot has
looked at over one through space it has not (which may hold what no cone has seen yet, a
wall's unseen length, the far side of a post), unless that one is twice as long.

Rules (``t`` the tick time, ``rho`` the distance to the goal):

- **Entry** (state ``apf`` -> ``escape``), while ``rho`` is beyond ``near_goal``: the best
  ``rho`` seen has not improved by ``progress`` metres for ``stall_time`` seconds (a stall),
  or, with ``detour`` on, the straight line to the goal comes within ``inflation`` (0.3 m)
  of a map point (checked every ``replan_period``): the robot then follows the path round
  what it has seen instead of first driving into the field's dead end in front of it. The
  ``rho`` at entry is remembered.
- **In escape**: every ``replan_period`` seconds (and on entry) the next ``commit_reach``
  metres of the path are checked on the current map and the path searched again only when
  they are blocked (closed cells): the carrot does not jump between routes of nearly equal
  cost as the map grows, and a far return (whose place across its 60 degree cone is a
  guess) does not swap the route before the robot is near enough to see it well. A new
  search prices the cells within ``route_width`` of the old path ``1 - route_bias`` times
  as much, so a block is driven round and the route kept. The carrot is the point
  ``lookahead`` metres along the path from the robot (the path's end if it is shorter),
  between vertices where it falls (pure pursuit): the line to it cuts a bend of the path by
  little. No path (the map encloses the
  goal): the previous path stays, or without one the carrot is the goal itself.
- A goal farther than ``plan_reach`` (50 m) is planned toward through the point that far
  along the straight line, so the grid stays bounded.
- **Exit** (``escape`` -> ``apf``): the straight line to the goal keeps ``inflation +
  exit_margin`` from every map point (a margin more than entry needs, so that a line on the
  edge does not switch the mode at each check) *and*, after a stall entry, ``rho`` is at
  least ``exit_gain`` metres below the entry ``rho``. The progress record restarts, so entry
  needs a fresh ``stall_time`` without progress: the two rules cannot alternate tick by tick
  (no chattering). ``max_escape_time`` bounds one escape; after it the state returns to
  ``apf`` with a fresh record.
- **Stuck** (``stuck``, read by the planner): in escape, the robot has stayed within
  ``unstick_radius`` (0.05 m) of one point for ``unstick_time`` (1.5 s; 0: never). The APF
  forces can balance to a heading the fuzzy controller will not drive (an obstacle close in
  front, the setpoint straight at it); the planner then heads for the carrot itself
  (``pipeline/planner_step.py``) until the robot has moved ``unstick_radius``: turned toward the
  path, the cones look along it and the map is corrected where it was wrong.
"""

from dataclasses import dataclass, replace
import importlib
import math

import numpy as np

from fuzzy_apf_nav.basics.checks import check_fields
from fuzzy_apf_nav.basics.schema import check_settings, setting
from fuzzy_apf_nav.additions.shortest_path import cheapest_path, Grid, smooth


#: The robot radius (m) the distances ``squeeze``, ``comfort`` and ``inflation`` are set for.
REFERENCE_RADIUS = 0.2


#: Fields of :class:`EscapeParams` that must be > 0 (a schema's ``low`` is inclusive).
_POSITIVE = ('near_goal', 'replan_period', 'inflation', 'cell', 'window', 'max_escape_time',
             'plan_reach', 'squeeze', 'comfort', 'route_width', 'commit_reach', 'unstick_radius')


@dataclass(frozen=True)
class EscapeParams:
    """Parameters of :class:`Escape` (metres and seconds); ``enabled`` False: never escape.

    ``squeeze``, ``comfort`` and ``inflation`` are distances from the robot's centre for a
    robot of ``REFERENCE_RADIUS``; :meth:`for_radius` gives them for another one. The node
    declares ``enabled`` as ``escape`` and ``detour``, ``stall_time``, ``progress``,
    ``exit_gain``, ``lookahead``, ``unstick_time``, ``unknown_cost`` as ``escape_<field>``;
    the other fields are not node parameters.
    """

    enabled: bool = setting(True, 'local-minimum escape (docs/navigation.md)', name='escape')
    detour: bool = setting(True, 'also follow the map path when the straight line to the goal '
                           'is blocked in the sensed map')
    stall_time: float = setting(3.0, 'time without progress before escaping', 's',
                                low=0.1, high=600.0)
    progress: float = setting(0.25, 'goal-distance decrease that counts as progress', 'm',
                              low=0.01, high=10.0)
    near_goal: float = setting(0.6, 'goal distance within which no escape starts', 'm')
    exit_gain: float = setting(0.3, 'how much closer than at entry before leaving', 'm',
                               low=0.01, high=10.0)
    lookahead: float = setting(1.0, 'distance of the sub-goal along the escape path', 'm',
                               low=0.1, high=10.0)
    replan_period: float = setting(0.5, 'time between checks of the path', 's')
    inflation: float = setting(0.3, 'clearance of the straight line to the goal that needs no '
                               'escape', 'm')
    cell: float = setting(0.1, 'cell size of the path search', 'm')
    window: float = setting(4.0, 'margin of the search grid round robot and goal', 'm')
    max_escape_time: float = setting(60.0, 'longest single escape', 's')
    plan_reach: float = setting(50.0, 'farthest point the path is searched to', 'm')
    squeeze: float = setting(0.22, 'clearance at or below which a cell is closed', 'm')
    comfort: float = setting(0.6, 'clearance from which a cell costs no more than free', 'm')
    proximity_weight: float = setting(4.0, 'extra price per metre of a cell at squeeze', low=0.0)
    route_bias: float = setting(0.3, 'price reduction near the previous path, below 1',
                                low=0.0)
    route_width: float = setting(0.3, 'width round the previous path that route_bias favours',
                                 'm')
    commit_reach: float = setting(1.5, 'length of the path ahead checked before a new search',
                                  'm')
    exit_margin: float = setting(0.1, 'clearance beyond inflation the line needs to leave', 'm')
    unstick_time: float = setting(1.5, 'time standing still in the escape before heading for '
                                  'the sub-goal itself (0: never)', 's', low=0.0, high=600.0)
    unstick_radius: float = setting(0.05, 'distance within which the robot counts as standing '
                                    'still', 'm')
    unknown_cost: float = setting(2.0, 'price factor of the escape path through cells no cone '
                                  'has seen empty (1: priced as seen)', low=1.0, high=100.0)

    def __post_init__(self):
        """Refuse values outside their schema; also zero distances and times, and relations.

        The fields of ``_POSITIVE`` must be > 0, ``squeeze`` below ``comfort`` and
        ``route_bias`` below 1.
        """
        check_settings(self)
        check_fields(self, positive=_POSITIVE)
        if not self.squeeze < self.comfort:
            raise ValueError('EscapeParams: squeeze must be below comfort, got '
                             f'{self.squeeze!r} and {self.comfort!r}')
        if not self.route_bias < 1.0:
            raise ValueError('EscapeParams.route_bias must be in [0, 1), got '
                             f'{self.route_bias!r}')

    def for_radius(self, radius):
        """Return these parameters for a robot of ``radius`` (m).

        ``squeeze``, ``comfort`` and ``inflation`` move by ``radius - REFERENCE_RADIUS``, so
        what they keep beyond the robot's rim stays: a wider robot's path closes the gaps it
        cannot pass. Unchanged for the reference radius.
        """
        shift = float(radius) - REFERENCE_RADIUS
        if shift == 0.0:
            return self
        return replace(self, squeeze=self.squeeze + shift, comfort=self.comfort + shift,
                       inflation=self.inflation + shift)


def clearance_field(points, robot_xy, goal_xy, cell, window):
    """Return ``(clearance, x0, y0)``: each cell's distance (m) to the nearest map point.

    The grid covers robot and goal widened by ``window`` (m), cells of ``cell`` metres, origin
    ``(x0, y0)`` the centre of cell ``(0, 0)``; without points every clearance is ``inf``.
    """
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
        from scipy import ndimage   # here: a planner that never escapes never loads scipy
        clearance = ndimage.distance_transform_edt(~occupied) * cell
    else:
        clearance = np.full(shape, math.inf)
    return clearance, low[0], low[1]


def proximity_cost(clearance, squeeze, comfort, weight):
    """Return the price per metre of each cell: 1, plus up to ``weight`` near obstacles.

    ``1 + weight ((comfort - d) / (comfort - squeeze))^2`` for a clearance ``d`` below
    ``comfort``, 1 beyond: the path search takes a narrow gap (down to ``squeeze``) only when
    the way round through wider ones is longer by more than what the squeeze costs.
    """
    closeness = np.clip((comfort - clearance) / (comfort - squeeze), 0.0, 1.0)
    return 1.0 + weight * closeness ** 2


def unseen_cells(grid, seen):
    """Return the boolean mask of ``grid``'s cells whose centre no cone has seen empty."""
    rows, cols = grid.free.shape
    xs = grid.x0 + grid.cell * np.arange(cols)
    ys = grid.y0 + grid.cell * np.arange(rows)
    return seen.last_seen_grid(xs, ys) == -math.inf


def near_path(grid, path, width):
    """Return the boolean mask of ``grid``'s cells within ``width`` (m) of polyline ``path``."""
    mask = np.zeros(grid.free.shape, dtype=bool)
    for a, b in zip(path, path[1:]):
        j, i = grid.segment_cells(a, b)
        mask[j, i] = True
    if not mask.any():
        return mask
    from scipy import ndimage
    return ndimage.distance_transform_edt(~mask) * grid.cell <= width


def carrot_on(path, lookahead):
    """Return the point ``lookahead`` metres along polyline ``path`` (its end if shorter)."""
    travelled = 0.0
    for a, b in zip(path, path[1:]):
        step = math.hypot(b[0] - a[0], b[1] - a[1])
        if step > 0.0 and travelled + step >= lookahead:
            share = (lookahead - travelled) / step
            return (a[0] + share * (b[0] - a[0]), a[1] + share * (b[1] - a[1]))
        travelled += step
    return tuple(path[-1])


#: What an escape plans with, imported where used (a planner that never escapes never loads
#: them); the planner node imports them at start when its escape is on.
PLANNING_MODULES = ('scipy.ndimage', 'scipy.sparse', 'scipy.sparse.csgraph')


def load_planning_modules():
    """Import :data:`PLANNING_MODULES` now, so that the first escape does not wait for them."""
    for module in PLANNING_MODULES:
        importlib.import_module(module)


class Escape:
    """The state machine of the module docstring: ``target()`` gives the point to attract to."""

    def __init__(self, params=None):
        """Start in state ``apf`` with ``params`` (an :class:`EscapeParams`).

        ``searches`` counts the path searches run (:meth:`_search`, the costly part of a tick:
        a Dijkstra over the whole grid), over the object's life; ``reset`` keeps it.
        """
        self.params = params or EscapeParams()
        self.searches = 0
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
        self.stuck = False
        self._anchor = None

    def _watch_stuck(self, position, t):
        """Set ``stuck``: the robot has stayed within ``unstick_radius`` for ``unstick_time``."""
        p = self.params
        anchor = self._anchor
        if anchor is None or math.hypot(position[0] - anchor[0],
                                        position[1] - anchor[1]) > p.unstick_radius:
            self._anchor = (position[0], position[1], t)
            self.stuck = False
        elif p.unstick_time > 0.0 and t - anchor[2] >= p.unstick_time:
            self.stuck = True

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
        """Return True if the next ``commit_reach`` metres of the current path are free.

        The rest starts at the path's vertex nearest the robot. A free path is kept, so that
        the carrot does not jump between routes of nearly equal length as the map grows; a
        block farther along than ``commit_reach`` is left until the robot is near enough to
        see it well (a far return's place across its cone is a guess).
        """
        if not self.path:
            return False
        rest = self._rest_of_path(position)
        travelled = 0.0
        for a, b in zip(rest, rest[1:]):
            length = math.hypot(b[0] - a[0], b[1] - a[1])
            if travelled + length > self.params.commit_reach:
                scale = (self.params.commit_reach - travelled) / length
                b = (a[0] + scale * (b[0] - a[0]), a[1] + scale * (b[1] - a[1]))
                return grid.segment_free(a, b)
            if not grid.segment_free(a, b):
                return False
            travelled += length
        return True

    def _rest_of_path(self, position):
        """Return the robot's position followed by the path's vertices after the nearest one."""
        gaps = [math.hypot(v[0] - position[0], v[1] - position[1]) for v in self.path]
        return [tuple(position)] + [tuple(v) for v in self.path[int(np.argmin(gaps)) + 1:]]

    def _field(self, points, position, aim):
        """Return ``(clearance, passable)``: the clearance field and its grid of open cells.

        ``passable`` is free where the clearance exceeds ``squeeze``; a straight line keeps a
        distance ``x`` from every point when ``passable.segment_min(a, b, clearance) > x``.
        """
        p = self.params
        clearance, x0, y0 = clearance_field(points, position, aim, p.cell, p.window)
        return clearance, Grid(clearance > p.squeeze, x0, y0, p.cell)

    def _search(self, passable, clearance, position, aim, seen=None):
        """Return the cheapest smoothed path to ``aim`` through ``passable`` cells, or None.

        Cells are priced by :func:`proximity_cost`, times ``unknown_cost`` where no cone has
        seen them empty (``seen``, a :class:`~fuzzy_apf_nav.additions.free_space.FreeSpace`);
        cells within ``route_width`` of the previous path cost ``1 - route_bias`` times as
        much, so that a path blocked somewhere is repaired around the block instead of
        swapped for another route.
        """
        p = self.params
        self.searches += 1
        cost = proximity_cost(clearance, p.squeeze, p.comfort, p.proximity_weight)
        if seen is not None and p.unknown_cost > 1.0:
            cost[unseen_cells(passable, seen)] *= p.unknown_cost
        if self.path and p.route_bias > 0.0:
            cost[near_path(passable, self.path, p.route_width)] *= 1.0 - p.route_bias
        return smooth(passable, cheapest_path(passable, cost, position, aim), clearance)

    def _restart_record(self, rho, t):
        self.best, self.best_time = rho, t

    def target(self, position, goal_xy, points, t, seen=None):
        """Return the point the attraction pulls to this tick (the goal, or the carrot).

        ``points`` are the map points to plan through, ``seen`` the space the cones have seen
        empty (``FreeSpace``; None: every cell priced as seen).
        """
        p = self.params
        if not p.enabled:
            return goal_xy
        rho = math.hypot(goal_xy[0] - position[0], goal_xy[1] - position[1])
        if self.best_time is None or rho < self.best - p.progress:
            self._restart_record(rho, t)
        aim = self._aim(position, goal_xy, rho)
        field = None       # (clearance, passable grid), computed at most once per tick
        if self.state == 'apf':
            reason = None
            if rho > p.near_goal and t - self.best_time >= p.stall_time:
                reason = 'stall'
            elif p.detour and rho > p.near_goal and len(points) and (
                    self._checked_at is None
                    or t - self._checked_at >= p.replan_period - 1e-9):
                self._checked_at = t
                field = self._field(points, position, aim)
                clearance, passable = field
                if not passable.segment_min(position, aim, clearance) > p.inflation:
                    reason = 'detour'
            if reason is None:
                return goal_xy
            self.state = 'escape'
            self.entry_rho, self.entry_time, self.entry_reason = rho, t, reason
            self._planned_at = None
        if self._planned_at is None or t - self._planned_at >= p.replan_period - 1e-9:
            clearance, passable = field or self._field(points, position, aim)
            if not self._path_still_free(passable, position):
                path = self._search(passable, clearance, position, aim, seen)
                if path is not None or self.path is None:
                    self.path = path
            self._planned_at = t
            gained = self.entry_reason == 'detour' or rho <= self.entry_rho - p.exit_gain
            roomy = p.inflation + p.exit_margin
            if gained and passable.segment_min(position, aim, clearance) > roomy:
                self.reset()
                self._restart_record(rho, t)
                return goal_xy
        if t - self.entry_time > p.max_escape_time:
            self.reset()
            self._restart_record(rho, t)
            return goal_xy
        self._watch_stuck(position, t)
        if self.path is None:
            self.carrot = tuple(goal_xy)
        else:
            path = self._rest_of_path(position)
            self.carrot = carrot_on(path, p.lookahead) if len(path) > 1 else tuple(goal_xy)
        return self.carrot
