"""The simulator node: steps ``sim_world.simulation.Simulation``, speaks its state as topics.

One file, in the spirit of nav2_loopback_sim. The node owns the simulated clock: it publishes
``/clock``, ``/ground_truth/pose`` and every sensor at each control tick. In lockstep mode (the
default) it advances to the next tick only when the wheel command stamped with the current tick's
time has arrived; if that takes longer than ``step_timeout`` (wall seconds) it says so and
publishes the tick again. In real time mode it advances on a wall timer at ``real_time_factor``
times real time, holding the last wheel command; ticks that fall behind the wall clock are caught
up (at most ``MAX_CATCH_UP`` per timer call), so the factor holds on average. There, a wheel
command older than ``command_timeout`` simulated seconds is replaced by zero volts, logged once
when it starts and once when fresh commands return, so a lost or lagging controller never leaves
the robot driving. A command's age runs from its stamp, the tick it answers (the pid controller
stamps its answer with the joint states' tick), so a command computed from inputs that waited in
a starved controller's queue is as stale as its inputs, however recently it arrived; an
unstamped command (stamp 0, ``ros2 topic pub``) or one stamped ahead of the clock (a clock
other than the simulated one) ages from its arrival. No command for that long is stale too
(the pid controller hung or died). A non-finite wheel command counts as zero volts.

Session mode (``session: true``, the default of ``ros2 launch`` and ``fuzzy-apf-nav session``): the
robot starts with no goal and waits; each goal the planner takes (``apf/goal``, latched, an
empty frame: none) starts a goal whose ``time_limit`` counts from its arrival, preempting one
under way; a reached goal leaves the robot waiting for the next. A goal that ends ``timeout``
or ``collided`` is called off on ``goal_pose`` (an empty frame, the planner's cancel), so the
robot stops. Each goal's record (``sim_world.goal_session``) is on ``sim/status`` as a status
named ``goal N`` whose message is its outcome. Without ``session`` the world's goal is the
one goal, from time 0.

Services (std_srvs/Trigger): ``/sim/pause``, ``/sim/resume`` (the first resume of a
``start_paused`` node publishes tick 0) and ``/sim/reset`` (back to the world's start at time 0;
the simulated clock jumps back, so the navigation nodes must be restarted or accept it).

Start (``start_subscribers``, ``sim_world.start_gate``): tick 0 is held until each listed
writer has matched its readers, at most ``start_timeout`` wall seconds (then it starts with one
warning naming the writers short of readers); the launcher lists the graph's readers, so no
node's first tick is lost to a match that came late.

Laser scan (``sensors.scan.enabled``, off by default): ``sensor_msgs/LaserScan`` on ``scan``
(sensor-data QoS) on every ``sensors.scan.publish_every``-th tick, stamped with the tick, in
frame ``sensors.scan.frame_id`` (its static TF at the mount, ``sim_world.live_tf``): the ranges
of ``Simulation.scan()``, ``angle_min``/``angle_max``/``angle_increment`` of
``robot.scan.scan_angles``, ``scan_time`` = ``control_period * publish_every``,
``time_increment`` 0 (all rays at the tick).

Markers (Foxglove, RViz; ``fuzzy_apf_nav.ros.markers``; ``marker_every`` 0: none at all): what
never changes goes once, at start, on ``markers/static`` (reliable, transient local, depth 1: a
viewer that subscribes late with transient-local durability still gets it): the static
obstacles and the goal. ``markers`` (reliable, volatile) carries, on every
``marker_every``-th tick, the robot, its cones, its path and each moving obstacle only when it
stands elsewhere than in the marker last sent of it (after a reset every moving one again).

Every robot, motor and sensor constant is a parameter (``robot.*``, ``motor.*``,
``sensors.<name>.*``, ``sensors.scan.*``). :data:`PARAMETERS` lists every parameter the node
declares; the table with defaults and ranges is docs/parameters.md (generated from it).
"""

from array import array
from dataclasses import dataclass
import math

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState, LaserScan, Range
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from fuzzy_apf_nav.basics.kinematics import quaternion_from_yaw
from fuzzy_apf_nav.basics.schema import check_settings, Group, setting
from fuzzy_apf_nav.ros import markers
from fuzzy_apf_nav.ros.lean_node import LeanNode
from fuzzy_apf_nav.ros.node_tools import (EpisodeLog, INPUT_TIMEOUT, LATCHED_QOS, ParameterSet,
                                          RELIABLE_QOS, run, SENSOR_QOS, stamp_ns)
