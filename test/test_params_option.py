"""``--params FILE``: a ROS params file over the nodes' own and the robot profile, under --set.

The file is read as rclpy reads one (nested names joined with dots, a leading ``/`` on a node,
``/**`` for every node that declares the name); ``run``, ``session`` and ``bench`` layer it as
profile < files in turn < ``--set``; a bad file is refused before anything runs, naming it. The
launch file takes it as ``params_file:=FILE``, and a node takes the same file with
``--ros-args --params-file`` (checked on a live planner over its parameter services).
"""

import json
from pathlib import Path

import pytest
import yaml

from fuzzy_apf_nav.evaluation import navigation_bench as bench
from fuzzy_apf_nav.harness.launcher import parse_args, RunSession
from fuzzy_apf_nav.harness.robot_profiles import params_file_triples, profile_overrides
from sim_world.world import load_world

ROOT = Path(__file__).resolve().parents[1]


def _write(path, document):
    """Write ``document`` as YAML to ``path``; return the path as text."""
    Path(path).write_text(yaml.safe_dump(document, sort_keys=False))
    return str(path)


def _params(**nodes):
    """Return a params file document of ``{node: {name: value}}``."""
    return {node: {'ros__parameters': values} for node, values in nodes.items()}


def test_a_params_file_reads_as_rclpy_reads_it(tmp_path):
    """Nested names joined with dots, ``/planner`` as ``planner``, ``/**`` to every declarer."""
    path = _write(tmp_path / 'p.yaml', {
        '/planner': {'ros__parameters': {'zeta': 2.0, 'robot': {'radius': 0.3}}},
        '/**': {'ros__parameters': {'sensor_input': 'both'}},
        'fuzzy_controller': {'ros__parameters': {'max_omega': 1.5}}})
    triples = params_file_triples(path)
    assert triples[:2] == [('planner', 'zeta', 2.0), ('planner', 'robot.radius', 0.3)]
    assert sorted(n for n, k, _ in triples if k == 'sensor_input') == \
        ['fuzzy_controller', 'planner']
    assert triples[-1] == ('fuzzy_controller', 'max_omega', 1.5)
    # a profile is such a file
    assert profile_overrides('paper_lidar') == params_file_triples(
        ROOT / 'config' / 'robots' / 'paper_lidar.yaml')


@pytest.mark.parametrize('content, expected', [
    ('planner: [1, 2', 'not YAML'),
    ('- 1\n- 2\n', 'expected a params file'),
    ('navigator:\n  ros__parameters: {zeta: 1.0}\n', "'navigator'"),
    ('planner:\n  zeta: 1.0\n', 'ros__parameters'),
])
def test_a_file_that_is_not_a_params_file_of_the_graph_is_refused_naming_it(
        tmp_path, capsys, content, expected):
    """``run`` and ``bench`` stop at once (exit 2), the message naming the file and the fault."""
    path = tmp_path / 'bad.yaml'
    path.write_text(content)
    for parse in (lambda: parse_args(['paper_static', '--params', str(path)]),
                  lambda: bench.parse_args(['--suite', 'paper', '--params', str(path)])):
        with pytest.raises(SystemExit) as stop:
            parse()
        assert stop.value.code == 2
        err = capsys.readouterr().err
        assert 'bad.yaml' in err and expected in err, err


def test_a_missing_file_or_a_key_the_launcher_owns_is_refused(tmp_path, capsys):
    owned = _write(tmp_path / 'owned.yaml', _params(planner={'variant': 'apf'}))
    for argv, expected in ((['--params', str(tmp_path / 'none.yaml')], 'cannot read'),
                           (['--params', owned], 'planner.variant is set by the launcher')):
        with pytest.raises(SystemExit):
            parse_args(['paper_static', *argv])
        assert expected in capsys.readouterr().err


