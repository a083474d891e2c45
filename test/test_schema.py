"""One schema per parameter: the settings fields, their checks, groups, and who may declare."""

import ast
from dataclasses import dataclass
import math
from pathlib import Path

import pytest

from fuzzy_apf_nav.basics.schema import check_settings, Group, group_parameters, schemas, setting

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Example:
    """A settings class of every kind of field."""

    gain: float = setting(1.0, 'a gain', '1/s', low=0.01, high=10.0)
    count: int = setting(3, 'a count', low=1)
    flag: bool = setting(True, 'a switch')
    mode: str = setting('a', 'a choice', choices=('a', 'b'))
    radius: float = setting(0.2, 'a radius', 'm', name='robot.radius', read_only=True)

    def __post_init__(self):
        """Refuse what the schemas refuse."""
        check_settings(self)


def test_a_field_refuses_by_its_schema_naming_class_and_field():
    """Type, finiteness, range and choices are each refused with the field's name."""
    cases = [({'gain': 0.0}, 'Example.gain: expected >= 0.01'),
             ({'gain': 11.0}, 'Example.gain: expected <= 10'),
             ({'gain': math.nan}, 'Example.gain: expected a finite number'),
             ({'gain': 'x'}, 'Example.gain: expected a number'),
             ({'count': 2.0}, 'Example.count: expected an integer'),
             ({'count': True}, 'Example.count: expected an integer'),
             ({'count': 0}, 'Example.count: expected >= 1'),
             ({'flag': 1}, 'Example.flag: expected true or false'),
             ({'mode': 'c'}, "Example.mode: expected one of ['a', 'b']")]
    for values, message in cases:
        with pytest.raises(ValueError, match=message.replace('[', r'\[').replace(']', r'\]')):
            Example(**values)
    assert Example(gain=2).gain == 2


def test_names_prefixes_and_full_names():
    """A parameter is prefix + field, unless its schema names it in full."""
    names = schemas(Example, 'x_')
    assert list(names) == ['x_gain', 'x_count', 'x_flag', 'x_mode', 'robot.radius']
    assert names['robot.radius'][0] == 'radius'
    assert names['x_gain'][1].text_range() == '[0.01, 10]'
    assert names['x_count'][1].text_range() == '>= 1'
    assert names['x_mode'][1].text_range() == 'a | b'


def test_a_group_takes_defaults_of_its_base_and_builds_over_them():
    """``only`` limits the names, ``base`` gives the defaults, ``build`` converts ints."""
    base = Example(gain=5.0)
    group = Group(Example, 'x_', only=('x_gain', 'robot.radius'), base=base)
    table = group.parameters()
    assert sorted(table) == ['robot.radius', 'x_gain']
    assert table['x_gain'][1].default == 5.0
    built = group.build({'x_gain': 2, 'x_count': 9, 'other': 1})
    assert built == Example(gain=2.0)                  # x_count is not of this group
    assert isinstance(built.gain, float)
    with pytest.raises(ValueError, match='Example.gain'):
        group.build({'x_gain': -1.0})
    both = group_parameters((group, Group(Example, 'y_', only=('y_flag',))))
    assert list(both) == ['x_gain', 'robot.radius', 'y_flag']


def _declare_calls(path):
    """Yield (function, line) of every ``.declare(`` or ``declare_parameter(`` call in ``path``."""
    tree = ast.parse(path.read_text())
    for function in ast.walk(tree):
        if not isinstance(function, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        for node in ast.walk(function):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) \
                    and node.func.attr in ('declare', 'declare_parameter'):
                yield function.name, node.lineno


def test_parameters_are_declared_only_from_their_schemas():
    """No node declares a parameter with a default of its own: only ``declare_group`` does.

    ``ParameterSet.declare_group`` (``ros/node_tools.py``) declares from the schemas, through
    ``ParameterSet.declare`` and rclpy's ``declare_parameter``; any other call would write a
    default or a range a second time.
    """
    allowed = {('node_tools.py', 'declare_group'), ('node_tools.py', 'declare')}
    found = []
    for path in sorted((ROOT / 'fuzzy_apf_nav').rglob('*.py')) + sorted(
            (ROOT / 'sim_world').rglob('*.py')):
        for function, line in _declare_calls(path):
            if (path.name, function) not in allowed:
                found.append(f'{path.relative_to(ROOT)}:{line} in {function}')
    assert not found, 'parameters declared outside the schemas:\n' + '\n'.join(found)