from fuzzy_apf_nav.robot.scan import scan_angles
from fuzzy_apf_nav.robot.sensors import ScanParams
from fuzzy_apf_nav.ros.robot_parameters import cone_groups, robot_group
from sim_world.goal_session import GoalSession, SessionGoal
from sim_world.live_tf import LiveTF
from sim_world.simulation import COLLIDED, Simulation, TIMEOUT
from sim_world.start_gate import parse_start_subscribers, StartGate
from sim_world.world import load_world

WHEEL_JOINTS = ['left_wheel_joint', 'right_wheel_joint']
#: Real time: the most ticks one timer call may run to catch up with the wall clock.
MAX_CATCH_UP = 10
STATUS_LEVEL = {'running': DiagnosticStatus.OK, 'reached': DiagnosticStatus.OK,
                'idle': DiagnosticStatus.OK, 'timeout': DiagnosticStatus.WARN,
                'collided': DiagnosticStatus.ERROR}
#: Goal outcomes after which the session calls the goal off, so the navigation stops.
CALLED_OFF = (TIMEOUT, COLLIDED)


@dataclass(frozen=True)
class SimulatorSettings:
    """The simulator's own parameters: world, stepping, timeouts, frames, markers."""

    world: str = setting('paper_static', 'world to simulate: an installed name or a YAML path',
                         read_only=True)
    lockstep: bool = setting(True, 'advance only when the wheel command of the current tick '
                             'arrived', read_only=True)
    real_time_factor: float = setting(1.0, 'simulated seconds per wall second in real-time mode',
                                      low=0.01, high=1000.0)
    control_period: float = setting(0.05, 'seconds between ticks (sensor and control rate)',
                                    low=0.001, high=1.0, read_only=True)
    step_timeout: float = setting(2.0, 'lockstep: wall seconds to wait for a wheel command',
                                  low=0.01, high=600.0)
    command_timeout: float = setting(INPUT_TIMEOUT, 'real time: a wheel command older than this '
                                     '(simulated s, from its stamp) is replaced by zero volts',
                                     low=0.01, high=600.0)
    start_paused: bool = setting(False, 'wait for the resume service before the first tick')
    session: bool = setting(False, 'interactive session: no goal at start, goal after goal from '
                            'apf/goal, each time limit from the goal\'s arrival', read_only=True)
    odom_frame: str = setting('odom', 'world-fixed frame', read_only=True)
    base_frame: str = setting('base_link', 'robot body frame', read_only=True)
    marker_every: int = setting(2, 'publish /markers on every k-th tick (0: no markers at '
                                'all, markers/static neither)', low=0, high=1000)
    start_subscribers: str = setting('', "hold tick 0 until each writer 'TOPIC=N,...' has "
                                     "matched N readers ('': do not wait)", read_only=True)
    start_timeout: float = setting(10.0, 'wall seconds tick 0 waits for start_subscribers, '
                                   'then starts with a warning', low=0.0, high=600.0)

    def __post_init__(self):
        """Refuse a value outside its schema."""
        check_settings(self)


#: The simulator's parameters: its own, the robot's (``robot.*``, ``motor.*``, ``physics_dt``,
#: ``noise_seed``), the three cones' (``sensors.<name>.*``) and the laser scan's
#: (``sensors.scan.*``).
PARAMETERS = (Group(SimulatorSettings), robot_group(), *cone_groups(),
              Group(ScanParams, 'sensors.scan.'))


def time_msg(t_ns):
    """Return a builtin_interfaces/Time for ``t_ns`` nanoseconds."""
    msg = ClockMsg().clock
    msg.sec, msg.nanosec = divmod(int(t_ns), 1_000_000_000)
    return msg


