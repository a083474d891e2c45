"""The planner node: the APF setpoint (desired heading and speed) toward ``/goal_pose``.

Subscribes ``odom``, ``range/{front,left,right}`` and ``goal_pose``; publishes
``apf/desired_velocity`` (geometry_msgs/Vector3Stamped in ``odom``: its direction is the desired
heading, its norm the desired speed) once per tick, stamped with the tick it was computed from.
The algorithm (obstacle map, escape, APF) is ``fuzzy_apf_nav.pipeline.navigation.PlannerStep``.

Goals: ``goal_pose`` is subscribed reliable and volatile, which every reliable publisher
matches, volatile (``ros2 topic pub``, RViz's "2D Goal Pose", Foxglove) or transient local (the
launcher), with no QoS warning on either side; a launcher re-sends its goal until ``apf/goal``
shows it taken. A new goal preempts the one under way. A goal with an empty ``frame_id``, or
the ``cancel_goal`` service (std_srvs/Trigger), cancels it: the setpoint is zero and the robot
stops. The goal pursued is published on ``apf/goal``
(PoseStamped, reliable, latched; an empty frame when there is none), the simulator's session
referee follows it.

Fail safe: goals refused by ``nodes.common.goal_refusal`` (non-finite, another frame, within the
robot radius of a sensed obstacle) are logged and dropped, and the goal under way is kept; a
tick with non-finite odometry or a non-finite result gives a zero setpoint; ranges are read per
REP 117.

The robot's radius and its cones (``robot.radius``, ``sensors.<name>.mount_angle``, ``.fov``,
``.max_range``) are parameters of the simulator's names (``ros/robot_parameters.py``); a
range message that describes another cone is warned of once per sensor.
"""

import math

from geometry_msgs.msg import PoseStamped, Vector3Stamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import Range
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from fuzzy_apf_nav.ros import markers
from fuzzy_apf_nav.method.apf import APFParams
from fuzzy_apf_nav.additions.escape import EscapeParams
from fuzzy_apf_nav.pipeline.navigation import OBSTACLE_SOURCES, PlannerConfig, PlannerStep
from fuzzy_apf_nav.robot.geometry import RobotGeometry
from fuzzy_apf_nav.robot.sensors import SENSOR_NAMES
from fuzzy_apf_nav.additions.sensed_map import MapParams, PLACEMENTS
from fuzzy_apf_nav.ros.node_tools import (EpisodeLog, pose_from_odometry, finite, goal_refusal,
                                          LATCHED_QOS, odometry_fault, ParameterSet, RELIABLE_QOS,
                                          rep117_range, RepeatablePublisher, run, SENSOR_QOS,
                                          stamp_ns, StampedInputs)
from fuzzy_apf_nav.ros.robot_parameters import ConeCheck, declare_cones, declare_robot


