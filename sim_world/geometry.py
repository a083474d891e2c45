"""Exact planar geometry of the simulator's obstacles: distances, closest points, ray casts.

Two shapes exist: a circle (``center``, ``radius``) and a simple polygon (``points``, convex or
not, either orientation). The functions accept any object with those attributes (the
``sim_world.world`` dataclasses), so this module imports nothing from the rest of the package.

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
    """Tell whether ``obstacle`` is a circle (has a ``radius``) rather than a polygon."""
    return hasattr(obstacle, 'radius')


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


def bounding_circle(obstacle):
    """Return ``(x, y, radius)`` of a circle holding the whole shape (for quick lower bounds).

    A circle bounds itself; a polygon is bounded by the circle about its vertex mean through
    its farthest vertex. ``|p - c| - radius`` never exceeds the distance from ``p`` to the shape.
    """
    if is_circle(obstacle):
        return (obstacle.center[0], obstacle.center[1], obstacle.radius)
    xs = [point[0] for point in obstacle.points]
    ys = [point[1] for point in obstacle.points]
    cx, cy = sum(xs) / len(xs), sum(ys) / len(ys)
    return (cx, cy, max(math.hypot(x - cx, y - cy) for x, y in zip(xs, ys)))


def closest_point(point, obstacle):
    """Return the point of the obstacle's boundary nearest to ``point``."""
    if is_circle(obstacle):
        return closest_point_circle(point, obstacle.center, obstacle.radius)
    return closest_point_polygon(point, obstacle.points)


def circle_signed_distance(point, center, radius):
    """Return ``|p - center| - radius``: the signed distance to a circle's boundary."""
    return math.hypot(point[0] - center[0], point[1] - center[1]) - radius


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


def ray_distances_polygon(origin, directions, points):
    """Return, for each unit ``directions[i]``, the distance along the ray to the polygon.

    Every edge ``a + s e`` (``s`` in [0, 1]) is intersected with every ray ``o + t d``:
    ``t d - s e = a - o = w`` gives ``t = (w x e) / (d x e)`` and ``s = (w x d) / (d x e)``.
    The nearest ``t >= 0`` over the edges is kept; edges parallel to a ray are skipped (their
    end points are reached through the neighbouring edges). Works for non-convex polygons. An
    origin inside or on the polygon gives 0.
    """
    o = np.asarray(origin, dtype=float)
    d = np.atleast_2d(np.asarray(directions, dtype=float))
    start = np.asarray(points, dtype=float)
    if polygon_signed_distance(o, start) <= 0.0:
        return np.zeros(len(d))
    edge = np.roll(start, -1, axis=0) - start
    w = start - o
    denominator = _cross(d[:, None, :], edge[None, :, :])
    parallel = np.abs(denominator) < 1e-15
    safe = np.where(parallel, 1.0, denominator)
    t = _cross(w, edge)[None, :] / safe
    s = _cross(w[None, :, :], d[:, None, :]) / safe
    valid = ~parallel & (t >= 0.0) & (s >= 0.0) & (s <= 1.0)
    return np.min(np.where(valid, t, np.inf), axis=1)


def ray_distances(origin, directions, obstacle):
    """Return the distance along each unit ray in ``directions`` (shape (n, 2)) to ``obstacle``."""
    if is_circle(obstacle):
        return ray_distances_circle(origin, directions, obstacle.center, obstacle.radius)
    return ray_distances_polygon(origin, directions, obstacle.points)


def ray_distance(origin, direction, obstacle):
    """Return the distance along one unit ray to ``obstacle`` (``inf`` when it misses)."""
    return float(ray_distances(origin, np.asarray(direction, dtype=float)[None, :], obstacle)[0])
