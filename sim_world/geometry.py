"""Exact planar geometry of the simulator's obstacles: distances, closest points, ray casts.

Three shapes exist: a circle (``center``, ``radius``), a simple polygon (``points``, convex or
not, either orientation) and a segment or wall (``start``, ``end``, ``thickness``: every point
within ``thickness / 2`` of the segment, a capsule with rounded ends; a thin line when the
thickness is 0). The functions accept any object with those attributes (the ``sim_world.world``
dataclasses), so this module imports nothing from the rest of the package.

Conventions:
- signed distance to the boundary: positive outside, zero on the boundary, negative inside;
- a ray is ``origin + t * direction`` with ``t >= 0`` and ``direction`` of unit length, so ``t``
  is a distance in metres; a ray that misses gives ``inf``; a ray that starts inside or on a shape
  gives ``0.0`` (the emitter is already in the obstacle).
"""

import math

import numpy as np


def _cross(a, b):
    """Return the z component of the 2-D cross product ``a x b`` (broadcast on the last axis)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def is_circle(obstacle):
    """Tell whether ``obstacle`` is a circle (has a ``radius``)."""
    return hasattr(obstacle, 'radius')


def is_segment(obstacle):
    """Tell whether ``obstacle`` is a segment or wall (has a ``thickness``)."""
    return hasattr(obstacle, 'thickness')


def polygon_signed_area(points):
    """Return the shoelace area of a polygon: positive when counter-clockwise."""
    vertices = np.asarray(points, dtype=float)
    following = np.roll(vertices, -1, axis=0)
    return 0.5 * float(np.sum(_cross(vertices, following)))


def _polygon_edges(points):
    """Yield the edges ``(x0, y0, x1, y1)`` of a closed polygon (last vertex back to first)."""
    previous = points[-1]
    for current in points:
        yield float(previous[0]), float(previous[1]), float(current[0]), float(current[1])
        previous = current


def point_in_polygon(point, points):
    """Tell whether ``point`` lies inside the polygon (even-odd crossing rule).

    A horizontal ray from the point to ``+x`` crosses the boundary an odd number of times
    exactly when the point is inside; each edge counts when it straddles the ray's height
    (half-open rule, so a vertex on the ray is counted once). A point on the boundary may go
    either way; its distance to the boundary is zero, so signed distances do not care.
    """
    px, py = float(point[0]), float(point[1])
    inside = False
    for x0, y0, x1, y1 in _polygon_edges(points):
        if (y0 > py) != (y1 > py) and px < x0 + (py - y0) * (x1 - x0) / (y1 - y0):
            inside = not inside
    return inside


def _segments_touch(a, b, c, d):
    """Tell whether the closed segments ``a b`` and ``c d`` share a point (orientation test)."""
    def orient(p, q, r):
        value = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
        return (value > 0.0) - (value < 0.0)

    def within(p, q, r):
        return (min(p[0], q[0]) <= r[0] <= max(p[0], q[0])
                and min(p[1], q[1]) <= r[1] <= max(p[1], q[1]))

    o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
    if o1 != o2 and o3 != o4 and 0 not in (o1, o2, o3, o4):
        return True
    return ((o1 == 0 and within(a, b, c)) or (o2 == 0 and within(a, b, d))
            or (o3 == 0 and within(c, d, a)) or (o4 == 0 and within(c, d, b)))


def polygon_self_intersection(points):
    """Return ``(i, j)``, two edges of the polygon that touch or cross, or ``None`` if simple.

    Edge ``i`` runs from vertex ``i`` to vertex ``i + 1``. Neighbouring edges may only share
    their common vertex (they must not fold back onto each other); any other pair must not
    meet at all. A repeated vertex makes a zero-length edge, which counts as touching.
    """
    n = len(points)
    edges = [(points[i], points[(i + 1) % n]) for i in range(n)]
    for i, (a, b) in enumerate(edges):
        if a == b:
            return (i, (i + 1) % n)
    for i in range(n):
        for j in range(i + 1, n):
            a, b = edges[i]
            c, d = edges[j]
            if j == i + 1 or (i == 0 and j == n - 1):
                # neighbours share one vertex: they overlap only if the other end lies on the
                # neighbour (folding back along the same line)
                shared = b if j == i + 1 else a
                other_i = a if shared == b else b
                other_j = d if shared == c else c
                if _segments_touch(a, b, other_j, other_j) or \
                        _segments_touch(c, d, other_i, other_i):
                    return (i, j)
                continue
            if _segments_touch(a, b, c, d):
                return (i, j)
    return None


def closest_point_on_segment(point, start, end):
    """Return the point of the segment ``start -> end`` nearest to ``point``.

    It is ``start + s (end - start)`` with
    ``s = clip(((p - start) . (end - start)) / |end - start|^2, 0, 1)``.
    """
    px, py = float(point[0]), float(point[1])
    x0, y0 = float(start[0]), float(start[1])
    ex, ey = float(end[0]) - x0, float(end[1]) - y0
    length_sq = ex * ex + ey * ey
    s = 0.0 if length_sq == 0.0 else min(max(((px - x0) * ex + (py - y0) * ey) / length_sq,
                                             0.0), 1.0)
    return (x0 + s * ex, y0 + s * ey)


def closest_point_circle(point, center, radius):
    """Return the point of the circle's boundary nearest to ``point``.

    It is ``center + radius * (p - center) / |p - center|``; at the centre every boundary
    point is equally near and ``center + (radius, 0)`` is returned.
    """
    dx, dy = float(point[0]) - center[0], float(point[1]) - center[1]
    norm = math.hypot(dx, dy)
    if norm == 0.0:
        return (center[0] + radius, float(center[1]))
    return (center[0] + radius * dx / norm, center[1] + radius * dy / norm)


def closest_point_polygon(point, points):
    """Return the point of the polygon's boundary nearest to ``point`` (nearest over edges)."""
    best, best_sq = None, math.inf
    for x0, y0, x1, y1 in _polygon_edges(points):
        cx, cy = closest_point_on_segment(point, (x0, y0), (x1, y1))
        gap_sq = (cx - point[0]) ** 2 + (cy - point[1]) ** 2
        if gap_sq < best_sq:
            best, best_sq = (cx, cy), gap_sq
    return best


