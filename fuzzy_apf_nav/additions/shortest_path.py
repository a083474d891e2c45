"""Shortest collision-free paths for a disc robot: grid A* with any-angle smoothing.

Two users:

- the benchmark reference (``evaluation/world_paths.py``): the shortest path on a world's true
  (static, time 0) obstacles, against which a run's path length is compared.
- the escape behaviour (``additions/escape.py``), on the planner's sensed obstacle map: there the
  path is the *cheapest* one (:func:`cheapest_path`, cells priced by their clearance) and the
  string pulling keeps the clearance of the stretch it replaces (``smooth(..., clearance)``).

Method: an occupancy grid ``free[j, i]`` (cell centre farther than the robot radius plus a
margin from every obstacle), A* over the 8-connected grid (octile costs, octile heuristic), then
string pulling: from each kept vertex on to the last later vertex in straight-line sight through
free cells (sampled at a quarter cell), the sight line extended vertex by vertex. The smoothed
path is never longer than the grid path and, on a fine grid, is within a few per cent of the
true shortest path (the visibility graph of the inflated obstacles); it errs long, never
short, so a ratio against it is conservative up to the grid's resolution.
"""

import heapq
import math

import numpy as np

_SQRT2 = math.sqrt(2.0)
_MOVES = ((1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0),
          (1, 1, _SQRT2), (1, -1, _SQRT2), (-1, 1, _SQRT2), (-1, -1, _SQRT2))


class Grid:
    """A boolean free-space grid ``free[j, i]`` with cell centres ``(x0 + i c, y0 + j c)``."""

    def __init__(self, free, x0, y0, cell):
        """Wrap ``free`` (2-D bool array, rows are y) with its origin and cell size (m)."""
        self.free = np.asarray(free, dtype=bool)
        self.x0, self.y0, self.cell = float(x0), float(y0), float(cell)

    def index(self, x, y):
        """Return the ``(j, i)`` of the cell nearest ``(x, y)``, clipped to the grid."""
        rows, cols = self.free.shape
        return (int(np.clip(round((y - self.y0) / self.cell), 0, rows - 1)),
                int(np.clip(round((x - self.x0) / self.cell), 0, cols - 1)))

    def centre(self, j, i):
        """Return the ``(x, y)`` centre of cell ``(j, i)``."""
        return (self.x0 + i * self.cell, self.y0 + j * self.cell)

    def segment_cells(self, a, b):
        """Return the cell indices ``(j, i)`` of samples a quarter cell apart along a -> b."""
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        samples = max(2, int(math.ceil(length / (0.25 * self.cell))) + 1)
        t = np.linspace(0.0, 1.0, samples)
        xs = a[0] + t * (b[0] - a[0])
        ys = a[1] + t * (b[1] - a[1])
        rows, cols = self.free.shape
        return (np.clip(np.round((ys - self.y0) / self.cell).astype(int), 0, rows - 1),
                np.clip(np.round((xs - self.x0) / self.cell).astype(int), 0, cols - 1))

    def segment_free(self, a, b):
        """Return True if the straight segment ``a`` -> ``b`` (points) crosses only free cells."""
        j, i = self.segment_cells(a, b)
        return bool(np.all(self.free[j, i]))

    def segment_min(self, a, b, values):
        """Return the least of ``values`` (an array of the grid's shape) along segment a -> b."""
        j, i = self.segment_cells(a, b)
        return float(np.min(values[j, i]))


def astar(grid, start_xy, goal_xy):
    """Return the cell-centre path (list of (x, y)) from start to goal, or None.

    The start and goal cells count as free (the robot may stand closer than the margin there).
    """
    free = grid.free.copy()
    start, goal = grid.index(*start_xy), grid.index(*goal_xy)
    free[start] = free[goal] = True
    rows, cols = free.shape
    gj, gi = goal

    def heuristic(j, i):
        dj, di = abs(j - gj), abs(i - gi)
        return (_SQRT2 - 1.0) * min(dj, di) + max(dj, di)

    cost = {start: 0.0}
    previous = {start: None}
    heap = [(heuristic(*start), 0.0, start)]
    closed = set()
    while heap:
        _, g, here = heapq.heappop(heap)
        if here in closed:
            continue
        if here == goal:
            path = []
            while here is not None:
                path.append(grid.centre(*here))
                here = previous[here]
            return path[::-1]
        closed.add(here)
        j, i = here
        for dj, di, step in _MOVES:
            nj, ni = j + dj, i + di
            if not (0 <= nj < rows and 0 <= ni < cols) or not free[nj, ni]:
                continue
            if dj and di and not (free[j, ni] and free[nj, i]):
                continue   # no corner cutting
            ng = g + step
            if ng < cost.get((nj, ni), math.inf):
                cost[(nj, ni)] = ng
                previous[(nj, ni)] = here
                heapq.heappush(heap, (ng + heuristic(nj, ni), ng, (nj, ni)))
    return None


