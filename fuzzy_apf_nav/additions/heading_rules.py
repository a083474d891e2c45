"""Heading rules on top of the APF force (ours, not the paper's): path slide and tangential.

- :func:`slide_heading`: while the escape follows a map path, the component of the force
  against the way to the carrot is dropped, so the robot slides along what pushes it.
- :func:`with_tangential`: a component ``k R F_rep`` added to the force, ``R`` the rotation by
  90 degrees toward the attraction's side (left when exactly opposed), steering the robot
  round an obstacle instead of straight at it.

The planner step (``pipeline/planner_step.py``) applies them; the paper's heading is the
direction of the total force of eq. 8 (``method/apf.py``).
"""

import math

import numpy as np


def slide_heading(force, way, heading):
    """Return the heading of ``force`` without its component against ``way`` (slide rule).

    While the robot follows a map path, ``way`` points to the carrot. A force with a component
    against it (a point in front pushing harder than the carrot pulls) would turn the robot
    around; once turned, the point is behind it and no longer repels (``nearest_per_sector``),
    the carrot pulls it round again, and the robot spins in place. Instead the backward
    component is dropped: the robot slides along what pushes it, across the way. ``heading``
    is returned unchanged when the force does not oppose the way, or is exactly opposed.
    """
    force = np.asarray(force, dtype=float)
    way = np.asarray(way, dtype=float)
    norm = float(np.hypot(way[0], way[1]))
    if norm == 0.0 or float(force @ way) >= 0.0:
        return heading
    way = way / norm
    side = force - float(force @ way) * way
    if float(np.hypot(side[0], side[1])) <= 1e-9 * max(1.0, float(np.hypot(*force))):
        return heading
    return math.atan2(side[1], side[0])


def with_tangential(plan, gain):
    """Return ``plan`` with ``gain R F_rep`` added to its force and heading (module text)."""
    rep, att = plan.repulsive, plan.attractive
    turn = np.array([-rep[1], rep[0]])
    if float(turn @ att) < 0.0:
        turn = -turn
    force = plan.force + gain * turn
    if not np.any(force):
        return plan
    heading = math.atan2(force[1], force[0])
    return type(plan)(heading, plan.speed, force, plan.attractive, plan.repulsive)
