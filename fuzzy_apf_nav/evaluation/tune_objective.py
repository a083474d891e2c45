"""The objective ``tune-nav`` minimises, and the runs that measure one point of the space.

A point (``tune_space``) is judged by running ``fuzzy_apf`` with it on every world of a suite
(in-process, ``navigation_bench.run_task``, on the cluster of ``evaluation.cluster``). Its
records give, over the ``N`` runs:

- ``s``, the success rate (reached runs over all);
- ``r``, the mean path ratio of the reached runs (path over the shortest path minus the goal
  tolerance, ``navigation_bench.path_ratio``), clipped to ``[1, RATIO_CAP]``;
- ``t``, the mean time ratio of the reached runs: time to goal over the time the shortest path
  takes at the robot's top speed, clipped to ``[1, TIME_CAP]``.

The objective, to minimise, is one scalar with lexicographic weights::

    J = (1 - s) + (RATIO_WEIGHT (r - 1) / (RATIO_CAP - 1)
                   + TIME_WEIGHT (t - 1) / (TIME_CAP - 1)) / N

The bracket lies in ``[0, RATIO_WEIGHT + TIME_WEIGHT)`` = ``[0, 0.99)``, so divided by ``N`` it
is less than one run's share of ``1 - s``: one more reached world always wins, whatever the
paths and times (success first). Between two points of equal success the path ratio weighs ten
times the time ratio (each over its capped span), so the time decides only between near-equal
paths. One scalar rather than a multi-objective study: the verb must hand back one setting to
write as a params file, and a Pareto front would still need this rule to pick it; the caps keep
one run lost in a loop from outweighing the rest.
"""

import math

from fuzzy_apf_nav.evaluation.navigation_bench import add_path_ratios, failed_result, run_task
from fuzzy_apf_nav.evaluation.tune_space import overrides
from fuzzy_apf_nav.robot.body import RobotParams

#: The controller whose planner and fuzzy controller are tuned.
CONTROLLER = 'fuzzy_apf'
RATIO_CAP, TIME_CAP = 3.0, 5.0
RATIO_WEIGHT, TIME_WEIGHT = 0.9, 0.09


def point_task(item):
    """Run one task of a point on a worker: ``item`` is ``(task, --set triples)``."""
    task, triples = item
    return run_task(task, overrides=triples)


def _clipped_mean(values, cap):
    """Return the mean of ``values`` clipped to ``[1, cap]`` (1 when there are none)."""
    values = [min(max(v, 1.0), cap) for v in values if v is not None and math.isfinite(v)]
    return sum(values) / len(values) if values else 1.0


def time_ratio(record, max_speed):
    """Return a reached run's time over its shortest path's at ``max_speed`` (None: unknown)."""
    shortest, time = record.get('shortest_path_m'), record.get('time_to_goal_s')
    if record['outcome'] != 'reached' or not shortest or time is None:
        return None
    return time * max_speed / shortest


def score(records, max_speed=RobotParams().max_speed):
    """Return the objective ``J`` of the records (module text) and its parts.

    ``{'objective', 'success_rate', 'mean_path_ratio', 'mean_time_ratio', 'runs', 'reached',
    'failed'}``; ``failed`` counts the runs the cluster lost (outcome ``failed``), which count
    as not reached. The means are the clipped ones the objective uses.
    """
    runs = len(records)
    reached = [r for r in records if r['outcome'] == 'reached']
    success = len(reached) / runs if runs else 0.0
    ratio = _clipped_mean([r['path_ratio'] for r in reached], RATIO_CAP)
    time = _clipped_mean([time_ratio(r, max_speed) for r in reached], TIME_CAP)
    tie = RATIO_WEIGHT * (ratio - 1.0) / (RATIO_CAP - 1.0) \
        + TIME_WEIGHT * (time - 1.0) / (TIME_CAP - 1.0)
    return {'objective': (1.0 - success) + tie / max(runs, 1), 'success_rate': success,
            'mean_path_ratio': ratio, 'mean_time_ratio': time, 'runs': runs,
            'reached': len(reached), 'failed': sum(r['outcome'] == 'failed' for r in records)}


class PointRuns:
    """The runs of points of the space over a fan-out: submit a point, take its records.

    ``specs`` are the worlds a point is run on, ``references`` their shortest paths
    (``navigation_bench.reference_entry`` by world name).
    """

    def __init__(self, spread, specs, references):
        """Run points over ``spread`` (an ``evaluation.cluster`` fan-out of :func:`point_task`)."""
        self.spread, self.specs, self.references = spread, list(specs), references
        self.results = {}

    def submit(self, tag, values):
        """Submit the runs of the point ``values`` (``{'NODE.NAME': value}``) under ``tag``."""
        triples = overrides(values)
        self.results[tag] = []
        self.spread.submit(tag, [(('run', spec, CONTROLLER), triples) for spec in self.specs])

    def next_finished(self):
        """Return ``(tag, records)`` of the next point whose runs are all in (None: none left).

        A run the cluster lost is a record of outcome ``failed``: it counts, as not reached.
        """
        for done in self.spread.completed():
            spec = self.specs[done.index]
            result = done.value if not done.reason else \
                failed_result(('run', spec, CONTROLLER), done.reason)
            runs = self.results[done.tag]
            runs.append(result[3]['record'])
            if len(runs) == len(self.specs):
                del self.results[done.tag]
                return done.tag, add_path_ratios(sorted(runs, key=lambda r: r['world']),
                                                 self.references)
        return None