def closest_point_capsule(point, start, end, half_width):
    """Return the point of a capsule's boundary nearest to ``point``.

    It is the segment's nearest point ``q`` moved by ``half_width`` toward ``point``; a point on
    the segment itself (``p = q``) is moved along the segment's left normal.
    """
    qx, qy = closest_point_on_segment(point, start, end)
    dx, dy = float(point[0]) - qx, float(point[1]) - qy
    norm = math.hypot(dx, dy)
    if norm == 0.0:
        ex, ey = float(end[0]) - float(start[0]), float(end[1]) - float(start[1])
        length = math.hypot(ex, ey)
        dx, dy, norm = (-ey, ex, length) if length > 0.0 else (1.0, 0.0, 1.0)
    return (qx + half_width * dx / norm, qy + half_width * dy / norm)


def bounding_circle(obstacle):
    """Return ``(x, y, radius)`` of a circle holding the whole shape (for quick lower bounds).

    A circle bounds itself; a segment is bounded by the circle about its midpoint through its
    ends, widened by half its thickness; a polygon by the circle about its vertex mean through
    its farthest vertex. ``|p - c| - radius`` never exceeds the distance from ``p`` to the shape.
    """
    if is_circle(obstacle):
        return (obstacle.center[0], obstacle.center[1], obstacle.radius)
    if is_segment(obstacle):
        (x0, y0), (x1, y1) = obstacle.start, obstacle.end
        return (0.5 * (x0 + x1), 0.5 * (y0 + y1),
                0.5 * math.hypot(x1 - x0, y1 - y0) + 0.5 * obstacle.thickness)
    xs = [point[0] for point in obstacle.points]
    ys = [point[1] for point in obstacle.points]
    cx, cy = sum(xs) / len(xs), sum(ys) / len(ys)
    return (cx, cy, max(math.hypot(x - cx, y - cy) for x, y in zip(xs, ys)))


