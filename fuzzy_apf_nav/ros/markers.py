"""Build the ``/markers`` view of a run: visualization_msgs messages from plain values.

Pure functions, no rclpy and no node: a node calls them with what it knows and publishes the
result. Everything is in the world-fixed frame (``odom`` by default), so a Foxglove 3D panel or
RViz with that display frame shows the run without any TF. Each kind of thing has its own
namespace and a stable id (an obstacle's id is its index in the world file), so publishing the
same namespace and id again moves the drawing instead of adding one: moving obstacles update.

Namespaces and ids:

=================  =====================================================  ===================
namespace          what                                                   ids
=================  =====================================================  ===================
``obstacles``      circles as cylinders, polygons as closed line strips,  obstacle index
                   walls (segments) as boxes
``obstacle_fill``  polygons' interiors as triangle lists                  obstacle index
``goal``           goal point (sphere) and tolerance disc (cylinder)      0, 1
``robot``          footprint (cylinder) and heading (arrow)               0, 1
``sensors``        each cone up to its reading (triangle list)            sensor index
``sensor_text``    each reading in metres (text)                          sensor index
``apf_force``      the APF force at the robot (arrow, eq. 8)              0
``path``           the path so far (line strip, bounded length)           0
=================  =====================================================  ===================
"""

from collections import deque
import math

from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Point, PoseStamped
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

FRAME = 'odom'
#: Height of the drawn obstacles and footprint (m); the world is planar.
OBSTACLE_HEIGHT = 0.5
FOOTPRINT_HEIGHT = 0.1
#: Segments of a cone's arc (the cone is a fan of this many triangles).
CONE_SEGMENTS = 8
#: Default number of points the path keeps (20 Hz ticks: 100 s of path).
PATH_POINTS = 2000

COLORS = {
    'obstacle': (0.45, 0.45, 0.45, 0.9),
    'moving_obstacle': (0.85, 0.55, 0.15, 0.9),
    'goal': (0.85, 0.1, 0.1, 1.0),
    'goal_area': (0.85, 0.1, 0.1, 0.25),
    'robot': (0.1, 0.35, 0.85, 0.8),
    'heading': (1.0, 1.0, 1.0, 1.0),
    'cone_clear': (0.2, 0.75, 0.3, 0.35),
    'cone_close': (0.9, 0.2, 0.1, 0.5),
    'text': (1.0, 1.0, 1.0, 1.0),
    'force': (0.95, 0.8, 0.1, 1.0),
    'path': (0.1, 0.6, 0.95, 1.0),
}


def time_msg(stamp_ns: int) -> Time:
    """Return ``builtin_interfaces/Time`` for ``stamp_ns`` nanoseconds."""
    sec, nanosec = divmod(int(stamp_ns), 1_000_000_000)
    return Time(sec=sec, nanosec=nanosec)


def color(name: str) -> ColorRGBA:
    """Return the :data:`COLORS` entry ``name`` as ``std_msgs/ColorRGBA``."""
    r, g, b, a = COLORS[name]
    return ColorRGBA(r=r, g=g, b=b, a=a)


def point(x: float, y: float, z: float = 0.0) -> Point:
    """Return ``geometry_msgs/Point`` (floats)."""
    return Point(x=float(x), y=float(y), z=float(z))


def make_marker(ns: str, marker_id: int, marker_type: int, stamp_ns: int,
                frame: str = FRAME) -> Marker:
    """Return an ADD marker with header, namespace, id, type and identity orientation."""
    marker = Marker()
    marker.header.frame_id = frame
    marker.header.stamp = time_msg(stamp_ns)
    marker.ns = ns
    marker.id = int(marker_id)
    marker.type = marker_type
    marker.action = Marker.ADD
    marker.pose.orientation.w = 1.0
    marker.lifetime = Duration()  # 0: until replaced or deleted
    return marker


def _set_yaw(marker: Marker, yaw: float) -> None:
    """Turn the marker's pose by ``yaw`` about z."""
    marker.pose.orientation.z = math.sin(0.5 * yaw)
    marker.pose.orientation.w = math.cos(0.5 * yaw)


