"""Nodes declare exactly their schemas; every ``config/*.yaml`` entry is declared with its value.

rclpy ignores an entry of a params file that its node does not declare, so a typo in a params
file would silently leave the default in place. Each node is started as its own process with
its params file (the launcher's way), and its declared parameters, their descriptors and
values are read over its ``list_parameters``, ``describe_parameters`` and ``get_parameters``
services. The read-out must be the node's parameter table (its ``PARAMETERS``,
``harness/node_parameters.py``): the same names, descriptions, ranges or choices, read-only
flags and defaults. Every file's names must be declared by the node its section names (extra
files such as ``pid_gains.yaml``, the tuned gains layered over the defaults, included), and the
values of a node's own file must be the node's: the schema defaults. ``docs/parameters.md``
must be the text generated from the same tables.
"""

import math
from pathlib import Path

import pytest
import yaml

from fuzzy_apf_nav.harness.graph import NODES
from fuzzy_apf_nav.harness.node_parameters import (main, node_parameters, parameters_doc,
                                                   WRITE_COMMAND)

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config'
DOC = ROOT / 'docs' / 'parameters.md'
#: Parameters every rclpy node has; not ours to document.
BUILTIN = {'use_sim_time', 'start_type_description_service'}
#: Parameters this test gives over the params file: the live view listens on a free port,
#: since its default port may be taken on the machine (its value is not checked).
TEST_OVERRIDES = {'live_view': {'port': 0}}
#: Parameters the launcher gives each run (this test too): not at their defaults.
GIVEN_PER_RUN = {'recorder': {'output'}}


def params_file_entries(path) -> dict:
    """Return ``{node: {name: value}}`` of a params file (nested names joined with dots)."""
    document = yaml.safe_load(Path(path).read_text()) or {}
    entries = {}
    for node, section in document.items():
        flat = {}

        def walk(prefix, value):
            if isinstance(value, dict):
                for key, item in value.items():
                    walk(f'{prefix}.{key}' if prefix else str(key), item)
            else:
                flat[prefix] = value

        walk('', (section or {}).get('ros__parameters') or {})
        entries[node.lstrip('/')] = flat
    return entries


def undeclared(entries: dict, declared: dict) -> list:
    """Return ``node/name`` of every params-file entry its node does not declare."""
    return sorted(f'{node}/{name}' for node, names in entries.items() for name in names
                  if name not in declared.get(node, {}))


def _value(parameter_value):
    """Return the Python value of an ``rcl_interfaces/ParameterValue``."""
    from rclpy.parameter import parameter_value_to_python
    return parameter_value_to_python(parameter_value)


def _call(ros, service_type, name, request, timeout=60.0):
    """Call service ``name`` from the test node; return the response."""
    client = ros.node.create_client(service_type, name)
    response = ros.call(client, request, timeout)
    assert response is not None, f'{name}: no service or no answer within {timeout} s'
    ros.node.destroy_client(client)
    return response


def read_declared(ros, node: str) -> dict:
    """Return ``{name: (descriptor, value)}`` of every parameter ``node`` declares."""
    from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters

    # A node's parameter services can answer before its constructor has declared everything:
    # ask again until its own parameters show (or give up after about 30 s).
    for _ in range(60):
        names = list(_call(ros, ListParameters, f'/{node}/list_parameters',
                           ListParameters.Request()).result.names)
        if set(names) - BUILTIN:
            break
        ros.spin_for(0.5)
    descriptors = _call(ros, DescribeParameters, f'/{node}/describe_parameters',
                        DescribeParameters.Request(names=names)).descriptors
    values = _call(ros, GetParameters, f'/{node}/get_parameters',
                   GetParameters.Request(names=names)).values
    return {name: (descriptor, _value(value))
            for name, descriptor, value in zip(names, descriptors, values)}


def start_nodes(start, tmp_path) -> None:
    """Start every node of the launcher with its params file (the recorder needs a bag path)."""
    from ros_helpers import param_args

    for node, (module, _) in NODES.items():
        extra = {'output': str(tmp_path / 'bag')} if node == 'recorder' else {}
        extra.update(TEST_OVERRIDES.get(node, {}))
        start(module, ros_args=['--params-file', str(CONFIG / f'{node}.yaml'),
                                *param_args(extra)])


def _descriptor_range(descriptor):
    """Return ``(from, to)`` of a descriptor's range (None: none), the ends of ints as +-inf."""
    for ranges in (descriptor.floating_point_range, descriptor.integer_range):
        if ranges:
            ends = (ranges[0].from_value, ranges[0].to_value)
            return tuple(-math.inf if end == -2**62 else math.inf if end == 2**62 else end
                         for end in ends)
    return None


