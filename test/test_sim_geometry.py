"""Geometry of the simulator: signed distances, closest points, ray casts against hand values."""

import math

import numpy as np
import pytest

from sim_world import geometry
from sim_world.world import Circle, Polygon

SQUARE = Polygon(points=((0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)))
SQUARE_CLOCKWISE = Polygon(points=tuple(reversed(SQUARE.points)))
# A U open at the top: the notch is the strip 1 < x < 2, 1 < y < 3.
U_SHAPE = Polygon(points=((0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)))
UNIT_CIRCLE = Circle(center=(0.0, 0.0), radius=1.0)


def test_polygon_area_sign_follows_orientation():
    """Shoelace area: +4 counter-clockwise, -4 clockwise, 7 for the U."""
    assert geometry.polygon_signed_area(SQUARE.points) == pytest.approx(4.0)
    assert geometry.polygon_signed_area(SQUARE_CLOCKWISE.points) == pytest.approx(-4.0)
    assert geometry.polygon_signed_area(U_SHAPE.points) == pytest.approx(9.0 - 2.0)


@pytest.mark.parametrize('point, expected', [
    ((3.0, 4.0), 4.0), ((0.5, 0.0), -0.5), ((0.0, 0.0), -1.0), ((0.0, -1.0), 0.0)])
def test_circle_signed_distance(point, expected):
    """Distance to the centre minus the radius."""
    assert geometry.signed_distance(point, UNIT_CIRCLE) == pytest.approx(expected)


@pytest.mark.parametrize('polygon', [SQUARE, SQUARE_CLOCKWISE])
@pytest.mark.parametrize('point, expected', [
    ((3.0, 1.0), 1.0), ((1.0, 1.0), -1.0), ((3.0, 3.0), math.sqrt(2.0)),
    ((1.0, 0.5), -0.5), ((-0.3, 1.9), 0.3), ((1.0, -2.0), 2.0)])
def test_polygon_signed_distance(polygon, point, expected):
    """Nearest-edge distance, negative inside, in either orientation."""
    assert geometry.signed_distance(point, polygon) == pytest.approx(expected)


@pytest.mark.parametrize('point, expected', [
    ((1.5, 2.0), 0.5),      # in the notch: outside, half a metre from both arms
    ((1.5, 1.2), 0.2),      # just above the notch floor
    ((0.5, 2.5), -0.5),     # inside the left arm
    ((1.5, 0.5), -0.5),     # inside the base below the notch
    ((1.5, 4.0), math.hypot(0.5, 1.0))])  # above the opening: nearest are the arm tops
def test_nonconvex_polygon_signed_distance(point, expected):
    """The notch of the U is outside; the arms and base are inside."""
    assert geometry.signed_distance(point, U_SHAPE) == pytest.approx(expected)


def test_closest_points():
    """Boundary points nearest to hand-picked points."""
    assert geometry.closest_point((3.0, 4.0), UNIT_CIRCLE) == pytest.approx((0.6, 0.8))
    assert geometry.closest_point((3.0, 1.5), SQUARE) == pytest.approx((2.0, 1.5))
    assert geometry.closest_point((3.0, 3.0), SQUARE) == pytest.approx((2.0, 2.0))
    assert geometry.closest_point((1.5, 0.2), SQUARE) == pytest.approx((1.5, 0.0))
    assert geometry.closest_point((1.5, 1.2), U_SHAPE) == pytest.approx((1.5, 1.0))


@pytest.mark.parametrize('origin, direction, expected', [
    ((-5.0, 0.0), (1.0, 0.0), 4.0),
    ((-5.0, 0.6), (1.0, 0.0), 5.0 - 0.8),           # chord: sqrt(1 - 0.6^2) = 0.8
    ((-5.0, 1.0), (1.0, 0.0), 5.0),                 # tangent
    ((-5.0, 1.5), (1.0, 0.0), math.inf),            # passes above
    ((-5.0, 0.0), (-1.0, 0.0), math.inf),           # circle behind the ray
    ((0.2, 0.1), (0.0, 1.0), 0.0),                  # starts inside
    ((3.0, 3.0), (-1 / math.sqrt(2), -1 / math.sqrt(2)), 3.0 * math.sqrt(2.0) - 1.0)])
def test_ray_circle(origin, direction, expected):
    """Hand-computed hits, tangent, misses and an inside origin."""
    assert geometry.ray_distance(origin, direction, UNIT_CIRCLE) == pytest.approx(expected)


@pytest.mark.parametrize('polygon', [SQUARE, SQUARE_CLOCKWISE])
@pytest.mark.parametrize('origin, direction, expected', [
    ((-1.0, 1.0), (1.0, 0.0), 1.0),
    ((-1.0, -1.0), (1 / math.sqrt(2), 1 / math.sqrt(2)), math.sqrt(2.0)),   # through a corner
    ((1.0, 5.0), (0.0, -1.0), 3.0),
    ((-1.0, 1.0), (-1.0, 0.0), math.inf),
    ((-1.0, 2.5), (1.0, 0.0), math.inf),
    ((1.0, 1.0), (1.0, 0.0), 0.0)])
def test_ray_polygon(polygon, origin, direction, expected):
    """Hand-computed hits on a square, through a corner, misses, inside."""
    assert geometry.ray_distance(origin, direction, polygon) == pytest.approx(expected)


@pytest.mark.parametrize('origin, direction, expected', [
    ((1.5, 5.0), (0.0, -1.0), 4.0),      # down through the opening to the notch floor
    ((-1.0, 2.0), (1.0, 0.0), 1.0),      # hits the outer face of the left arm
    ((1.5, 2.0), (1.0, 0.0), 0.5),       # from inside the notch to the right arm
    ((1.5, 2.0), (0.0, 1.0), math.inf),  # out through the opening
    ((-1.0, 4.0), (1.0, 0.0), math.inf)])
def test_ray_nonconvex_polygon(origin, direction, expected):
    """Rays into, inside and out of the notch of the U."""
    assert geometry.ray_distance(origin, direction, U_SHAPE) == pytest.approx(expected)


def sphere_trace(origin, direction, obstacle, limit=20.0):
    """Cast a reference ray: march by the signed distance, which never overshoots the boundary."""
    t = 0.0
    while t < limit:
        gap = geometry.signed_distance(np.asarray(origin) + t * np.asarray(direction), obstacle)
        if gap < 1e-10:
            return t
        t += gap
    return math.inf


@pytest.mark.parametrize('obstacle', [UNIT_CIRCLE, U_SHAPE, SQUARE_CLOCKWISE])
def test_vectorised_rays_match_sphere_tracing(obstacle):
    """Vectorised casts agree with an independent march on the signed distance."""
    rng = np.random.default_rng(7)
    origins = rng.uniform(-4.0, 6.0, size=(30, 2))
    angles = rng.uniform(-math.pi, math.pi, size=20)
    directions = np.column_stack([np.cos(angles), np.sin(angles)])
    checked_hits = 0
    for origin in origins:
        if geometry.signed_distance(origin, obstacle) <= 0.0:
            assert np.all(geometry.ray_distances(origin, directions, obstacle) == 0.0)
            continue
        cast = geometry.ray_distances(origin, directions, obstacle)
        for direction, value in zip(directions, cast):
            reference = sphere_trace(origin, direction, obstacle)
            # Sphere tracing never gets exactly to a grazing tangent: compare the sure cases.
            if math.isfinite(reference) and math.isfinite(value):
                assert value == pytest.approx(reference, abs=1e-6)
                checked_hits += 1
            elif math.isinf(value):
                assert math.isinf(reference) or reference > 19.0
    assert checked_hits > 40