class Planner(Node):
    """Artificial potential field planner (classic eq. 1-8 or modified eq. 9-12)."""

    def __init__(self):
        """Declare the APF parameters and wire the topics."""
        super().__init__('planner')
        params = ParameterSet(self)
        apf = APFParams(
            variant=params.declare('variant', 'modified_apf',
                                   'repulsive potential: apf (eq. 4) or modified_apf (eq. 9)',
                                   choices=('apf', 'modified_apf')),
            zeta=params.declare('zeta', APFParams.zeta, 'attractive gain zeta (eq. 1)',
                                low=1e-6, high=1e3),
            eta=params.declare('eta', APFParams.eta, 'repulsive gain eta (eq. 4, 9)',
                               low=0.0, high=1e3),
            d0=params.declare('d0', APFParams.d0, 'obstacle influence distance d0 (m)',
                              low=1e-3, high=20.0),
            n=params.declare('n', APFParams.n, 'goal-distance exponent n of eq. 9',
                             low=1e-3, high=10.0),
            max_speed=params.declare('max_speed', APFParams.max_speed,
                                     'highest desired speed (m/s)', low=0.0, high=10.0),
            min_speed=params.declare('min_speed', APFParams.min_speed,
                                     'lowest desired speed away from the goal (m/s)',
                                     low=0.0, high=10.0),
            slow_radius=params.declare('slow_radius', APFParams.slow_radius,
                                       'distance to the goal where slowing starts (m)',
                                       low=0.0, high=50.0),
            obstacle_slow_radius=params.declare(
                'obstacle_slow_radius', APFParams.obstacle_slow_radius,
                'distance of the nearest obstacle point where slowing starts (m)',
                low=0.01, high=20.0),
        )
        self.tolerance = params.declare('goal_tolerance', 0.3,
                                        'distance to the goal counted as reached (m)',
                                        low=0.01, high=10.0)
        self.frame = params.declare('odom_frame', 'odom', 'frame of goals and setpoints',
                                    read_only=True)
        self.marker_every = params.declare(
            'marker_every', 2, 'publish the APF force on /markers every k-th tick (0: never)',
            low=0, high=1000)
        self.pub_markers = self.create_publisher(MarkerArray, 'markers', RELIABLE_QOS)
        self.ticks = 0
        source = params.declare('obstacle_source', 'sensed',
                                'obstacles the APF sees: sensed (the map of range returns) or '
                                'map (the world file\'s true obstacles, comparison only)',
                                choices=OBSTACLE_SOURCES)
        escape_source = params.declare('escape_source', PlannerConfig.escape_source,
                                       'points the escape plans through: sensed (the map of '
                                       'range returns) or map (the world file\'s true '
                                       'obstacles, comparison only)', choices=OBSTACLE_SOURCES)
        world_file = params.declare('world', '', 'world name or YAML file; used and required '
                                    'only with obstacle_source or escape_source map')
        map_params = MapParams(
            cell=params.declare('map_cell', MapParams.cell, 'obstacle map cell size (m)',
                                low=0.01, high=1.0),
            ttl=params.declare('map_ttl', MapParams.ttl,
                               'seconds an unseen map point is kept (s)', low=0.1, high=3600.0),
            confirm_hits=params.declare('map_confirm_hits', MapParams.confirm_hits,
                                        'returns in its cell that confirm a map point '
                                        '(0, 1: every point is confirmed)', low=0, high=1000),
            brief_ttl=params.declare('map_brief_ttl', MapParams.brief_ttl,
                                     'seconds an unseen unconfirmed map point is kept (s)',
                                     low=0.1, high=3600.0),
            max_points=params.declare('map_max_points', MapParams.max_points,
                                      'most points kept in the obstacle map', low=1,
                                      high=100000),
            clear_margin=params.declare('map_clear_margin', MapParams.clear_margin,
                                        'points this much short of a reading are kept (m)',
                                        low=0.0, high=1.0),
            placement=params.declare('map_placement', MapParams.placement,
                                     'ray of a cone a return is put on: edges (rules of '
                                     'docs/navigation.md) or axis', choices=PLACEMENTS),
            edge_tolerance=params.declare('map_edge_tolerance', MapParams.edge_tolerance,
                                          'a neighbour cone reading at most this much farther '
                                          'puts a return on the shared edge (m)',
                                          low=0.0, high=3.0),
            free_memory=params.declare('map_free_memory', MapParams.free_memory,
                                       'seconds a cell seen empty refuses a return placed in '
                                       'it (s, 0: off)', low=0.0, high=3600.0))
        escape = EscapeParams(
            enabled=params.declare('escape', True, 'local-minimum escape (docs/navigation.md)'),
            detour=params.declare('escape_detour', EscapeParams.detour,
                                  'also follow the map path when the straight line to the goal '
                                  'is blocked in the sensed map'),
            stall_time=params.declare('escape_stall_time', EscapeParams.stall_time,
                                      'seconds without progress before escaping (s)',
                                      low=0.1, high=600.0),
            progress=params.declare('escape_progress', EscapeParams.progress,
                                    'goal-distance decrease that counts as progress (m)',
                                    low=0.01, high=10.0),
            exit_gain=params.declare('escape_exit_gain', EscapeParams.exit_gain,
                                     'how much closer than at entry before leaving (m)',
                                     low=0.01, high=10.0),
            lookahead=params.declare('escape_lookahead', EscapeParams.lookahead,
                                     'distance of the sub-goal along the escape path (m)',
                                     low=0.1, high=10.0),
            unstick_time=params.declare('escape_unstick_time', EscapeParams.unstick_time,
                                        'seconds standing still in the escape before heading '
                                        'for the sub-goal itself (s, 0: never)',
                                        low=0.0, high=600.0),
            unknown_cost=params.declare('escape_unknown_cost', EscapeParams.unknown_cost,
                                        'price factor of the escape path through cells no '
                                        'cone has seen empty (1: priced as seen)',
                                        low=1.0, high=100.0))
        config = PlannerConfig(
            obstacle_source=source, escape_source=escape_source, map=map_params, escape=escape,
            sectors=params.declare('sectors', PlannerConfig.sectors,
                                   'angular sectors for the nearest map points', low=1,
                                   high=360),
            passage_margin=params.declare('passage_margin', PlannerConfig.passage_margin,
                                          'points beyond robot radius + this from the straight '
                                          'run push sideways only (m, negative: off)',
                                          low=-1.0, high=3.0))
        truth = None
        if 'map' in (source, escape_source):
            from sim_world.obstacle_truth import TrueObstacles
            from sim_world.world import load_world, WorldError
            try:
                truth = TrueObstacles(load_world(world_file))
            except WorldError as error:
                raise ValueError(f'parameter world (needed by obstacle_source or escape_source '
                                 f'map): {error}') from error
        geometry = RobotGeometry(**declare_robot(params, ('robot.radius',)),
                                 **declare_cones(params, ('mount_angle', 'fov', 'max_range')))
        self.step = PlannerStep(apf, geometry, config, truth=truth)
        self.check_cone = ConeCheck(self.get_logger(), geometry, ('fov', 'max_range'))
        self.goal = None
        self.odometry = None
        self.faults = EpisodeLog(self.get_logger())
        self.inputs = StampedInputs(('odom',) + SENSOR_NAMES,
                                    on_repeat=lambda stamp: self.pub.repeat())
        self.pub = RepeatablePublisher(self.create_publisher(
            Vector3Stamped, 'apf/desired_velocity', RELIABLE_QOS))
        self.create_subscription(Odometry, 'odom', self.on_odom, RELIABLE_QOS)
        for name in SENSOR_NAMES:
            self.create_subscription(Range, f'range/{name}',
                                     lambda msg, n=name: self.on_input(n, msg), SENSOR_QOS)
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

    def on_input(self, name, msg):
        """Store one input; plan when odometry and all ranges of one tick are in."""
        if name != 'odom':
            self.check_cone(name, msg)
        self.inputs.put(name, msg, stamp_ns(msg.header))
        ready = self.inputs.take()
        if ready is None:
            return
        stamp, latest = ready
        self.odometry = latest['odom']
        ranges = {n: rep117_range(latest[n]) for n in SENSOR_NAMES}
        fault = odometry_fault(latest['odom'])
        vx, vy = (math.nan, math.nan) if fault else self.step(
            pose_from_odometry(latest['odom']), ranges, self.goal, stamp * 1e-9)
        if fault or not finite(vx, vy):
            self.faults.report('setpoint', f"zero setpoint: {fault or 'non-finite result'}")
            vx, vy = 0.0, 0.0
        else:
            self.faults.clear('setpoint')
        out = Vector3Stamped()
        out.header.stamp = latest['odom'].header.stamp
        out.header.frame_id = self.frame
        out.vector.x, out.vector.y = vx, vy
        self.pub.publish(out)
        self.ticks += 1
        if self.marker_every and self.ticks % self.marker_every == 0:
            self.publish_force(latest['odom'], stamp)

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
