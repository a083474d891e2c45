"""The simulation loop: robot physics, moving obstacles, sensors, events and run metrics.

One ``step(u_left, u_right)`` is one control period: the wheel voltages are held (zero-order
hold) over ``control_period / physics_dt`` physics steps. After each physics step the obstacles
are placed at the new simulated time and the events are checked, in this order:

- collision: the robot disc touches an obstacle when the signed distance from its centre to the
  obstacle's boundary is below the robot radius (exact for circles, polygons and segments). A
  contact episode (consecutive physics steps in contact) counts once; its time and the contact
  point (the obstacle's boundary point nearest the centre) are stored. The first contact ends
  the run with outcome ``collided`` (unless the world says ``stop_on_collision: false`` or the
  constructor's ``stop_on_collision=False``; then contacts are only counted);
- goal: the centre within ``goal.tolerance`` of the goal ends the run with ``reached``;
- timeout: the simulated time reaching ``world.time_limit`` ends the run with ``timeout``; so
  does a stall, when the world sets ``stall_time``: the robot's centre has stayed within
  ``world.stall_radius`` of an anchor point for ``stall_time`` seconds (the anchor moves to
  the centre whenever the centre gets farther than that from it). Metric ``stalled`` tells
  the two timeouts apart. A robot stuck in a local minimum, standing or rocking in place,
  ends there instead of idling to the time limit.

The run stops at the physics step of its event (so the final time may fall between control
ticks); afterwards ``step`` does nothing. Everything is deterministic: no wall clock, and the
optional motor and sensor noise come from seeded generators (``RobotParams.noise_seed``).
``reset()`` puts the run back to its start, noise generators included.

Goals (a session, ``sim_world.goal_session``): ``set_goal(goal)`` makes ``goal`` (x, y,
tolerance) the one the events check, with ``world.time_limit`` counted from the current time,
and sets the outcome back to ``running``; ``clear_goal()`` leaves the robot with no goal, outcome
``idle``: physics, obstacles and contacts go on, and no goal, time limit or stall is checked.
``step`` advances while the outcome is ``running`` or ``idle``. ``Simulation(..., goal=None)``
starts idle; by default the run starts with the world's goal and its time limit from 0.

Laser scan: ``Simulation(..., scan=ScanParams(enabled=True, ...))`` adds one; ``scan()`` returns
its REP 117 ranges at the current tick (``sim_world.range_sensing``: the cones' ray code).
Without one (``scan=None``, the default, or a scan not enabled) nothing is cast for it and
``scan()`` returns None.

Broad phase: each obstacle's bounding circle (moved with the obstacle) gives a lower bound of its
distance (for segments the exact capsule distance, vectorised); a static obstacle measured exactly
at clearance ``c`` when the robot's odometer read ``s0`` is also at least ``c - (s - s0)`` away
now (the clearance is 1-Lipschitz in the centre and the centre moved at most ``s - s0``). One
numpy expression per physics step bounds all obstacles, and only those whose bound could touch
the robot or lower ``min_clearance`` are checked exactly, so the result is the same as checking
every one.
"""

import math

import numpy as np

from sim_world import geometry
from sim_world.dynamics import DiffDriveRobot
from fuzzy_apf_nav.robot.body import RobotParams
from fuzzy_apf_nav.robot.sensors import default_sensors
from sim_world.range_sensing import (noisy, noisy_scan, ray_angles, RayScene,
                                     SCAN_NOISE_STREAM, scan_origin, scan_ray_angles,
                                     scan_rep117, sensor_origin, to_rep117)
from sim_world.run_metrics import run_metrics
from sim_world.world import motion_offset, translated

RUNNING = 'running'
REACHED = 'reached'
COLLIDED = 'collided'
TIMEOUT = 'timeout'
IDLE = 'idle'
#: Outcomes in which ``step`` advances.
ACTIVE = (RUNNING, IDLE)


def check_control_period(control_period, physics_dt):
    """Return the physics steps per control period; ValueError if not a positive whole number."""
    substeps = control_period / physics_dt
    if control_period <= 0.0 or abs(substeps - round(substeps)) > 1e-9 or round(substeps) < 1:
        raise ValueError('control_period: expected a positive multiple of physics_dt '
                         f'({physics_dt}), got {control_period!r}')
    return int(round(substeps))