def test_run_layers_profile_then_files_then_set():
    """jackal's planner max_speed 2.0 < file 1.5 < later file 1.2 < --set 1.1; the file's
    other key survives; every node gets the description the file gives the simulator."""
    import tempfile
    with tempfile.TemporaryDirectory() as folder:
        first = _write(Path(folder) / 'a.yaml', _params(
            planner={'max_speed': 1.5, 'zeta': 3.0}, simulator={'robot.radius': 0.25}))
        second = _write(Path(folder) / 'b.yaml', _params(planner={'max_speed': 1.2}))
        args = parse_args(['paper_static', '--robot', 'jackal', '--params', first,
                           '--params', second])
        params = RunSession(load_world('paper_static'), args).node_parameters(
            'paper_static', Path(folder))
        assert params['planner']['max_speed'] == 1.2 and params['planner']['zeta'] == 3.0
        assert params['planner']['robot.radius'] == 0.25           # shared, over the profile's
        assert params['fuzzy_controller']['robot.radius'] == 0.25
        assert params['planner']['sensor_input'] == 'scan'        # the profile's, untouched
        args = parse_args(['paper_static', '--robot', 'jackal', '--params', first,
                           '--set', 'planner.max_speed=1.1'])
        params = RunSession(load_world('paper_static'), args).node_parameters(
            'paper_static', Path(folder))
        assert params['planner']['max_speed'] == '1.1'


def test_bench_takes_a_params_file_as_the_same_set(tmp_path):
    """In-process, ``--params`` of escape_source map gives record for record the runs of
    ``--set planner.escape_source=map``: discs_18 reached on a short path (a timeout at the
    defaults, as test_bench's ``--set`` test shows)."""
    path = _write(tmp_path / 'map.yaml', _params(planner={'escape_source': 'map'}))
    documents = []
    for option in (['--params', path], ['--set', 'planner.escape_source=map']):
        out = tmp_path / f'{option[0][2:]}.json'
        assert bench.main(['--suite', 'discs', '--seeds', '18', '--controllers', 'fuzzy_apf',
                           '--jobs', '1', *option, '--json', str(out)]) == 0
        documents.append(json.loads(out.read_text()))
    timing = ('wall_time_s',)
    records = [[{k: v for k, v in r.items() if k not in timing} for r in d['records']]
               for d in documents]
    assert records[0] == records[1]
    assert records[0][0]['outcome'] == 'reached' and records[0][0]['path_ratio'] < 1.4
    assert '--params' in documents[0]['command']


def test_the_launch_file_takes_params_file_over_the_profile(tmp_path):
    """``params_file:=FILE`` reaches its nodes over ``robot:=jackal``; empty means none."""
    import importlib.util
    pytest.importorskip('launch_ros', reason='the upstream launch_ros is not installed')
    spec = importlib.util.spec_from_file_location(
        'navigation_launch', ROOT / 'launch' / 'navigation.launch.py')
    launch_file = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(launch_file)
    values = {name: default for name, (default, _) in launch_file.ARGUMENTS.items()}
    path = _write(tmp_path / 'p.yaml', _params(planner={'max_speed': 1.5}))
    planner = dict((n, p) for n, _, p in launch_file.node_specs(
        dict(values, robot='jackal', params_file=path)))['planner']
    assert planner['max_speed'] == 1.5 and planner['sensor_input'] == 'scan'
    plain = dict((n, p) for n, _, p in launch_file.node_specs(
        dict(values, robot='jackal')))['planner']
    assert plain['max_speed'] == 2.0


@pytest.mark.ros
def test_a_node_takes_the_same_file_with_params_file(tmp_path, ros_processes):
    """``python -m fuzzy_apf_nav.nodes.planner --ros-args --params-file config/planner.yaml
    --params-file FILE``: the live planner holds the file's values (nested names too)."""
    from rcl_interfaces.srv import GetParameters
    from rclpy.parameter import parameter_value_to_python
    from ros_helpers import RosTestNode

    path = _write(tmp_path / 'tuned.yaml', _params(planner={'zeta': 2.5, 'slow_radius': 0.9}))
    ros_processes('fuzzy_apf_nav.nodes.planner', ros_args=[
        '--params-file', str(ROOT / 'config' / 'planner.yaml'), '--params-file', path])
    with RosTestNode(ros_processes.domain_id, 'params_option_test') as ros:
        client = ros.node.create_client(GetParameters, '/planner/get_parameters')
        response = ros.call(client, GetParameters.Request(names=['zeta', 'slow_radius']), 60.0)
    assert response is not None, 'the planner answered no get_parameters'
    assert [parameter_value_to_python(v) for v in response.values] == [2.5, 0.9]
