"""Robot profiles: a named robot as one ROS params file, ``config/robots/<name>.yaml``.

A profile is what ``--robot NAME`` (``run``, ``session``, ``bench``) and ``robot:=NAME`` (the
launch file) put over the nodes' own params files. Its file is a ROS params file: per node,
``ros__parameters`` set over ``config/<node>.yaml``; the simulator's robot description
(``robot.*``, ``motor.*``, ``sensors.*``) goes to every node that declares it
(:func:`with_shared_description`), as ``--set simulator.KEY=VALUE`` does. ``--set`` wins over
the profile.

Contract:

- :func:`profile_names`: the installed profiles (``paper``, the default, sets nothing).
- :func:`profile_overrides`: a profile as ``[(node, name, value), ...]``, the triples ``--set``
  gives; ValueError naming ``robot`` and the choices for an unknown name, or naming the file
  and the node for a file that is not a params file of the graph's nodes.
- :func:`params_file_triples`: any ROS params file of the graph's nodes as such triples
  (``--params FILE`` of ``run``, ``session`` and ``bench``, layered over the profile, under
  ``--set``; a ``tune-nav`` result is one).
- :func:`profile_wheel_gains`: the profile's PID gains (the six ``pid_controller`` gains) over
  the given ones, for the in-process loop.
- :func:`profile_robot`: the ``RobotParams`` the profile describes (the bench's worlds are
  made for its disc and its speed).
"""

from pathlib import Path

import yaml

from fuzzy_apf_nav.basics.resources import config_file, share_directory, SOURCE_ROOT
from fuzzy_apf_nav.harness.graph import NODES
from fuzzy_apf_nav.harness.parameter_overrides import (declared_names, loop_settings,
                                                       shared_with_nodes)
from fuzzy_apf_nav.method.pid import WheelGains
from fuzzy_apf_nav.robot.body import RobotParams

#: The profile of no ``--robot``: the paper's robot, every node's own params file.
DEFAULT_PROFILE = 'paper'
#: Folder of the profiles, under ``config/``.
PROFILE_FOLDER = 'robots'
#: The pid_controller's gains in ``run_world``'s ``wheel_gains`` order.
GAIN_NAMES = tuple(WheelGains.__dataclass_fields__)


def profile_names():
    """Return the installed profiles' names, sorted (``config/robots/*.yaml``)."""
    folders = [SOURCE_ROOT / 'config' / PROFILE_FOLDER]
    share = share_directory()
    if share is not None:
        folders.append(share / 'config' / PROFILE_FOLDER)
    return sorted({path.stem for folder in folders if folder.is_dir()
                   for path in folder.glob('*.yaml')})


def profile_file(name):
    """Return the path of profile ``name``; ValueError naming ``robot`` and the choices."""
    names = profile_names()
    if name not in names:
        raise ValueError(f'robot: expected one of {", ".join(names)}, got {name!r}')
    return Path(config_file(f'{PROFILE_FOLDER}/{name}'))


def profile_overrides(name):
    """Return profile ``name`` as ``[(node, parameter, value), ...]``, in the file's order.

    ValueError for an unknown profile (:func:`profile_file`), and as
    :func:`params_file_triples` for a file that is not a params file of the graph's nodes.
    """
    return params_file_triples(profile_file(name))


def _flat(prefix, value):
    """Yield ``(name, value)`` of a ``ros__parameters`` mapping, nested names joined by dots."""
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _flat(f'{prefix}.{key}' if prefix else str(key), item)
    else:
        yield prefix, value


def params_file_triples(path):
    """Return the ROS params file ``path`` as ``[(node, parameter, value), ...]``, in its order.

    The file is ``{node: {ros__parameters: {name: value}}}`` of the graph's nodes (a leading
    ``/`` allowed, as rclpy allows it); nested names are joined with dots, as rclpy reads them.
    A ``/**`` section (every node) gives each of its names to every node whose params file
    declares it. ValueError naming the file: not readable, not YAML, not such a mapping, a node
    the graph does not run, or a section without ``ros__parameters``.
    """
    path = Path(path)
    try:
        document = yaml.safe_load(path.read_text()) or {}
    except OSError as error:
        raise ValueError(f'{path}: cannot read it ({error.strerror})') from error
    except yaml.YAMLError as error:
        raise ValueError(f'{path.name}: not YAML ({error})') from error
    if not isinstance(document, dict):
        raise ValueError(f'{path.name}: expected a params file (node: ros__parameters: ...)')
    triples = []
    for key, section in document.items():
        node = str(key).lstrip('/') if str(key) != '/**' else '/**'
        values = (section or {}).get('ros__parameters') if isinstance(section, dict) else None
        if (node not in NODES and node != '/**') or not isinstance(values, dict):
            raise ValueError(f'{path.name}: {key!r}: expected a node of the graph '
                             f'({", ".join(NODES)}) or /** with ros__parameters')
        for name, value in _flat('', values):
            targets = [n for n in NODES if name in declared_names(n)] if node == '/**' \
                else [node]
            triples += [(target, name, value) for target in targets]
    return triples


def params_files_triples(paths):
    """Return the triples of the params files ``paths`` in turn (a later file wins)."""
    return [triple for path in paths for triple in params_file_triples(path)]


def with_profile(name, overrides=()):
    """Return profile ``name``'s triples followed by ``overrides``, which win.

    ``overrides``: ``--params`` files' triples (:func:`params_files_triples`), then ``--set``'s.
    """
    return profile_overrides(name or DEFAULT_PROFILE) + list(overrides)


def with_shared_description(overrides):
    """Return ``overrides`` (``{node: {name: value}}``) with the simulator's description shared.

    Each simulator override of the robot's description or the tick period
    (``parameter_overrides.shared_with_nodes``) is added to every other node whose params file
    holds that name (``parameter_overrides.declared_names``), unless the node has its own
    override of it.
    """
    shared = {name: value for name, value in overrides.get('simulator', {}).items()
              if shared_with_nodes(name)}
    result = {node: dict(values) for node, values in overrides.items()}
    for node in NODES:
        for name, value in shared.items():
            if node != 'simulator' and name in declared_names(node):
                result.setdefault(node, {}).setdefault(name, value)
    return result


def node_overrides(triples):
    """Return ``{node: {name: value}}`` of ``triples``, a later one winning, description shared."""
    overrides = {}
    for node, name, value in triples:
        overrides.setdefault(node, {})[name] = value
    return with_shared_description(overrides)


def profile_wheel_gains(triples, gains):
    """Return ``gains`` (six floats, ``GAIN_NAMES`` order) with those ``triples`` set.

    Only ``pid_controller`` gains are read; the in-process loop takes the PID's gains this way,
    since ``--set`` of the loop has no PID parameters.
    """
    chosen = {name: float(value) for node, name, value in triples
              if node == 'pid_controller' and name in GAIN_NAMES}
    return tuple(chosen.get(name, gain) for name, gain in zip(GAIN_NAMES, gains))


def loop_triples(triples):
    """Return the ``triples`` the in-process loop takes (``parameter_overrides.loop_settings``).

    The PID's gains (:func:`profile_wheel_gains`) are left out.
    """
    return [triple for triple in triples if triple[0] != 'pid_controller']


def profile_robot(triples):
    """Return the ``RobotParams`` of ``triples``' simulator description (defaults elsewhere)."""
    return loop_settings(loop_triples(triples)).get('robot', RobotParams())