def closest_point(point, obstacle):
    """Return the point of the obstacle's boundary nearest to ``point``."""
    if is_circle(obstacle):
        return closest_point_circle(point, obstacle.center, obstacle.radius)
    if is_segment(obstacle):
        return closest_point_capsule(point, obstacle.start, obstacle.end,
                                     0.5 * obstacle.thickness)
    return closest_point_polygon(point, obstacle.points)


def circle_signed_distance(point, center, radius):
    """Return ``|p - center| - radius``: the signed distance to a circle's boundary."""
    return math.hypot(point[0] - center[0], point[1] - center[1]) - radius


def capsule_signed_distance(point, start, end, half_width):
    """Return the distance from ``point`` to the segment minus ``half_width`` (a capsule)."""
    qx, qy = closest_point_on_segment(point, start, end)
    return math.hypot(point[0] - qx, point[1] - qy) - half_width


def polygon_signed_distance(point, points):
    """Return the signed distance from ``point`` to a polygon's boundary.

    The magnitude is the distance to the nearest edge; the sign is negative inside.
    """
    nearest = closest_point_polygon(point, points)
    distance = math.hypot(nearest[0] - point[0], nearest[1] - point[1])
    return -distance if point_in_polygon(point, points) else distance


def signed_distance(point, obstacle):
    """Return the signed distance from ``point`` to the obstacle's boundary (negative inside)."""
    if is_circle(obstacle):
        return circle_signed_distance(point, obstacle.center, obstacle.radius)
    if is_segment(obstacle):
        return capsule_signed_distance(point, obstacle.start, obstacle.end,
                                       0.5 * obstacle.thickness)
    return polygon_signed_distance(point, obstacle.points)


def ray_distances_circle(origin, directions, center, radius):
    """Return, for each unit ``directions[i]``, the distance along the ray to the circle.

    With ``m = origin - center``, ``|m + t d|^2 = r^2`` gives ``t^2 + 2 b t + c = 0`` with
    ``b = m . d`` and ``c = |m|^2 - r^2``; the entry is the smaller root ``-b - sqrt(b^2 - c)``,
    kept when it is ``>= 0`` (a negative discriminant is a miss). An origin inside or on the
    circle (``c <= 0``) gives 0.
    """
    m = np.asarray(origin, dtype=float) - np.asarray(center, dtype=float)
    d = np.atleast_2d(np.asarray(directions, dtype=float))
    c = float(m @ m) - radius * radius
    if c <= 0.0:
        return np.zeros(len(d))
    b = d @ m
    discriminant = b * b - c
    with np.errstate(invalid='ignore'):
        t_near = -b - np.sqrt(discriminant)
    hit = (discriminant >= 0.0) & (t_near >= 0.0)
    return np.where(hit, t_near, np.inf)


def _ray_distances_segments(origin, directions, starts, ends):
    """Return, per ray, the nearest ``t >= 0`` where it crosses any of the given segments.

    The same ``t = (w x e) / (d x e)``, ``s = (w x d) / (d x e)`` as for polygon edges; segments
    parallel to a ray are skipped.
    """
    o = np.asarray(origin, dtype=float)
    d = np.atleast_2d(np.asarray(directions, dtype=float))
    start = np.atleast_2d(np.asarray(starts, dtype=float))
    edge = np.atleast_2d(np.asarray(ends, dtype=float)) - start
    w = start - o
    denominator = _cross(d[:, None, :], edge[None, :, :])
    parallel = np.abs(denominator) < 1e-15
    safe = np.where(parallel, 1.0, denominator)
    t = _cross(w, edge)[None, :] / safe
    s = _cross(w[None, :, :], d[:, None, :]) / safe
    valid = ~parallel & (t >= 0.0) & (s >= 0.0) & (s <= 1.0)
    return np.min(np.where(valid, t, np.inf), axis=1)


def ray_distances_polygon(origin, directions, points):
    """Return, for each unit ``directions[i]``, the distance along the ray to the polygon.

    Every edge ``a + s e`` (``s`` in [0, 1]) is intersected with every ray ``o + t d``:
    ``t d - s e = a - o = w`` gives ``t = (w x e) / (d x e)`` and ``s = (w x d) / (d x e)``.
    The nearest ``t >= 0`` over the edges is kept; edges parallel to a ray are skipped (their
    end points are reached through the neighbouring edges). Works for non-convex polygons. An
    origin inside or on the polygon gives 0.
    """
    d = np.atleast_2d(np.asarray(directions, dtype=float))
    start = np.asarray(points, dtype=float)
    if polygon_signed_distance(origin, start) <= 0.0:
        return np.zeros(len(d))
    return _ray_distances_segments(origin, d, start, np.roll(start, -1, axis=0))


