"""The planner node: the APF setpoint (desired heading and speed) toward ``/goal_pose``.

Subscribes ``odom``, ``range/{front,left,right}`` and/or ``scan`` (``sensor_input``) and
``goal_pose``; publishes ``apf/desired_velocity`` (geometry_msgs/Vector3Stamped in ``odom``: its
direction is the desired heading, its norm the desired speed) once per tick, stamped with the
tick it was computed from.
The algorithm (obstacle map, escape, APF) is
``fuzzy_apf_nav.pipeline.planner_step.PlannerStep``; its parameters are ``PARAMETERS``.

Goals: ``goal_pose`` is subscribed reliable and volatile, which every reliable publisher
matches, volatile (``ros2 topic pub``, RViz's "2D Goal Pose", Foxglove) or transient local (the
launcher), with no QoS warning on either side; a launcher re-sends its goal until ``apf/goal``
shows it taken. A new goal preempts the one under way. A goal with an empty ``frame_id``, or
the ``cancel_goal`` service (std_srvs/Trigger), cancels it: the setpoint is zero and the robot
stops. The goal pursued is published on ``apf/goal``
(PoseStamped, reliable, latched; an empty frame when there is none), the simulator's session
referee follows it.

Fail safe: goals refused by ``ros.node_tools.goal_refusal`` (non-finite, another frame, within the
robot radius of a sensed obstacle) are logged and dropped, and the goal under way is kept; a
tick with non-finite odometry or a non-finite result gives a zero setpoint; ranges are read per
REP 117. With ``sensor_input`` ``scan`` or ``both`` the planner reads ``scan``
(sensor_msgs/LaserScan, sensor-data QoS) as ``ros.node_tools.ScanReader`` does, a tick then
taking the newest scan (held between scans, ``ros.node_tools.StampedInputs``) instead of
(``scan``) or beside (``both``) the three ranges; a scan it
refuses (another frame than ``sensors.scan.frame_id``, malformed: ``laser_scan_refusal``) is
logged once per episode and its tick gets a zero setpoint.

The robot's radius and its cones (``robot.radius``, ``sensors.<name>.mount_angle``, ``.fov``,
``.max_range``) and where its scan frame is (``sensors.scan.frame_id``, ``.mount_x``,
``.mount_y``, ``.mount_angle``) are parameters of the simulator's names
(``ros/robot_parameters.py``); a range message that describes another cone is warned of once
per sensor.
"""

from dataclasses import dataclass, replace
import math

from geometry_msgs.msg import PoseStamped, Vector3Stamped
from nav_msgs.msg import Odometry
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from fuzzy_apf_nav.additions.escape import EscapeParams, load_planning_modules
from fuzzy_apf_nav.additions.moving_obstacles import PredictionSettings
from fuzzy_apf_nav.additions.sensed_map import MapParams
from fuzzy_apf_nav.basics.schema import check_settings, Group, setting
from fuzzy_apf_nav.method.apf import APFParams
from fuzzy_apf_nav.pipeline.planner_step import PlannerConfig, PlannerStep
from fuzzy_apf_nav.robot.geometry import RobotGeometry
from fuzzy_apf_nav.robot.scan import sensor_topics
from fuzzy_apf_nav.robot.sensors import SENSOR_NAMES
from fuzzy_apf_nav.ros import markers
from fuzzy_apf_nav.ros.lean_node import LeanNode
from fuzzy_apf_nav.ros.node_tools import (EpisodeLog, pose_from_odometry, finite, goal_refusal,
                                          keep_at_start, LATCHED_QOS, odometry_fault,
                                          ParameterSet, RELIABLE_QOS, rep117_range,
                                          RepeatablePublisher, run, stamp_ns, StampedInputs,
                                          subscribe_sensors)
from fuzzy_apf_nav.ros.robot_parameters import (ConeCheck, cone_groups, declare_cones,
                                                declare_robot, declare_scan_mount, robot_group,
                                                SCAN_MOUNT_KEYS, scan_group)


@dataclass(frozen=True)
class PlannerNodeSettings:
    """The planner node's own parameters: goal tolerance, frame, markers, world."""

    goal_tolerance: float = setting(0.3, 'distance to the goal counted as reached', 'm',
                                    low=0.01, high=10.0)
    odom_frame: str = setting('odom', 'frame of goals and setpoints', read_only=True)
    marker_every: int = setting(2, 'publish the APF force on /markers every k-th tick '
                                '(0: never)', low=0, high=1000)
    world: str = setting('', 'world name or YAML file; used and required only with '
                         'obstacle_source or escape_source map')

    def __post_init__(self):
        """Refuse a value its schema refuses, naming the field."""
        check_settings(self)


