"""One control tick of each part of the navigation graph, in the form its messages carry.

The nodes and the in-process closed loop call exactly these steps, so both produce the same
trajectory. Each step takes and returns the values its topics carry (a yaw recovered from a
quaternion, the setpoint as a velocity vector), so that no rounding differs between the two.

- ``PlannerStep``: odometry and ranges -> desired velocity vector (heading and speed, eq. 1-12),
  through the sensed obstacle map (``additions/sensed_map.py``) and the local-minimum escape
  (``additions/escape.py``).
- ``CollisionAvoidanceStep``: desired velocity, odometry and ranges -> ``cmd_vel``: the fuzzy
  collision controller of section VII (mode ``fuzzy``) or a plain heading/speed tracker (mode
  ``follow``, for the APF baselines).
- ``WheelControlStep``: ``cmd_vel`` and wheel speeds -> wheel voltages (section V, eq. 13).
"""

from dataclasses import dataclass, field
import math

import numpy as np

from fuzzy_apf_nav.method.apf import APFParams, APFPlanner
from fuzzy_apf_nav.basics.checks import require_count, require_non_negative, require_positive
from fuzzy_apf_nav.additions.escape import Escape, EscapeParams
from fuzzy_apf_nav.method.fuzzy import FuzzyCollisionController, FuzzyParams
from fuzzy_apf_nav.basics.kinematics import wheels_to_body, wrap_angle
from fuzzy_apf_nav.additions.sensed_map import MapParams, ObstacleMap
from fuzzy_apf_nav.robot.geometry import RobotGeometry
from fuzzy_apf_nav.robot.sensors import SENSOR_NAMES
from fuzzy_apf_nav.method.pid import (DEFAULT_ANGLE_GAINS, DEFAULT_VELOCITY_GAINS,
                                      WheelVelocityController)

OBSTACLE_SOURCES = ('sensed', 'map')
MODES = ('follow', 'fuzzy')
#: Defaults of :class:`CollisionAvoidanceStep` (the fuzzy_controller node's parameters).
HEADING_GAIN, MAX_OMEGA, TURN_SPEED = 3.0, 4.0, 0.2
#: Defaults of the speed bound of :func:`contact_speed` (s, m).
TIME_GAP, CONTACT_MARGIN = 0.3, 0.06
#: Default time gap (s) of the speed floor of :class:`CollisionAvoidanceStep`.
FLOOR_GAP = 1.0
#: A fuzzy turn slower than this (rad/s) counts as "straight on" in the hand-over of the turn.
STRAIGHT_ON_TURN = 0.5
#: Defaults of the approach alarm of :class:`CollisionAvoidanceStep`: speed (m/s), margin (m),
#: hold (s).
APPROACH_SPEED, APPROACH_MARGIN, APPROACH_HOLD = 0.6, 0.05, 1.0
#: The alarm compares a side cone's reading with the one this long before (s), for readings
#: nearer than ``APPROACH_REACH`` (m), and speeds up only while the front cone reads beyond
#: ``APPROACH_FRONT`` (m).
APPROACH_WINDOW, APPROACH_REACH, APPROACH_FRONT = 0.3, 1.5, 0.5


