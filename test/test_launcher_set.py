"""``fuzzy-apf-nav run --set NODE.NAME=VALUE`` through the whole graph.

Two launcher runs of ``paper_static``: one with ``escape_source: map`` from a ``--params`` file
under a ``--set`` (the graph must then drive exactly the in-process loop with
``PlannerConfig(escape_source='map')``, whose path differs from the default one), one with a value
the planner refuses (the run must end ``failed`` with the planner as ``failed_node``, the planner's
log naming the key). A key the launcher owns is refused before any node starts (exit 2). Two on the
robot's description: a simulator ``--set`` of ``robot.*``, ``motor.*`` or ``sensors.*`` reaches the
navigation nodes (the graph drives the in-process loop of that robot), and a cone width the
navigation cannot take fails the run at start.
"""

import json
import subprocess
import sys

import pytest

from dataclasses import replace

from fuzzy_apf_nav.ros.bag import read_bag_rosbags, read_metadata
from fuzzy_apf_nav.harness.closed_loop import run_world
from fuzzy_apf_nav.pipeline.planner_step import PlannerConfig
from fuzzy_apf_nav.basics.resources import config_file
from fuzzy_apf_nav.tuning.tune_pid import load_gains
from ros_helpers import release_domain_id, reserve_domain_id, ros_env
from fuzzy_apf_nav.robot.body import RobotParams
from fuzzy_apf_nav.robot.sensors import default_sensors
from sim_world.world import load_world

pytestmark = [pytest.mark.ros, pytest.mark.e2e]


def launch(tmp_path, name, *options):
    """Run ``fuzzy-apf-nav run paper_static`` with ``options``; return (result, run folder)."""
    run_dir = tmp_path / name
    domain_id = reserve_domain_id()
    try:
        result = subprocess.run(
            [sys.executable, '-m', 'fuzzy_apf_nav.cli', 'run', 'paper_static', '--run-dir',
             str(run_dir), '--wall-timeout', '300', *options],
            env=ros_env(tmp_path, domain_id), capture_output=True, text=True, timeout=420)
    finally:
        release_domain_id(domain_id)
    return result, run_dir


def test_a_set_parameter_drives_the_graph_as_the_same_setting_drives_the_loop(tmp_path):
    """escape_source map: same path as in-process to 1 mm, not the default path.

    It comes from a ``--params`` file that also sets zeta 4.0, which ``--set planner.zeta=1.0``
    (the default) overrides: the file reaches the graph and ``--set`` wins over it.
    """
    params = tmp_path / 'map.yaml'
    params.write_text('planner:\n  ros__parameters:\n    escape_source: map\n    zeta: 4.0\n')
    result, run_dir = launch(tmp_path, 'map', '--params', str(params), '--set', 'planner.zeta=1.0')
    assert result.returncode == 0, result.stdout + result.stderr
    summary = json.loads((run_dir / 'summary.json').read_text())
    assert summary['parameters'] == {'planner.escape_source': 'map', 'planner.zeta': '1.0'}
    assert summary['params_files'] == [str(params)]
    world, gains = load_world('paper_static'), load_gains(config_file('pid_gains'))
    with_map = run_world(world, wheel_gains=gains,
                         planner_config=PlannerConfig(escape_source='map')).metrics
    default = run_world(world, wheel_gains=gains).metrics
    assert summary['path_length_m'] == pytest.approx(with_map['path_length_m'], abs=1e-3)
    assert abs(with_map['path_length_m'] - default['path_length_m']) > 0.1
    custom = read_metadata(run_dir / 'bag')['custom_data']
    assert custom['planner.zeta'] == '1.0' and custom['controller'] == 'fuzzy_apf'
    assert custom['params'] == str(params)


def test_a_value_the_node_refuses_fails_the_run_naming_the_key(tmp_path):
    """The planner exits 2 at start; the launcher stops the rest and says which node."""
    result, run_dir = launch(tmp_path, 'bad', '--set', 'planner.escape_source=oracle')
    assert result.returncode == 1, result.stdout + result.stderr
    summary = json.loads((run_dir / 'summary.json').read_text())
    assert summary['outcome'] == 'failed' and summary['failed_node'] == 'planner'
    assert summary['exit_code'] == 2
    assert 'escape_source' in (run_dir / 'logs' / 'planner.log').read_text()


@pytest.mark.parametrize('text, expected', [
    ('planner.variant=apf', 'planner.variant is set by the launcher'),
    ('navigator.d0=1', "node 'navigator' is not one of"),
    ('planner.d0', 'expected NODE.NAME=VALUE'),
])
def test_a_key_the_launcher_owns_or_cannot_place_is_refused_before_any_node(tmp_path, text,
                                                                            expected):
    """Exit 2 from the command line; no run folder is made."""
    result, run_dir = launch(tmp_path, 'refused', '--set', text)
    assert result.returncode == 2 and expected in result.stderr, result.stderr
    assert not run_dir.exists()


