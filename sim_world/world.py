"""The world model: world files, their validation, and obstacle motion in time.

A world file (``sim_world/worlds/<name>.yaml``, format of the design card, every key in
docs/worlds.md) gives the start pose, the goal, the time limit and the obstacles (circles,
polygons and segments/walls, optionally moving). ``load_world`` reads one with
``yaml.safe_load`` and checks every key; a malformed file raises ``WorldError`` naming the file,
the key at fault and what was expected.

Optional ``bounds: {x_min, x_max, y_min, y_max}`` describe the arena (plots, checks that start and
goal lie inside, the box bouncing obstacles stay in); with ``walls: true`` its four sides are
also obstacles (zero-thickness segments appended to ``World.obstacles``).

Motion of an obstacle is a translation of the shape as written, in one of two forms:

- waypoints: the shape sits at the first waypoint; at time ``t`` it is translated by
  ``p(t) - waypoints[0]``, where ``p(t)`` runs along the waypoint polyline at constant ``speed``.
  With ``loop: true`` the polyline is closed (last waypoint back to the first) and run round and
  round; with ``loop: false`` it is run forth and back (ping-pong);
- constant velocity: translated by ``velocity * t``; with ``bounce: true`` each axis is folded
  back at the bounds (elastic reflection of the shape's bounding box off the bounds' sides).
"""

from bisect import bisect_right
from dataclasses import dataclass, replace
from functools import lru_cache
import math
from pathlib import Path

import numpy as np
import yaml

from sim_world import geometry

WORLDS_DIR = Path(__file__).resolve().parent / 'worlds'
DEFAULT_TIME_LIMIT = 120.0
#: How far (m) the robot may wander and still count as stalled (world key ``stall_radius``).
DEFAULT_STALL_RADIUS = 0.5


class WorldError(ValueError):
    """A world file that cannot be used: names the file, the key at fault and the expectation."""

    def __init__(self, path, key, expected, got=None):
        """Store the parts; ``got`` is a short text describing what was found, if anything."""
        self.path = str(path)
        self.key = key
        self.expected = expected
        self.got = got
        message = f'{self.path}: {key}: expected {expected}'
        if got is not None:
            message += f', got {got}'
        super().__init__(message)


@dataclass(frozen=True)
class Pose2D:
    """A planar pose in the ``odom`` frame: metres and radians."""

    x: float
    y: float
    yaw: float


@dataclass(frozen=True)
class Goal:
    """The goal position and the distance (m) within which it counts as reached."""

    x: float
    y: float
    tolerance: float


@dataclass(frozen=True)
class Motion:
    """Constant-speed travel along ``waypoints`` (closed loop or ping-pong)."""

    waypoints: tuple
    speed: float
    loop: bool = False


@dataclass(frozen=True)
class Drift:
    """Constant-velocity travel, optionally bouncing inside the bounds.

    ``limits`` = ``(dx_min, dx_max, dy_min, dy_max)``: the translations that keep the shape's
    bounding box inside the world's bounds (set on load when ``bounce`` is true).
    """

    velocity: tuple
    bounce: bool = False
    limits: tuple = None


@dataclass(frozen=True)
class Circle:
    """A disc obstacle: ``center`` (x, y) and ``radius`` in metres."""

    center: tuple
    radius: float
    motion: Motion = None


@dataclass(frozen=True)
class Polygon:
    """A simple polygon obstacle (convex or not): ``points`` is a tuple of (x, y) vertices."""

    points: tuple
    motion: Motion = None


@dataclass(frozen=True)
class Segment:
    """A wall: every point within ``thickness / 2`` of the segment ``start`` -> ``end`` (m)."""

    start: tuple
    end: tuple
    thickness: float = 0.0
    motion: Motion = None


@dataclass(frozen=True)
class World:
    """A scenario: start, goal, time limit (simulated seconds) and obstacles.

    ``stall_time`` (s, None: never) ends a run as a timeout once the robot has stayed within
    ``stall_radius`` (m) of one point for that long (a stuck run, ``sim_world.simulation``).
    """

    name: str
    description: str
    start: Pose2D
    goal: Goal
    time_limit: float
    obstacles: tuple
    bounds: dict = None
    stop_on_collision: bool = True
    stall_time: float = None
    stall_radius: float = DEFAULT_STALL_RADIUS


# ---------------------------------------------------------------- obstacle motion in time

