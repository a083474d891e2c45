"""Launch the fuzzy_apf_nav graph on a full ROS 2 install: ``ros2 launch fuzzy_apf_nav ...``.

What runs is ``fuzzy_apf_nav.harness.graph``, the table the Python launcher (``fuzzy-apf-nav run``
and
``session``) reads too: the same nodes, params files (the tuned PID gains of
``config/pid_gains.yaml`` over ``config/pid_controller.yaml``), ``--controller`` presets and
``use_sim_time`` (every node but the simulator, which owns ``/clock``); no remappings.

By default it is an interactive session: the simulator runs in real time and waits for goal
after goal on ``/goal_pose`` (RViz's or Foxglove's "2D Goal Pose", ``ros2 topic pub``); each
goal's time limit counts from its arrival, and ``/sim/status`` tells each goal's outcome. An
empty ``frame_id`` on ``/goal_pose`` or ``ros2 service call /cancel_goal std_srvs/srv/Trigger``
cancels the goal. Ctrl-C ends it; the bag (``record:=true``) is finalized.

Arguments: ``world`` (installed name or YAML path), ``controller`` (``apf``, ``modified_apf``,
``fuzzy_apf``), ``robot`` (a robot profile, ``config/robots/NAME.yaml``: ``paper``, ``turtlebot3``,
``jackal``; the simulator's description in it goes to every node that declares it, as with
``fuzzy-apf-nav run --robot``), ``session`` (``false``: one goal, the world's, in lockstep, as
``fuzzy-apf-nav run`` but with nothing sending the goal), ``real_time_factor``, ``record``, ``bag``
(the bag folder; empty: ``rosbag2_<date>-<time>`` in the working directory), ``live`` (``true``
also starts the ``live_view`` node, Foxglove's WebSocket protocol) and ``live_port``.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from fuzzy_apf_nav.harness import graph, robot_profiles

PACKAGE = 'fuzzy_apf_nav'
#: argument -> (default, description)
ARGUMENTS = {
    'world': ('paper_static', 'world to simulate: installed name or YAML path'),
    'controller': (graph.DEFAULT_CONTROLLER, 'navigation method: '
                   + ', '.join(sorted(graph.CONTROLLERS)) + " (fuzzy_apf: the paper's)"),
    'robot': (robot_profiles.DEFAULT_PROFILE, 'robot profile: '
              + ', '.join(robot_profiles.profile_names()) + " (paper: the paper's robot)"),
    'params_file': ('', 'a ROS params file over the nodes\' own and the robot profile (e.g. '
                    'tune-nav\'s best.yaml; empty: none)'),
    'session': ('true', 'true: real time, goal after goal; false: one goal in lockstep'),
    'real_time_factor': ('1.0', 'simulated seconds per wall second (a session)'),
    'record': ('true', 'start the recorder (rosbag2, MCAP storage)'),
    'bag': ('', 'bag folder the recorder creates (empty: rosbag2_<date>-<time> here)'),
    'live': ('false', 'also serve the graph to Foxglove (WebSocket, the live_view node)'),
    'live_port': ('8765', 'port of the live view on 127.0.0.1'),
}
#: Remappings per node: none, the topic names are the graph's own (see docs/ros_interface.md).
REMAPPINGS = []


def launch_arguments():
    """Return the declared arguments (:data:`ARGUMENTS`)."""
    return [DeclareLaunchArgument(name, default_value=default, description=description)
            for name, (default, description) in ARGUMENTS.items()]


def truth(text, name):
    """Return a launch argument's ``true``/``false`` as a bool; ValueError naming it if neither."""
    if text.lower() not in ('true', 'false'):
        raise ValueError(f'{name}: expected true or false, got {text!r}')
    return text.lower() == 'true'


def node_specs(values):
    """Return ``[(node name, params files, parameters)]`` for the argument ``values`` (text).

    The parameters are ``graph.graph_parameters`` of the controller, the world (its goal
    tolerance read from the world file) and the mode, with the robot profile's
    (``robot_profiles.node_overrides``) with the ``params_file``'s over it, the recorder's
    ``bag`` and the live view's port;
    ValueError (naming the argument) for a value that is not one of the choices.
    """
    from sim_world.world import load_world

    if values['controller'] not in graph.CONTROLLERS:
        raise ValueError(f"controller: expected one of {', '.join(sorted(graph.CONTROLLERS))}, "
                         f"got {values['controller']!r}")
    session = truth(values['session'], 'session')
    nodes = list(graph.GRAPH_NODES)
    if not truth(values['record'], 'record'):
        nodes.remove('recorder')
    if truth(values['live'], 'live'):
        nodes.append(graph.LIVE_NODE)
    params = graph.graph_parameters(
        values['controller'], values['world'], load_world(values['world']).goal.tolerance,
        'session' if session else 'run',
        float(values['real_time_factor']) if session else None, nodes=tuple(nodes))
    given = robot_profiles.params_file_triples(values['params_file']) \
        if values['params_file'] else []
    profile = robot_profiles.node_overrides(
        robot_profiles.with_profile(values['robot'], given))
    for name in nodes:
        params[name].update(profile.get(name, {}))
    if 'recorder' in params:
        params['recorder']['output'] = values['bag']
    if graph.LIVE_NODE in params:
        params[graph.LIVE_NODE].update(address='127.0.0.1', port=int(values['live_port']))
    return [(name, [str(path) for path in graph.params_files(name)], params[name])
            for name in nodes]


def launch_nodes(context):
    """Return the Node actions for the arguments as given on the command line."""
    values = {name: LaunchConfiguration(name).perform(context) for name in ARGUMENTS}
    return [Node(package=PACKAGE, executable=name, name=name, output='screen',
                 parameters=[*files, params], remappings=REMAPPINGS)
            for name, files, params in node_specs(values)]


def generate_launch_description():
    """Return the launch description: the arguments, then the nodes they ask for."""
    return LaunchDescription(launch_arguments() + [OpaqueFunction(function=launch_nodes)])
