"""The simulation loop: robot physics, moving obstacles, sensors, events and run metrics.

One ``step(u_left, u_right)`` is one control period: the wheel voltages are held (zero-order
hold) over ``control_period / physics_dt`` physics steps. After each physics step the obstacles
are placed at the new simulated time and the events are checked, in this order:

- collision: the robot disc touches an obstacle when the signed distance from its centre to the
  obstacle's boundary is below the robot radius (exact for circles and polygons). A contact
  episode (consecutive physics steps in contact) counts once; its time and the contact point
  (the obstacle's boundary point nearest the centre) are stored. The first contact ends the run
  with outcome ``collided`` (unless ``stop_on_collision=False``, then contacts are only counted);
- goal: the centre within ``goal.tolerance`` of the goal ends the run with ``reached``;
- timeout: the simulated time reaching ``world.time_limit`` ends the run with ``timeout``.

The run stops at the physics step of its event (so the final time may fall between control
ticks); afterwards ``step`` does nothing. Everything is deterministic: no randomness, no wall
clock.
"""

import math

from sim_world import geometry
from sim_world.robot import DiffDriveRobot, RobotParams
from sim_world.sensors import default_sensors, read_range
from sim_world.world import motion_position, obstacles_at

RUNNING = 'running'
REACHED = 'reached'
COLLIDED = 'collided'
TIMEOUT = 'timeout'


class Simulation:
    """A world, a robot and its range sensors advanced in lockstep with the controller."""

    def __init__(self, world, robot=RobotParams(), sensors=None, control_period=0.05,
                 stop_on_collision=True):
        """Place the robot at the world's start; check the events of time 0."""
        substeps = control_period / robot.physics_dt
        if control_period <= 0.0 or abs(substeps - round(substeps)) > 1e-9 or round(substeps) < 1:
            raise ValueError('control_period: expected a positive multiple of physics_dt '
                             f'({robot.physics_dt}), got {control_period!r}')
        self.world = world
        self.params = robot
        self.sensors = tuple(default_sensors() if sensors is None else sensors)
        self.control_period = float(control_period)
        self.substeps = int(round(substeps))
        self.stop_on_collision = stop_on_collision
        self.robot = DiffDriveRobot(robot, world.start.x, world.start.y, world.start.yaw)
        self.physics_steps = 0
        self.outcome = RUNNING
        self.time_to_goal = None
        self.collisions = 0
        self.contacts = []
        self.min_clearance = math.inf
        self._in_contact = False
        self._bounding_circles = [geometry.bounding_circle(o) for o in world.obstacles]
        self._moving = any(obstacle.motion is not None for obstacle in world.obstacles)
        self._offsets = [(0.0, 0.0)] * len(world.obstacles)
        self._snapshot = None
        self._move_obstacles()
        self._check_events()
        self.trajectory = [(self.time,) + self.robot.pose()]

    # ------------------------------------------------------------ time and stepping

    @property
    def time(self):
        """Return the simulated seconds: an integer count of physics steps times ``physics_dt``."""
        return self.physics_steps * self.params.physics_dt

    def step(self, u_left, u_right):
        """Advance one control period with the wheel voltages held; no-op once the run ended."""
        if self.outcome != RUNNING:
            return
        for _ in range(self.substeps):
            self.robot.step(u_left, u_right, self.params.physics_dt)
            self.physics_steps += 1
            if self._moving:
                self._move_obstacles()
            self._check_events()
            if self.outcome != RUNNING:
                break
        self.trajectory.append((self.time,) + self.robot.pose())

    def _move_obstacles(self):
        """Store each obstacle's translation ``p(t) - waypoints[0]`` at the current time."""
        self._snapshot = None
        for index, obstacle in enumerate(self.world.obstacles):
            if obstacle.motion is not None:
                x, y = motion_position(obstacle.motion, self.time)
                x0, y0 = obstacle.motion.waypoints[0]
                self._offsets[index] = (x - x0, y - y0)

    def _check_events(self):
        """Update clearance, contacts and the outcome for the current state.

        The distance to a moved obstacle is the distance from the centre moved back by the
        obstacle's translation to the shape as written. A bounding circle gives a lower bound of
        that distance; an obstacle whose bound can neither touch the robot nor lower
        ``min_clearance`` is skipped, so the result is the same as checking every one exactly.
        """
        radius = self.params.radius
        touching = None
        for obstacle, (bx, by, b_radius), (dx, dy) in zip(
                self.world.obstacles, self._bounding_circles, self._offsets):
            local = (self.robot.x - dx, self.robot.y - dy)
            lower_bound = math.hypot(local[0] - bx, local[1] - by) - b_radius - radius
            if lower_bound >= 0.0 and lower_bound >= self.min_clearance:
                continue
            clearance = geometry.signed_distance(local, obstacle) - radius
            self.min_clearance = min(self.min_clearance, clearance)
            if clearance < 0.0 and touching is None:
                contact = geometry.closest_point(local, obstacle)
                touching = (float(contact[0]) + dx, float(contact[1]) + dy)
        if touching is not None and not self._in_contact:
            self.collisions += 1
            self.contacts.append((self.time,) + touching)
            if self.stop_on_collision:
                self.outcome = COLLIDED
        self._in_contact = touching is not None
        if self.outcome == RUNNING:
            goal = self.world.goal
            if math.hypot(self.robot.x - goal.x, self.robot.y - goal.y) <= goal.tolerance:
                self.outcome = REACHED
                self.time_to_goal = self.time
            elif self.time >= self.world.time_limit - 1e-9:
                self.outcome = TIMEOUT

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
        if self._snapshot is None:
            self._snapshot = obstacles_at(self.world.obstacles, self.time)
        return self._snapshot

    def ranges(self):
        """Return the current REP 117 readings ``{sensor name: range}`` (front, left, right)."""
        pose = self.robot.pose()
        obstacles = self.obstacles_now()
        return {sensor.name: read_range(sensor, pose, self.params.radius, obstacles)
                for sensor in self.sensors}

    @property
    def contact_point(self):
        """Return the ``(x, y)`` of the first contact, or ``None`` without collision."""
        return self.contacts[0][1:] if self.contacts else None

    def metrics(self):
        """Return the run's metrics, in simulated seconds and SI units.

        ``min_clearance_m`` is the smallest robot-disc-to-obstacle gap seen at any physics step
        (negative once in contact, ``inf`` in a world without obstacles); ``time_to_goal_s`` is
        ``None`` unless the goal was reached.
        """
        return {
            'outcome': self.outcome,
            'time_to_goal_s': self.time_to_goal,
            'path_length_m': self.robot.distance_travelled,
            'min_clearance_m': self.min_clearance,
            'collisions': self.collisions,
            'sim_time_s': self.time,
        }
