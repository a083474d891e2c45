"""``launch/navigation.launch.py``: what can be checked without ``launch`` and ``launch_ros``.

Those packages come with a full ROS 2 install and are not installable here, so the test checks:

1. the file parses (``ast``) and every public function has a docstring;
2. the executables it starts are exactly setup.py's console_scripts that run a node (every
   console script whose module is one of the launcher's ``NODES``), read from setup.py's AST;
3. with tiny fakes of ``launch``, ``launch.actions``, ``launch.conditions``,
   ``launch.substitutions``, ``launch_ros.actions`` and ``ament_index_python.packages`` put
   in ``sys.modules`` (the share directory faked as the source tree), running
   ``generate_launch_description()`` gives the launcher's node list: the same names, a params
   file per node that exists under ``config/`` and is the one the launcher loads,
   ``use_sim_time`` as in ``fuzzy_apf_nav.launcher.NODES``, the same extra parameter names as
   the launcher passes, and the same (no) remappings.
"""

import ast
import importlib.util
from pathlib import Path
import sys
import types

import pytest

from fuzzy_apf_nav.launcher import NODES
from fuzzy_apf_nav.resources import config_file

ROOT = Path(__file__).resolve().parents[1]
LAUNCH_FILE = ROOT / 'launch' / 'navigation.launch.py'
#: The parameters the launcher passes beside the params file (fuzzy_apf_nav/launcher.py drive),
#: less its run control: ``start_paused`` (it resumes the simulator after sending the goal) and
#: the planner's ``goal_tolerance`` from the world file (the params file's default is used).
LAUNCHER_EXTRA_PARAMETERS = {
    'simulator': {'world'}, 'planner': {'variant'}, 'fuzzy_controller': {'mode'},
    'pid_controller': set(), 'recorder': {'output'},
}


def _console_scripts():
    """Return setup.py's console_scripts as ``{name: module}``, read from its AST."""
    tree = ast.parse((ROOT / 'setup.py').read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            for key, value in zip(node.keys, node.values):
                if isinstance(key, ast.Constant) and key.value == 'console_scripts':
                    entries = [ast.literal_eval(item) for item in value.elts]
                    return {name.strip(): target.split(':')[0].strip()
                            for name, target in (entry.split('=') for entry in entries)}
    raise AssertionError('setup.py: no console_scripts')


class _Recorded:
    """A fake launch entity: keeps the arguments it was built with."""

    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


class _LaunchConfiguration(_Recorded):
    """A fake substitution that remembers the argument it names."""

    def __repr__(self):
        return f'LaunchConfiguration({self.args[0]!r})'


def _fake_modules():
    """Return fake ``launch``/``launch_ros``/``ament_index_python`` modules by name."""
    def module(name, **attributes):
        fake = types.ModuleType(name)
        fake.__dict__.update(attributes)
        return fake

    return {
        'launch': module('launch', LaunchDescription=_Recorded),
        'launch.actions': module('launch.actions', DeclareLaunchArgument=_Recorded),
        'launch.conditions': module('launch.conditions', IfCondition=_Recorded),
        'launch.substitutions': module('launch.substitutions',
                                       LaunchConfiguration=_LaunchConfiguration),
        'launch_ros': module('launch_ros'),
        'launch_ros.actions': module('launch_ros.actions', Node=_Recorded),
        'ament_index_python.packages': module(
            'ament_index_python.packages', get_package_share_directory=lambda name: str(ROOT)),
    }


@pytest.fixture
def description(monkeypatch):
    """Run generate_launch_description() with the fakes; return (arguments, nodes)."""
    for name, fake in _fake_modules().items():
        monkeypatch.setitem(sys.modules, name, fake)
    spec = importlib.util.spec_from_file_location('navigation_launch', LAUNCH_FILE)
    launch_module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(launch_module)
    result = launch_module.generate_launch_description()
    [entities] = result.args
    arguments = [e for e in entities if 'package' not in e.kwargs]
    nodes = [e for e in entities if 'package' in e.kwargs]
    return arguments, nodes


def test_launch_file_parses_and_documents_itself():
    """The file is valid Python; the module and its functions have docstrings."""
    tree = ast.parse(LAUNCH_FILE.read_text())
    assert ast.get_docstring(tree)
    functions = [n for n in tree.body if isinstance(n, ast.FunctionDef)]
    assert 'generate_launch_description' in [f.name for f in functions]
    assert all(ast.get_docstring(f) for f in functions)


def test_executables_are_the_node_console_scripts(description):
    """The launched executables are exactly the console scripts that run the launcher's nodes."""
    scripts = _console_scripts()
    node_modules = {module for module, _ in NODES.values()}
    node_scripts = {name for name, module in scripts.items() if module in node_modules}
    _, nodes = description
    executables = [node.kwargs['executable'] for node in nodes]
    assert sorted(executables) == sorted(node_scripts) == sorted(NODES)
    for node in nodes:
        assert scripts[node.kwargs['executable']] == NODES[node.kwargs['name']][0]
        assert node.kwargs['package'] == 'fuzzy_apf_nav'


def test_nodes_parameters_and_remappings_match_the_launcher(description):
    """Params files, use_sim_time, extra parameter names and remappings as the launcher's."""
    arguments, nodes = description
    assert [node.kwargs['name'] for node in nodes] == list(NODES)
    for node in nodes:
        name = node.kwargs['name']
        params_file, overrides = node.kwargs['parameters']
        assert Path(params_file).is_file(), params_file
        assert Path(params_file).resolve() == config_file(name).resolve()
        assert Path(params_file).parent == ROOT / 'config'
        assert overrides['use_sim_time'] is NODES[name][1]
        assert set(overrides) - {'use_sim_time'} == LAUNCHER_EXTRA_PARAMETERS[name]
        assert node.kwargs['remappings'] == []  # the launcher remaps nothing
    declared = {argument.args[0] for argument in arguments}
    used = {repr(value) for node in nodes for value in node.kwargs['parameters'][1].values()
            if isinstance(value, _LaunchConfiguration)}
    assert used
    assert {f'LaunchConfiguration({name!r})' for name in declared} >= used
    recorder = nodes[-1]
    assert recorder.kwargs['condition'].args[0].args == ('record',)
