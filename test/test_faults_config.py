"""Bad configuration fails loudly: unknown params-file keys, broken relations, malformed worlds.

Nodes are real processes started with the bad configuration (they must exit with code 2 and a
message naming the key); malformed world files go through ``fuzzy-apf-nav run`` and ``world
check`` (one clear line, exit 2, never a traceback).
"""

import subprocess
import sys

import pytest

from fuzzy_apf_nav.harness.launcher import main as run_main
from fuzzy_apf_nav.harness.world_cli import main as world_main

PAPER_DYNAMIC = """name: bad
start: {x: 0.0, y: 0.0, yaw: 0.0}
goal: {x: 8.0, y: 14.0, tolerance: 0.3}
time_limit: 150.0
obstacles:
  - {shape: circle, center: [3.0, 5.0], radius: 0.6}
"""
MALFORMED = {
    'not_yaml': '{{{',
    'empty': '',
    'a_list': '- 1\n- 2\n',
    'missing_goal': 'name: x\nstart: {x: 0, y: 0, yaw: 0}\n',
    'negative_radius': PAPER_DYNAMIC.replace('radius: 0.6', 'radius: -1'),
    'unknown_shape': PAPER_DYNAMIC.replace('shape: circle', 'shape: blob'),
    'nan_goal': PAPER_DYNAMIC.replace('x: 8.0', 'x: .nan'),
    'text_number': PAPER_DYNAMIC.replace('time_limit: 150.0', 'time_limit: soon'),
    'python_tag': PAPER_DYNAMIC + 'extra: !!python/object/apply:os.system ["true"]\n',
}


@pytest.mark.parametrize('case', sorted(MALFORMED))
def test_malformed_world_one_clear_message_exit_2(case, tmp_path, capsys):
    """``run`` and ``world check``: exit 2, one line naming the file, no traceback."""
    path = tmp_path / f'{case}.yaml'
    path.write_text(MALFORMED[case])
    for main, argv in ((run_main, [str(path), '--runs-dir', str(tmp_path / 'runs')]),
                       (world_main, ['check', str(path)])):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and path.name in err and 'expected' in err, err
        assert 'Traceback' not in err
    assert not (tmp_path / 'runs').exists()


def test_missing_and_binary_world_files(tmp_path, capsys):
    """A missing file and a binary file: exit 2 with one line."""
    binary = tmp_path / 'binary.yaml'
    binary.write_bytes(bytes(range(256)))
    for path in (tmp_path / 'missing.yaml', binary):
        assert world_main(['check', str(path)]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and path.name in err, err


def test_cli_malformed_world_exit_2(tmp_path):
    """The installed command itself: exit 2, no traceback."""
    path = tmp_path / 'bad.yaml'
    path.write_text(MALFORMED['negative_radius'])
    result = subprocess.run([sys.executable, '-m', 'fuzzy_apf_nav.cli', 'run', str(path)],
                            capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert result.returncode == 2 and 'Traceback' not in result.stderr
    assert 'obstacles[0].radius' in result.stderr


@pytest.mark.ros
@pytest.mark.parametrize('module, params_file, expected', [
    ('fuzzy_apf_nav.nodes.pid_controller',
     'pid_controller:\n  ros__parameters:\n    velocity_kp: 2.0\n    velocity_kpp: 3.0\n',
     'velocity_kpp'),
    ('sim_world.simulator_node',
     'simulator:\n  ros__parameters:\n    sensors.front.min_range: 5.0\n',
     'min_range'),
    ('fuzzy_apf_nav.nodes.planner',
     'planner:\n  ros__parameters:\n    min_speed: 2.0\n    max_speed: 1.0\n',
     'min_speed'),
    ('fuzzy_apf_nav.nodes.planner',
     'planner:\n  ros__parameters:\n    escape_source: map\n',
     'parameter world'),
    ('fuzzy_apf_nav.nodes.planner',
     'planner:\n  ros__parameters:\n    sensors.left.fov: 0.9\n',
     'sensors.left.fov=0.9'),
    ('fuzzy_apf_nav.nodes.fuzzy_controller',
     'fuzzy_controller:\n  ros__parameters:\n    sensors.right.fov: 0.9\n',
     'sensors.right.fov=0.9'),
    ('fuzzy_apf_nav.nodes.pid_controller',
     'pid_controller:\n  ros__parameters:\n    robot.wheel_radius: 0.0\n',
     'robot.wheel_radius'),
])
def test_bad_params_file_refused_at_start(ros_processes, tmp_path, module, params_file,
                                          expected):
    """Unknown key, min_range >= max_range, min_speed > max_speed, escape_source map without
    a world, cones of two widths, a wheel radius out of range: exit 2 naming the key."""
    path = tmp_path / 'bad.yaml'
    path.write_text(params_file)
    node = ros_processes(module, ros_args=['--params-file', str(path)])
    assert node.wait(90.0) == 2, node.output()
    assert 'refused' in node.output() and expected in node.output()


@pytest.mark.ros
@pytest.mark.parametrize('source', ['obstacle_source', 'escape_source'])
def test_planner_with_a_map_source_and_its_world_starts(ros_processes, source):
    """obstacle_source or escape_source map with a world: the planner loads it and comes up."""
    from ros_helpers import RosTestNode

    node = ros_processes('fuzzy_apf_nav.nodes.planner',
                         params={source: 'map', 'world': 'paper_dynamic'})
    with RosTestNode(ros_processes.domain_id) as ros:
        assert ros.spin_until(
            lambda: ros.node.count_publishers('/apf/desired_velocity') > 0, 60.0), \
            node.output()
    assert node.is_running() and 'refused' not in node.output()
