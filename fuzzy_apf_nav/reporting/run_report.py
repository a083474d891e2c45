"""``fuzzy-apf-nav report RUN_DIR_OR_BAG [--out DIR]``: a run's summary and plots from its bag.

Nothing but the bag is needed (no live graph): the metrics are recomputed from the recorded
messages and the world's geometry, and written as ``summary.json`` with the figures into DIR
(by default ``report/`` in the run folder). The metrics are
``sim_world.run_metrics.sampled_metrics`` of the ``/odom`` poses:

- ``path_length_m``: the polyline through the ``/odom`` positions (one per control tick);
- ``min_clearance_m``: over the ``/odom`` poses, the smallest
  ``sim_world.geometry.signed_distance`` to any obstacle (moved to the pose's time) minus the
  robot radius;
- ``time_to_goal_s``: the time of the first ``/odom`` within the goal tolerance (None if none);
- ``sim_time_s``: the last ``/clock``; ``outcome``, ``stalled`` and ``collisions``: the final
  ``/sim/status`` values (the simulator sees every physics step, the bag only the ticks).

The simulator measures path and clearance at every physics step, so the bag's values agree
with the live ones to the sampling: the path within a fraction of a percent, the clearance
within about a centimetre. The final ``/sim/status`` values are kept beside them under
``status``.

Figures: ``trajectory.png`` (drawn by the same function as the launcher's, so the two agree),
``speeds.png`` (speed and yaw rate, measured and commanded), ``ranges.png`` (the three ranges,
periods where the fuzzy controller sees a possible collision shaded) and
``potential_field.png`` (equipotentials and force directions of eq. 6-12 for the world's true
obstacles sampled as points, with the path).

The world comes from, in order: ``--world``; the bag's ``custom_data`` key ``world`` (a world
file path or name, which the launcher can pass to the recorder); ``summary.json`` beside the
bag; the ``hardware_id`` of ``/sim/status`` (the world's name).
"""

import argparse
import json
from pathlib import Path
import sys

import numpy as np
import yaml

from fuzzy_apf_nav.ros.bag import BagError, message_counts, read_bag_rosbags, read_metadata
from fuzzy_apf_nav.method.apf import APFParams, total_force, total_potential
from fuzzy_apf_nav.basics.kinematics import yaw_from_quaternion
from fuzzy_apf_nav.reporting.run_summary import parse_value, SUMMARY_KEYS, write_trajectory
from fuzzy_apf_nav.robot.body import RobotParams
from sim_world.obstacle_truth import outline_points
from sim_world.run_metrics import sampled_metrics
from sim_world.world import load_world, obstacles_at, WorldError

RANGE_TOPICS = {'front': '/range/front', 'left': '/range/left', 'right': '/range/right'}
#: Spacing (m) of the points sampled on obstacle boundaries for the potential-field plot.
OBSTACLE_POINT_SPACING = 0.1
#: Grid cells along the longer side of the potential-field plot.
FIELD_CELLS = 60


class ReportError(ValueError):
    """The report cannot be made; the message says why."""


def locate_bag(target) -> tuple:
    """Return ``(bag_dir, run_dir)`` for a run folder (holding ``bag/``) or a bag folder."""
    target = Path(target)
    if (target / 'metadata.yaml').is_file():
        return target, target.parent
    if (target / 'bag' / 'metadata.yaml').is_file():
        return target / 'bag', target
    raise ReportError(f'{target}: neither a rosbag2 folder (metadata.yaml) nor a run folder '
                      'holding one in bag/')


def stamp_s(header) -> float:
    """Return a header's stamp in seconds."""
    return header.stamp.sec + 1e-9 * header.stamp.nanosec


def final_status(messages) -> dict:
    """Return the last ``simulator`` status of ``/sim/status`` as numbers (plus hardware_id)."""
    for _, array in reversed(messages.get('/sim/status', [])):
        for status in array.status:
            if status.name == 'simulator':
                values = {kv.key: parse_value(kv.value) for kv in status.values}
                values['outcome'] = status.message
                values['hardware_id'] = status.hardware_id
                return values
    return {}


def resolve_world(world_arg, bag_dir, run_dir, status):
    """Load the world of the run (see the module text for the order of the sources)."""
    candidates = []
    if world_arg:
        candidates.append(('--world', world_arg))
    custom = read_metadata(bag_dir).get('custom_data') or {}
    if custom.get('world'):
        candidates.append(('the bag custom_data', custom['world']))
    summary_path = Path(run_dir) / 'summary.json'
    if summary_path.is_file():
        world_name = json.loads(summary_path.read_text()).get('world')
        if world_name:
            candidates.append(('summary.json', world_name))
    if status.get('hardware_id'):
        candidates.append(('/sim/status', status['hardware_id']))
    errors = []
    for source, name in candidates:
        try:
            return load_world(name)
        except (WorldError, OSError) as error:
            errors.append(f'{source} names {name!r}: {error}')
            if source == '--world':
                break
    raise ReportError('no usable world: ' + ('; '.join(errors) if errors else
                                             'give --world NAME_OR_PATH'))


