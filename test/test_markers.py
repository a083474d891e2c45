"""The /markers builders: frames, stable ids, finite values, counts and the geometry drawn."""

import math

import pytest
from rclpy.serialization import deserialize_message, serialize_message
from visualization_msgs.msg import Marker, MarkerArray

from fuzzy_apf_nav.ros.markers import (delete_all, force_marker, goal_markers, marker_array,
                                       obstacle_markers, PathTrail, pose_stamped, robot_markers,
                                       sensor_markers, triangulate)
from fuzzy_apf_nav.robot.sensors import default_sensors
from sim_world.world import load_world, obstacles_at

STAMP = 12_345_000_000


def _coordinates(marker):
    """Yield every number of a marker's pose, scale and points."""
    p, o, s = marker.pose.position, marker.pose.orientation, marker.scale
    yield from (p.x, p.y, p.z, o.x, o.y, o.z, o.w, s.x, s.y, s.z)
    for q in marker.points:
        yield from (q.x, q.y, q.z)


def _check_common(markers, frame='odom'):
    """Every marker: the frame, the stamp, ADD, finite numbers, unique (ns, id)."""
    assert markers
    for marker in markers:
        assert marker.header.frame_id == frame
        assert marker.header.stamp.sec == 12 and marker.header.stamp.nanosec == 345_000_000
        assert marker.action == Marker.ADD
        assert all(math.isfinite(v) for v in _coordinates(marker)), marker
        assert 0.0 < marker.color.a <= 1.0
    keys = [(marker.ns, marker.id) for marker in markers]
    assert len(keys) == len(set(keys))


def _polygon_area(points):
    """Return the shoelace area (signed, counter-clockwise positive)."""
    return 0.5 * sum(points[i - 1][0] * points[i][1] - points[i][0] * points[i - 1][1]
                     for i in range(len(points)))


@pytest.mark.parametrize('polygon', [
    [(0, 0), (1, 0), (1, 1), (0, 1)],                           # square, ccw
    [(0, 1), (1, 1), (1, 0), (0, 0)],                           # square, cw
    [(0, 0), (4, 0), (4, 3), (2, 1), (0, 3)],                   # non-convex (a notch)
    [(0, 0), (3, 0), (3, 1), (1, 1), (1, 2), (3, 2), (3, 3), (0, 3)],  # a C shape
])
def test_triangulation_covers_the_polygon_exactly(polygon):
    """n - 2 counter-clockwise triangles whose areas add up to the polygon's."""
    triangles = triangulate(polygon)
    assert len(triangles) == len(polygon) - 2
    areas = [_polygon_area([polygon[i] for i in triangle]) for triangle in triangles]
    assert all(area > 0.0 for area in areas)
    assert sum(areas) == pytest.approx(abs(_polygon_area(polygon)))


def test_obstacles_have_stable_ids_and_follow_their_motion():
    """One id per obstacle, the same at every time; a moving obstacle's marker moves."""
    world = load_world('paper_dynamic')
    moving = [obstacle.motion is not None for obstacle in world.obstacles]
    assert any(moving)
    early = obstacle_markers(obstacles_at(world.obstacles, 0.0), STAMP, moving=moving)
    late = obstacle_markers(obstacles_at(world.obstacles, 5.0), STAMP, moving=moving)
    _check_common(early)
    circles = sum(hasattr(o, 'radius') for o in world.obstacles)
    polygons = len(world.obstacles) - circles
    assert len(early) == circles + 2 * polygons
    assert [(m.ns, m.id) for m in early] == [(m.ns, m.id) for m in late]
    assert {m.id for m in early if m.ns == 'obstacles'} == set(range(len(world.obstacles)))
    index = moving.index(True)
    [before] = [m for m in early if m.ns == 'obstacles' and m.id == index]
    [after] = [m for m in late if m.ns == 'obstacles' and m.id == index]
    assert list(_coordinates(before)) != list(_coordinates(after))
    [still] = [m for m in early if m.ns == 'obstacles' and m.id == moving.index(False)]
    [still_late] = [m for m in late if m.ns == 'obstacles' and m.id == moving.index(False)]
    assert list(_coordinates(still)) == list(_coordinates(still_late))