class Simulator(LeanNode):
    """Publish the robot's clock, odometry, ranges and wheel states; take wheel voltages."""

    def __init__(self):
        """Load the world and set up topics, services and the stepping timer."""
        super().__init__('simulator')
        params = ParameterSet(self)
        settings, robot, *cones, scan = [params.declare_group(group) for group in PARAMETERS]
        self.sensors = tuple(cones)
        self.scan = scan if scan.enabled else None
        self.lockstep = settings.lockstep
        self.real_time_factor = settings.real_time_factor
        self.step_timeout = settings.step_timeout
        self.command_timeout_ns = int(1e9 * settings.command_timeout)
        self.session = settings.session
        self.frame_odom = settings.odom_frame
        self.frame_base = settings.base_frame
        self.marker_every = settings.marker_every
        self.world = load_world(settings.world)
        self.sim = Simulation(self.world, robot=robot, sensors=self.sensors,
                              control_period=settings.control_period,
                              goal=None if self.session else 'world', scan=self.scan)
        self.goals = GoalSession(self.sim, keep_going=self.session)
        self.paused = settings.start_paused
        self.command = (0.0, 0.0)
        self.command_time = self.command_received = 0
        self.faults = EpisodeLog(self.get_logger())
        self.waiting_since = None
        self.published = 0
        self.republished = 0
        self.tick = 0
        self.anchor = None
        self.trail = markers.PathTrail(min_spacing=0.05)
        #: moving obstacles: index -> the shape its last marker drew
        self.drawn = {}
        self.moving = [index for index, obstacle in enumerate(self.world.obstacles)
                       if obstacle.motion is not None]
        self.create_interfaces()
        self.gate = StartGate(self.publishers, parse_start_subscribers(
            settings.start_subscribers), settings.start_timeout)
        self.starting = False
        self.publish_static_markers()
        self.wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.timer = None
        self.start_timer()
        self.add_post_set_parameters_callback(self.on_parameters_set)
        self.status_timer = self.create_timer(0.5, self.publish_status, clock=self.wall)
        self.get_logger().info(
            f"world '{self.world.name}', {'lockstep' if self.lockstep else 'real time'}, "
            f"{'paused' if self.paused else 'running'}"
            f"{', session: waiting for goals' if self.session else ''}")
        if not self.paused:
            self.start_ticks()

    def create_interfaces(self):
        """Create the publishers (live TF included), subscriptions and services."""
        self.pub_clock = self.create_publisher(ClockMsg, '/clock', RELIABLE_QOS)
        self.pub_odom = self.create_publisher(Odometry, 'odom', RELIABLE_QOS)
        self.pub_truth = self.create_publisher(PoseStamped, 'ground_truth/pose', RELIABLE_QOS)
        self.pub_markers = self.create_publisher(MarkerArray, 'markers', RELIABLE_QOS)
        self.pub_static_markers = self.create_publisher(MarkerArray, 'markers/static',
                                                        LATCHED_QOS)
        self.pub_joints = self.create_publisher(JointState, 'joint_states', RELIABLE_QOS)
        self.pub_status = self.create_publisher(DiagnosticArray, 'sim/status', RELIABLE_QOS)
        self.pub_ranges = {
            s.name: self.create_publisher(Range, f'range/{s.name}', SENSOR_QOS)
            for s in self.sensors}
        self.pub_scan = (self.create_publisher(LaserScan, 'scan', SENSOR_QOS)
                         if self.scan is not None else None)
        self.live_tf = LiveTF(self, self.sim.params.radius, self.sensors, self.frame_base,
                              scan=self.scan)
        self.create_subscription(JointState, 'wheel_command', self.on_wheel_command,
                                 RELIABLE_QOS)
        if self.session:
            self.create_subscription(PoseStamped, 'apf/goal', self.on_goal, LATCHED_QOS)
            self.pub_call_off = self.create_publisher(PoseStamped, 'goal_pose', RELIABLE_QOS)
        self.create_service(Trigger, 'sim/pause', self.on_pause)
        self.create_service(Trigger, 'sim/resume', self.on_resume)
        self.create_service(Trigger, 'sim/reset', self.on_reset)

    def start_timer(self):
        """(Re)create the stepping timer: lockstep watchdog or the real-time period."""
        if self.timer is not None:
            self.destroy_timer(self.timer)
        period = 0.01 if self.lockstep else self.sim.control_period / self.real_time_factor
        self.timer = self.create_timer(period, self.on_timer, clock=self.wall)
        self.anchor = None

    def on_parameters_set(self, parameters):
        """Apply a new ``real_time_factor`` at once."""
        for parameter in parameters:
            if parameter.name == 'real_time_factor':
                self.real_time_factor = parameter.value
                self.start_timer()

    @property
    def now_ns(self):
        """Return the simulated time of the current tick in nanoseconds.

        A run ends at the physics step of its event, so the last tick may fall between two
        control periods.
        """
        return int(round(self.sim.time * 1e9))

    def on_pause(self, request, response):
        """Stop advancing time."""
        self.paused = True
        response.success, response.message = True, 'paused'
        return response

    def on_resume(self, request, response):
        """Advance time again; the first resume publishes tick 0."""
        was_paused = self.paused
        self.paused = False
        self.anchor = None
        if was_paused and self.published == 0:
            self.start_ticks()
        response.success, response.message = True, 'running'
        return response

    def on_reset(self, request, response):
        """Put the run back at the world's start, time 0; publish tick 0 unless paused."""
        self.sim.reset()
        self.goals = GoalSession(self.sim, keep_going=self.session)
        self.command = (0.0, 0.0)
        self.command_time = self.command_received = 0
        self.published = 0
        self.republished = 0
        self.tick = 0
        self.anchor = None
        self.drawn.clear()
        self.get_logger().info('reset to the start')
        if not self.paused:
            self.start_ticks()
        response.success, response.message = True, 'reset to t=0'
        return response

    def on_goal(self, msg):
        """Session: start the goal the planner took (an empty frame: call the goal off)."""
        if not msg.header.frame_id:
            ended = self.goals.cancel()
        else:
            goal = SessionGoal(msg.pose.position.x, msg.pose.position.y,
                               self.world.goal.tolerance)
            preempted = self.goals.start(goal)
            self.log_goal(preempted)
            self.get_logger().info(f'goal {len(self.goals.records())}: ({goal.x:.2f}, '
                                   f'{goal.y:.2f}) at t={self.sim.time:.2f} s')
            ended = None if self.goals.current else self.goals.records()[-1]   # reached at once
        self.log_goal(ended)
        self.publish_status()

    def log_goal(self, record):
        """Log a goal's end, and call it off on goal_pose when it timed out or collided."""
        if record is None:
            return
        self.get_logger().info(
            f"goal {record['goal']}: {record['outcome']} after {record['time_s']:.2f} s, "
            f"path {record['path_m']:.2f} m")
        if self.session and record['outcome'] in CALLED_OFF:
            call_off = PoseStamped()
            call_off.header.stamp = time_msg(self.now_ns)
            self.pub_call_off.publish(call_off)

    def on_wheel_command(self, msg):
        """Take the wheel voltages; in lockstep, advance when they answer the current tick."""
        try:
            efforts = dict(zip(msg.name, msg.effort))
            command = (float(efforts[WHEEL_JOINTS[0]]), float(efforts[WHEEL_JOINTS[1]]))
        except (KeyError, TypeError, ValueError):
            self.get_logger().warn('wheel command without both wheel efforts: ignored')
            return
        if not all(math.isfinite(u) for u in command):
            self.get_logger().warn('non-finite wheel command: ignored, wheels held at zero')
            command = (0.0, 0.0)
        self.command = command
        self.command_time = self.data_time(msg.header)
        self.command_received = self.now_ns
        if self.now_ns - self.command_time <= self.command_timeout_ns:
            self.faults.clear('wheel_command')
        if self.lockstep and not self.paused and stamp_ns(msg.header) == self.now_ns:
            self.advance()

    def data_time(self, header):
        """Return the simulated time (ns) a wheel command's age counts from.

        Its stamp, the tick it answers; its arrival (now) when it is unstamped (zero) or
        stamped ahead of the simulated clock.
        """
        stamp = stamp_ns(header)
        return stamp if 0 < stamp <= self.now_ns else self.now_ns

    def start_ticks(self):
        """Publish tick 0 once the start gate is open; until then the timer asks again."""
        is_open, lacking = self.gate.start()
        self.starting = not is_open
        if self.starting:
            return
        if lacking:
            self.get_logger().warn(
                f'starting after {self.gate.timeout} s with writers short of their readers: '
                f"{', '.join(lacking)} (parameter start_subscribers)")
        self.publish_tick()

    def on_timer(self):
        """Real time: advance one tick. Lockstep: watch for a command that does not come."""
        if self.starting and not self.paused:
            self.start_ticks()
            return
        if self.paused or self.published == 0 or not self.sim.active:
            return
        if not self.lockstep:
            self.advance_real_time()
            return
        wall = self.wall.now().nanoseconds
        if self.waiting_since is None:
            self.waiting_since = wall
        elif (wall - self.waiting_since) * 1e-9 > self.step_timeout:
            self.republished += 1
            self.get_logger().warn(
                f'lockstep: no wheel command for t={self.now_ns * 1e-9:.3f} s after '
                f'{self.step_timeout} s; publishing the tick again ({self.republished})')
            self.publish_tick()

    def advance_real_time(self):
        """Run the ticks due by the wall clock since the anchor (at most ``MAX_CATCH_UP``)."""
        wall = self.wall.now().nanoseconds * 1e-9
        if self.anchor is None:
            self.anchor = (wall, self.tick)
        due = self.anchor[1] + int((wall - self.anchor[0]) * self.real_time_factor
                                   / self.sim.control_period)
        for _ in range(min(due - self.tick, MAX_CATCH_UP)):
            self.advance()
        if due - self.tick > 0:
            self.anchor = (wall, self.tick)  # fell too far behind: do not burst, start anew

    def advance(self):
        """Step the physics one control period and publish the new tick."""
        if not self.sim.active:
            return
        if not self.lockstep and self.now_ns - self.command_time > self.command_timeout_ns:
            limit = self.command_timeout_ns * 1e-9
            if self.now_ns - self.command_received > self.command_timeout_ns:
                why = f'no wheel command for more than {limit:.2f} s simulated'
            else:
                why = (f'wheel command for a tick {(self.now_ns - self.command_time) * 1e-9:.2f}'
                       f' s old (more than {limit:.2f} s: its controllers lag)')
            self.faults.report('wheel_command', f'{why}, zero volts')
            self.command = (0.0, 0.0)
        self.sim.step(*self.command)
        self.tick += 1
        ended = self.goals.after_step()
        self.publish_tick()
        if ended and not self.session:
            self.get_logger().info(f'outcome: {self.sim.outcome} at t={self.sim.time:.2f} s')
        self.log_goal(ended)

    def publish_tick(self):
        """Publish clock, joint states, ranges, odometry and status of the current tick."""
        self.waiting_since = None
        stamp = time_msg(self.now_ns)
        clock = ClockMsg()
        clock.clock = stamp
        self.pub_clock.publish(clock)
        self.pub_joints.publish(self.joint_state(stamp))
        ranges = self.sim.ranges()
        for sensor in self.sensors:
            if self.tick % sensor.publish_every == 0:
                self.pub_ranges[sensor.name].publish(self.range_msg(sensor, stamp, ranges))
        if self.scan is not None and self.tick % self.scan.publish_every == 0:
            self.pub_scan.publish(self.scan_msg(stamp))
        odometry = self.odometry(stamp)
        self.pub_odom.publish(odometry)
        self.live_tf.publish(odometry)
        self.pub_truth.publish(PoseStamped(header=odometry.header, pose=odometry.pose.pose))
        if self.marker_every and self.tick % self.marker_every == 0:
            self.publish_markers(odometry, ranges)
        if self.published == 0:
            self.get_logger().info('first tick published')
        self.published += 1
        self.publish_status()

    def publish_static_markers(self):
        """Publish, latched, what the view never changes: the static obstacles and the goal."""
        if not self.marker_every:
            return
        static = [index for index, obstacle in enumerate(self.world.obstacles)
                  if obstacle.motion is None]
        goal = self.world.goal
        self.pub_static_markers.publish(markers.marker_array(
            markers.obstacle_markers([self.world.obstacles[i] for i in static], 0,
                                     self.frame_odom, ids=static),
            markers.goal_markers(goal.x, goal.y, goal.tolerance, 0, self.frame_odom)))

    def moved_obstacles(self):
        """Return ``[(index, shape now)]`` of the moving obstacles not drawn where they stand."""
        now = self.sim.obstacles_now() if self.moving else ()
        moved = [(index, now[index]) for index in self.moving
                 if self.drawn.get(index) != now[index]]
        self.drawn.update(moved)
        return moved

    def publish_markers(self, odometry, ranges):
        """Publish the view's changing part: moved obstacles, robot, sensor cones, path."""
        x, y, yaw = self.sim.pose()
        self.trail.add(x, y)
        stamp_ns = self.now_ns
        moved = self.moved_obstacles()
        self.pub_markers.publish(markers.marker_array(
            markers.obstacle_markers([shape for _, shape in moved], stamp_ns, self.frame_odom,
                                     moving=[True] * len(moved),
                                     ids=[index for index, _ in moved]),
            markers.robot_markers(x, y, yaw, self.sim.params.radius, stamp_ns,
                                  self.frame_odom),
            markers.sensor_markers(x, y, yaw, self.sim.params.radius, self.sensors, ranges,
                                   stamp_ns, self.frame_odom),
            self.trail.marker(stamp_ns, self.frame_odom)))

    def joint_state(self, stamp):
        """Wheel angles and speeds as sensor_msgs/JointState."""
        msg = JointState()
        msg.header.stamp = stamp
        msg.header.frame_id = self.frame_base
        msg.name = list(WHEEL_JOINTS)
        msg.position = [float(a) for a in self.sim.wheel_angles()]
        msg.velocity = [float(w) for w in self.sim.wheel_speeds()]
        return msg

    def range_msg(self, sensor, stamp, ranges):
        """One cone's reading from ``ranges`` as sensor_msgs/Range (REP 117 values)."""
        msg = Range()
        msg.header.stamp = stamp
        msg.header.frame_id = f'range_{sensor.name}'
        msg.radiation_type = Range.INFRARED
        msg.field_of_view = float(sensor.fov)
        msg.min_range = float(sensor.min_range)
        msg.max_range = float(sensor.max_range)
        msg.range = float(ranges[sensor.name])
        return msg

    def scan_msg(self, stamp):
        """Return the current tick's laser scan as sensor_msgs/LaserScan (REP 117, float32)."""
        scan = self.scan
        angles = scan_angles(scan)
        msg = LaserScan()
        msg.header.stamp = stamp
        msg.header.frame_id = scan.frame_id
        msg.angle_min = float(angles[0])
        msg.angle_max = float(angles[-1])
        msg.angle_increment = float(angles[1] - angles[0]) if len(angles) > 1 else 0.0
        msg.time_increment = 0.0
        msg.scan_time = float(self.sim.control_period * scan.publish_every)
        msg.range_min = float(scan.min_range)
        msg.range_max = float(scan.max_range)
        msg.ranges = array('f', self.sim.scan().tobytes())
        return msg

    def odometry(self, stamp):
        """Pose and body velocity as nav_msgs/Odometry (odom -> base_link)."""
        x, y, yaw, v, omega = self.sim.odometry()
        msg = Odometry()
        msg.header.stamp = stamp
        msg.header.frame_id = self.frame_odom
        msg.child_frame_id = self.frame_base
        msg.pose.pose.position.x = float(x)
        msg.pose.pose.position.y = float(y)
        q = quaternion_from_yaw(yaw)
        o = msg.pose.pose.orientation
        o.x, o.y, o.z, o.w = (float(c) for c in q)
        msg.twist.twist.linear.x = float(v)
        msg.twist.twist.angular.z = float(omega)
        return msg

    def publish_status(self):
        """Publish the run status: outcome and metrics so far, in simulated time."""
        metrics = self.sim.metrics()
        status = DiagnosticStatus(name='simulator', hardware_id=self.world.name)
        status.level = STATUS_LEVEL.get(metrics['outcome'], DiagnosticStatus.WARN)
        status.message = metrics['outcome']
        values = dict(metrics)
        values['ticks_published'] = self.published
        values['ticks_republished'] = self.republished
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        msg = DiagnosticArray()
        msg.header.stamp = time_msg(self.now_ns)
        msg.status = [status] + [goal_status(record, self.world.name)
                                 for record in self.goals.records()]
        self.pub_status.publish(msg)


def goal_status(record, world_name):
    """Return one goal's record (``sim_world.goal_session``) as a status named ``goal N``."""
    status = DiagnosticStatus(name=f"goal {record['goal']}", hardware_id=world_name)
    status.level = STATUS_LEVEL.get(record['outcome'], DiagnosticStatus.WARN)
    status.message = record['outcome']
    status.values = [KeyValue(key=k, value=str(v)) for k, v in record.items() if k != 'goal']
    return status


def main(args=None):
    """Run the simulator node."""
    return run(Simulator, args)


if __name__ == '__main__':
    raise SystemExit(main())