def _cross(o, a, b) -> float:
    """Return the z of ``(a - o) x (b - o)``."""
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _inside_triangle(p, a, b, c) -> bool:
    """Tell whether ``p`` lies in the counter-clockwise triangle ``abc`` (edges included)."""
    return _cross(a, b, p) >= 0.0 and _cross(b, c, p) >= 0.0 and _cross(c, a, p) >= 0.0


def triangulate(points) -> list:
    """Split a simple polygon (convex or not) into triangles by ear clipping.

    Returns a list of vertex-index triples, counter-clockwise, ``len(points) - 2`` of them.
    """
    vertices = [(float(x), float(y)) for x, y in points]
    area2 = sum(_cross((0.0, 0.0), vertices[i], vertices[(i + 1) % len(vertices)])
                for i in range(len(vertices)))
    order = list(range(len(vertices)))
    if area2 < 0.0:
        order.reverse()
    triangles = []
    while len(order) > 3:
        for k in range(len(order)):
            i, j, m = order[k - 1], order[k], order[(k + 1) % len(order)]
            a, b, c = vertices[i], vertices[j], vertices[m]
            if _cross(a, b, c) <= 0.0:
                continue  # reflex or flat corner: not an ear
            if any(_inside_triangle(vertices[n], a, b, c)
                   for n in order if n not in (i, j, m)):
                continue
            triangles.append((i, j, m))
            del order[k]
            break
        else:  # degenerate input (collinear points): fan out the rest
            triangles += [(order[0], order[n], order[n + 1]) for n in range(1, len(order) - 1)]
            return triangles
    triangles.append(tuple(order))
    return triangles


def _wall_marker(index: int, wall, stamp_ns: int, frame: str, shade) -> Marker:
    """Return a wall (``Segment``) as a box from end to end, ``thickness`` wide (caps included)."""
    (x0, y0), (x1, y1) = wall.start, wall.end
    thickness = max(float(wall.thickness), 0.02)
    box = make_marker('obstacles', index, Marker.CUBE, stamp_ns, frame)
    box.pose.position = point(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * OBSTACLE_HEIGHT)
    _set_yaw(box, math.atan2(y1 - y0, x1 - x0))
    box.scale.x = math.hypot(x1 - x0, y1 - y0) + float(wall.thickness)
    box.scale.y = thickness
    box.scale.z = OBSTACLE_HEIGHT
    box.color = shade
    return box


def obstacle_markers(obstacles, stamp_ns: int, frame: str = FRAME, moving=None,
                     ids=None) -> list:
    """Return markers of ``obstacles`` (world ``Circle``/``Polygon``/``Segment``, moved to now).

    ``moving`` is an optional parallel sequence of booleans that picks the moving colour. A
    circle gives one cylinder and a wall one box in ``obstacles``; a polygon a closed line
    strip in ``obstacles`` and a triangle list in ``obstacle_fill``; the id is the obstacle's
    index in the world, which ``ids`` (parallel to ``obstacles``) gives when they are only
    some of the world's obstacles (default: their position in ``obstacles``).
    """
    markers = []
    for position, obstacle in enumerate(obstacles):
        index = position if ids is None else int(ids[position])
        shade = color('moving_obstacle' if moving is not None and moving[position]
                      else 'obstacle')
        if hasattr(obstacle, 'radius'):
            marker = make_marker('obstacles', index, Marker.CYLINDER, stamp_ns, frame)
            marker.pose.position = point(*obstacle.center, 0.5 * OBSTACLE_HEIGHT)
            diameter = 2.0 * float(obstacle.radius)
            marker.scale.x = marker.scale.y = diameter
            marker.scale.z = OBSTACLE_HEIGHT
            marker.color = shade
            markers.append(marker)
            continue
        if hasattr(obstacle, 'thickness'):  # a wall: a box along the segment
            markers.append(_wall_marker(index, obstacle, stamp_ns, frame, shade))
            continue
        corners = [(float(x), float(y)) for x, y in obstacle.points]
        outline = make_marker('obstacles', index, Marker.LINE_STRIP, stamp_ns, frame)
        outline.points = [point(x, y, OBSTACLE_HEIGHT) for x, y in corners + corners[:1]]
        outline.scale.x = 0.03
        outline.color = shade
        fill = make_marker('obstacle_fill', index, Marker.TRIANGLE_LIST, stamp_ns, frame)
        fill.points = [point(*corners[n], OBSTACLE_HEIGHT)
                       for triangle in triangulate(corners) for n in triangle]
        fill.scale.x = fill.scale.y = fill.scale.z = 1.0
        fill.color = shade
        markers += [outline, fill]
    return markers


