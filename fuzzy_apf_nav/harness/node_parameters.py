"""The graph's parameter tables, read from the nodes' own ``PARAMETERS``; ``docs/parameters.md``.

Each node module (:data:`fuzzy_apf_nav.harness.graph.NODES`, the live view included) holds a
module-level ``PARAMETERS``: the settings groups (``basics.schema.Group``) it declares, in
order. :func:`node_parameters` turns them into the node's table ``{name: (group, field,
Schema)}``, the one place every consumer reads a parameter's default, range, unit and
description from: the in-process ``--set`` mapping (``harness/parameter_overrides.py``), the
check of the params files (``test/test_params_files.py``) and the reference page written by
:func:`parameters_doc`. A node module is imported on first use only (it loads rclpy).

Run ``python -m fuzzy_apf_nav.harness.node_parameters --write docs/parameters.md`` to rewrite
the page, ``--check docs/parameters.md`` to exit 1 when it is out of date.
"""

import argparse
from functools import lru_cache
import importlib
from pathlib import Path
import sys

from fuzzy_apf_nav.basics.schema import group_parameters
from fuzzy_apf_nav.harness.graph import DEFAULT_CONTROLLER, NODES, preset_parameters

#: The command that rewrites the page (named in the page and in the check's message).
WRITE_COMMAND = 'python -m fuzzy_apf_nav.harness.node_parameters --write docs/parameters.md'
#: The mark of a parameter ``--controller`` sets (explained under each table that has one).
CONTROLLER_MARK = '(c)'
#: The page's opening, above the nodes' sections.
HEADER = """# Node parameters

<!-- generated from the nodes' PARAMETERS, do not edit; rewrite with
     {command} -->

Every parameter of every node as the node declares it, generated from the schemas of the
settings classes (`fuzzy_apf_nav/basics/schema.py`) each node module lists in its `PARAMETERS`.
A range is inclusive. A read-only parameter is taken at start only (params file, `-p NAME:=VALUE`,
`--set NODE.NAME=VALUE`); the others may also be changed on the running node.

The robot's description (`robot.*`, `motor.*`, `sensors.<name>.*`) has the same names in the
simulator and in each navigation node that uses part of it; a `--set simulator.KEY=VALUE` of it
reaches every node that declares `KEY`.
"""


@lru_cache(maxsize=None)
def node_groups(node):
    """Return the ``PARAMETERS`` of ``node``'s module (imported now); None if it has none.

    KeyError for a name that is not one of :data:`NODES`.
    """
    module = importlib.import_module(NODES[node][0])
    return getattr(module, 'PARAMETERS', None)


def nodes_with_parameters():
    """Return the names of the nodes whose modules hold ``PARAMETERS``, in :data:`NODES` order."""
    return tuple(node for node in NODES if node_groups(node) is not None)


@lru_cache(maxsize=None)
def node_parameters(node):
    """Return ``{name: (group, field name, Schema)}`` of every parameter ``node`` declares.

    The node's ``PARAMETERS`` through ``basics.schema.group_parameters``, in declaration
    order. LookupError when the node has none.
    """
    groups = node_groups(node)
    if groups is None:
        raise LookupError(f'{NODES[node][0]} has no PARAMETERS')
    return group_parameters(groups)


def controller_owned():
    """Return ``{node: names}`` of the parameters ``--controller`` sets (the presets')."""
    return {node: tuple(values) for node, values in preset_parameters(DEFAULT_CONTROLLER).items()}


def value_text(value):
    """Return a default as the page shows it: Python's text, a tuple written as a list."""
    if isinstance(value, tuple):
        value = list(value)
    return f'`{value!r}`'


def _cell(text):
    return str(text).replace('|', '\\|')


def node_table(node):
    """Return the Markdown section of ``node``: its parameters, sorted by name."""
    owned = controller_owned().get(node, ())
    lines = [f'## `{node}`', '',
             f'Declared by `{NODES[node][0]}` (its `PARAMETERS`).', '',
             '| parameter | default | range | unit | read-only | description |',
             '|---|---|---|---|---|---|']
    table = node_parameters(node)
    for name in sorted(table):
        _, _, schema = table[name]
        mark = f' {CONTROLLER_MARK}' if name in owned else ''
        lines.append(f'| `{name}`{mark} | {_cell(value_text(schema.default))} | '
                     f'{_cell(schema.text_range())} | {_cell(schema.unit)} | '
                     f"{'yes' if schema.read_only else ''} | {_cell(schema.description)} |")
    if owned:
        lines += ['', f'{CONTROLLER_MARK}: set by `--controller` (`controller:=` of the launch '
                  'file) from the preset; not for `--set`.']
    return '\n'.join(lines)


def parameters_doc():
    """Return the text of ``docs/parameters.md``: a header, then one section per node."""
    header = HEADER.format(command=WRITE_COMMAND).rstrip('\n')
    sections = [node_table(node) for node in nodes_with_parameters()]
    missing = [node for node in NODES if node not in nodes_with_parameters()]
    if missing:
        sections.append('Not listed (no `PARAMETERS` yet): '
                        + ', '.join(f'`{node}`' for node in missing) + '.')
    return '\n\n'.join([header] + sections) + '\n'


def main(argv=None):
    """Write (``--write PATH``) or check (``--check PATH``) the parameters page; exit code."""
    parser = argparse.ArgumentParser(
        prog='python -m fuzzy_apf_nav.harness.node_parameters', description=__doc__.split(
            '\n')[0])
    action = parser.add_mutually_exclusive_group(required=True)
    action.add_argument('--write', metavar='PATH', type=Path, help='rewrite the page')
    action.add_argument('--check', metavar='PATH', type=Path,
                        help='exit 1 if the page is not the generated text')
    args = parser.parse_args(argv)
    text = parameters_doc()
    if args.write is not None:
        args.write.write_text(text)
        print(f'{args.write}: {len(nodes_with_parameters())} nodes written')
        return 0
    if not args.check.exists() or args.check.read_text() != text:
        print(f'{args.check} is out of date: run {WRITE_COMMAND}', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