def odometry_series(messages) -> dict:
    """Return the ``/odom`` samples as arrays: t (s), x, y, yaw, v and omega."""
    odometry = [msg for _, msg in messages.get('/odom', [])]
    series = {
        't': [stamp_s(m.header) for m in odometry],
        'x': [m.pose.pose.position.x for m in odometry],
        'y': [m.pose.pose.position.y for m in odometry],
        'yaw': [yaw_from_quaternion(m.pose.pose.orientation.x, m.pose.pose.orientation.y,
                                    m.pose.pose.orientation.z, m.pose.pose.orientation.w)
                for m in odometry],
        'v': [m.twist.twist.linear.x for m in odometry],
        'omega': [m.twist.twist.angular.z for m in odometry],
    }
    return {key: np.asarray(values, dtype=float) for key, values in series.items()}


def bag_metrics(messages, world, robot_radius) -> dict:
    """Recompute a run's metrics from decoded bag messages (see the module text)."""
    odom = odometry_series(messages)
    status = final_status(messages)
    clocks = messages.get('/clock', [])
    sim_time = (clocks[-1][1].clock.sec + 1e-9 * clocks[-1][1].clock.nanosec
                if clocks else status.get('sim_time_s'))
    return sampled_metrics(world, odom['t'], odom['x'], odom['y'], robot_radius,
                           outcome=status.get('outcome', 'unknown'),
                           stalled=status.get('stalled'), collisions=status.get('collisions'),
                           sim_time_s=sim_time)


def obstacle_points(obstacles, spacing=OBSTACLE_POINT_SPACING) -> np.ndarray:
    """Return points every ``spacing`` m along the obstacles' boundaries, shape ``(N, 2)``."""
    return outline_points(obstacles, spacing, 'boundary')


def planner_params() -> APFParams:
    """Return the APF parameters of ``config/planner.yaml`` (the fields APFParams has)."""
    from dataclasses import fields

    from fuzzy_apf_nav.basics.resources import config_file

    try:
        document = yaml.safe_load(config_file('planner').read_text()) or {}
        values = document['planner']['ros__parameters'] or {}
    except (FileNotFoundError, KeyError, TypeError):
        return APFParams()
    known = {f.name for f in fields(APFParams)}
    return APFParams(**{key: value for key, value in values.items() if key in known})


def possible_collision_distance() -> float:
    """Return the fuzzy controller's "collision possible" distance (``possible_zero``)."""
    try:
        from fuzzy_apf_nav.method.fuzzy import FuzzyParams
    except ImportError:
        return 1.0
    return float(FuzzyParams().possible_zero)


def plot_extent(world, xs, ys) -> tuple:
    """Return ``(x_min, x_max, y_min, y_max)``: the world bounds, or what the run covers."""
    if world.bounds:
        b = world.bounds
        return b['x_min'], b['x_max'], b['y_min'], b['y_max']
    px = [world.start.x, world.goal.x, *xs] + [p[0] for p in obstacle_points(world.obstacles)]
    py = [world.start.y, world.goal.y, *ys] + [p[1] for p in obstacle_points(world.obstacles)]
    return min(px) - 1.0, max(px) + 1.0, min(py) - 1.0, max(py) + 1.0


def potential_field(world, params, points, extent, cells=FIELD_CELLS):
    """Return ``(grid_x, grid_y, U, Fx, Fy)`` of eq. 6-8 over ``extent`` for ``points``."""
    x_min, x_max, y_min, y_max = extent
    step = max(x_max - x_min, y_max - y_min) / cells
    grid_x = np.arange(x_min, x_max + 0.5 * step, step)
    grid_y = np.arange(y_min, y_max + 0.5 * step, step)
    goal = (world.goal.x, world.goal.y)
    shape = (len(grid_y), len(grid_x))
    potential, force_x, force_y = np.zeros(shape), np.zeros(shape), np.zeros(shape)
    for row, y in enumerate(grid_y):
        for col, x in enumerate(grid_x):
            q = (float(x), float(y))
            potential[row, col] = total_potential(q, goal, points, params)
            force, _, _ = total_force(q, goal, points, params)
            force_x[row, col], force_y[row, col] = force
    return grid_x, grid_y, potential, force_x, force_y