def ray_distances_capsule(origin, directions, start, end, half_width):
    """Return, for each unit ``directions[i]``, the distance along the ray to a capsule.

    The capsule's boundary is two discs of radius ``half_width`` at the ends and the two sides,
    the segment moved by ``+-half_width`` along its normal; the nearest hit of those four is
    the entry point. An origin inside or on the capsule gives 0. A zero thickness is the
    segment itself (both sides coincide, the end discs are points).
    """
    d = np.atleast_2d(np.asarray(directions, dtype=float))
    if capsule_signed_distance(origin, start, end, half_width) <= 0.0:
        return np.zeros(len(d))
    a = np.asarray(start, dtype=float)
    b = np.asarray(end, dtype=float)
    edge = b - a
    length = math.hypot(edge[0], edge[1])
    nearest = np.minimum(ray_distances_circle(origin, d, a, half_width),
                         ray_distances_circle(origin, d, b, half_width))
    if length > 0.0:
        offset = half_width * np.array([-edge[1], edge[0]]) / length
        sides = _ray_distances_segments(origin, d, [a + offset, a - offset],
                                        [b + offset, b - offset])
        nearest = np.minimum(nearest, sides)
    return nearest


def ray_distances(origin, directions, obstacle):
    """Return the distance along each unit ray in ``directions`` (shape (n, 2)) to ``obstacle``."""
    if is_circle(obstacle):
        return ray_distances_circle(origin, directions, obstacle.center, obstacle.radius)
    if is_segment(obstacle):
        return ray_distances_capsule(origin, directions, obstacle.start, obstacle.end,
                                     0.5 * obstacle.thickness)
    return ray_distances_polygon(origin, directions, obstacle.points)


def ray_distance(origin, direction, obstacle):
    """Return the distance along one unit ray to ``obstacle`` (``inf`` when it misses)."""
    return float(ray_distances(origin, np.asarray(direction, dtype=float)[None, :], obstacle)[0])


# ---------------------------------------------------------------- many points at once

def _segment_distances(points, start, end):
    """Return the distance from each of ``points`` (n, 2) to the segment ``start -> end``."""
    a = np.asarray(start, dtype=float)
    e = np.asarray(end, dtype=float) - a
    w = points - a
    length_sq = float(e @ e)
    s = np.zeros(len(points)) if length_sq == 0.0 else np.clip(w @ e / length_sq, 0.0, 1.0)
    return np.hypot(w[:, 0] - s * e[0], w[:, 1] - s * e[1])


def signed_distances(points, obstacle):
    """Return the signed distance of each of ``points`` (n, 2) to ``obstacle`` (vectorised).

    The same values as :func:`signed_distance` point by point (inside test: even-odd rule).
    """
    p = np.atleast_2d(np.asarray(points, dtype=float))
    if is_circle(obstacle):
        c = obstacle.center
        return np.hypot(p[:, 0] - c[0], p[:, 1] - c[1]) - obstacle.radius
    if is_segment(obstacle):
        return _segment_distances(p, obstacle.start, obstacle.end) - 0.5 * obstacle.thickness
    vertices = [tuple(map(float, v)) for v in obstacle.points]
    distance = np.full(len(p), np.inf)
    inside = np.zeros(len(p), dtype=bool)
    for x0, y0, x1, y1 in _polygon_edges(vertices):
        distance = np.minimum(distance, _segment_distances(p, (x0, y0), (x1, y1)))
        straddles = (y0 > p[:, 1]) != (y1 > p[:, 1])
        if y1 != y0:
            crossing = x0 + (p[:, 1] - y0) * (x1 - x0) / (y1 - y0)
            inside ^= straddles & (p[:, 0] < crossing)
    return np.where(inside, -distance, distance)