@lru_cache(maxsize=256)
def _motion_path(motion):
    """Return the polyline run by ``motion`` (closed for a loop) and its cumulative lengths."""
    path = [tuple(map(float, point)) for point in motion.waypoints]
    if motion.loop:
        path.append(path[0])
    cumulative = [0.0]
    for (x0, y0), (x1, y1) in zip(path[:-1], path[1:]):
        cumulative.append(cumulative[-1] + math.hypot(x1 - x0, y1 - y0))
    return tuple(path), tuple(cumulative)


def _fold(value, low, high):
    """Fold ``value`` into ``[low, high]`` like a point bouncing between both ends."""
    span = high - low
    if span <= 0.0:
        return low
    u = math.fmod(value - low, 2.0 * span)
    u = u + 2.0 * span if u < 0.0 else u
    return low + (2.0 * span - u if u > span else u)


def motion_offset(motion, t):
    """Return the translation ``(dx, dy)`` at time ``t`` of a moving shape from its written place.

    Waypoints: ``p(t) - waypoints[0]``. Velocity: ``velocity * t``, each axis folded into its
    limits when bouncing.
    """
    if isinstance(motion, Drift):
        dx, dy = motion.velocity[0] * t, motion.velocity[1] * t
        if motion.bounce:
            x_low, x_high, y_low, y_high = motion.limits
            dx, dy = _fold(dx, x_low, x_high), _fold(dy, y_low, y_high)
        return (dx, dy)
    x, y = motion_position(motion, t)
    return (x - motion.waypoints[0][0], y - motion.waypoints[0][1])


def translated(obstacle, dx, dy):
    """Return a static copy of ``obstacle`` moved by ``(dx, dy)``."""
    if geometry.is_circle(obstacle):
        cx, cy = obstacle.center
        return replace(obstacle, center=(cx + dx, cy + dy), motion=None)
    if geometry.is_segment(obstacle):
        return replace(obstacle, start=(obstacle.start[0] + dx, obstacle.start[1] + dy),
                       end=(obstacle.end[0] + dx, obstacle.end[1] + dy), motion=None)
    moved = tuple((px + dx, py + dy) for px, py in obstacle.points)
    return replace(obstacle, points=moved, motion=None)


def extent(obstacle):
    """Return the axis-aligned bounding box ``(x_min, x_max, y_min, y_max)`` of a shape."""
    if geometry.is_circle(obstacle):
        (cx, cy), r = obstacle.center, obstacle.radius
        return (cx - r, cx + r, cy - r, cy + r)
    if geometry.is_segment(obstacle):
        h = 0.5 * obstacle.thickness
        xs, ys = (obstacle.start[0], obstacle.end[0]), (obstacle.start[1], obstacle.end[1])
        return (min(xs) - h, max(xs) + h, min(ys) - h, max(ys) + h)
    xs = [point[0] for point in obstacle.points]
    ys = [point[1] for point in obstacle.points]
    return (min(xs), max(xs), min(ys), max(ys))


def bounds_walls(bounds):
    """Return the four sides of ``bounds`` as zero-thickness segments (counter-clockwise)."""
    corners = ((bounds['x_min'], bounds['y_min']), (bounds['x_max'], bounds['y_min']),
               (bounds['x_max'], bounds['y_max']), (bounds['x_min'], bounds['y_max']))
    return tuple(Segment(start=corners[i], end=corners[(i + 1) % 4]) for i in range(4))


def motion_position(motion, t):
    """Return the point ``p(t)`` reached at time ``t`` along the motion's waypoint polyline.

    The arc length run is ``s = speed * t``; for a loop it is taken modulo the closed
    polyline's length ``L``; for ping-pong modulo ``2 L`` and folded back (``2 L - s`` when
    ``s > L``). The point is then interpolated linearly on the segment holding ``s``.
    """
    path, cumulative = _motion_path(motion)
    total = cumulative[-1]
    if total <= 0.0:
        return path[0]
    period = total if motion.loop else 2.0 * total
    s = math.fmod(motion.speed * t, period)
    s = s + period if s < 0.0 else s
    s = period - s if s > total else s
    index = min(max(bisect_right(cumulative, s) - 1, 0), len(path) - 2)
    length = cumulative[index + 1] - cumulative[index]
    fraction = (s - cumulative[index]) / length if length > 0.0 else 0.0
    (x0, y0), (x1, y1) = path[index], path[index + 1]
    return (x0 + fraction * (x1 - x0), y0 + fraction * (y1 - y0))