class Simulation:
    """A world, a robot and its range sensors advanced in lockstep with the controller."""

    def __init__(self, world, robot=RobotParams(), sensors=None, control_period=0.05,
                 stop_on_collision=None, goal='world', scan=None):
        """Place the robot at the world's start; check the events of time 0.

        ``stop_on_collision`` None takes the world's ``stop_on_collision``. ``goal`` is the
        first goal (x, y, tolerance attributes): ``'world'`` the world's, None none (idle).
        ``scan`` a ``ScanParams`` (used when ``enabled``) or None: the laser scan.
        """
        self.substeps = check_control_period(control_period, robot.physics_dt)
        self.world = world
        self.params = robot
        self.sensors = tuple(default_sensors() if sensors is None else sensors)
        self.scan_params = scan if scan is not None and scan.enabled else None
        self.control_period = float(control_period)
        self.stop_on_collision = (world.stop_on_collision if stop_on_collision is None
                                  else stop_on_collision)
        bounds = np.array([geometry.bounding_circle(o) for o in world.obstacles],
                          dtype=float).reshape(-1, 3)
        self._scene = RayScene(world.obstacles)
        self._bound_x, self._bound_y, self._bound_r = bounds.T.copy()
        # segments (long walls have useless bounding circles): exact capsule distances instead
        self._segments = np.array([i for i, o in enumerate(world.obstacles)
                                   if geometry.is_segment(o)], dtype=int)
        ends = np.array([(o.start, o.end) for o in world.obstacles if geometry.is_segment(o)],
                        dtype=float).reshape(-1, 2, 2)
        self._seg_start = ends[:, 0, :]
        self._seg_edge = ends[:, 1, :] - ends[:, 0, :]
        self._seg_length_sq = np.maximum(np.sum(self._seg_edge ** 2, axis=1), 1e-300)
        self._seg_half = np.array([0.5 * world.obstacles[i].thickness for i in self._segments])
        self._moving = [i for i, o in enumerate(world.obstacles) if o.motion is not None]
        self._static = np.array([o.motion is None for o in world.obstacles], dtype=bool)
        self._first_goal = world.goal if goal == 'world' else goal
        self.reset()

    def reset(self):
        """Put the robot back at the start at rest, time 0, metrics and noise restarted."""
        world = self.world
        self.robot = DiffDriveRobot(self.params, world.start.x, world.start.y, world.start.yaw)
        self.physics_steps = 0
        self.goal = None
        self.deadline = math.inf
        self.outcome = IDLE
        self.time_to_goal = None
        self.stalled = False
        self._anchor = (world.start.x, world.start.y, 0.0)
        if self._first_goal is not None:
            self._start_goal(self._first_goal)
        self.collisions = 0
        self.contacts = []
        self.min_clearance = math.inf
        self._in_contact = False
        self._offset_x = np.zeros(len(world.obstacles))
        self._offset_y = np.zeros(len(world.obstacles))
        self._snapshot = None
        self._ranges = None
        self._scan = None
        # exact clearance + odometer at the last exact check (static obstacles), -inf unknown
        self._measured = np.full(len(world.obstacles), -np.inf)
        # odometer reading below which no obstacle can need an exact check (static worlds)
        self._quiet_until = -math.inf
        self._move_obstacles()
        self._check_events()
        self.trajectory = [(self.time,) + self.robot.pose()]

    # ------------------------------------------------------------ goals

    def _start_goal(self, goal):
        self.goal = goal
        self.deadline = self.time + self.world.time_limit
        self.outcome = RUNNING
        self.time_to_goal = None
        self.stalled = False
        x, y = self.robot.x, self.robot.y
        self._anchor = (x, y, self.time)

    def set_goal(self, goal):
        """Make ``goal`` (x, y, tolerance) the goal, its time limit counted from now; check it."""
        self._start_goal(goal)
        self._check_goal(self.robot.x, self.robot.y)

    def clear_goal(self):
        """Leave the robot without a goal: outcome ``idle``, only physics and contacts go on."""
        self.goal = None
        self.deadline = math.inf
        self.outcome = IDLE

    @property
    def active(self):
        """Return True while ``step`` advances (outcome ``running`` or ``idle``)."""
        return self.outcome in ACTIVE

    # ------------------------------------------------------------ time and stepping

    @property
    def time(self):
        """Return the simulated seconds: an integer count of physics steps times ``physics_dt``."""
        return self.physics_steps * self.params.physics_dt

    def step(self, u_left, u_right):
        """Advance one control period with the wheel voltages held; no-op once the run ended."""
        if self.outcome not in ACTIVE:
            return
        self._snapshot = None
        self._ranges = None
        self._scan = None
        for _ in range(self.substeps):
            self.robot.step(u_left, u_right, self.params.physics_dt)
            self.physics_steps += 1
            if self._moving:
                self._move_obstacles()
            self._check_events()
            if self.outcome not in ACTIVE:
                break
        self.trajectory.append((self.time,) + self.robot.pose())

    def _move_obstacles(self):
        """Store each moving obstacle's translation at the current time."""
        t = self.time
        for index in self._moving:
            dx, dy = motion_offset(self.world.obstacles[index].motion, t)
            self._offset_x[index] = dx
            self._offset_y[index] = dy

    def _check_events(self):
        """Update clearance, contacts and the outcome for the current state.

        The distance to a moved obstacle is the distance from the centre moved back by the
        obstacle's translation to the shape as written. The bounding circles' lower bounds
        select the obstacles that can touch the robot or lower ``min_clearance``; only those
        are measured exactly, in index order.
        """
        radius = self.params.radius
        x, y = self.robot.x, self.robot.y
        odometer = self.robot.distance_travelled
        if odometer < self._quiet_until:
            self._check_goal(x, y)
            return
        local_x = x - self._offset_x
        local_y = y - self._offset_y
        lower = np.hypot(local_x - self._bound_x, local_y - self._bound_y) - self._bound_r - radius
        if len(self._segments):
            index = self._segments
            wx = local_x[index] - self._seg_start[:, 0]
            wy = local_y[index] - self._seg_start[:, 1]
            ex, ey = self._seg_edge[:, 0], self._seg_edge[:, 1]
            along = np.clip((wx * ex + wy * ey) / self._seg_length_sq, 0.0, 1.0)
            # a hair below the exact clearance, so rounding can never skip a needed check
            lower[index] = (np.hypot(wx - along * ex, wy - along * ey) - self._seg_half
                            - radius - 1e-9)
        lower = np.maximum(lower, self._measured - odometer - 1e-9)
        touching = None
        for index in np.flatnonzero((lower < 0.0) | (lower < self.min_clearance)).tolist():
            obstacle = self.world.obstacles[index]
            local = (float(local_x[index]), float(local_y[index]))
            clearance = geometry.signed_distance(local, obstacle) - radius
            lower[index] = clearance - 1e-9
            if self._static[index]:
                self._measured[index] = clearance + odometer
            if clearance < self.min_clearance:
                self.min_clearance = clearance
            if clearance < 0.0 and touching is None:
                contact = geometry.closest_point(local, obstacle)
                touching = (float(contact[0]) + x - local[0], float(contact[1]) + y - local[1])
        if touching is not None and not self._in_contact:
            self.collisions += 1
            self.contacts.append((self.time,) + touching)
            if self.stop_on_collision and self.outcome == RUNNING:
                self.outcome = COLLIDED
        self._in_contact = touching is not None
        if not self._moving and len(lower):
            # every lower bound falls at most as fast as the odometer grows (the centre moves
            # no farther than it drives): until it has grown by the slack, no obstacle can
            # come below zero or below the least clearance, so the checks can be skipped
            slack = float(np.min(lower)) - max(0.0, self.min_clearance)
            self._quiet_until = odometer + slack if slack > 0.0 else -math.inf
        self._check_goal(x, y)

    def _check_goal(self, x, y):
        """End the run as reached when the centre is inside the goal's tolerance circle."""
        if self.outcome == RUNNING:
            goal = self.goal
            if math.hypot(x - goal.x, y - goal.y) <= goal.tolerance:
                self.outcome = REACHED
                self.time_to_goal = self.time
            elif self._stalled_at(x, y):
                self.outcome = TIMEOUT
                self.stalled = True
            elif self.time >= self.deadline - 1e-9:
                self.outcome = TIMEOUT

    def _stalled_at(self, x, y):
        """Return True when the centre has stayed near its anchor for ``world.stall_time``."""
        stall_time = self.world.stall_time
        if stall_time is None:
            return False
        ax, ay, since = self._anchor
        if math.hypot(x - ax, y - ay) > self.world.stall_radius:
            self._anchor = (x, y, self.time)
            return False
        return self.time - since >= stall_time - 1e-9

    # ------------------------------------------------------------ accessors

    def pose(self):
        """Return the true pose ``(x, y, yaw)``."""
        return self.robot.pose()

    def odometry(self):
        """Return ``(x, y, yaw, v, omega)`` (ground truth, body velocity from wheel speeds)."""
        return self.robot.pose() + self.robot.body_velocity()

    def wheel_speeds(self):
        """Return ``(w_left, w_right)`` in rad/s."""
        return (self.robot.w_left, self.robot.w_right)

    def wheel_angles(self):
        """Return ``(angle_left, angle_right)`` in rad (not wrapped)."""
        return (self.robot.angle_left, self.robot.angle_right)

    def obstacles_now(self):
        """Return the obstacles as they stand at the current time (snapshots)."""
        if not self._moving:
            return tuple(self.world.obstacles)
        if self._snapshot is None:
            self._snapshot = tuple(
                translated(o, float(dx), float(dy)) if o.motion is not None else o
                for o, dx, dy in zip(self.world.obstacles, self._offset_x, self._offset_y))
        return self._snapshot

    def bounding_circles_now(self):
        """Return the obstacles' bounding circles ``(x, y, r)`` arrays at the current time."""
        return (self._bound_x + self._offset_x, self._bound_y + self._offset_y, self._bound_r)

    def ranges(self):
        """Return the current REP 117 readings ``{sensor name: range}`` (front, left, right).

        Computed once per tick (a copy is returned); a noisy sensor's draw is seeded with
        ``(noise_seed, physics step, sensor index)``.
        """
        if self._ranges is None:
            pose = self.robot.pose()
            obstacles = self.obstacles_now()
            seed = self.params.noise_seed
            bounds = self.bounding_circles_now()
            offsets = (self._offset_x, self._offset_y)
            origins = [sensor_origin(sensor, pose, self.params.radius) for sensor in self.sensors]
            directions = []
            for sensor in self.sensors:
                angles = ray_angles(sensor, pose[2])
                directions.append(np.column_stack([np.cos(angles), np.sin(angles)]))
            if len({len(d) for d in directions}) == 1:
                distances = self._scene.nearest(origins, directions,
                                                [sensor.max_range for sensor in self.sensors],
                                                offsets, bounds, obstacles)
            else:                       # sensors with different ray counts: one by one
                distances = [self._scene.nearest([o], [d], [sensor.max_range], offsets,
                                                 bounds, obstacles)[0]
                             for o, d, sensor in zip(origins, directions, self.sensors)]
            self._ranges = {}
            for index, (sensor, distance) in enumerate(zip(self.sensors, distances)):
                distance = noisy(distance, sensor, (seed, self.physics_steps, index))
                self._ranges[sensor.name] = to_rep117(distance, sensor)
        return dict(self._ranges)

    def scan(self):
        """Return the laser scan's REP 117 ranges now (float32 array, ray order), or None.

        None without a scan. Computed once per tick (a copy is returned): ray ``k`` leaves the
        mount point at ``yaw + mount_angle + scan_angles(scan)[k]``; a noisy scan's draws are
        seeded with ``(noise_seed, physics step, SCAN_NOISE_STREAM)``.
        """
        scan = self.scan_params
        if scan is None:
            return None
        if self._scan is None:
            pose = self.robot.pose()
            distances = self._scene.fan_distances(
                scan_origin(scan, pose), scan_ray_angles(scan, pose[2]), scan.max_range,
                (self._offset_x, self._offset_y) if self._moving else None,
                self.bounding_circles_now(), self.obstacles_now())
            distances = noisy_scan(distances, scan, (self.params.noise_seed,
                                                     self.physics_steps, SCAN_NOISE_STREAM))
            self._scan = scan_rep117(distances, scan)
        return self._scan.copy()

    @property
    def contact_point(self):
        """Return the ``(x, y)`` of the first contact, or ``None`` without collision."""
        return self.contacts[0][1:] if self.contacts else None

    def metrics(self):
        """Return the run's metrics record so far (``sim_world.run_metrics``).

        Measured at every physics step: ``min_clearance_m`` is the smallest gap seen at any
        of them, ``path_length_m`` the distance the robot's centre travelled.
        """
        return run_metrics(self.outcome, self.stalled, self.time_to_goal,
                           self.robot.distance_travelled, self.min_clearance, self.collisions,
                           self.time)