def test_circle_and_polygon_geometry():
    """A circle is a cylinder of its diameter at its centre; a polygon closes its outline."""
    world = load_world('paper_static')
    markers = obstacle_markers(world.obstacles, STAMP)
    for index, obstacle in enumerate(world.obstacles):
        drawn = {m.ns: m for m in markers if m.id == index}
        if hasattr(obstacle, 'radius'):
            cylinder = drawn['obstacles']
            assert cylinder.type == Marker.CYLINDER
            assert (cylinder.pose.position.x, cylinder.pose.position.y) == tuple(obstacle.center)
            assert cylinder.scale.x == cylinder.scale.y == 2 * obstacle.radius
        else:
            outline, fill = drawn['obstacles'], drawn['obstacle_fill']
            assert outline.type == Marker.LINE_STRIP and fill.type == Marker.TRIANGLE_LIST
            assert len(outline.points) == len(obstacle.points) + 1
            assert outline.points[0] == outline.points[-1]
            assert len(fill.points) == 3 * (len(obstacle.points) - 2)


def test_goal_robot_force_and_pose():
    """Goal, footprint, heading and force carry the values given; the force arrow is capped."""
    goal = goal_markers(6.0, 14.0, 0.3, STAMP)
    robot = robot_markers(1.0, 2.0, math.pi / 2, 0.2, STAMP)
    force = force_marker(1.0, 2.0, 3.0, 4.0, STAMP, scale=0.1)
    capped = force_marker(1.0, 2.0, 300.0, 400.0, STAMP, scale=0.1, max_length=2.0)
    broken = force_marker(1.0, 2.0, math.nan, 1.0, STAMP)
    _check_common(goal + robot + [force])
    assert goal[1].scale.x == pytest.approx(0.6)
    footprint, heading = robot
    assert footprint.scale.x == pytest.approx(0.4)
    assert heading.type == Marker.ARROW
    assert heading.pose.orientation.z == pytest.approx(math.sqrt(0.5))
    start, end = force.points
    assert (start.x, start.y) == (1.0, 2.0)
    assert (end.x, end.y) == pytest.approx((1.3, 2.4))
    start, end = capped.points
    assert math.hypot(end.x - start.x, end.y - start.y) == pytest.approx(2.0)
    assert broken.points[0] == broken.points[1]
    pose = pose_stamped(1.0, 2.0, -math.pi / 2, STAMP)
    assert pose.header.frame_id == 'odom' and pose.header.stamp.sec == 12
    assert pose.pose.orientation.z == pytest.approx(-math.sqrt(0.5))


def test_sensor_cones_are_drawn_up_to_their_readings():
    """Three cones from the rim, as far as the reading (REP 117 values handled), coloured."""
    sensors = default_sensors()
    readings = {'front': 0.5, 'left': math.inf, 'right': -math.inf}
    markers = sensor_markers(0.0, 0.0, 0.0, 0.2, sensors, readings, STAMP)
    _check_common(markers)
    cones = {m.id: m for m in markers if m.ns == 'sensors'}
    texts = {m.id: m for m in markers if m.ns == 'sensor_text'}
    assert sorted(cones) == sorted(texts) == [0, 1, 2]
    for index, sensor in enumerate(sensors):
        cone = cones[index]
        assert cone.type == Marker.TRIANGLE_LIST and len(cone.points) % 3 == 0
        axis = sensor.mount_angle
        apex = cone.points[0]
        assert (apex.x, apex.y) == pytest.approx((0.2 * math.cos(axis), 0.2 * math.sin(axis)))
        reach = max(math.hypot(p.x - apex.x, p.y - apex.y) for p in cone.points)
        expected = {'front': 0.5, 'left': sensor.max_range, 'right': sensor.min_range}
        assert reach == pytest.approx(expected[sensor.name])
        assert sensor.name in texts[index].text
    assert cones[0].color.r > cones[0].color.g   # 0.5 m: collision possible
    assert cones[1].color.g > cones[1].color.r   # nothing in range
    assert cones[2].color.r > cones[2].color.g   # closer than min_range
    missing = sensor_markers(0.0, 0.0, 0.0, 0.2, sensors, {}, STAMP)
    _check_common(missing)