#: The robot's parameters the planner declares (``ros/robot_parameters.py``).
ROBOT_NAMES, CONE_KEYS = ('robot.radius',), ('mount_angle', 'fov', 'max_range')
#: The planner's parameters: its six settings groups (the sixth the movers',
#: ``additions/moving_obstacles.py``) (its range input ``sensor_input`` is
#: ``PlannerConfig``'s), then the robot's description (declared by ``declare_robot`` and
#: ``declare_cones``, which check the cones together, and ``declare_scan_mount``). ``d_att``
#: (APFParams), ``tangential`` and ``path_slide`` (PlannerConfig) and the map's and escape's
#: inner constants are not node parameters.
PARAMETERS = (
    Group(APFParams, only=('variant', 'zeta', 'eta', 'd0', 'n', 'max_speed', 'min_speed',
                           'slow_radius', 'obstacle_slow_radius')),
    Group(PlannerNodeSettings),
    Group(PlannerConfig, only=('obstacle_source', 'escape_source', 'sectors', 'passage_margin',
                               'sensor_input')),
    Group(MapParams, 'map_', only=('map_cell', 'map_ttl', 'map_confirm_hits', 'map_brief_ttl',
                                   'map_max_points', 'map_clear_margin', 'map_placement',
                                   'map_edge_tolerance', 'map_free_memory')),
    Group(EscapeParams, 'escape_', only=('escape', 'escape_detour', 'escape_stall_time',
                                         'escape_progress', 'escape_exit_gain',
                                         'escape_lookahead', 'escape_unstick_time',
                                         'escape_unknown_cost')),
    Group(PredictionSettings, 'movers_'),
    robot_group(ROBOT_NAMES),
    *cone_groups(CONE_KEYS),
    scan_group(SCAN_MOUNT_KEYS),
)