@dataclass(frozen=True)
class PlannerConfig:
    """How the planner sees obstacles and escapes local minima.

    ``obstacle_source``: ``sensed`` (the obstacle map built from the range returns, the
    default) or ``map`` (the world's true obstacles, for comparison only; needs the world).
    ``sectors``: the sensed points within ``d0`` are reduced to the nearest one in each of
    ``sectors`` equal angular sectors around the robot, so that the repulsion of a wall does
    not grow with the number of returns it gave (each sector acts as one obstacle of eq. 3);
    points behind the robot's way to its target (more than 90 degrees off) are left out.
    ``tangential``: gain ``k`` of a component ``k R F_rep`` added to the force, ``R`` the
    rotation by 90 degrees toward the attraction's side (left when exactly opposed): near an
    obstacle the robot is steered around it instead of straight at it and back (0: off).
    Applied only with ``escape.enabled`` (``fuzzy_apf``); the baselines keep the paper's field.
    Off by default: gain 3 shortens ``paper_static`` (1.117 x shortest, no escape) but steers
    into a moving obstacle in ``paper_dynamic`` (docs/navigation.md).
    ``path_slide``: while the escape follows a map path, the component of the force against
    the way to the carrot is dropped (:func:`slide_heading`): the robot slides along a point
    in front instead of turning back from its path and round again. While the escape
    reports the robot ``stuck`` (``additions/escape.py``), the heading is the way to the carrot
    instead of the force's.
    ``passage_margin``: the passage rule of ``method/apf.py`` with a strip half as wide as the
    robot plus this margin (m): points beside the strip push sideways only. Applied only with
    ``escape.enabled`` (``fuzzy_apf``); negative: off.
    ``escape_source``: the points the escape searches its path through: ``sensed`` (the
    obstacle map, the default) or ``map`` (the surfaces of the world's true obstacles at the
    tick's time, ``sim_world.obstacle_truth``; for comparison only, it needs the world). It
    measures what the sensed map's errors cost the escape (docs/navigation.md).
    """

    obstacle_source: str = 'sensed'
    escape_source: str = 'sensed'
    sectors: int = 16
    tangential: float = 0.0
    passage_margin: float = 0.1
    path_slide: bool = True
    map: MapParams = field(default_factory=MapParams)
    escape: EscapeParams = field(default_factory=EscapeParams)

    def __post_init__(self):
        """Refuse unknown sources and sector counts that are not integers >= 1."""
        for name in ('obstacle_source', 'escape_source'):
            if getattr(self, name) not in OBSTACLE_SOURCES:
                raise ValueError(f'{name} must be one of {OBSTACLE_SOURCES}, '
                                 f'got {getattr(self, name)!r}')
        require_count('sectors', self.sectors, 1)
        if not math.isfinite(self.passage_margin):
            raise ValueError(f'passage_margin must be finite, got {self.passage_margin!r}')
        require_non_negative('tangential', self.tangential)


def nearest_per_sector(position, points, radius, sectors, ahead=None):
    """Return the nearest point of ``points`` within ``radius`` in each angular sector.

    With ``ahead`` (a direction (x, y)), only points less than 90 degrees off it count: an
    obstacle already passed (behind the robot's way to its target) no longer repels.
    """
    if not len(points):
        return points
    offsets = points - np.asarray(position, dtype=float)
    distances = np.hypot(offsets[:, 0], offsets[:, 1])
    inside = distances < radius
    if ahead is not None:
        inside &= offsets @ np.asarray(ahead, dtype=float) > 0.0
    if not np.any(inside):
        return points[:0]
    offsets, distances, candidates = offsets[inside], distances[inside], points[inside]
    sector = np.floor((np.arctan2(offsets[:, 1], offsets[:, 0]) + math.pi)
                      / (2.0 * math.pi) * sectors).astype(int) % sectors
    order = np.lexsort((distances, sector))
    first = np.ones(len(order), dtype=bool)
    first[1:] = sector[order][1:] != sector[order][:-1]
    return candidates[order[first]]


def slide_heading(force, way, heading):
    """Return the heading of ``force`` without its component against ``way`` (slide rule).

    While the robot follows a map path, ``way`` points to the carrot. A force with a component
    against it (a point in front pushing harder than the carrot pulls) would turn the robot
    around; once turned, the point is behind it and no longer repels (``nearest_per_sector``),
    the carrot pulls it round again, and the robot spins in place. Instead the backward
    component is dropped: the robot slides along what pushes it, across the way. ``heading``
    is returned unchanged when the force does not oppose the way, or is exactly opposed.
    """
    force = np.asarray(force, dtype=float)
    way = np.asarray(way, dtype=float)
    norm = float(np.hypot(way[0], way[1]))
    if norm == 0.0 or float(force @ way) >= 0.0:
        return heading
    way = way / norm
    side = force - float(force @ way) * way
    if float(np.hypot(side[0], side[1])) <= 1e-9 * max(1.0, float(np.hypot(*force))):
        return heading
    return math.atan2(side[1], side[0])


def with_tangential(plan, gain):
    """Return ``plan`` with ``gain R F_rep`` added to its force and heading (PlannerConfig)."""
    rep, att = plan.repulsive, plan.attractive
    turn = np.array([-rep[1], rep[0]])
    if float(turn @ att) < 0.0:
        turn = -turn
    force = plan.force + gain * turn
    if not np.any(force):
        return plan
    heading = math.atan2(force[1], force[0])
    return type(plan)(heading, plan.speed, force, plan.attractive, plan.repulsive)