def cheapest_path(grid, cost, start_xy, goal_xy):
    """Return the cell-centre path of least summed ``cost`` from start to goal, or None.

    ``cost[j, i] >= 1`` is the price of one metre through cell ``(j, i)``; a move between two
    cells costs its length times the mean of their prices (8-connected, no corner cutting, only
    through ``grid.free`` cells; the start and goal cells count as free). With every price 1
    this is :func:`astar`'s shortest path. Dijkstra over the grid graph (scipy, in C), so the
    cost of a call is a few milliseconds for a grid of some 10^4 cells.
    """
    free = grid.free.copy()
    start, goal = grid.index(*start_xy), grid.index(*goal_xy)
    free[start] = free[goal] = True
    rows, cols = free.shape
    number = np.arange(rows * cols).reshape(rows, cols)
    cost = np.asarray(cost, dtype=float)
    sources, targets, weights = [], [], []
    for dj, di, step in _MOVES:
        a = (slice(max(0, -dj), rows - max(0, dj)), slice(max(0, -di), cols - max(0, di)))
        b = (slice(max(0, dj), rows + min(0, dj)), slice(max(0, di), cols + min(0, di)))
        both = free[a] & free[b]
        if dj and di:   # no corner cutting: both cells beside the diagonal free too
            side_j = (b[0], a[1])
            side_i = (a[0], b[1])
            both &= free[side_j] & free[side_i]
        sources.append(number[a][both])
        targets.append(number[b][both])
        weights.append(step * 0.5 * (cost[a][both] + cost[b][both]))
    from scipy.sparse import coo_matrix   # here: loaded by the first escape, not at start
    from scipy.sparse.csgraph import dijkstra
    graph = coo_matrix((np.concatenate(weights),
                        (np.concatenate(sources), np.concatenate(targets))),
                       shape=(rows * cols, rows * cols)).tocsr()
    goal_number = int(number[goal])
    _, previous = dijkstra(graph, indices=int(number[start]), return_predecessors=True)
    if goal_number != number[start] and previous[goal_number] < 0:
        return None
    path, here = [], goal_number
    while here >= 0:
        path.append(grid.centre(*divmod(int(here), cols)))
        here = previous[here]
    return path[::-1]


def smooth(grid, path, clearance=None):
    """Return ``path`` string-pulled: from each kept vertex, on to the last one in free sight.

    Greedy forward (the sight line is extended vertex by vertex until it is blocked), so the
    cost is linear in the path's length times the sight checks. With ``clearance`` (an array
    of the grid's shape, e.g. the distance to the nearest obstacle), a shortcut must also keep
    at least the least clearance of the stretch of ``path`` it replaces: the pulled string
    does not cut closer to obstacles than the path it came from (a path that kept to the wide
    middle of a gap stays there).
    """
    if path is None or len(path) < 3:
        return path
    if clearance is not None:
        along = [clearance[grid.index(*v)] for v in path]

    def in_sight(k, far):
        j, i = grid.segment_cells(path[k], path[far])
        if not np.all(grid.free[j, i]):
            return False
        return clearance is None or np.min(clearance[j, i]) >= min(along[k:far + 1]) - 1e-9

    out = [path[0]]
    k = 0
    while k < len(path) - 1:
        far = k + 1
        while far + 1 < len(path) and in_sight(k, far + 1):
            far += 1
        out.append(path[far])
        k = far
    return out


def path_length(path):
    """Return the length of a polyline (m)."""
    return float(sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(path, path[1:])))
