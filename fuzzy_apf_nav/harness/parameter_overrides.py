"""Node parameters by name, applied to the in-process loop (``bench --set``).

The graph's nodes take their settings as ROS parameters (README, "Parameters"); the in-process
loop takes dataclasses. This module maps the first onto the second, by the nodes' naming rule,
so that one ``NODE.NAME=VALUE`` means the same on both backends:

- ``planner.NAME``: a field of ``APFParams`` (``d0``, ``eta``, ...), a scalar field of
  ``PlannerConfig`` (``escape_source``, ``sectors``, ...), ``map_X`` the field ``X`` of
  ``MapParams``, ``escape_X`` the field ``X`` of ``EscapeParams``. ``variant`` and ``escape``
  (on/off) belong to ``--controller``.
- ``fuzzy_controller.NAME``: a keyword of ``CollisionAvoidanceStep`` (``time_gap``,
  ``floor_gap``, ...) or a field of ``FuzzyParams`` (``possible_full``, ...); ``mode``
  belongs to ``--controller``.
- ``simulator.robot.X``, ``simulator.motor.X``, ``simulator.sensors.NAME.X``: the robot's
  description (``ros/robot_parameters.py``), a field of ``RobotParams`` or of the cone
  ``NAME``'s ``RangeSensorParams``. The loop gives it to every step, as the launcher gives it
  to every node that declares it; set on a navigation node alone it is refused here, since
  the loop has one robot. ``simulator.control_period`` likewise: the loop's tick, the
  simulator's and the PID's.

Only names the node's params file holds (``config/NODE.yaml``, every parameter the node
declares) are taken, so a name the node would refuse is refused here too. A value is read as
YAML, as ``-p NAME:=VALUE`` reads it, then converted to the type of the field's default; the
dataclasses check the ranges. Anything else is refused with a message naming the key.
"""

from dataclasses import fields, replace
from functools import lru_cache
import inspect

import yaml

from fuzzy_apf_nav.method.apf import APFParams
from fuzzy_apf_nav.additions.escape import EscapeParams
from fuzzy_apf_nav.method.fuzzy import FuzzyParams
from fuzzy_apf_nav.pipeline.navigation import CollisionAvoidanceStep, PlannerConfig
from fuzzy_apf_nav.robot.geometry import RobotGeometry
from fuzzy_apf_nav.additions.sensed_map import MapParams
from fuzzy_apf_nav.harness.graph import DEFAULT_CONTROLLER, preset_parameters
from fuzzy_apf_nav.ros.robot_parameters import ROBOT_PARAMETERS, SENSOR_PARAMETERS
from fuzzy_apf_nav.basics.resources import config_file
from fuzzy_apf_nav.robot.body import RobotParams
from fuzzy_apf_nav.robot.sensors import default_sensors
from sim_world.simulation import check_control_period

#: Name prefixes of the robot's description (``ros/robot_parameters.py``): the simulator's
#: is every step's in-process, and the launcher gives it to every node that declares it.
DESCRIPTION_PREFIXES = ('robot.', 'motor.', 'sensors.')
#: The tick period: shared by the simulator and the pid_controller (the PID's dt) like the
#: description.
TICK_PERIOD = 'control_period'


def shared_with_nodes(name):
    """Return True if a simulator parameter ``name`` is also every declaring node's."""
    return name.startswith(DESCRIPTION_PREFIXES) or name == TICK_PERIOD


#: Parameters that ``--controller`` sets (not settable by name): the presets' (``graph``).
CONTROLLER_OWNED = {node: tuple(values)
                    for node, values in preset_parameters(DEFAULT_CONTROLLER).items()}
#: Keywords of ``CollisionAvoidanceStep`` that are node parameters of the same name: defaults.
AVOIDANCE_DEFAULTS = {
    name: p.default for name, p in inspect.signature(CollisionAvoidanceStep).parameters.items()
    if p.default is not inspect.Parameter.empty
    and name not in ('fuzzy_params', 'geometry', 'mode')}


def _defaults(cls):
    return {f.name: f.default for f in fields(cls)
            if isinstance(f.default, (bool, int, float, str))}


def convert(key, text, default):
    """Return ``text`` (YAML) as the type of ``default``; ValueError naming ``key`` if not."""
    try:
        value = yaml.safe_load(text) if isinstance(text, str) else text
    except yaml.YAMLError as error:
        raise ValueError(f'{key}: not a YAML value ({error})') from error
    kind = type(default)
    if kind is bool:
        if not isinstance(value, bool):
            raise ValueError(f'{key}: expected true or false, got {text!r}')
        return value
    if kind is float and isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if kind is int and isinstance(value, int) and not isinstance(value, bool):
        return value
    if kind is str and isinstance(value, str):
        return value
    article = 'an' if kind is int else 'a'
    raise ValueError(f'{key}: expected {article} {kind.__name__}, got {text!r}')


