"""A dynamic-window controller on the Fuzzy-APF's sensors: the benchmarks' reference baseline.

Not the paper's method: a textbook dynamic-window approach (Fox, Burgard and Thrun, 1997) on
exactly the sensors the Fuzzy-APF uses, so that the benchmark compares the paper's method with
a well-known local planner that sees no more than it does. One tick (:class:`DWA`):

1. **Obstacles**: the sensed obstacle map of the planner (``additions/sensed_map.py``: axis
   points of past returns, cleared along the rays) plus, for this tick, each finite reading as
   an arc of ``arc_points`` points across its cone at the reading's range (the cone's nearest
   return may lie anywhere across it). What it reads is ``sensor_input``
   (``robot/scan.py``, as the planner's and the fuzzy controller's): ``ranges`` the three
   cones, as above; ``scan`` a laser scan (``robot.scan.Scan``): the map takes its returns
   (``ObstacleMap.update_scan``) and this tick adds every finite return where its ray hit
   (:func:`scan_obstacles`); ``both`` the two together.
2. **Dynamic window**: linear speeds ``v`` in ``[v0 - a dt, v0 + a dt] & [0, v_max]`` and yaw
   rates ``w`` in ``[w0 - alpha dt, w0 + alpha dt] & [-w_max, w_max]`` around the last command
   ``(v0, w0)``, ``dt`` the control period, sampled on a ``v_samples x w_samples`` grid;
   ``v_max`` also falls as ``sqrt(2 a d)`` near the goal (``d`` its distance) to stop there.
3. **Rollout**: each sample held for ``horizon`` seconds (unicycle arcs, ``rollout_dt``
   steps); its clearance ``c`` is the smallest distance of the rollout's centres to the
   obstacle points minus the robot's radius. A sample is admissible when ``c > safety`` and it
   can still stop before the obstacle: ``v <= sqrt(2 a max(0, c - safety))``.
4. **Score** of an admissible sample: ``heading_weight * (1 - |e| / pi) + clearance_weight *
   min(c, clearance_cap) / clearance_cap + speed_weight * v / v_max``, ``e`` the angle from the
   rollout's final heading to the goal seen from its final position. The best one is the
   command. With none admissible the robot turns on the spot toward the cone reading farther.
5. **Recovery**: when the chosen speed falls below ``stuck_speed`` away from the goal (the
   dynamic window's local minimum: facing an obstacle with the goal behind it, where turning
   on the spot changes no rollout's clearance), the robot turns on the spot toward the side
   cone reading farther until the front cone reads more than ``front_clear`` (at most
   ``recovery_time`` seconds), then for ``recovery_time`` seconds scores with the heading
   weight scaled by ``recovery_heading``, so clearance and speed lead it past the obstacle.
   The cone readings steps 4 and 5 read are the cones' (``ranges``), the scan's cone
   sectors (``scan``: ``robot.scan.cone_readings``) or the nearer of the two (``both``), as
   the fuzzy controller reads them.

:func:`run_dwa_world` runs a world in-process with this controller as the ``cmd_vel`` source
and the same PID wheel loop (``WheelControlStep``) and simulator as ``closed_loop.run_world``.
"""

from dataclasses import dataclass
import math

import numpy as np

from fuzzy_apf_nav.basics.checks import check_fields, require_count
from fuzzy_apf_nav.robot.geometry import RobotGeometry
from fuzzy_apf_nav.robot.scan import cone_inputs, ray_layout, SensorInputSettings
from fuzzy_apf_nav.robot.sensors import reading_or_rim, SENSOR_NAMES
from fuzzy_apf_nav.additions.sensed_map import MapParams, ObstacleMap


