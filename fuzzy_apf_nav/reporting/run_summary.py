"""The outputs of a run: ``summary.json`` and ``trajectory.png`` from the status and the bag."""

import json
from pathlib import Path

from sim_world.run_metrics import METRIC_KEYS, run_metrics

#: The keys every summary and bench record starts with: the run's metrics among them.
SUMMARY_KEYS = ('world', 'controller') + METRIC_KEYS + ('wall_time_s',)


def parse_value(text):
    """Turn a status value back into a number, a bool, None or text."""
    if text in ('None', 'none', ''):
        return None
    if text in ('True', 'False'):
        return text == 'True'
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            continue
    return text


def path_from_odometry(odometry):
    """Return ``(xs, ys)`` of the robot from decoded ``/odom`` entries ``[(t_ns, msg), ...]``."""
    xs = [m.pose.pose.position.x for _, m in odometry]
    ys = [m.pose.pose.position.y for _, m in odometry]
    return xs, ys


def odometry_path(bag_dir):
    """Return ``(xs, ys)`` of the robot from the bag's ``/odom`` (read with ``mcap`` alone)."""
    from fuzzy_apf_nav.ros.bag import read_bag_mcap
    return path_from_odometry(read_bag_mcap(bag_dir, topics=('/odom',)).get('/odom', []))


def write_trajectory(world, xs, ys, outcome, path):
    """Save ``trajectory.png``: the one figure a run and its report both draw, the same way.

    matplotlib is imported here, not with the module: the launcher reads statuses with
    :func:`parse_value` while the graph starts and should not pay for it then.
    """
    from fuzzy_apf_nav.reporting.plots import plot_trajectory
    plot_trajectory(world, xs, ys, path, title=f'{world.name}: {outcome}')


def run_summary(world, run_dir, status, failure, wall_time, controller, domain_id=None,
                extra=None):
    """Write the run's summary and trajectory figure; return the summary dict.

    ``extra`` (a dict) is merged into the summary, e.g. ``failed_node`` and ``exit_code``.
    """
    run_dir = Path(run_dir)
    values = {k: parse_value(v) if isinstance(v, str) else v for k, v in status.items()}
    if failure and failure.startswith('interrupted'):
        outcome = 'interrupted'
    elif failure:
        outcome = 'failed'
    else:
        outcome = values.get('outcome', 'failed')
    summary = {
        'world': world.name,
        'controller': controller,
        **run_metrics(outcome, values.get('stalled'), values.get('time_to_goal_s'),
                      values.get('path_length_m'), values.get('min_clearance_m'),
                      values.get('collisions'), values.get('sim_time_s')),
        'wall_time_s': round(wall_time, 3),
        'failure': failure,
        'ticks': values.get('ticks_published'),
        'ticks_republished': values.get('ticks_republished'),
        'domain_id': domain_id,
        'bag': 'bag',
        **(extra or {}),
    }
    bag_dir = run_dir / 'bag'
    counts = {}
    if (bag_dir / 'metadata.yaml').is_file():
        from fuzzy_apf_nav.ros.bag import message_counts
        counts = message_counts(bag_dir)
        xs, ys = odometry_path(bag_dir)
        write_trajectory(world, xs, ys, outcome, run_dir / 'trajectory.png')
    summary['message_counts'] = counts
    (run_dir / 'summary.json').write_text(json.dumps(summary, indent=2) + '\n')
    return summary