@lru_cache(maxsize=None)
def declared_names(node):
    """Return the parameter names of ``node``'s params file (``config/NODE.yaml``), read once."""
    document = yaml.safe_load(config_file(node).read_text()) or {}
    return frozenset((document.get(node) or {}).get('ros__parameters') or {})


def _cone_key(name):
    """Return ``(NAME, X)`` of a parameter ``sensors.NAME.X`` of a known ``X``, else None."""
    parts = name.split('.')
    if len(parts) == 3 and parts[0] == 'sensors' and parts[2] in SENSOR_PARAMETERS:
        return parts[1], parts[2]
    return None


def loop_settings(overrides):
    """Return run_world keywords for ``overrides`` [(node, name, text), ...].

    The result holds ``apf_params``, ``planner_config``, ``fuzzy_params``,
    ``avoidance_options``, ``robot``, ``sensors`` and ``control_period`` (only those the
    overrides touch).
    ValueError, naming ``NODE.NAME``, for a parameter the in-process loop has no counterpart
    for, one that ``--controller`` owns, or a value of the wrong type or outside its range.
    """
    groups = {'apf': {}, 'config': {}, 'map': {}, 'escape': {}, 'fuzzy': {}, 'avoidance': {},
              'robot': {}}
    cones = {sensor.name: {} for sensor in default_sensors()}
    period = None
    tables = {'apf': _defaults(APFParams), 'config': _defaults(PlannerConfig),
              'map': _defaults(MapParams), 'escape': _defaults(EscapeParams),
              'fuzzy': _defaults(FuzzyParams)}
    for node, name, text in overrides:
        key = f'{node}.{name}'
        if node in ('planner', 'fuzzy_controller') and name not in declared_names(node):
            raise ValueError(f'{key}: node {node} has no parameter {name!r}')
        if name in CONTROLLER_OWNED.get(node, ()):
            raise ValueError(f'{key} is set by --controller')
        if node == 'simulator' and name == TICK_PERIOD:
            period = convert(key, text, 0.05)
        elif node == 'simulator' and name in ROBOT_PARAMETERS:
            field_name = ROBOT_PARAMETERS[name][0]
            groups['robot'][field_name] = convert(key, text, getattr(RobotParams, field_name))
        elif node == 'simulator' and _cone_key(name) and _cone_key(name)[0] in cones:
            cone, cone_key = _cone_key(name)
            field_name = SENSOR_PARAMETERS[cone_key][0]
            default = getattr(default_sensors()[0], field_name)
            cones[cone][field_name] = convert(key, text, default)
        elif node != 'simulator' and name.startswith(DESCRIPTION_PREFIXES):
            raise ValueError(f'{key}: in-process the steps take the robot of the simulator: '
                             f'set simulator.{name}')
        elif node == 'planner':
            for group, prefix in (('apf', ''), ('config', ''), ('map', 'map_'),
                                  ('escape', 'escape_')):
                field_name = name[len(prefix):] if name.startswith(prefix) else None
                if field_name in tables[group]:
                    groups[group][field_name] = convert(key, text, tables[group][field_name])
                    break
            else:
                raise ValueError(f'{key}: not a planner parameter of the in-process loop')
        elif node == 'fuzzy_controller' and name in AVOIDANCE_DEFAULTS:
            groups['avoidance'][name] = convert(key, text, AVOIDANCE_DEFAULTS[name])
        elif node == 'fuzzy_controller' and name in tables['fuzzy']:
            groups['fuzzy'][name] = convert(key, text, tables['fuzzy'][name])
        else:
            raise ValueError(f'{key}: the in-process loop has no such parameter '
                             '(--backend ros passes any node parameter)')
    settings = {}
    try:
        if groups['apf']:
            settings['apf_params'] = APFParams(**groups['apf'])
        if groups['config'] or groups['map'] or groups['escape']:
            base = PlannerConfig()
            settings['planner_config'] = replace(
                base, map=replace(base.map, **groups['map']),
                escape=replace(base.escape, **groups['escape']), **groups['config'])
        if groups['fuzzy']:
            settings['fuzzy_params'] = FuzzyParams(**groups['fuzzy'])
        if groups['avoidance']:
            CollisionAvoidanceStep(**groups['avoidance'])        # checks the values
            settings['avoidance_options'] = groups['avoidance']
        if period is not None:
            check_control_period(period, RobotParams.physics_dt)    # not settable here
            settings['control_period'] = period
        if groups['robot']:
            settings['robot'] = RobotParams(**groups['robot'])
        if any(cones.values()):
            sensors = tuple(replace(s, **cones[s.name]) for s in default_sensors())
            RobotGeometry.of_robot(RobotParams(), sensors)    # one width and range for all
            settings['sensors'] = sensors
    except ValueError as error:
        raise ValueError(f'--set: {error}') from error
    return settings