@dataclass(frozen=True)
class DWAParams:
    """Limits, sampling and weights of :class:`DWA` (SI units)."""

    max_accel: float = 1.5
    max_alpha: float = 8.0
    max_omega: float = 2.5
    v_samples: int = 6
    w_samples: int = 15
    horizon: float = 1.5
    rollout_dt: float = 0.1
    safety: float = 0.05
    arc_points: int = 7
    heading_weight: float = 1.0
    clearance_weight: float = 0.2
    clearance_cap: float = 0.5
    speed_weight: float = 1.0
    memory_ttl: float = 10.0
    stuck_speed: float = 0.05
    recovery_time: float = 2.0
    recovery_heading: float = 0.1
    front_clear: float = 1.5
    turn_speed: float = 1.5

    def __post_init__(self):
        """Refuse non-positive limits and sample counts that are not integers >= 2."""
        check_fields(self, positive=('max_accel', 'max_alpha', 'max_omega', 'horizon',
                                     'rollout_dt', 'clearance_cap', 'memory_ttl'))
        for name in ('v_samples', 'w_samples', 'arc_points'):
            require_count(f'DWAParams.{name}', getattr(self, name), 2)


def cone_arcs(pose, ranges, geometry, points_per_cone):
    """Return the (N, 2) odom points of each finite reading spread across its cone.

    A reading ``r`` (``-inf`` and NaN as 0, ``robot.sensors.reading_or_rim``) of the cone
    mounted at angle ``m`` on the rim gives the points ``rim + r (cos a, sin a)`` for ``a``
    evenly across ``m +- fov / 2`` (plus the yaw).
    """
    x, y, yaw = pose
    out = []
    for name in SENSOR_NAMES:
        reading = reading_or_rim(ranges[name])
        if reading == math.inf or reading > geometry.max_range:
            continue
        reading = max(0.0, reading)
        mount = yaw + geometry.mounts[name]
        rim = np.array([x + geometry.radius * math.cos(mount),
                        y + geometry.radius * math.sin(mount)])
        angles = mount + np.linspace(-0.5, 0.5, points_per_cone) * geometry.fov
        out.append(rim + reading * np.column_stack([np.cos(angles), np.sin(angles)]))
    return np.concatenate(out) if out else np.zeros((0, 2))


def scan_obstacles(pose, scan):
    """Return the (N, 2) odom points of this tick's scan (a ``robot.scan.Scan``).

    Every finite return (within ``[range_min, range_max]``, ``robot.scan.ray_layout``) is a
    point where its ray hit: mount ``(mx, my, myaw)`` in ``base_link`` and ``pose`` (x, y,
    yaw) in odom. ``+inf`` rays give none; a ``-inf`` or NaN ray reads as 0 as a cone's does
    (``cone_arcs``, ``robot.sensors.reading_or_rim``): one point at the scan's origin, the
    mount. ValueError (``robot.scan.scan_refusal``'s reason) for a scan that cannot be read.
    """
    ranges, angles = ray_layout(scan)
    mx, my = float(scan.mount[0]), float(scan.mount[1])
    hit = np.isfinite(ranges)
    local = np.column_stack([mx + ranges[hit] * np.cos(angles[hit]),
                             my + ranges[hit] * np.sin(angles[hit])])
    if np.any(~hit & (ranges != math.inf)):
        local = np.vstack([local, [[mx, my]]])
    x, y, yaw = (float(v) for v in pose)
    c, s = math.cos(yaw), math.sin(yaw)
    return np.column_stack([x + c * local[:, 0] - s * local[:, 1],
                            y + s * local[:, 0] + c * local[:, 1]])


def rollouts(pose, v, w, horizon, dt):
    """Return the centres ``(S, K, 2)`` and final yaws ``(S,)`` of unicycle arcs held ``horizon``.

    ``v``, ``w`` are arrays of ``S`` samples; exact arcs (not Euler steps) at ``K`` times
    ``dt, 2 dt, ..., horizon``.
    """
    x, y, yaw = pose
    t = np.arange(1, int(round(horizon / dt)) + 1) * dt
    v, w = np.asarray(v, float)[:, None], np.asarray(w, float)[:, None]
    yaws = yaw + w * t
    straight = np.abs(w) < 1e-6
    safe_w = np.where(straight, 1.0, w)
    xs = np.where(straight, x + v * t * math.cos(yaw),
                  x + v / safe_w * (np.sin(yaws) - math.sin(yaw)))
    ys = np.where(straight, y + v * t * math.sin(yaw),
                  y - v / safe_w * (np.cos(yaws) - math.cos(yaw)))
    return np.stack([xs, ys], axis=-1), yaws[:, -1]


