"""What ``tune-nav`` tunes: the search space, from the nodes' schemas, and the params file.

:data:`TUNED` names the parameters (node, name): the APF of eq. 1-12 (``zeta``, ``eta``,
``d0``, ``n``), the planner's slowing near obstacles, passage margin and local-minimum escape,
and the fuzzy controller's sets of section VII (``possible_full``, ``possible_zero``,
``angle_zero_width``), its heading tracker and its speed bounds. Nothing else is written here:
each one's default, type and range are its schema's (``harness.node_parameters``, the same
tables the nodes declare), and its search interval is the default divided and multiplied by
:data:`SPAN`, inside the schema's range, on a log scale (every tuned default is a positive
float).

A point of the space is ``{'NODE.NAME': value}`` (the Optuna parameter names); it becomes the
in-process loop's ``--set`` triples (:func:`overrides`) and a ROS 2 params file holding only
the tuned keys (:func:`write_params`), which the nodes take after their own
(``--params-file``) and ``run``/``bench``/``session`` with ``--params FILE``; nothing else is
in it, so it is layered over the nodes' own files.
"""

from dataclasses import dataclass
from pathlib import Path

import yaml

from fuzzy_apf_nav.harness.node_parameters import node_parameters

#: The tuned parameters, (node, name).
TUNED = (
    ('planner', 'zeta'), ('planner', 'eta'), ('planner', 'd0'), ('planner', 'n'),
    ('planner', 'obstacle_slow_radius'), ('planner', 'passage_margin'),
    ('planner', 'escape_stall_time'), ('planner', 'escape_exit_gain'),
    ('planner', 'escape_lookahead'),
    ('fuzzy_controller', 'possible_full'), ('fuzzy_controller', 'possible_zero'),
    ('fuzzy_controller', 'angle_zero_width'), ('fuzzy_controller', 'heading_gain'),
    ('fuzzy_controller', 'max_omega'), ('fuzzy_controller', 'time_gap'),
    ('fuzzy_controller', 'floor_gap'),
)
#: A parameter is searched between its default / SPAN and its default * SPAN.
SPAN = 2.0
#: Significant digits of a value written to the params file.
DIGITS = 6


@dataclass(frozen=True)
class Dimension:
    """One tuned parameter: ``node.name``, its schema's default, its search interval."""

    node: str
    name: str
    default: float
    low: float
    high: float

    @property
    def key(self):
        """Return the parameter's Optuna name, ``NODE.NAME``."""
        return f'{self.node}.{self.name}'


def dimension(node, name, span=SPAN):
    """Return the :class:`Dimension` of ``node.name`` from its schema (module text).

    ValueError naming the key when the node has no such parameter or its default is not a
    positive float (no log interval around it).
    """
    table = node_parameters(node)
    if name not in table:
        raise ValueError(f'{node}.{name}: node {node} has no parameter {name!r}')
    schema = table[name][2]
    default = schema.default
    if not isinstance(default, float) or not default > 0.0:
        raise ValueError(f'{node}.{name}: expected a positive float to tune, got {default!r}')
    low, high = default / span, default * span
    if schema.low is not None:
        low = max(low, schema.low)
    if schema.high is not None:
        high = min(high, schema.high)
    return Dimension(node, name, default, low, high)


def search_space(tuned=TUNED, span=SPAN):
    """Return the :class:`Dimension` of every tuned parameter, in order."""
    return tuple(dimension(node, name, span) for node, name in tuned)


def describe(space):
    """Return the space as JSON-ready data: key -> default and interval (a study's identity)."""
    return {d.key: {'default': d.default, 'low': d.low, 'high': d.high} for d in space}


def suggest(trial, space):
    """Return ``{key: value}`` drawn by the Optuna ``trial`` over ``space`` (log scale)."""
    return {d.key: trial.suggest_float(d.key, d.low, d.high, log=True) for d in space}


def defaults(space):
    """Return the point of the schemas' defaults."""
    return {d.key: d.default for d in space}


def rounded(values, digits=DIGITS):
    """Return ``values`` with each float rounded to ``digits`` significant digits."""
    return {key: float(f'{float(value):.{digits}g}') for key, value in values.items()}


def overrides(values):
    """Return the ``--set`` triples ``(node, name, value)`` of a point ``{'NODE.NAME': v}``."""
    return tuple((key.split('.', 1)[0], key.split('.', 1)[1], value)
                 for key, value in values.items())


def params_document(values):
    """Return the ROS 2 params document of a point: ``{node: {'ros__parameters': {...}}}``."""
    document = {}
    for node, name, value in overrides(values):
        document.setdefault(node, {'ros__parameters': {}})['ros__parameters'][name] = value
    return document


def write_params(path, values, comment=''):
    """Write the point ``values`` as a ROS 2 params file at ``path``, ``comment`` on top."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    header = ''.join(f'# {line}\n' for line in comment.splitlines())
    path.write_text(header + yaml.safe_dump(params_document(values), sort_keys=False))
