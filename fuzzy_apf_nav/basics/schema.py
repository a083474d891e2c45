"""One schema per parameter: the dataclass field that holds a setting also describes it.

A settings class is a frozen dataclass whose fields are made with :func:`setting`. Each field's
:class:`Schema` holds the parameter's default, its range or choices, its unit, a one-line
description and whether a running node may change it. Everything that needs one of those reads
it from here: the class's own check (:func:`check_settings`, called from ``__post_init__``), the
nodes' ROS parameter declarations, the in-process loop's ``--set`` mapping, the check of the
params files and the generated ``docs/parameters.md``. No default or range is written twice.

A node parameter is the field's name with a prefix (``map_`` + ``cell`` is the planner's
``map_cell``) unless the schema gives the full name (``robot.radius``).
"""

from dataclasses import dataclass, field, fields, replace
import math


def _number(value):
    """Return a bound as text: an integer in full, a float in its shortest ``g`` form."""
    return str(value) if isinstance(value, int) else f'{value:g}'


@dataclass(frozen=True)
class Schema:
    """What one parameter is: default, range or choices, unit, description, read-only."""

    default: object
    description: str
    unit: str = ''
    low: float = None
    high: float = None
    choices: tuple = None
    read_only: bool = False
    name: str = ''

    def reason(self, value):
        """Return why ``value`` is refused ('' when it is accepted).

        The type is the default's: a bool for a bool, an int (not a bool) for an int, any
        real number for a float, a string for a string; numbers must be finite and within
        ``[low, high]``; a value of ``choices`` must be one of them.
        """
        kind = type(self.default)
        if kind is bool and not isinstance(value, bool):
            return f'expected true or false, got {value!r}'
        if kind is int and (isinstance(value, bool) or not isinstance(value, int)):
            return f'expected an integer, got {value!r}'
        if kind is float:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                return f'expected a number, got {value!r}'
            if not math.isfinite(value):
                return f'expected a finite number, got {value!r}'
        if kind is str and not isinstance(value, str):
            return f'expected a string, got {value!r}'
        if self.low is not None and value < self.low:
            return f'expected >= {_number(self.low)}, got {value!r}'
        if self.high is not None and value > self.high:
            return f'expected <= {_number(self.high)}, got {value!r}'
        if self.choices is not None and value not in self.choices:
            return f'expected one of {list(self.choices)}, got {value!r}'
        return ''

    def convert(self, value):
        """Return ``value`` as the default's type (an int given for a float becomes a float)."""
        if type(self.default) is float and isinstance(value, int) and not isinstance(value, bool):
            return float(value)
        return value

    def text_range(self):
        """Return the range or choices as text: ``[0, 10]``, ``>= 0``, ``a | b`` or ''."""
        if self.choices is not None:
            return ' | '.join(str(choice) for choice in self.choices)
        if self.low is not None and self.high is not None:
            return f'[{_number(self.low)}, {_number(self.high)}]'
        if self.low is not None:
            return f'>= {_number(self.low)}'
        if self.high is not None:
            return f'<= {_number(self.high)}'
        return ''


def setting(default, description, unit='', *, low=None, high=None, choices=None,
            read_only=False, name=''):
    """Return a dataclass field holding ``default`` whose metadata is its :class:`Schema`."""
    schema = Schema(default, description, unit, low, high,
                    tuple(choices) if choices is not None else None, read_only, name)
    return field(default=default, metadata={'schema': schema})


def schemas(cls, prefix=''):
    """Return ``{parameter name: (field name, Schema)}`` of the settings class ``cls``.

    The parameter name is the schema's ``name`` if it has one, else ``prefix`` + field name.
    Fields without a schema (nested settings, internal state) are left out.
    """
    found = {}
    for item in fields(cls):
        schema = item.metadata.get('schema')
        if schema is not None:
            found[schema.name or prefix + item.name] = (item.name, schema)
    return found


def check_settings(instance):
    """Raise ValueError naming ``Class.field`` for the first field its schema refuses."""
    for item in fields(instance):
        schema = item.metadata.get('schema')
        if schema is None:
            continue
        reason = schema.reason(getattr(instance, item.name))
        if reason:
            raise ValueError(f'{type(instance).__name__}.{item.name}: {reason}')


@dataclass(frozen=True)
class Group:
    """A settings class as a node declares it: under ``prefix``, all or ``only`` some names.

    ``base`` is an instance whose values are the defaults (one cone of three, say); None: the
    class's own defaults. A node's parameters are a tuple of groups (its ``PARAMETERS``).
    """

    cls: type
    prefix: str = ''
    only: tuple = None
    base: object = None

    def parameters(self):
        """Return ``{parameter name: (field name, Schema)}``, defaults those of ``base``."""
        found = {}
        for name, (field_name, schema) in schemas(self.cls, self.prefix).items():
            if self.only is not None and name not in self.only:
                continue
            if self.base is not None:
                schema = replace(schema, default=getattr(self.base, field_name))
            found[name] = (field_name, schema)
        return found

    def build(self, values):
        """Return the settings of ``values`` (``{parameter name: value}``) over the defaults.

        Names not of this group are ignored; the class's own check refuses bad values
        (ValueError naming the field).
        """
        chosen = {field_name: schema.convert(values[name])
                  for name, (field_name, schema) in self.parameters().items() if name in values}
        return replace(self.base if self.base is not None else self.cls(), **chosen)


def group_parameters(groups):
    """Return ``{parameter name: (group, field name, Schema)}`` of a node's groups, in order."""
    found = {}
    for group in groups:
        for name, (field_name, schema) in group.parameters().items():
            found[name] = (group, field_name, schema)
    return found