def _schema_range(schema):
    """Return ``(low, high)`` of a schema with a range (a missing end +-inf), else None."""
    if schema.low is None and schema.high is None:
        return None
    return (-math.inf if schema.low is None else schema.low,
            math.inf if schema.high is None else schema.high)


def _same_value(live, default):
    """Return True if a live parameter value is a schema default (a tuple read as a list)."""
    if isinstance(default, tuple):
        return list(live) == list(default)
    return type(live) is type(default) and live == default


def schema_mismatches(node, declared):
    """Return what ``node``'s live read-out says that its parameter table does not."""
    table = node_parameters(node)
    found = [f'declared, not in PARAMETERS: {name}' for name in sorted(set(declared) - BUILTIN)
             if name not in table]
    found += [f'in PARAMETERS, not declared: {name}' for name in table if name not in declared]
    for name in sorted(set(table) & set(declared)):
        _, _, schema = table[name]
        descriptor, value = declared[name]
        text = f'{schema.description} ({schema.unit})' if schema.unit else schema.description
        choices = ('one of: ' + ', '.join(schema.choices)) if schema.choices else None
        checks = {'description': descriptor.description == text,
                  'read-only': descriptor.read_only == schema.read_only,
                  'range': _descriptor_range(descriptor) == _schema_range(schema),
                  'choices': choices is None or descriptor.additional_constraints == choices,
                  'default': name in TEST_OVERRIDES.get(node, {})
                  or name in GIVEN_PER_RUN.get(node, ()) or _same_value(value, schema.default)}
        found += [f'{name}: {what} differs' for what, same in checks.items() if not same]
    return found


@pytest.fixture(scope='module')
def declared_by_node(tmp_path_factory):
    """Start every node with its params file once; return ``{node: read_declared(...)}``."""
    from ros_helpers import (ManagedProcess, release_domain_id, reserve_domain_id, ros_env,
                             RosTestNode)

    folder = tmp_path_factory.mktemp('params_files')
    domain_id = reserve_domain_id()
    env, started = ros_env(folder, domain_id), []

    def start(module, **kwargs):
        process = ManagedProcess(module, env, folder / f'{module.rsplit(".", 1)[-1]}.log',
                                 **kwargs)
        started.append(process)
        return process.start()

    try:
        start_nodes(start, folder)
        with RosTestNode(domain_id, 'params_file_test') as ros:
            return {node: read_declared(ros, node) for node in NODES}
    finally:
        for process in reversed(started):
            process.stop()
        release_domain_id(domain_id)


@pytest.mark.ros
def test_every_params_file_entry_is_declared_with_its_value(declared_by_node):
    """No typo in any params file: each name is declared by its node and has the file's value."""
    files = sorted(CONFIG.glob('*.yaml'))
    assert {path.stem for path in files} >= set(NODES)
    for path in files:
        entries = params_file_entries(path)
        assert entries and set(entries) <= set(NODES), f'{path.name}: sections {sorted(entries)}'
        assert undeclared(entries, declared_by_node) == [], path.name
        if path.stem in NODES:  # the node's own file, the one it was started with
            for name, value in entries[path.stem].items():
                if name in TEST_OVERRIDES.get(path.stem, {}):
                    continue
                assert declared_by_node[path.stem][name][1] == value, f'{path.name}: {name}'
    # the check itself catches a typo
    typo = {'planner': {'zetta': 1.0, 'zeta': 1.0}}
    assert undeclared(typo, declared_by_node) == ['planner/zetta']


@pytest.mark.ros
def test_every_parameter_has_a_description(declared_by_node):
    """Each node's own parameters carry a descriptor with a description."""
    for node, declared in declared_by_node.items():
        missing = [name for name, (descriptor, _) in declared.items()
                   if name not in BUILTIN and not descriptor.description]
        assert missing == [], node


@pytest.mark.ros
@pytest.mark.parametrize('node', list(NODES))
def test_each_node_declares_exactly_its_schemas(declared_by_node, node):
    """Names, descriptions, ranges, choices, read-only and defaults are the node's schemas."""
    found = schema_mismatches(node, declared_by_node[node])
    assert found == [], '\n'.join([f'{node}:'] + found)


def test_the_parameters_page_is_the_generated_text():
    """docs/parameters.md is what the nodes' tables give (generated, never edited)."""
    assert DOC.read_text() == parameters_doc(), f'{DOC.name} is out of date: run {WRITE_COMMAND}'


def test_the_page_s_check_refuses_a_stale_page_and_write_makes_it_current(tmp_path, capsys):
    """``--check`` exits 1 naming the command on a stale page; ``--write`` makes it pass."""
    page = tmp_path / 'parameters.md'
    page.write_text('edited by hand\n')
    assert main(['--check', str(page)]) == 1
    assert WRITE_COMMAND in capsys.readouterr().err
    assert main(['--write', str(page)]) == 0 and main(['--check', str(page)]) == 0