def obstacle_at(obstacle, t):
    """Return the obstacle as it stands at time ``t`` (a snapshot, with ``motion=None``).

    A static obstacle is returned unchanged.
    """
    if obstacle.motion is None:
        return obstacle
    return translated(obstacle, *motion_offset(obstacle.motion, t))


def obstacles_at(obstacles, t):
    """Return the snapshots of all ``obstacles`` at time ``t``."""
    return tuple(obstacle_at(obstacle, t) for obstacle in obstacles)


# ---------------------------------------------------------------- validation

class _Checker:
    """Reads one parsed world document, raising ``WorldError`` at the first fault."""

    def __init__(self, path):
        self.path = path

    def fail(self, key, expected, value=None, missing=False, got_text=None):
        """Raise a ``WorldError`` for ``key`` describing ``value`` (or ``got_text``)."""
        if missing:
            got_text = 'nothing (the key is missing)'
        raise WorldError(self.path, key, expected, got_text if got_text else repr(value))

    def mapping(self, key, value, required, optional=()):
        """Check a mapping with the given required and optional keys; return it."""
        if not isinstance(value, dict):
            self.fail(key, 'a mapping', value)
        known = tuple(required) + tuple(optional)
        for name in value:
            if name not in known:
                where = f'{key}.{name}' if key else str(name)
                self.fail(where, 'one of the keys ' + ', '.join(known),
                          got_text=f'the unknown key {name!r}')
        for name in required:
            if name not in value:
                self.fail(f'{key}.{name}' if key else name, 'a value', missing=True)
        return value

    def number(self, key, value, positive=False):
        """Check for a finite real value, optionally > 0 (``bool`` refused); return it as float."""
        is_number = isinstance(value, (int, float)) and not isinstance(value, bool)
        if not is_number or not math.isfinite(value):
            self.fail(key, 'a positive number' if positive else 'a finite number', value)
        if positive and value <= 0:
            self.fail(key, 'a positive number', value)
        return float(value)

    def point(self, key, value):
        """Check an ``[x, y]`` pair of numbers; return it as a tuple of floats."""
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            self.fail(key, 'a point [x, y]', value)
        return (self.number(f'{key}[0]', value[0]), self.number(f'{key}[1]', value[1]))

    def point_list(self, key, value, minimum):
        """Check a list of at least ``minimum`` points; return a tuple of point tuples."""
        if not isinstance(value, (list, tuple)) or len(value) < minimum:
            self.fail(key, f'a list of at least {minimum} points [x, y]', value)
        return tuple(self.point(f'{key}[{i}]', item) for i, item in enumerate(value))

    def flag(self, key, value):
        """Check a ``true``/``false`` value; return it."""
        if not isinstance(value, bool):
            self.fail(key, 'true or false', value)
        return value

    def motion(self, key, value, shape, bounds):
        """Check a ``motion`` mapping (waypoints or velocity); return a ``Motion`` or ``Drift``."""
        if isinstance(value, dict) and 'velocity' in value:
            return self.drift(key, value, shape, bounds)
        self.mapping(key, value, ('waypoints', 'speed'), ('loop',))
        waypoints = self.point_list(f'{key}.waypoints', value['waypoints'], 2)
        lengths = np.hypot(*np.diff(np.asarray(waypoints), axis=0).T)
        if not np.sum(lengths) > 0.0:
            self.fail(f'{key}.waypoints', 'waypoints that are not all the same point',
                      value['waypoints'])
        speed = self.number(f'{key}.speed', value['speed'], positive=True)
        loop = self.flag(f'{key}.loop', value.get('loop', False))
        return Motion(waypoints=waypoints, speed=speed, loop=loop)

    def drift(self, key, value, shape, bounds):
        """Check a constant-velocity ``motion``; a bouncing one needs bounds around the shape."""
        self.mapping(key, value, ('velocity',), ('bounce',))
        velocity = self.point(f'{key}.velocity', value['velocity'])
        bounce = self.flag(f'{key}.bounce', value.get('bounce', False))
        if not bounce:
            return Drift(velocity=velocity)
        if bounds is None:
            self.fail(f'{key}.bounce', 'world bounds to bounce in (the key bounds)',
                      got_text='no bounds')
        x_min, x_max, y_min, y_max = extent(shape)
        limits = (bounds['x_min'] - x_min, bounds['x_max'] - x_max,
                  bounds['y_min'] - y_min, bounds['y_max'] - y_max)
        if not (limits[0] <= 0.0 <= limits[1] and limits[2] <= 0.0 <= limits[3]):
            self.fail(f'{key}.bounce', 'a shape inside bounds to bounce in',
                      got_text=f'a shape spanning x {x_min}..{x_max}, y {y_min}..{y_max}')
        return Drift(velocity=velocity, bounce=True, limits=limits)

    def polygon_points(self, key, value):
        """Check a polygon's vertices: at least 3, non-zero area, no repeated or crossing edges."""
        points = self.point_list(key, value, 3)
        if abs(geometry.polygon_signed_area(points)) < 1e-12:
            self.fail(key, 'a polygon of non-zero area', value)
        crossing = geometry.polygon_self_intersection(points)
        if crossing is not None:
            self.fail(key, 'a simple polygon (edges meet only at shared vertices)',
                      got_text=f'edges {crossing[0]} and {crossing[1]} touching or crossing')
        return points

    def obstacle(self, key, value, bounds):
        """Check one obstacle mapping; return a ``Circle``, ``Polygon`` or ``Segment``."""
        shapes = 'circle, polygon or segment'
        if not isinstance(value, dict):
            self.fail(key, 'a mapping with a shape', value)
        if 'shape' not in value:
            self.fail(f'{key}.shape', shapes, missing=True)
        kind = value['shape']
        if kind == 'circle':
            self.mapping(key, value, ('shape', 'center', 'radius'), ('motion',))
            shape = Circle(center=self.point(f'{key}.center', value['center']),
                           radius=self.number(f'{key}.radius', value['radius'], positive=True))
        elif kind == 'polygon':
            self.mapping(key, value, ('shape', 'points'), ('motion',))
            shape = Polygon(points=self.polygon_points(f'{key}.points', value['points']))
        elif kind == 'segment':
            self.mapping(key, value, ('shape', 'points'), ('thickness', 'motion'))
            ends = value['points']
            if not isinstance(ends, (list, tuple)) or len(ends) != 2:
                self.fail(f'{key}.points', 'two points [[x, y], [x, y]]', ends)
            start, end = (self.point(f'{key}.points[{i}]', ends[i]) for i in range(2))
            if start == end:
                self.fail(f'{key}.points', 'two different points', ends)
            thickness = self.number(f'{key}.thickness', value.get('thickness', 0.0))
            if thickness < 0.0:
                self.fail(f'{key}.thickness', 'a number >= 0', value['thickness'])
            shape = Segment(start=start, end=end, thickness=thickness)
        else:
            self.fail(f'{key}.shape', shapes, kind)
        if 'motion' not in value:
            return shape
        return replace(shape, motion=self.motion(f'{key}.motion', value['motion'], shape, bounds))

    def bounds(self, value):
        """Check the optional ``bounds`` mapping; return it as a dict (floats, ``walls`` flag)."""
        names = ('x_min', 'x_max', 'y_min', 'y_max')
        self.mapping('bounds', value, names, ('walls',))
        bounds = {name: self.number(f'bounds.{name}', value[name]) for name in names}
        for axis in ('x', 'y'):
            if not bounds[f'{axis}_min'] < bounds[f'{axis}_max']:
                self.fail(f'bounds.{axis}_max', f'a number greater than {axis}_min',
                          value[f'{axis}_max'])
        bounds['walls'] = self.flag('bounds.walls', value.get('walls', False))
        return bounds


