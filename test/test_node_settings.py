"""``--set NODE.NAME=VALUE`` on the in-process loop: the nodes' parameter tables, the settings.

The bench runs in-process by default and through the graph with ``--backend ros``; one
``--set`` must mean the same on both. These tests hold the mapping to the nodes' params files:
every parameter a file holds either maps onto the loop, giving the loop's default for the
file's value, or is listed below as one the loop has no counterpart for.
"""

import argparse
from dataclasses import replace

import pytest
import yaml

from fuzzy_apf_nav.method.apf import APFParams
from fuzzy_apf_nav.additions.escape import EscapeParams
from fuzzy_apf_nav.method.fuzzy import FuzzyParams
from fuzzy_apf_nav.pipeline.presets import CONTROLLERS
from fuzzy_apf_nav.pipeline.planner_step import PlannerConfig
from fuzzy_apf_nav.harness.launcher import node_parameter
from fuzzy_apf_nav.harness.parameter_overrides import (CONTROLLER_OWNED, declared_names,
                                                       loop_settings)
from fuzzy_apf_nav.basics.resources import config_file
from fuzzy_apf_nav.robot.body import RobotParams
from fuzzy_apf_nav.robot.sensors import default_sensors

#: Node parameters with no in-process counterpart (the loop has no topics, frames or clock),
#: or whose counterpart is the simulator's (the robot's description: the loop has one robot).
CONES = ('front', 'left', 'right')
#: Where the scan frame is (the simulator's description). ``sensor_input`` set on one node
#: alone is refused: in-process both steps read one input (test below).
SCAN_MOUNT = {f'sensors.scan.{k}' for k in ('frame_id', 'mount_x', 'mount_y', 'mount_angle')}
GRAPH_ONLY = {
    'planner': {'goal_tolerance', 'odom_frame', 'marker_every', 'world', 'variant', 'escape',
                'robot.radius', 'sensor_input'} | {
        f'sensors.{c}.{k}' for c in CONES for k in ('mount_angle', 'fov', 'max_range')}
    | SCAN_MOUNT,
    'fuzzy_controller': {'mode', 'cmd_vel_stamped', 'input_timeout', 'robot.radius',
                         'robot.max_speed', 'robot.wheel_separation', 'sensor_input'} | {
        f'sensors.{c}.{k}' for c in CONES for k in ('mount_angle', 'fov')} | SCAN_MOUNT,
}


def file_values(node):
    """Return the parameters of ``config/NODE.yaml`` with their values."""
    return yaml.safe_load(config_file(node).read_text())[node]['ros__parameters']


@pytest.mark.parametrize('node', ['planner', 'fuzzy_controller'])
def test_every_file_parameter_maps_to_the_loop_default_or_is_graph_only(node):
    """The file's value of each parameter, set by name, gives the loop's own default."""
    mapped = 0
    for name, value in file_values(node).items():
        if name in GRAPH_ONLY[node]:
            with pytest.raises(ValueError, match=f'{node}.{name}'):
                loop_settings([(node, name, yaml.safe_dump(value))])
            continue
        settings = loop_settings([(node, name, yaml.safe_dump(value))])
        assert settings, name
        for key, made in settings.items():
            default = {'apf_params': APFParams(), 'planner_config': PlannerConfig(),
                       'fuzzy_params': FuzzyParams()}.get(key)
            if default is not None:
                assert made == default, (name, key)
        mapped += 1
    assert mapped >= {'planner': 25, 'fuzzy_controller': 14}[node]
    assert declared_names(node) == set(file_values(node))


def test_overrides_land_in_the_fields_they_name():
    """Each naming rule: APF field, PlannerConfig field, map_X, escape_X, avoidance, fuzzy."""
    settings = loop_settings([
        ('planner', 'd0', '0.8'), ('planner', 'escape_source', 'map'),
        ('planner', 'sectors', '8'), ('planner', 'map_cell', '0.05'),
        ('planner', 'escape_lookahead', '1.5'), ('planner', 'escape_detour', 'false'),
        ('fuzzy_controller', 'time_gap', '0.4'), ('fuzzy_controller', 'possible_full', '0.3')])
    assert settings['apf_params'] == APFParams(d0=0.8)
    config = settings['planner_config']
    assert (config.escape_source, config.sectors, config.map.cell) == ('map', 8, 0.05)
    assert config.escape == EscapeParams(lookahead=1.5, detour=False)
    assert settings['avoidance_options'] == {'time_gap': 0.4}
    assert settings['fuzzy_params'] == FuzzyParams(possible_full=0.3)
    assert loop_settings([('planner', 'd0', '1')])['apf_params'].d0 == 1.0   # int as float