def write_figures(world, messages, odom, outcome, out_dir) -> list:
    """Draw the report's four figures into ``out_dir``; return their paths."""
    from fuzzy_apf_nav.reporting import plots

    out_dir = Path(out_dir)
    paths = {name: out_dir / f'{name}.png'
             for name in ('trajectory', 'speeds', 'ranges', 'potential_field')}
    write_trajectory(world, list(odom['x']), list(odom['y']), outcome, paths['trajectory'])
    commands = messages.get('/cmd_vel', [])
    plots.plot_speeds(
        odom['t'], odom['v'], odom['omega'], paths['speeds'],
        commanded=([t * 1e-9 for t, _ in commands], [m.linear.x for _, m in commands],
                   [m.angular.z for _, m in commands]),
        title=f'{world.name}: speed and yaw rate')
    readings = {name: messages.get(topic, []) for name, topic in RANGE_TOPICS.items()}
    count = min(len(entries) for entries in readings.values())
    times = [stamp_s(msg.header) for _, msg in readings['front'][:count]]
    max_range = max((msg.max_range for entries in readings.values() for _, msg in entries),
                    default=3.0)
    plots.plot_ranges(times, {name: [msg.range for _, msg in entries[:count]]
                              for name, entries in readings.items()},
                      max_range, possible_collision_distance(), paths['ranges'],
                      title=f'{world.name}: range sensors')
    points = obstacle_points(obstacles_at(world.obstacles, 0.0))
    extent = plot_extent(world, odom['x'], odom['y'])
    grid_x, grid_y, potential, force_x, force_y = potential_field(
        world, planner_params(), points, extent)
    plots.plot_potential_field(world, grid_x, grid_y, potential, force_x, force_y,
                               paths['potential_field'], obstacle_points=points,
                               trajectory=(odom['x'], odom['y']))
    return list(paths.values())


def make_report(target, out_dir=None, world_arg=None) -> dict:
    """Read the bag of ``target``, write ``summary.json`` and the figures; return the summary."""
    bag_dir, run_dir = locate_bag(target)
    out_dir = Path(out_dir) if out_dir is not None else run_dir / 'report'
    messages = read_bag_rosbags(bag_dir)
    status = final_status(messages)
    world = resolve_world(world_arg, bag_dir, run_dir, status)
    metrics = bag_metrics(messages, world, RobotParams().radius)
    live_path = run_dir / 'summary.json'
    live = json.loads(live_path.read_text()) if live_path.is_file() else {}
    summary = {key: None for key in SUMMARY_KEYS}
    summary.update(metrics)
    summary.update({
        'world': world.name,
        'controller': live.get('controller'),
        'wall_time_s': None,  # not in the bag
        'source': 'bag',
        'bag': str(Path(bag_dir).resolve()),
        'status': {key: value for key, value in status.items() if key != 'hardware_id'},
        'message_counts': message_counts(bag_dir),
    })
    out_dir.mkdir(parents=True, exist_ok=True)
    summary['figures'] = [path.name for path in write_figures(
        world, messages, odometry_series(messages), summary['outcome'], out_dir)]
    (out_dir / 'summary.json').write_text(json.dumps(summary, indent=2) + '\n')
    return summary


def parse_args(argv=None):
    """Return the parsed command line of ``fuzzy-apf-nav report``."""
    parser = argparse.ArgumentParser(
        prog='fuzzy-apf-nav report',
        description="Rebuild a run's summary.json and plots from its bag alone.")
    parser.add_argument('target', metavar='RUN_DIR_OR_BAG',
                        help='a run folder (runs/<world>-<stamp>) or a rosbag2 folder')
    parser.add_argument('--out', metavar='DIR',
                        help='where to write (default: report/ in the run folder)')
    parser.add_argument('--world', metavar='NAME_OR_PATH',
                        help='the world file, when the bag and run folder do not name it')
    return parser.parse_args(argv)


def main(argv=None) -> int:
    """Write the report; return 0, or 2 with the reason when it cannot be made."""
    args = parse_args(argv)
    try:
        summary = make_report(args.target, args.out, args.world)
    except (ReportError, BagError) as error:
        print(f'error: {error}', file=sys.stderr)
        return 2
    out_dir = Path(args.out) if args.out else locate_bag(args.target)[1] / 'report'
    print(f"{summary['world']}: {summary['outcome']}, path {summary['path_length_m']:.3f} m, "
          f"min clearance {summary['min_clearance_m']:.3f} m, "
          f"{summary['collisions']} collisions -> {out_dir}")
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