def world_from_dict(document, path='<memory>'):
    """Validate a parsed world document and return the ``World``; ``path`` names it in errors."""
    check = _Checker(path)
    check.mapping('', document, ('name', 'start', 'goal', 'obstacles'),
                  ('description', 'time_limit', 'bounds', 'stop_on_collision', 'stall_time',
                   'stall_radius'))
    name = document['name']
    if not isinstance(name, str) or not name:
        check.fail('name', 'a non-empty string', name)
    description = document.get('description', '')
    if not isinstance(description, str):
        check.fail('description', 'a string', description)
    check.mapping('start', document['start'], ('x', 'y', 'yaw'))
    start = Pose2D(*(check.number(f'start.{k}', document['start'][k]) for k in ('x', 'y', 'yaw')))
    check.mapping('goal', document['goal'], ('x', 'y', 'tolerance'))
    goal = Goal(check.number('goal.x', document['goal']['x']),
                check.number('goal.y', document['goal']['y']),
                check.number('goal.tolerance', document['goal']['tolerance'], positive=True))
    time_limit = check.number('time_limit', document.get('time_limit', DEFAULT_TIME_LIMIT),
                              positive=True)
    stop_on_collision = check.flag('stop_on_collision', document.get('stop_on_collision', True))
    stall_time = (check.number('stall_time', document['stall_time'], positive=True)
                  if document.get('stall_time') is not None else None)
    stall_radius = check.number('stall_radius',
                                document.get('stall_radius', DEFAULT_STALL_RADIUS), positive=True)
    bounds = check.bounds(document['bounds']) if 'bounds' in document else None
    raw_obstacles = document['obstacles']
    if raw_obstacles is None:
        raw_obstacles = []
    if not isinstance(raw_obstacles, list):
        check.fail('obstacles', 'a list of obstacles', raw_obstacles)
    obstacles = tuple(check.obstacle(f'obstacles[{i}]', item, bounds)
                      for i, item in enumerate(raw_obstacles))
    for key, (x, y) in (('start', (start.x, start.y)), ('goal', (goal.x, goal.y))):
        for i, obstacle in enumerate(obstacles_at(obstacles, 0.0)):
            if geometry.signed_distance((x, y), obstacle) < 0.0:
                check.fail(key, 'a point outside every obstacle',
                           got_text=f'({x}, {y}), inside obstacles[{i}]')
        if bounds is not None and not (bounds['x_min'] <= x <= bounds['x_max']
                                       and bounds['y_min'] <= y <= bounds['y_max']):
            check.fail(key, 'a point inside bounds', got_text=f'({x}, {y})')
    if bounds is not None and bounds['walls']:
        obstacles += bounds_walls(bounds)
    return World(name=name, description=description, start=start, goal=goal,
                 time_limit=time_limit, obstacles=obstacles, bounds=bounds,
                 stop_on_collision=stop_on_collision, stall_time=stall_time,
                 stall_radius=stall_radius)


