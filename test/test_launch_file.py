"""``launch/navigation.launch.py`` starts what the launcher starts: one table, ``graph``.

``launch`` and ``launch_ros`` come with a full ROS 2 install (test_ros2_launch.py runs the file
under the upstream ``ros2 launch``); here tiny stand-ins of their modules let the file be
loaded, and the test compares, for every ``controller:=`` and both modes, the nodes, params
files (the tuned PID gains included) and parameters the launch file gives each node with the
command line the Python launcher (``fuzzy-apf-nav run`` / ``session``) builds for it.
"""

import argparse
import ast
import importlib.util
from pathlib import Path
import sys
import types

import pytest

from fuzzy_apf_nav.harness import graph
from fuzzy_apf_nav.harness.launcher import node_command, parse_args, RunSession
from sim_world.world import load_world

ROOT = Path(__file__).resolve().parents[1]
LAUNCH_FILE = ROOT / 'launch' / 'navigation.launch.py'
#: What only the launcher sets: its run folder, run control and the live view's address.
#: What only the launcher sets: its run folder, its paused start, and the readers tick 0 waits
#: for (its own observer among them; a ``ros2 launch`` graph starts at once).
LAUNCHER_ONLY = {'recorder': {'output', 'custom_data'},
                 'simulator': {'start_paused', 'start_subscribers'},
                 graph.LIVE_NODE: {'address', 'port'}}


class _Recorded:
    """A stand-in launch entity: keeps the arguments it was built with."""

    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


class _Configuration(_Recorded):
    """A stand-in LaunchConfiguration: ``perform`` reads the stand-in context's values."""

    def perform(self, context):
        return context[self.args[0]]