class PlannerStep:
    """The APF planner of one tick: map update, escape target, then a desired velocity vector.

    ``__call__(pose, ranges, goal, t)``: the sensed map takes this tick's ranges (``t`` the tick
    time, s), the escape behaviour picks the point the attraction pulls to (the goal, or a
    sub-goal while escaping a local minimum), and ``APFPlanner.plan`` (eq. 1-12) gives heading
    and speed. The speed law always uses the true goal, so the robot slows and stops there.
    """

    def __init__(self, apf_params=None, geometry=None, config=None, truth=None):
        """Set up with APF parameters, robot geometry, a :class:`PlannerConfig` (and a truth).

        ``truth`` (``sim_world.obstacle_truth.TrueObstacles`` or any object with
        ``nearest_points(position, t)`` and ``surface_points(t)``, each an (N, 2) array) is
        used, and required, only with ``obstacle_source`` or ``escape_source`` ``map``.
        """
        self.geometry = geometry or RobotGeometry()
        self.planner = APFPlanner(apf_params or APFParams())
        self.config = config or PlannerConfig()
        for name in ('obstacle_source', 'escape_source'):
            if getattr(self.config, name) == 'map' and truth is None:
                raise ValueError(f"{name} 'map' needs the world's true obstacles")
        self.truth = truth
        self.map = ObstacleMap(self.config.map)
        self.escape = Escape(self.config.escape.for_radius(self.geometry.radius))
        self.last = None
        self.obstacles = np.zeros((0, 2))
        self.target = None

    def __call__(self, pose, ranges, goal, t=0.0):
        """Return the desired velocity (vx, vy) in odom; zero without a goal.

        ``pose`` is (x, y, yaw), ``goal`` (x, y, tolerance) or None, ``t`` the tick time (s).
        """
        g = self.geometry
        readings = [(g.mounts[name], ranges[name]) for name in SENSOR_NAMES]
        self.map.update(pose, readings, t, g.radius, g.fov, g.max_range)
        if goal is None:
            self.last = None
            self.escape.reset()
            return 0.0, 0.0
        position = (pose[0], pose[1])
        seen = self.map.seen if self.config.escape_source == 'sensed' else None
        self.target = self.escape.target(position, (goal[0], goal[1]), self.escape_points(t), t,
                                         seen)
        way = (self.target[0] - position[0], self.target[1] - position[1])
        if self.config.obstacle_source == 'map':
            points = self.truth.nearest_points(position, t)
        else:
            points = nearest_per_sector(position, self.map.points(), self.planner.params.d0,
                                        self.config.sectors, way)
        self.obstacles = points
        half_width = None
        if self.config.escape.enabled and self.config.passage_margin >= 0.0:
            half_width = g.radius + self.config.passage_margin
        plan = self.planner.plan(pose, (self.target[0], self.target[1], goal[2]), points,
                                 half_width)
        if self.config.tangential > 0.0 and self.config.escape.enabled and len(points):
            plan = with_tangential(plan, self.config.tangential)
        if self.escape.state == 'escape':
            speed = self.planner.speed(pose, goal, points)
            heading = plan.heading
            if self.escape.stuck:
                heading = math.atan2(way[1], way[0])
            elif self.config.path_slide:
                heading = slide_heading(plan.force, way, heading)
            plan = type(plan)(heading, speed, plan.force, plan.attractive, plan.repulsive)
        self.last = plan
        return plan.speed * math.cos(plan.heading), plan.speed * math.sin(plan.heading)

    def escape_points(self, t):
        """Return the points the escape plans through at time ``t`` (``escape_source``)."""
        if self.config.escape_source == 'sensed':
            return self.map.points()
        return self.truth.surface_points(t)


def contact_speed(ranges, geometry, time_gap, margin=0.0):
    """Return the highest forward speed that closes on no cone's return within ``time_gap``.

    A return at range ``r`` in a cone mounted at ``m`` (width ``fov``) may lie anywhere across
    the cone; driving forward at ``v`` closes on it at most at ``v cos(max(0, |m| - fov/2))``
    (``v`` for the front cone, ``0.87 v`` for the side cones at 60 degrees). So
    ``v <= (r - margin) / (time_gap cos(...))`` keeps the robot ``time_gap`` seconds from
    coming within ``margin`` of what any cone sees. The margin is for what the cone's reading
    overstates: a post touching the body between two cones is seen by neither cone's nearest
    ray, only by rays that hit its side farther out. REP 117: ``-inf`` (closer than the
    minimum range) counts as 0, ``+inf`` (nothing in range) and NaN (no valid reading) set no
    bound, nor does a cone that looks backward (``|m| - fov/2 >= 90`` degrees). ``inf`` when
    nothing bounds the speed.
    """
    cap = math.inf
    for name in SENSOR_NAMES:
        reading = float(ranges[name])
        if math.isnan(reading) or reading == math.inf:
            continue
        nearest = max(0.0, abs(math.remainder(geometry.mounts[name], 2.0 * math.pi))
                      - 0.5 * geometry.fov)
        if nearest >= 0.5 * math.pi:
            continue
        cap = min(cap, max(0.0, reading - margin) / (time_gap * math.cos(nearest)))
    return cap