# ---------------------------------------------------------------- files and names

def world_names():
    """Return the sorted names of the installed worlds (``worlds/<name>.yaml`` here)."""
    return sorted(path.stem for path in WORLDS_DIR.glob('*.yaml'))


def world_path(name):
    """Return the path of the installed world ``name`` (which may not exist)."""
    return WORLDS_DIR / f'{name}.yaml'


def load_world(path_or_name):
    """Load and validate a world from a YAML file path or an installed world's name."""
    candidate = Path(path_or_name)
    if not candidate.is_file():
        installed = world_path(str(path_or_name))
        if candidate.suffix in ('.yaml', '.yml') or not installed.is_file():
            raise WorldError(path_or_name, 'file', 'an existing world file or one of the '
                             'installed worlds (' + ', '.join(world_names()) + ')')
        candidate = installed
    try:
        with open(candidate, encoding='utf-8') as stream:
            document = yaml.safe_load(stream)
    except yaml.YAMLError as error:
        raise WorldError(path_or_name, 'file', 'valid YAML', str(error).replace('\n', ' '))
    except (UnicodeDecodeError, OSError) as error:
        raise WorldError(path_or_name, 'file', 'a readable UTF-8 YAML file', str(error))
    return world_from_dict(document, path=str(path_or_name))


def segment_outline(segment, arc_points=8):
    """Return the vertices of a segment's capsule outline (for drawing).

    Half circles of ``arc_points`` vertices about each end; a zero thickness gives the two ends.
    """
    (x0, y0), (x1, y1) = segment.start, segment.end
    h = 0.5 * segment.thickness
    if h == 0.0:
        return [(x0, y0), (x1, y1)]
    heading = math.atan2(y1 - y0, x1 - x0)
    arc = np.linspace(-0.5 * math.pi, 0.5 * math.pi, arc_points)
    ahead = [(x1 + h * math.cos(heading + a), y1 + h * math.sin(heading + a)) for a in arc]
    behind = [(x0 + h * math.cos(heading + math.pi + a), y0 + h * math.sin(heading + math.pi + a))
              for a in arc]
    return ahead + behind