class Planner(LeanNode):
    """Artificial potential field planner (classic eq. 1-8 or modified eq. 9-12)."""

    def __init__(self):
        """Declare the parameters (``PARAMETERS``, the robot's) and wire the topics."""
        super().__init__('planner')
        params = ParameterSet(self)
        apf, settings, config, map_params, escape, movers = (params.declare_group(group)
                                                             for group in PARAMETERS[:6])
        config = replace(config, map=map_params, escape=escape, movers=movers)
        self.tolerance = settings.goal_tolerance
        self.frame = settings.odom_frame
        self.marker_every = settings.marker_every
        self.ticks = 0
        geometry = RobotGeometry(**declare_robot(params, ROBOT_NAMES),
                                 **declare_cones(params, CONE_KEYS))
        self.step = PlannerStep(apf, geometry, config, truth=self._truth(config, settings.world))
        self.check_cone = ConeCheck(self.get_logger(), geometry, ('fov', 'max_range'))
        self.read_scan = declare_scan_mount(params)
        keep_at_start(params, 'sensor_input', config.sensor_input)
        self.goal = None
        self.odometry = None
        self.faults = EpisodeLog(self.get_logger())
        # Loaded at start, not in the first escape; before the topics, so that once the
        # launcher sees this node's subscriptions it takes a goal at once (imported after
        # them, a loaded machine's import outlasted the launcher's goal resend: two goals).
        if escape.enabled:
            load_planning_modules()
        self._wire()

    @staticmethod
    def _truth(config, world_file):
        """Return the world's true obstacles when a source is ``map``, else None."""
        if 'map' not in (config.obstacle_source, config.escape_source):
            return None
        from sim_world.obstacle_truth import TrueObstacles
        from sim_world.world import load_world, WorldError
        try:
            return TrueObstacles(load_world(world_file))
        except WorldError as error:
            raise ValueError(f'parameter world (needed by obstacle_source or escape_source '
                             f'map): {error}') from error

    def _wire(self):
        """Create the publishers, subscriptions and the cancel_goal service."""
        self.pub_markers = self.create_publisher(MarkerArray, 'markers', RELIABLE_QOS)
        sensors = sensor_topics(self.step.config.sensor_input)
        self.inputs = StampedInputs(('odom',) + sensors, held=('scan',),
                                    on_repeat=lambda stamp: self.pub.repeat())
        self.pub = RepeatablePublisher(self.create_publisher(
            Vector3Stamped, 'apf/desired_velocity', RELIABLE_QOS))
        self.create_subscription(Odometry, 'odom', self.on_odom, RELIABLE_QOS)
        subscribe_sensors(self, sensors, self.on_input, self.on_scan)
        self.pub_goal = self.create_publisher(PoseStamped, 'apf/goal', LATCHED_QOS)
        self.create_subscription(PoseStamped, 'goal_pose', self.on_goal, RELIABLE_QOS)
        self.create_service(Trigger, 'cancel_goal', self.on_cancel)

    def on_goal(self, msg):
        """Take a new goal (preempting), cancel on an empty frame; refuse bad goals, log why."""
        if not msg.header.frame_id:
            self.cancel('a goal with an empty frame_id')
            return
        x, y = msg.pose.position.x, msg.pose.position.y
        reason = goal_refusal(x, y, msg.header.frame_id, self.frame, self.step.map.points(),
                              self.step.geometry.radius)
        if reason:
            self.get_logger().error(f'goal refused: {reason}')
            return
        if self.goal is not None and not self.at_goal():
            self.get_logger().info(f'goal ({self.goal[0]:.2f}, {self.goal[1]:.2f}) preempted')
        self.goal = (x, y, self.tolerance)
        self.step.escape.reset()
        self.get_logger().info(f'goal ({x:.2f}, {y:.2f})')
        self.publish_goal(x, y)

    def at_goal(self):
        """Return True when the last odometry is within ``goal_tolerance`` of the goal."""
        if self.goal is None or self.odometry is None:
            return False
        p = self.odometry.pose.pose.position
        return math.hypot(p.x - self.goal[0], p.y - self.goal[1]) <= self.goal[2]

    def on_cancel(self, request, response):
        """Serve cancel_goal: cancel the goal under way (success False if there is none)."""
        response.success = self.cancel('the cancel_goal service')
        response.message = 'goal cancelled' if response.success else 'no goal to cancel'
        return response

    def cancel(self, by):
        """Drop the goal under way (the setpoint goes to zero); return False if there was none."""
        if self.goal is None:
            self.get_logger().info(f'cancel by {by}: no goal under way')
            return False
        self.get_logger().info(f'goal ({self.goal[0]:.2f}, {self.goal[1]:.2f}) cancelled by {by}')
        self.goal = None
        self.publish_goal(None, None)
        return True

    def publish_goal(self, x, y):
        """Publish the goal pursued on apf/goal; ``x`` None: none (an empty frame)."""
        msg = PoseStamped()
        msg.header.stamp = self.get_clock().now().to_msg()
        if x is not None:
            msg.header.frame_id = self.frame
            msg.pose.position.x, msg.pose.position.y = float(x), float(y)
            msg.pose.orientation.w = 1.0
        self.pub_goal.publish(msg)

    def on_odom(self, msg):
        """Store odometry of a tick."""
        self.on_input('odom', msg)

    def on_scan(self, msg):
        """Store the scan of a tick: its ``Scan``, or why it was refused (logged once)."""
        scan, reason = self.read_scan(msg)
        if reason:
            self.faults.report('scan', f'scan refused: {reason}')
        else:
            self.faults.clear('scan')
        self.on_input('scan', msg, scan if scan is not None else reason)

    def on_input(self, name, msg, value=None):
        """Store one input (``value``, else ``msg``); plan when one tick's inputs are all in."""
        if name in SENSOR_NAMES:
            self.check_cone(name, msg)
        self.inputs.put(name, msg if value is None else value, stamp_ns(msg.header))
        ready = self.inputs.take()
        if ready is None:
            return
        stamp, latest = ready
        self.odometry = latest['odom']
        vx, vy = self.tick_setpoint(latest, stamp)
        out = Vector3Stamped()
        out.header.stamp = latest['odom'].header.stamp
        out.header.frame_id = self.frame
        out.vector.x, out.vector.y = vx, vy
        self.pub.publish(out)
        self.ticks += 1
        if self.marker_every and self.ticks % self.marker_every == 0:
            self.publish_force(latest['odom'], stamp)

    def tick_setpoint(self, latest, stamp):
        """Return the setpoint ``(vx, vy)`` of one tick's inputs, zero on a fault.

        A refused scan (its reason in place of the ``Scan``, logged when it came) counts as
        a missing input: zero. Non-finite odometry or result: zero, logged once per episode.
        """
        scan = latest.get('scan')
        if isinstance(scan, str):
            return 0.0, 0.0
        ranges = {n: rep117_range(latest[n]) for n in SENSOR_NAMES if n in latest}
        fault = odometry_fault(latest['odom'])
        vx, vy = (math.nan, math.nan) if fault else self.step(
            pose_from_odometry(latest['odom']), ranges, self.goal, stamp * 1e-9, scan=scan)
        if fault or not finite(vx, vy):
            self.faults.report('setpoint', f"zero setpoint: {fault or 'non-finite result'}")
            return 0.0, 0.0
        self.faults.clear('setpoint')
        return vx, vy

    def publish_force(self, odometry, stamp):
        """Publish the total APF force of this tick (eq. 8) as an arrow at the robot."""
        plan = self.step.last
        force = (0.0, 0.0) if plan is None else (float(plan.force[0]), float(plan.force[1]))
        p = odometry.pose.pose.position
        self.pub_markers.publish(markers.marker_array(
            markers.force_marker(p.x, p.y, force[0], force[1], stamp, frame=self.frame)))


def main(args=None):
    """Run the planner node."""
    return run(Planner, args)


if __name__ == '__main__':
    raise SystemExit(main())