class DWA:
    """The dynamic-window controller of one tick: pose, ranges, goal -> ``cmd_vel`` (v, w).

    ``sensor_input`` (``ranges``, ``scan``, ``both``: ``robot.scan.SENSOR_INPUTS``) is what
    it reads (module text); ``scan`` and ``both`` need this tick's ``robot.scan.Scan``.
    """

    def __init__(self, params=None, geometry=None, control_period=0.05, sensor_input='ranges'):
        """Set up with :class:`DWAParams`, the robot geometry, the control period (s), the input.

        ValueError for a ``sensor_input`` not of ``robot.scan.SENSOR_INPUTS``.
        """
        self.params = params or DWAParams()
        self.geometry = geometry or RobotGeometry()
        self.control_period = float(control_period)
        self.sensor_input = SensorInputSettings(sensor_input).sensor_input
        # every point kept memory_ttl (no brief life for unconfirmed points: the baseline's
        # memory as it was measured)
        self.map = ObstacleMap(MapParams(ttl=self.params.memory_ttl, confirm_hits=0,
                                         free_window=0.0))     # no seen space: unused
        self.command = (0.0, 0.0)
        self.best = None
        self.recover_until = -math.inf
        self.turn_until = -math.inf
        self.turn_side = 1.0

    def window(self, goal_distance):
        """Return the sampled ``(v, w)`` arrays of the dynamic window around the last command."""
        p, dt = self.params, self.control_period
        v0, w0 = self.command
        v_top = min(self.geometry.max_speed, math.sqrt(2.0 * p.max_accel * goal_distance))
        v_low = min(max(0.0, v0 - p.max_accel * dt), v_top)
        v_high = min(max(v0 + p.max_accel * dt, v_low), v_top)
        w_low = max(-p.max_omega, w0 - p.max_alpha * dt)
        w_high = min(p.max_omega, w0 + p.max_alpha * dt)
        v, w = np.meshgrid(np.linspace(v_low, v_high, p.v_samples),
                           np.linspace(w_low, w_high, p.w_samples))
        return v.ravel(), w.ravel()

    def remember(self, pose, ranges, t, scan=None):
        """Fold this tick's readings into the memory map, as ``sensor_input`` says.

        ``ranges`` the cones' ``{name: reading}`` (unread with ``scan``), ``scan`` a
        ``robot.scan.Scan`` (read with ``scan`` and ``both``: ValueError if None or refused).
        """
        if self.sensor_input != 'ranges' and scan is None:
            raise ValueError(f'DWA: sensor_input {self.sensor_input!r} needs a scan, got none')
        self.map.update_inputs(pose, self.geometry, self.sensor_input, ranges, scan, t)

    def obstacles(self, pose, ranges, scan=None):
        """Return the (N, 2) odom points the rollouts are scored against (module text, 1).

        The memory map's points, then the cone arcs (``ranges``, ``both``), then the scan's
        points (``scan``, ``both``: :func:`scan_obstacles`).
        """
        parts = [self.map.points()]
        if self.sensor_input != 'scan':
            parts.append(cone_arcs(pose, ranges, self.geometry, self.params.arc_points))
        if self.sensor_input != 'ranges':
            parts.append(scan_obstacles(pose, scan))
        return np.concatenate(parts)

    def cones(self, ranges, scan=None):
        """Return the three cone readings the recovery reads ``{front, left, right}`` (REP 117).

        The cones' ``ranges``, the scan's cone sectors (``robot.scan.cone_readings``) or,
        with ``both``, the nearer per cone (``robot.scan.nearer_readings``).
        """
        return cone_inputs(self.sensor_input, ranges, scan, self.geometry)

    def clearances(self, pose, centres, points):
        """Return each rollout's clearance (m): nearest ``points`` to its ``centres``, less radius.

        ``centres`` (S, K, 2) of :func:`rollouts`; only points within reach of the horizon are
        looked at; ``+inf`` without any.
        """
        p, g = self.params, self.geometry
        reach = g.max_speed * p.horizon + g.radius + p.clearance_cap
        if len(points):
            near = points[np.hypot(points[:, 0] - pose[0], points[:, 1] - pose[1]) < reach]
        else:
            near = points
        if not len(near):
            return np.full(centres.shape[0], math.inf)
        from scipy.spatial import cKDTree   # here: only the dwa controller loads scipy
        gaps, _ = cKDTree(near).query(centres.reshape(-1, 2))
        return gaps.reshape(centres.shape[:2]).min(axis=1) - g.radius

    def __call__(self, pose, ranges, goal, t=0.0, scan=None):
        """Return ``cmd_vel`` (v, w) for ``pose`` (x, y, yaw), the three ranges and ``goal``.

        ``goal`` is (x, y, tolerance) or None (then the robot stops); ``t`` the tick time (s);
        ``scan`` this tick's ``robot.scan.Scan``, read with ``sensor_input`` ``scan`` or
        ``both`` (ValueError without one, or for one ``robot.scan.scan_refusal`` refuses) and
        unread with ``ranges``.
        """
        p, g = self.params, self.geometry
        self.remember(pose, ranges, t, scan)
        if goal is None:
            self.command = (0.0, 0.0)
            return self.command
        distance = math.hypot(goal[0] - pose[0], goal[1] - pose[1])
        v, w = self.window(distance)
        centres, final_yaw = rollouts(pose, v, w, p.horizon, p.rollout_dt)
        clearance = self.clearances(pose, centres, self.obstacles(pose, ranges, scan))
        admissible = (clearance > p.safety) & (
            v <= np.sqrt(2.0 * p.max_accel * np.maximum(0.0, clearance - p.safety)))
        turning = t < self.turn_until and _reading(
            self.cones(ranges, scan)['front']) <= p.front_clear
        if turning or not np.any(admissible):
            if not turning:
                self.turn_side = _freer_side(self.cones(ranges, scan))
            self.best = None
            self.command = (0.0, self.turn_side * p.turn_speed)
            return self.command
        if self.turn_until > -math.inf and t < self.turn_until + p.recovery_time:
            self.recover_until = max(self.recover_until, t + p.recovery_time)
            self.turn_until = -math.inf
        end = centres[:, -1, :]
        error = np.arctan2(goal[1] - end[:, 1], goal[0] - end[:, 0]) - final_yaw
        error = np.abs(np.arctan2(np.sin(error), np.cos(error)))
        heading_weight = p.heading_weight * (p.recovery_heading if t < self.recover_until else 1.0)
        score = (heading_weight * (1.0 - error / math.pi)
                 + p.clearance_weight * np.minimum(clearance, p.clearance_cap) / p.clearance_cap
                 + p.speed_weight * v / g.max_speed)
        score = np.where(admissible, score, -np.inf)
        self.best = int(np.argmax(score))
        self.command = (float(v[self.best]), float(w[self.best]))
        if self.command[0] < p.stuck_speed and distance > 2.0 * goal[2] \
                and t >= self.recover_until:
            self.turn_side = _freer_side(self.cones(ranges, scan))
            self.turn_until = t + p.recovery_time
        return self.command


def _freer_side(ranges):
    """Return +1 (turn left) if the left cone reads at least as far as the right, else -1."""
    return 1.0 if _reading(ranges['left']) >= _reading(ranges['right']) else -1.0


def _reading(value):
    """Return a range reading as a comparable distance (``+inf`` far, ``-inf``/NaN as 0)."""
    value = reading_or_rim(value)
    return 0.0 if value < 0.0 else value