def test_the_simulated_robot_s_description_reaches_the_navigation_nodes(tmp_path):
    """A wider robot on larger wheels, a stronger motor at 11 V, the front cone turned 0.05
    rad: the graph's path is the in-process loop's of that robot to 1 mm. With the navigation
    nodes at their defaults (the simulator alone changed) it is 16.25 m against 16.45 m."""
    settings = {'robot.radius': 0.25, 'robot.wheel_radius': 0.055, 'motor.gain': 2.2,
                'motor.max_voltage': 11.0, 'sensors.front.mount_angle': 0.05}
    options = [item for key, value in settings.items()
               for item in ('--set', f'simulator.{key}={value}')]
    result, run_dir = launch(tmp_path, 'robot', *options)
    assert result.returncode == 0, result.stdout + result.stderr
    summary = json.loads((run_dir / 'summary.json').read_text())
    sensors = default_sensors()
    robot = RobotParams(radius=0.25, wheel_radius=0.055, motor_gain=2.2, max_voltage=11.0)
    gains = load_gains(config_file('pid_gains'))
    described = run_world(load_world('paper_static'), wheel_gains=gains, robot=robot,
                          sensors=(replace(sensors[0], mount_angle=0.05),) + sensors[1:])
    assert summary['path_length_m'] == pytest.approx(described.metrics['path_length_m'],
                                                     abs=1e-3)
    for node in ('planner', 'fuzzy_controller'):
        assert 'describes another cone' not in (run_dir / 'logs' / f'{node}.log').read_text()


def test_cones_of_two_widths_fail_the_run_at_start_naming_the_key(tmp_path):
    """sensors.left.fov alone changed: planner and fuzzy controller refuse it (exit 2)."""
    result, run_dir = launch(tmp_path, 'fov', '--set', 'simulator.sensors.left.fov=0.9')
    assert result.returncode == 1, result.stdout + result.stderr
    summary = json.loads((run_dir / 'summary.json').read_text())
    assert summary['outcome'] == 'failed' and summary['exit_code'] == 2
    assert summary['failed_node'] in ('planner', 'fuzzy_controller')
    log = (run_dir / 'logs' / f"{summary['failed_node']}.log").read_text()
    assert 'sensors.left.fov=0.9' in log


#: A scan every other tick (10 Hz at the 20 Hz tick): the nodes hold it between scans.
SCAN_ONLY = ('simulator.sensors.scan.enabled=true', 'simulator.sensors.scan.publish_every=2',
             'planner.sensor_input=scan', 'fuzzy_controller.sensor_input=scan')


def test_a_graph_on_the_scan_alone_drives_the_in_process_loop_of_the_same_set(tmp_path):
    """sensor_input scan through the graph: it comes up on /scan, and the path is the loop's.

    The launcher waits for the planner and the fuzzy controller on ``/scan`` instead of the
    three ranges (``launcher.ready_subscribers``), and ``loop_settings`` maps the same
    ``--set`` onto ``run_world(scan=..., sensor_input='scan')``. The scan comes every other
    tick: the nodes take the last one on the ticks between (``StampedInputs`` held inputs), as
    the loop does, instead of waiting for a scan stamped with each tick.
    """
    from fuzzy_apf_nav.harness.parameter_overrides import loop_settings
    options = [item for text in SCAN_ONLY for item in ('--set', text)]
    result, run_dir = launch(tmp_path, 'scan', *options)
    assert result.returncode == 0, result.stdout + result.stderr
    summary = json.loads((run_dir / 'summary.json').read_text())
    bag = read_bag_rosbags(run_dir / 'bag')                  # read back with rosbags
    scans, ticks = bag['/scan'], len(bag['/odom'])
    assert len(scans) > 100 and len(scans[0][1].ranges) == 360
    assert abs(len(scans) - ticks / 2) <= 2 + summary['ticks_republished']
    overrides = [tuple(text.split('=', 1)[0].split('.', 1)) + (text.split('=', 1)[1],)
                 for text in SCAN_ONLY]
    in_process = run_world(load_world('paper_static'),
                           wheel_gains=load_gains(config_file('pid_gains')),
                           **loop_settings(overrides)).metrics
    assert in_process['outcome'] == 'reached'
    assert summary['path_length_m'] == pytest.approx(in_process['path_length_m'], abs=1e-3)


def test_the_launcher_waits_for_the_readers_each_sensor_input_has():
    """Ranges: three readers of each /range topic; scan: /scan instead; both: both."""
    from fuzzy_apf_nav.harness.launcher import READY_SUBSCRIBERS, ready_subscribers
    assert ready_subscribers([]) == READY_SUBSCRIBERS
    scan = ready_subscribers([('planner', 'sensor_input', 'scan'),
                              ('fuzzy_controller', 'sensor_input', 'scan')])
    assert scan['/scan'] == 2 and scan['/range/front'] == READY_SUBSCRIBERS['/range/front'] - 2
    both = ready_subscribers([('planner', 'sensor_input', 'both')])
    assert both['/scan'] == 1 and both['/range/left'] == READY_SUBSCRIBERS['/range/left']