def goal_markers(x: float, y: float, tolerance: float, stamp_ns: int,
                 frame: str = FRAME) -> list:
    """Return the goal as a sphere (id 0) and its tolerance as a flat disc (id 1)."""
    sphere = make_marker('goal', 0, Marker.SPHERE, stamp_ns, frame)
    sphere.pose.position = point(x, y, 0.15)
    sphere.scale.x = sphere.scale.y = sphere.scale.z = 0.3
    sphere.color = color('goal')
    area = make_marker('goal', 1, Marker.CYLINDER, stamp_ns, frame)
    area.pose.position = point(x, y, 0.005)
    area.scale.x = area.scale.y = 2.0 * float(tolerance)
    area.scale.z = 0.01
    area.color = color('goal_area')
    return [sphere, area]


def robot_markers(x: float, y: float, yaw: float, radius: float, stamp_ns: int,
                  frame: str = FRAME) -> list:
    """Return the robot's disc footprint (id 0) and a heading arrow one radius long (id 1)."""
    footprint = make_marker('robot', 0, Marker.CYLINDER, stamp_ns, frame)
    footprint.pose.position = point(x, y, 0.5 * FOOTPRINT_HEIGHT)
    _set_yaw(footprint, yaw)
    footprint.scale.x = footprint.scale.y = 2.0 * float(radius)
    footprint.scale.z = FOOTPRINT_HEIGHT
    footprint.color = color('robot')
    heading = make_marker('robot', 1, Marker.ARROW, stamp_ns, frame)
    heading.pose.position = point(x, y, FOOTPRINT_HEIGHT + 0.01)
    _set_yaw(heading, yaw)
    heading.scale.x = 1.5 * float(radius)  # arrow length along the pose's x
    heading.scale.y = heading.scale.z = 0.3 * float(radius)
    heading.color = color('heading')
    return [footprint, heading]


def _drawn_range(value: float, min_range: float, max_range: float) -> float:
    """Return how far to draw a cone for a REP 117 reading (+inf, NaN: max; -inf: min)."""
    if math.isnan(value) or value == math.inf:
        return max_range
    if value == -math.inf:
        return min_range
    return min(max(value, min_range), max_range)


def sensor_markers(x: float, y: float, yaw: float, radius: float, sensors, ranges: dict,
                   stamp_ns: int, frame: str = FRAME, close_distance: float = 1.0) -> list:
    """Return each range cone drawn up to its reading, and the reading as text.

    ``sensors`` are objects with ``name``, ``mount_angle``, ``fov``, ``min_range`` and
    ``max_range`` (``sim_world.range_sensing.RangeSensorParams``); cones sit on the rim of the
    robot's disc, readings are measured from the rim. ``ranges`` maps names to REP 117
    readings (a missing one is drawn as NaN). A cone whose reading is below ``close_distance``
    (the fuzzy controller's "collision possible" distance) is drawn in the warning colour.
    """
    markers = []
    for index, sensor in enumerate(sensors):
        value = float(ranges.get(sensor.name, math.nan))
        reach = _drawn_range(value, sensor.min_range, sensor.max_range)
        axis = yaw + sensor.mount_angle
        origin = (x + radius * math.cos(axis), y + radius * math.sin(axis))
        arc = [axis - 0.5 * sensor.fov + sensor.fov * k / CONE_SEGMENTS
               for k in range(CONE_SEGMENTS + 1)]
        rim = [point(origin[0] + reach * math.cos(a), origin[1] + reach * math.sin(a), 0.02)
               for a in arc]
        cone = make_marker('sensors', index, Marker.TRIANGLE_LIST, stamp_ns, frame)
        apex = point(*origin, 0.02)
        cone.points = [p for k in range(CONE_SEGMENTS) for p in (apex, rim[k], rim[k + 1])]
        cone.scale.x = cone.scale.y = cone.scale.z = 1.0
        close = (math.isfinite(value) and value < close_distance) or value == -math.inf
        cone.color = color('cone_close' if close else 'cone_clear')
        label = make_marker('sensor_text', index, Marker.TEXT_VIEW_FACING, stamp_ns, frame)
        label.pose.position = point(origin[0] + 0.5 * reach * math.cos(axis),
                                    origin[1] + 0.5 * reach * math.sin(axis), 0.3)
        label.scale.z = 0.2
        label.color = color('text')
        label.text = f'{sensor.name} {value:.2f} m' if math.isfinite(value) else \
            f'{sensor.name} {value}'
        markers += [cone, label]
    return markers


