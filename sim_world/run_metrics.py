"""A run's metrics: one record, whether measured live or recomputed from recorded poses.

:func:`run_metrics` is the record (its keys :data:`METRIC_KEYS`, in simulated seconds and SI
units): ``outcome``, ``stalled`` (a ``timeout`` because the robot stalled), ``time_to_goal_s``
(None unless reached), ``path_length_m``, ``min_clearance_m`` (the smallest
robot-disc-to-obstacle gap, negative once in contact, ``inf`` without obstacles),
``collisions`` and ``sim_time_s``. The simulation (``sim_world.simulation``) fills it from
every physics step; :func:`sampled_metrics` from poses sampled over time (a bag's ``/odom``),
by the same definitions taken at the samples only.
"""

import math

import numpy as np

from sim_world import geometry
from sim_world.world import obstacles_at

METRIC_KEYS = ('outcome', 'stalled', 'time_to_goal_s', 'path_length_m', 'min_clearance_m',
               'collisions', 'sim_time_s')


def run_metrics(outcome, stalled, time_to_goal_s, path_length_m, min_clearance_m, collisions,
                sim_time_s):
    """Return the metrics record of a run (keys :data:`METRIC_KEYS`, in that order)."""
    return {
        'outcome': outcome,
        'stalled': stalled,
        'time_to_goal_s': time_to_goal_s,
        'path_length_m': path_length_m,
        'min_clearance_m': min_clearance_m,
        'collisions': collisions,
        'sim_time_s': sim_time_s,
    }


def path_length(xs, ys) -> float:
    """Return the length of the polyline through ``(xs, ys)`` (m)."""
    if len(xs) < 2:
        return 0.0
    return float(np.sum(np.hypot(np.diff(xs), np.diff(ys))))


def min_clearance(world, times, xs, ys, robot_radius) -> float:
    """Return the smallest gap between the robot's disc and any obstacle over the samples.

    Each obstacle is taken where it was at the sample's time; negative means contact,
    ``inf`` a world without obstacles (or no samples).
    """
    best = math.inf
    for t, x, y in zip(times, xs, ys):
        for obstacle in obstacles_at(world.obstacles, float(t)):
            best = min(best, geometry.signed_distance((float(x), float(y)), obstacle)
                       - robot_radius)
    return float(best)


def time_to_goal(world, times, xs, ys):
    """Return the first sample time within the goal tolerance, or None."""
    inside = np.hypot(np.asarray(xs) - world.goal.x,
                      np.asarray(ys) - world.goal.y) <= world.goal.tolerance
    return float(np.asarray(times)[inside][0]) if inside.any() else None


def sampled_metrics(world, times, xs, ys, robot_radius, outcome, stalled, collisions,
                    sim_time_s):
    """Return :func:`run_metrics` with path, clearance and time to goal from pose samples.

    ``times``, ``xs``, ``ys``: the robot centre over the run; the outcome, the stall, the
    collisions and the final time are the simulator's (it saw every physics step).
    """
    return run_metrics(outcome, stalled, time_to_goal(world, times, xs, ys),
                       path_length(xs, ys), min_clearance(world, times, xs, ys, robot_radius),
                       collisions, sim_time_s)