def test_path_trail_is_bounded_and_keeps_the_newest():
    """The path keeps the last max_points positions, skips non-finite and too close ones."""
    trail = PathTrail(max_points=5, min_spacing=0.05)
    for index in range(20):
        trail.add(0.1 * index, 0.0)
        trail.add(0.1 * index + 0.01, 0.0)   # too close to the one before
    trail.add(math.nan, 1.0)
    strip = trail.marker(STAMP)
    _check_common([strip])
    assert strip.type == Marker.LINE_STRIP
    assert [p.x for p in strip.points] == pytest.approx([1.5, 1.6, 1.7, 1.8, 1.9])
    with pytest.raises(ValueError):
        PathTrail(max_points=1)


def test_a_trail_strip_holds_the_points_made_as_they_were_added_and_keeps_them():
    """The strip's points are the trail's positions at z 0.01; a strip taken earlier keeps
    its points when the trail goes on (and drops its oldest)."""
    from fuzzy_apf_nav.ros.markers import point
    trail = PathTrail(max_points=4)
    for index in range(3):
        trail.add(0.5 * index, -0.5 * index)
    first = trail.marker(STAMP)
    for index in range(3, 9):
        trail.add(0.5 * index, -0.5 * index)
    later = trail.marker(STAMP)
    assert first.points == [point(0.5 * i, -0.5 * i, 0.01) for i in range(3)]
    assert later.points == [point(x, y, 0.01) for x, y in trail.points]
    assert [p.x for p in later.points] == [2.5, 3.0, 3.5, 4.0]


def test_marker_array_round_trips_and_delete_all():
    """A whole view survives the wire (CDR round trip); delete_all clears."""
    world = load_world('paper_static')
    trail = PathTrail()
    trail.add(0.0, 0.0)
    trail.add(1.0, 1.0)
    view = marker_array(
        obstacle_markers(world.obstacles, STAMP), goal_markers(6.0, 14.0, 0.3, STAMP),
        robot_markers(1.0, 1.0, 0.5, 0.2, STAMP),
        sensor_markers(1.0, 1.0, 0.5, 0.2, default_sensors(), {'front': 1.0}, STAMP),
        force_marker(1.0, 1.0, 0.5, 0.5, STAMP), trail.marker(STAMP))
    _check_common(view.markers)
    data = serialize_message(view)
    back = deserialize_message(data, MarkerArray)
    # colours are float32 on the wire: once through, the message is a fixed point
    assert deserialize_message(serialize_message(back), MarkerArray) == back
    assert all(math.isclose(a.color.r, b.color.r, rel_tol=1e-6)
               for a, b in zip(back.markers, view.markers))
    assert [(m.ns, m.id, len(m.points)) for m in back.markers] == [
        (m.ns, m.id, len(m.points)) for m in view.markers]
    [clear] = delete_all().markers
    assert clear.action == Marker.DELETEALL


def test_a_wall_is_a_box_along_its_segment():
    """A Segment obstacle: a box centred between its ends, turned along it, caps included."""
    from sim_world.world import Segment

    wall = Segment(start=(0.0, 0.0), end=(0.0, 4.0), thickness=0.2)
    [box] = obstacle_markers([wall], STAMP)
    _check_common([box])
    assert box.type == Marker.CUBE and (box.ns, box.id) == ('obstacles', 0)
    assert (box.pose.position.x, box.pose.position.y) == (0.0, 2.0)
    assert box.pose.orientation.z == pytest.approx(math.sqrt(0.5))
    assert (box.scale.x, box.scale.y) == pytest.approx((4.2, 0.2))