def force_marker(x: float, y: float, fx: float, fy: float, stamp_ns: int, scale: float = 0.5,
                 max_length: float = 2.0, frame: str = FRAME) -> Marker:
    """Return the APF force (eq. 8) at the robot as an arrow ``scale`` m per unit of force.

    The arrow is capped at ``max_length`` m so that a huge repulsion stays on screen; a
    non-finite force is drawn as a zero-length arrow.
    """
    fx, fy = (float(fx), float(fy)) if math.isfinite(fx) and math.isfinite(fy) else (0.0, 0.0)
    length = scale * math.hypot(fx, fy)
    factor = scale if length <= max_length else scale * max_length / length
    arrow = make_marker('apf_force', 0, Marker.ARROW, stamp_ns, frame)
    arrow.points = [point(x, y, 0.3), point(x + factor * fx, y + factor * fy, 0.3)]
    arrow.scale.x, arrow.scale.y, arrow.scale.z = 0.05, 0.1, 0.1  # shaft, head width, head
    arrow.color = color('force')
    return arrow


class PathTrail:
    """The robot's path so far, keeping at most ``max_points`` points (the newest).

    Each point's ``geometry_msgs/Point`` is made once, when it is added, and the line strips
    of :meth:`marker` share them: a strip is sent again every few ticks with the whole path,
    up to ``max_points`` long. Do not modify a returned strip's points.
    """

    def __init__(self, max_points: int = PATH_POINTS, min_spacing: float = 0.0):
        """Start empty; points closer than ``min_spacing`` m to the last one are skipped."""
        if max_points < 2:
            raise ValueError(f'PathTrail.max_points: expected >= 2, got {max_points}')
        self._messages = deque(maxlen=int(max_points))
        self.min_spacing = float(min_spacing)

    @property
    def points(self) -> list:
        """Return the kept positions ``[(x, y), ...]``, oldest first."""
        return [(p.x, p.y) for p in self._messages]

    def add(self, x: float, y: float) -> None:
        """Append a position (non-finite ones are ignored)."""
        if not (math.isfinite(x) and math.isfinite(y)):
            return
        last = self._messages[-1] if self._messages else None
        if last is not None and math.hypot(x - last.x, y - last.y) < self.min_spacing:
            return
        self._messages.append(point(x, y, 0.01))

    def marker(self, stamp_ns: int, frame: str = FRAME) -> Marker:
        """Return the path as a line strip (namespace ``path``, id 0)."""
        strip = make_marker('path', 0, Marker.LINE_STRIP, stamp_ns, frame)
        strip.points = list(self._messages)
        strip.scale.x = 0.04
        strip.color = color('path')
        return strip


def pose_stamped(x: float, y: float, yaw: float, stamp_ns: int,
                 frame: str = FRAME) -> PoseStamped:
    """Return the robot's pose as ``geometry_msgs/PoseStamped`` (for a Foxglove 3D panel)."""
    pose = PoseStamped()
    pose.header.frame_id = frame
    pose.header.stamp = time_msg(stamp_ns)
    pose.pose.position = point(x, y)
    pose.pose.orientation.z = math.sin(0.5 * yaw)
    pose.pose.orientation.w = math.cos(0.5 * yaw)
    return pose


def marker_array(*groups) -> MarkerArray:
    """Return a MarkerArray of the given markers and lists of markers, in order."""
    array = MarkerArray()
    for group in groups:
        array.markers += [group] if isinstance(group, Marker) else list(group)
    return array


def delete_all(stamp_ns: int = 0, frame: str = FRAME) -> MarkerArray:
    """Return a MarkerArray that clears every marker (send once at start-up)."""
    marker = make_marker('', 0, Marker.CUBE, stamp_ns, frame)
    marker.action = Marker.DELETEALL
    return marker_array(marker)