class CollisionAvoidanceStep:
    """One tick of ``cmd_vel`` from the setpoint: fuzzy control (section VII) or a tracker.

    The tracker: ``omega = clip(heading_gain * angle_error, +-max_omega)``,
    ``v = speed * max(0, cos(angle_error))`` (turn first when the setpoint is behind).
    Mode ``follow`` (the APF baselines) is the tracker alone. Mode ``fuzzy`` (section VII:
    the fuzzy controller takes over when the sensors report a collision possibility and hands
    back to the APF path when they no longer do): with ``c`` the collision possibility (the
    largest ``possible`` degree of the three sensors, in [0, 1]) and ``(v_f, omega_f)`` the
    fuzzy command (72 rules on the ranges, the angle error and the speed demand),
    ``cmd = (1 - c) tracker + c (v_f, omega_f)``: a continuous hand-over, no switching.
    The fuzzy turn's share of ``omega`` is further scaled by ``min(1, v_f / turn_speed)``: a
    fuzzy turn steers a robot that drives; when the fuzzy rules stop it, the turn in place
    (harmless with a disc footprint) is the tracker's, toward the setpoint. Without this, a
    setpoint just inside 90 degrees with a side obstacle deadlocked: the fuzzy rules turned
    the robot away past 90 degrees, the tracker turned it back, and it stood there.
    Last, in mode ``fuzzy``, ``v`` is capped by :func:`contact_speed` with ``time_gap`` (s;
    0: off) and ``contact_margin`` (m): where the fuzzy rules for a goal on one side and an
    obstacle on the same side cancel to "straight on, fast", the robot drove into a post at
    45 degrees. When the cap holds the robot below the fuzzy speed while the fuzzy rules
    steer straight on (a turn below ``STRAIGHT_ON_TURN``), the fuzzy turn's share is that of
    the capped speed: the rules drive "straight on" between two posts, the cap stops the
    robot, and without the tracker's turn toward the setpoint it stood there for good. A
    fuzzy turn away from the near side keeps its full share (handed to the tracker too, the
    robot turned toward the setpoint and the near side, and crept into surfaces right beside
    a sensor, outside its cone).

    **Approach alarm** (mode ``fuzzy``, when the tick's time ``t`` is given;
    :class:`ApproachAlarm`): a side cone whose reading, nearer than ``APPROACH_REACH``, fell
    over the last ``APPROACH_WINDOW`` seconds by more than the commanded motion explains (the
    commanded speed times the time, plus the rim's turn ``radius |d yaw|``) plus
    ``approach_margin`` raises it. For ``approach_hold`` seconds after, while the setpoint
    asks for motion and the front cone reads beyond ``APPROACH_FRONT``, the speed is at least
    ``min(approach_speed, cap)`` (the speed bound still caps it). It rises for a mover coming
    closer by itself, which hits a slow robot from the side or from behind where no cone
    looks; but also while the robot brakes beside a surface (its speed lags the command, so
    the surface closes faster than the command says) and when a turn sweeps a cone onto a
    nearer surface. So it mostly keeps the robot from braking below ``approach_speed`` near
    side surfaces (in a static fence world it held 633 of 1200 ticks). Measured
    (docs/navigation.md): more worlds reached on every suite, fewer collisions with movers;
    the same rule against the robot's true motion (odometry) instead of the command, a mover
    detector proper, gained nothing beyond the spread. ``approach_speed`` 0: off.
    """

    def __init__(self, fuzzy_params=None, geometry=None, mode='fuzzy', heading_gain=HEADING_GAIN,
                 max_omega=MAX_OMEGA, turn_speed=TURN_SPEED, time_gap=TIME_GAP,
                 contact_margin=CONTACT_MARGIN, floor_gap=FLOOR_GAP,
                 approach_speed=APPROACH_SPEED, approach_margin=APPROACH_MARGIN,
                 approach_hold=APPROACH_HOLD):
        """Set up with membership parameters (``FuzzyParams``), the geometry and the mode.

        ``heading_gain`` (1/s) and ``max_omega`` (rad/s) are the tracker's; ``turn_speed``
        (m/s) the fuzzy speed from which the fuzzy turn has its full share. Each must be
        finite and > 0. ``time_gap`` (s) and ``contact_margin`` (m), finite and >= 0, bound
        the speed by the ranges (:func:`contact_speed`); ``floor_gap`` (s, finite and >= 0;
        0: off) is the time gap of the speed floor; ``approach_speed`` (m/s),
        ``approach_margin`` (m) and ``approach_hold`` (s), finite and >= 0, set the approach
        alarm (``approach_speed`` 0: off).
        """
        if mode not in MODES:
            raise ValueError(f'mode must be one of {MODES}, got {mode!r}')
        self.geometry = geometry or RobotGeometry()
        self.mode = mode
        for name, value in (('heading_gain', heading_gain), ('max_omega', max_omega),
                            ('turn_speed', turn_speed)):
            require_positive(name, value)
        self.heading_gain = float(heading_gain)
        self.max_omega = float(max_omega)
        self.turn_speed = float(turn_speed)
        require_non_negative('time_gap', time_gap)
        require_non_negative('contact_margin', contact_margin)
        self.time_gap = float(time_gap)
        self.contact_margin = float(contact_margin)
        require_non_negative('floor_gap', floor_gap)
        self.floor_gap = float(floor_gap)
        for name, value in (('approach_speed', approach_speed),
                            ('approach_margin', approach_margin),
                            ('approach_hold', approach_hold)):
            require_non_negative(name, value)
        self.approach_speed = float(approach_speed)
        self.approach_margin = float(approach_margin)
        self.approach_hold = float(approach_hold)
        self.approach = ApproachAlarm(self.geometry.radius)
        self.fuzzy_params = fuzzy_params or FuzzyParams()
        self.controller = FuzzyCollisionController(
            self.fuzzy_params, max_speed=self.geometry.max_speed,
            wheel_separation=self.geometry.wheel_separation) if mode == 'fuzzy' else None
        self.info = None

    def __call__(self, desired, yaw, ranges, t=None):
        """Return ``cmd_vel`` (v, omega) from the desired velocity vector and the robot's yaw.

        The setpoint's speed is capped at the robot's ``max_speed``. ``t`` is the tick's time
        (s; None: no approach alarm).
        """
        v, omega = self._command(desired, yaw, ranges)
        if self.mode != 'fuzzy' or t is None or self.approach_speed <= 0.0:
            return v, omega
        alarm = self.approach.update(t, yaw, ranges, self.approach_margin, self.approach_hold)
        if alarm and math.hypot(desired[0], desired[1]) > 0.0 \
                and float(ranges['front']) > APPROACH_FRONT:
            v = max(v, min(self.approach_speed, self._speed_cap(ranges)))
        self.approach.commanded = v
        return v, omega

    def _command(self, desired, yaw, ranges):
        """Return ``cmd_vel`` of the class text but the approach alarm."""
        speed = min(math.hypot(desired[0], desired[1]), self.geometry.max_speed)
        if speed <= 0.0:
            self.info = None
            return 0.0, 0.0
        angle_error = wrap_angle(math.atan2(desired[1], desired[0]) - yaw)
        omega = min(max(self.heading_gain * angle_error, -self.max_omega), self.max_omega)
        v = speed * max(0.0, math.cos(angle_error))
        if self.mode == 'follow':
            return v, omega
        demand = min(1.0, speed / self.geometry.max_speed)
        v_fuzzy, omega_fuzzy, self.info = self.controller.command(ranges, angle_error, demand)
        weight = self.info['collision_possibility']
        cap = self._speed_cap(ranges)
        if abs(angle_error) <= 0.5 * math.pi:
            floor = self._speed_floor(v, ranges)
            v = max((1.0 - weight) * v + weight * v_fuzzy, floor)
            driven = v_fuzzy if abs(omega_fuzzy) >= STRAIGHT_ON_TURN else min(v_fuzzy, cap)
            driven = max(driven, floor)
            turn_weight = weight * min(1.0, max(0.0, driven) / self.turn_speed)
            omega = (1.0 - turn_weight) * omega + turn_weight * omega_fuzzy
        # else the setpoint is behind: the robot turns in place toward it as the tracker says
        # (turning in place cannot hit anything with a disc footprint). Blended with a fuzzy
        # turn the other way the two would cancel and the robot would stand still; and the
        # fuzzy speed belongs to the fuzzy turn (away from the near side): driven with the
        # tracker's turn instead, it ran the robot into what the fuzzy rules were avoiding.
        return float(min(v, cap)), float(omega)

    def _speed_cap(self, ranges):
        """Return the speed bound of the class text (``inf`` with ``time_gap`` 0: off)."""
        if self.time_gap <= 0.0:
            return math.inf
        return contact_speed(ranges, self.geometry, self.time_gap, self.contact_margin)

    def _speed_floor(self, tracker_speed, ranges):
        """Return the speed floor of the class text (-inf when off or a cone reads too close)."""
        if self.floor_gap <= 0.0:
            return -math.inf
        for name in SENSOR_NAMES:
            reading = float(ranges[name])
            if reading < self.fuzzy_params.possible_full:     # -inf too; NaN compares False
                return -math.inf
        return min(tracker_speed, contact_speed(ranges, self.geometry, self.floor_gap,
                                                self.contact_margin))