@pytest.mark.parametrize('override, expected', [
    (('planner', 'squeeze', '0.2'), "planner.squeeze: node planner has no parameter"),
    (('planner', 'd0', 'abc'), 'planner.d0: expected a number'),
    (('planner', 'd0', '-1'), 'planner.d0: expected >= 0.001, got -1'),
    (('planner', 'sectors', '2.5'), 'planner.sectors: expected an integer'),
    (('planner', 'escape_detour', 'maybe'), 'planner.escape_detour: expected true or false'),
    (('planner', 'escape_source', 'oracle'), 'planner.escape_source: expected one of'),
    (('planner', 'variant', 'apf'), 'planner.variant is set by --controller'),
    (('fuzzy_controller', 'mode', 'follow'), 'fuzzy_controller.mode is set by --controller'),
    (('fuzzy_controller', 'time_gap', '-0.1'), 'fuzzy_controller.time_gap: expected >= 0'),
    (('fuzzy_controller', 'possible_full', '0.9'), 'possible_full < possible_zero'),
    (('simulator', 'lockstep', 'false'), 'simulator.lockstep: the in-process loop has no'),
    (('planner', 'robot.radius', '0.3'), 'planner.robot.radius: in-process the steps take the '
                                         'robot of the simulator: set simulator.robot.radius'),
    (('simulator', 'robot.radius', 'wide'), 'simulator.robot.radius: expected a number'),
    (('simulator', 'sensors.left.fov', '0.9'), 'one fov for the three cones'),
    (('simulator', 'sensors.rear.fov', '0.9'), 'simulator.sensors.rear.fov: node simulator has'),
    (('simulator', 'physics_dt', '0.001'), 'simulator.physics_dt: the in-process loop has no'),
    (('pid_controller', 'velocity_kp', '3'), 'pid_controller.velocity_kp: the in-process loop'),
    (('pid_controller', 'control_period', '0.1'), 'set simulator.control_period'),
    (('recorder', 'queue_depth', '0'), 'recorder.queue_depth: the in-process loop has no'),
    (('simulator', 'control_period', '0.052'), 'a positive multiple of physics_dt'),
])
def test_bad_overrides_are_refused_naming_the_key(override, expected):
    """Unknown names, wrong types, values out of range, controller-owned names, other nodes."""
    with pytest.raises(ValueError, match=expected.replace('(', r'\(')):
        loop_settings([override])


def test_the_simulator_s_robot_is_the_loop_s_robot():
    """simulator.robot.X, motor.X, sensors.NAME.X, control_period: robot, sensors, tick.

    They become run_world's ``robot``, ``sensors`` and ``control_period``.
    """
    settings = loop_settings([('simulator', 'robot.radius', '0.25'),
                              ('simulator', 'motor.gain', '2.2'),
                              ('simulator', 'sensors.front.mount_angle', '0.05'),
                              ('simulator', 'sensors.right.rays', '5')])
    assert settings['robot'] == RobotParams(radius=0.25, motor_gain=2.2)
    front, left, right = default_sensors()
    assert settings['sensors'] == (replace(front, mount_angle=0.05), left,
                                   replace(right, rays=5))
    assert set(settings) == {'robot', 'sensors'}
    assert loop_settings([('simulator', 'control_period', '0.1')]) == {'control_period': 0.1}


def test_what_the_controller_sets_is_refused_by_both_backends():
    """``--set`` of a parameter ``--controller`` sets: refused in-process and by the launcher."""
    # the controller table's three columns (variant, mode, escape) are the names it owns
    assert all(len(columns) == 3 for columns in CONTROLLERS.values())
    assert sorted(CONTROLLER_OWNED['planner'] + CONTROLLER_OWNED['fuzzy_controller']) == \
        ['escape', 'mode', 'variant']
    for node, names in CONTROLLER_OWNED.items():
        for name in names:
            with pytest.raises(ValueError, match='is set by --controller'):
                loop_settings([(node, name, 'x')])
            with pytest.raises(argparse.ArgumentTypeError, match='is set by the launcher'):
                node_parameter(f'{node}.{name}=x')


def test_the_scan_and_one_sensor_input_for_both_steps_map_onto_the_loop():
    """simulator.sensors.scan.* give run_world's scan; both nodes' sensor_input its input."""
    settings = loop_settings([('simulator', 'sensors.scan.enabled', 'true'),
                              ('simulator', 'sensors.scan.rays', '720'),
                              ('planner', 'sensor_input', 'both'),
                              ('fuzzy_controller', 'sensor_input', 'both')])
    assert settings['scan'].enabled and settings['scan'].rays == 720
    assert settings['sensor_input'] == 'both'
    with pytest.raises(ValueError, match='fuzzy_controller.sensor_input alike'):
        loop_settings([('planner', 'sensor_input', 'scan'),
                       ('fuzzy_controller', 'sensor_input', 'both')])
    with pytest.raises(ValueError, match='set simulator.sensors.scan.mount_x'):
        loop_settings([('planner', 'sensors.scan.mount_x', '0.1')])
