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
from functools import lru_cache
import math

import numpy as np

_SQRT2 = math.sqrt(2.0)
_MOVES = ((1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0),
          (1, 1, _SQRT2), (1, -1, _SQRT2), (-1, 1, _SQRT2), (-1, -1, _SQRT2))
#: The 8 moves ``(dj, di)`` in the order of the neighbour's cell number ``j cols + i``.
_NEIGHBOURS = tuple((dj, di) for dj in (-1, 0, 1) for di in (-1, 0, 1) if dj or di)


@lru_cache(maxsize=512)
def _unit_samples(count):
    """Return ``np.linspace(0, 1, count)``, read-only (the samples of every segment)."""
    samples = np.linspace(0.0, 1.0, count)
    samples.flags.writeable = False
    return samples


class Grid:
    """A boolean free-space grid ``free[j, i]`` with cell centres ``(x0 + i c, y0 + j c)``."""

    def __init__(self, free, x0, y0, cell):
        """Wrap ``free`` (2-D bool array, rows are y) with its origin and cell size (m)."""
        self.free = np.asarray(free, dtype=bool)
        self.x0, self.y0, self.cell = float(x0), float(y0), float(cell)

    def index(self, x, y):
        """Return the ``(j, i)`` of the cell nearest ``(x, y)``, clipped to the grid."""
        rows, cols = self.free.shape
        return (min(max(round((y - self.y0) / self.cell), 0), rows - 1),
                min(max(round((x - self.x0) / self.cell), 0), cols - 1))

    def centre(self, j, i):
        """Return the ``(x, y)`` centre of cell ``(j, i)``."""
        return (self.x0 + i * self.cell, self.y0 + j * self.cell)

    def segment_cells(self, a, b):
        """Return the cell indices ``(j, i)`` of samples a quarter cell apart along a -> b."""
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        t = _unit_samples(max(2, int(math.ceil(length / (0.25 * self.cell))) + 1))
        return self.cells_of(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))

    def cells_of(self, xs, ys):
        """Return the ``(j, i)`` arrays of the cells nearest points ``(xs, ys)``, clipped."""
        rows, cols = self.free.shape
        j = np.round((ys - self.y0) / self.cell).astype(int)
        i = np.round((xs - self.x0) / self.cell).astype(int)
        return (np.minimum(np.maximum(j, 0), rows - 1), np.minimum(np.maximum(i, 0), cols - 1))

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


def grid_graph(free, cost):
    """Return the 8-connected graph of the ``free`` cells as a CSR matrix of move prices.

    Cell ``(j, i)`` is node ``j cols + i``; a move to a free neighbour (a diagonal one only when
    both cells beside the diagonal are free: no corner cutting) costs its length (1 or
    sqrt 2 cells) times the mean of the two cells' ``cost``, computed as
    ``step * 0.5 * (cost_a + cost_b)``. Each row lists its moves by the neighbour's number,
    the canonical (sorted) CSR order, so Dijkstra scans the moves in a fixed order.
    """
    from scipy.sparse import csr_matrix   # here: loaded by the first escape, not at start
    rows, cols = free.shape
    open_ = np.zeros((rows + 2, cols + 2), dtype=bool)      # free, with a closed border
    open_[1:-1, 1:-1] = free
    price = np.zeros((rows + 2, cols + 2))
    price[1:-1, 1:-1] = cost
    moves = np.empty((8, rows, cols), dtype=bool)
    weights = np.empty((8, rows, cols))
    for k, (dj, di) in enumerate(_NEIGHBOURS):
        there = (slice(1 + dj, 1 + dj + rows), slice(1 + di, 1 + di + cols))
        np.logical_and(free, open_[there], out=moves[k])
        if dj and di:
            moves[k] &= open_[there[0], 1:1 + cols] & open_[1:1 + rows, there[1]]
        step = _SQRT2 if dj and di else 1.0
        np.multiply(step * 0.5, cost + price[there], out=weights[k])
    chosen = moves.transpose(1, 2, 0).ravel()
    offsets = np.array([dj * cols + di for dj, di in _NEIGHBOURS])
    indices = (np.arange(rows * cols)[:, None] + offsets).ravel()[chosen]
    indptr = np.zeros(rows * cols + 1, dtype=np.int64)
    np.cumsum(moves.sum(axis=0).ravel(), out=indptr[1:])
    return csr_matrix((weights.transpose(1, 2, 0).ravel()[chosen], indices, indptr),
                      shape=(rows * cols, rows * cols))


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
    from scipy.sparse.csgraph import dijkstra   # here: loaded by the first escape
    graph = grid_graph(free, np.asarray(cost, dtype=float))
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
    along = None if clearance is None else np.array([clearance[grid.index(*v)] for v in path])
    out = [path[0]]
    k = 0
    while k < len(path) - 1:
        far, block = k + 1, 4
        while far + 1 < len(path):
            ends = range(far + 1, min(len(path), far + 1 + block))
            blocked = np.flatnonzero(~_in_sight(grid, path, k, ends, clearance, along))
            if len(blocked):
                far += int(blocked[0])
                break
            far, block = ends[-1], 2 * block
        out.append(path[far])
        k = far
    return out


def _in_sight(grid, path, k, ends, clearance, along):
    """Return, per vertex index of ``ends``, whether ``smooth`` may cut from ``path[k]`` to it.

    The segment's samples (``Grid.segment_cells``) are all free and, with ``clearance``, their
    least clearance is at least the least ``along`` the stretch ``k..end`` (less 1e-9). All the
    segments are sampled in one array operation.
    """
    a = path[k]
    counts, dx, dy = [], [], []
    for end in ends:
        b = path[end]
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        counts.append(max(2, int(math.ceil(length / (0.25 * grid.cell))) + 1))
        dx.append(b[0] - a[0])
        dy.append(b[1] - a[1])
    t = np.concatenate([_unit_samples(count) for count in counts])
    j, i = grid.cells_of(a[0] + t * np.repeat(dx, counts), a[1] + t * np.repeat(dy, counts))
    starts = np.cumsum([0] + counts[:-1])
    sight = np.logical_and.reduceat(grid.free[j, i], starts)
    if clearance is None:
        return sight
    least = np.minimum.accumulate(along[k:])[np.asarray(ends) - k]
    return sight & (np.minimum.reduceat(clearance[j, i], starts) >= least - 1e-9)


def path_length(path):
    """Return the length of a polyline (m)."""
    return float(sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(path, path[1:])))