def _console_scripts():
    """Return setup.py's console_scripts as ``{name: module}``, read from its AST.

    ``module`` is the module whose ``main`` the script runs: for a node's script, the module
    its ``nodes.entry`` function imports.
    """
    tree = ast.parse((ROOT / 'setup.py').read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            for key, value in zip(node.keys, node.values):
                if isinstance(key, ast.Constant) and key.value == 'console_scripts':
                    entries = [ast.literal_eval(item) for item in value.elts]
                    targets = {name.strip(): target.strip().split(':')
                               for name, target in (entry.split('=') for entry in entries)}
                    return {name: (getattr(importlib.import_module(module), function).module
                                   if module == 'fuzzy_apf_nav.nodes.entry' else module)
                            for name, (module, function) in targets.items()}
    raise AssertionError('setup.py: no console_scripts')


@pytest.fixture
def launch_file(monkeypatch):
    """Return the launch file loaded as a module, over stand-ins of launch and launch_ros."""
    def module(name, **attributes):
        fake = types.ModuleType(name)
        fake.__dict__.update(attributes)
        return fake

    for name, fake in {
            'launch': module('launch', LaunchDescription=_Recorded),
            'launch.actions': module('launch.actions', DeclareLaunchArgument=_Recorded,
                                     OpaqueFunction=_Recorded),
            'launch.substitutions': module('launch.substitutions',
                                           LaunchConfiguration=_Configuration),
            'launch_ros': module('launch_ros'),
            'launch_ros.actions': module('launch_ros.actions', Node=_Recorded)}.items():
        monkeypatch.setitem(sys.modules, name, fake)
    spec = importlib.util.spec_from_file_location('navigation_launch', LAUNCH_FILE)
    launch_module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(launch_module)
    return launch_module


def _defaults(launch_file, **values):
    """Return the launch arguments' defaults with ``values`` over them (text)."""
    return {**{name: default for name, (default, _) in launch_file.ARGUMENTS.items()},
            **{name: str(value) for name, value in values.items()}}


def _launcher_command(tmp_path, argv, mode):
    """Return ``{node: (params files, {name: value text})}`` of the launcher's command lines."""
    args = parse_args(argv, mode)
    session = RunSession(load_world(args.world), args)
    commands = {}
    for name, params in session.node_parameters(args.world, tmp_path).items():
        command = node_command(name, params)
        files = [command[i + 1] for i, word in enumerate(command) if word == '--params-file']
        values = dict(command[i + 1].split(':=', 1) for i, word in enumerate(command)
                      if word == '-p')
        commands[name] = (files, values)
    return commands


def test_launch_file_parses_and_documents_itself():
    """The file is valid Python; the module and its functions have docstrings."""
    tree = ast.parse(LAUNCH_FILE.read_text())
    assert ast.get_docstring(tree)
    functions = [n for n in tree.body if isinstance(n, ast.FunctionDef)]
    assert 'generate_launch_description' in [f.name for f in functions]
    assert all(ast.get_docstring(f) for f in functions)


def test_description_declares_every_argument_and_defers_the_nodes(launch_file):
    """Every argument is declared with its default; the nodes come from one OpaqueFunction."""
    description = launch_file.generate_launch_description()
    [entities] = description.args
    declared = {e.args[0]: e.kwargs['default_value'] for e in entities[:-1]}
    assert declared == {name: d for name, (d, _) in launch_file.ARGUMENTS.items()}
    assert entities[-1].kwargs['function'] is launch_file.launch_nodes
    nodes = launch_file.launch_nodes(_defaults(launch_file))
    scripts = _console_scripts()
    assert [node.kwargs['name'] for node in nodes] == list(graph.GRAPH_NODES)
    for node in nodes:
        name = node.kwargs['name']
        assert node.kwargs['executable'] == name and node.kwargs['package'] == 'fuzzy_apf_nav'
        assert scripts[name] == graph.NODES[name][0]          # ros2 run starts that module
        assert node.kwargs['remappings'] == []
    # the session, recorded by default, the live view on request
    names = [n.kwargs['name'] for n in launch_file.launch_nodes(
        _defaults(launch_file, record='false', live='true'))]
    assert 'recorder' not in names and graph.LIVE_NODE in names


@pytest.mark.parametrize('controller', sorted(graph.CONTROLLERS))
@pytest.mark.parametrize('mode', graph.MODES)
def test_launch_file_and_launcher_start_the_same_graph(launch_file, tmp_path, controller, mode):
    """Same nodes, params files (tuned gains too) and parameters as the launcher's commands."""
    session = mode == 'session'
    specs = launch_file.node_specs(_defaults(
        launch_file, controller=controller, session=str(session).lower(), live='true'))
    argv = ['paper_static', '--controller', controller]
    argv += ['--live', '127.0.0.1:8765'] if not session else []
    commands = _launcher_command(tmp_path, argv, mode)
    assert [name for name, _, _ in specs] == list(commands)
    for name, files, params in specs:
        launcher_files, launcher_values = commands[name]
        assert files == launcher_files
        launched = {k: graph.parameter_text(v) for k, v in params.items()
                    if k not in LAUNCHER_ONLY.get(name, ())}
        expected = {k: v for k, v in launcher_values.items()
                    if k not in LAUNCHER_ONLY.get(name, ())}
        assert launched == expected, name
    pid_files = dict((n, f) for n, f, _ in specs)['pid_controller']
    assert [Path(f).name for f in pid_files] == ['pid_controller.yaml', 'pid_gains.yaml']
    planner = dict((n, p) for n, _, p in specs)['planner']
    variant, _, escape = graph.CONTROLLERS[controller]
    assert (planner['variant'], planner['escape']) == (variant, escape)


@pytest.mark.parametrize('robot', ['turtlebot3', 'jackal'])
def test_robot_profile_reaches_every_node_as_with_the_launcher(launch_file, tmp_path, robot):
    """``robot:=NAME`` gives each node what ``run --robot NAME`` gives it: the profile's own
    values and the simulator's description in every node that declares it."""
    specs = launch_file.node_specs(_defaults(launch_file, robot=robot, session='false'))
    commands = _launcher_command(tmp_path, ['paper_static', '--robot', robot], 'run')
    assert [name for name, _, _ in specs] == list(commands)
    for name, files, params in specs:
        launched = {k: graph.parameter_text(v) for k, v in params.items()
                    if k not in LAUNCHER_ONLY.get(name, ())}
        expected = {k: v for k, v in commands[name][1].items()
                    if k not in LAUNCHER_ONLY.get(name, ())}
        assert launched == expected, name
    params = {name: values for name, _, values in specs}
    radius = params['simulator']['robot.radius']
    assert radius != 0.2 and params['planner']['robot.radius'] == radius
    assert params['fuzzy_controller']['robot.radius'] == radius
    assert params['simulator']['sensors.scan.enabled'] is True
    assert params['planner']['sensor_input'] == params['fuzzy_controller']['sensor_input'] \
        == 'scan'
    assert params['pid_controller']['robot.wheel_radius'] \
        == params['simulator']['robot.wheel_radius']


def test_bad_arguments_are_refused_with_their_name(launch_file):
    """A controller or a flag that is not one of the choices is refused, naming it."""
    for values, text in (({'controller': 'nav2'}, 'controller: expected one of'),
                         ({'robot': 'nav2'}, 'robot: expected one of'),
                         ({'session': 'yes'}, 'session: expected true or false')):
        with pytest.raises(ValueError, match=text):
            launch_file.node_specs(_defaults(launch_file, **values))


def test_parse_args_namespace_has_a_mode():
    """``parse_args`` says which mode it parsed for (the launcher's RunSession reads it)."""
    assert isinstance(parse_args(['paper_static']), argparse.Namespace)
    assert parse_args(['paper_static']).mode == 'run'
    assert parse_args(['paper_static'], 'session').mode == 'session'
