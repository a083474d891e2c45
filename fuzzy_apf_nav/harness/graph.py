"""The ROS graph as one table: nodes, params files, ``--controller`` presets, run modes.

Both ways of starting the graph read this module and nothing else for what to start and how:
the Python launcher (``fuzzy-apf-nav run`` / ``session``, ``fuzzy_apf_nav/harness/launcher.py``)
and the launch file (``ros2 launch fuzzy_apf_nav navigation.launch.py``). Contract:

- :data:`NODES`: node name (= executable = params file ``config/<name>.yaml``) -> (python
  module, uses simulated time). :data:`GRAPH_NODES` are always started, in that order (the
  recorder first, so it records from the first message); :data:`LIVE_NODE` only with a live
  view.
- :func:`params_files`: a node's params files in load order, a later one winning: its own,
  then :data:`PARAMS_OVERLAYS` that exist (the PID gains tuned by ``tune-pid``).
- :func:`graph_parameters`: the parameters set beside the params files, per node:
  ``use_sim_time``, the ``--controller`` preset (:data:`CONTROLLERS`), the world (the
  simulator's and the planner's ``world``, the planner's ``goal_tolerance`` from the world
  file) and the mode: a one-goal ``run`` (lockstep, or real time at ``real_time_factor``) or an
  interactive ``session`` (real time, goal after goal).

Importing it loads neither rclpy nor the method's algorithms.
"""

from fuzzy_apf_nav.pipeline.presets import CONTROLLERS
from fuzzy_apf_nav.basics.resources import config_file

NODES = {
    # node name: (python module, uses simulated time)
    'recorder': ('fuzzy_apf_nav.nodes.recorder', True),
    'simulator': ('sim_world.simulator_node', False),
    'planner': ('fuzzy_apf_nav.nodes.planner', True),
    'fuzzy_controller': ('fuzzy_apf_nav.nodes.fuzzy_controller', True),
    'pid_controller': ('fuzzy_apf_nav.nodes.pid_controller', True),
    'live_view': ('fuzzy_apf_nav.nodes.live_view', True),
}
#: The nodes every run and session starts, in this order.
GRAPH_NODES = ('recorder', 'simulator', 'planner', 'fuzzy_controller', 'pid_controller')
#: The node that serves the graph to Foxglove (``run --live``, ``session``), when there is one.
LIVE_NODE = 'live_view'
#: Node -> params files layered over its own when present (a later file wins).
PARAMS_OVERLAYS = {'pid_controller': ('pid_gains',)}
#: The run modes: one goal per run, or an interactive session.
MODES = ('run', 'session')
#: Default ``--controller`` / ``controller:=``: the paper's method.
DEFAULT_CONTROLLER = 'fuzzy_apf'


def params_files(name):
    """Return node ``name``'s params files in load order (its own, then the present overlays)."""
    files = [config_file(name)]
    for overlay in PARAMS_OVERLAYS.get(name, ()):
        try:
            files.append(config_file(overlay))
        except FileNotFoundError:
            pass
    return files


def preset_parameters(controller):
    """Return ``{node: {name: value}}`` of a ``--controller`` preset; KeyError if unknown."""
    variant, mode, escape = CONTROLLERS[controller]
    return {'planner': {'variant': variant, 'escape': escape},
            'fuzzy_controller': {'mode': mode}}


def graph_parameters(controller=DEFAULT_CONTROLLER, world_file=None, goal_tolerance=None,
                     mode='run', real_time_factor=None, nodes=GRAPH_NODES):
    """Return ``{node: {name: value}}``: what is set beside ``nodes``' params files.

    ``world_file`` (a name or a path) goes to the simulator and the planner, ``goal_tolerance``
    (the world's) to the planner. ``mode`` ``session`` runs the simulator in a session in real
    time at ``real_time_factor`` (default 1.0); ``run`` keeps lockstep unless
    ``real_time_factor`` is given. Values are typed (bool, float, str).
    """
    if mode not in MODES:
        raise ValueError(f'mode: expected one of {", ".join(MODES)}, got {mode!r}')
    result = {name: {'use_sim_time': NODES[name][1]} for name in nodes}
    for name, values in preset_parameters(controller).items():
        result[name].update(values)
    if world_file is not None:
        result['simulator']['world'] = str(world_file)
        result['planner']['world'] = str(world_file)
    if goal_tolerance is not None:
        result['planner']['goal_tolerance'] = float(goal_tolerance)
    if mode == 'session':
        result['simulator'].update(session=True, lockstep=False,
                                   real_time_factor=float(real_time_factor or 1.0))
    elif real_time_factor is not None:
        result['simulator'].update(lockstep=False, real_time_factor=float(real_time_factor))
    return result


def parameter_text(value):
    """Return ``value`` as the text of ``-p NAME:=VALUE`` (YAML: true/false, numbers, text)."""
    if isinstance(value, bool):
        return str(value).lower()
    return str(value)