class ApproachAlarm:
    """Whether a side cone's reading falls faster than the commanded motion explains.

    Keeps, per tick, the side cones' readings and the most a static surface would have come
    closer since the tick before if the robot drove as commanded: ``commanded * dt + radius
    |d yaw|`` (``commanded``, set by the caller, is the forward speed it sent last). The alarm
    rises when a reading nearer than ``APPROACH_REACH`` is lower than the one
    ``APPROACH_WINDOW`` seconds before by more than the sum of those over the window plus
    ``margin``, and holds for ``hold`` seconds. A time that does not increase starts the
    record afresh.
    """

    SIDES = ('left', 'right')

    def __init__(self, radius):
        """Start with no record, for a robot of ``radius`` (m: the sensors' rim)."""
        self.radius = float(radius)
        self.commanded = 0.0
        self.history = []      # (t, {side: reading}, most a static surface closed since before)
        self.until = -math.inf
        self._last = None      # (t, yaw) of the previous tick

    def update(self, t, yaw, ranges, margin, hold):
        """Add the tick at time ``t`` (s); return True while the alarm holds."""
        t = float(t)
        if self._last is None or not t > self._last[0]:
            self.history.clear()
            self.until = -math.inf
            closed = 0.0
        else:
            closed = (abs(self.commanded) * (t - self._last[0])
                      + self.radius * abs(math.remainder(yaw - self._last[1], 2.0 * math.pi)))
        self._last = (t, yaw)
        self.history.append((t, {side: float(ranges[side]) for side in self.SIDES}, closed))
        while len(self.history) > 1 and t - self.history[1][0] >= APPROACH_WINDOW - 1e-9:
            self.history.pop(0)
        then, before, _ = self.history[0]
        if t - then >= APPROACH_WINDOW - 1e-9:
            own = sum(h[2] for h in self.history[1:])
            now = self.history[-1][1]
            for side in self.SIDES:
                if (math.isfinite(before[side]) and math.isfinite(now[side])
                        and now[side] < APPROACH_REACH
                        and before[side] - now[side] > own + margin):
                    self.until = t + hold
        return t <= self.until + 1e-9


class WheelControlStep:
    """The two PID loops of Fig. 6 of one tick: cmd_vel -> wheel voltages."""

    def __init__(self, control_period=0.05, velocity_gains=DEFAULT_VELOCITY_GAINS,
                 angle_gains=DEFAULT_ANGLE_GAINS, geometry=None, max_voltage=12.0,
                 motor_gain=2.0):
        """Set up both loops with gains (kp, ki, kd) for the control period."""
        self.geometry = geometry or RobotGeometry()
        self.controller = WheelVelocityController(
            velocity_gains, angle_gains, control_period, max_voltage=max_voltage,
            wheel_radius=self.geometry.wheel_radius,
            wheel_separation=self.geometry.wheel_separation, motor_gain=motor_gain)

    def __call__(self, cmd, wheel_speeds):
        """Return (u_left, u_right) in volts for ``cmd`` (v, omega) and wheel speeds (rad/s)."""
        v_meas, omega_meas = wheels_to_body(wheel_speeds[0], wheel_speeds[1],
                                            self.geometry.wheel_radius,
                                            self.geometry.wheel_separation)
        u_left, u_right = self.controller.update(cmd[0], cmd[1], v_meas, omega_meas)
        return float(u_left), float(u_right)
