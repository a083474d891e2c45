"""Artificial potential field (APF): potentials and forces of the paper's eq. 1-12, and a planner.

What is the paper's and what is ours: the potentials and forces of eq. 1-12, their numerical
safety and the planner's heading (the direction of eq. 8) are the paper's. Two parts of this
module are our additions, each off unless asked for: the **passage rule** (``passage``,
:func:`passage_units`) and the **far-goal capping** (``d_att``, ``goal_distance_cap``); see
"Our additions" below. They stay in this module: they are woven into the force functions'
sums (moving them out would change the order of floating-point operations), and the paper's
layer may not import ``additions``.

Notation (paper, section III): ``q = [x, y]^T`` the robot position, ``q_goal`` the goal,
``q_obs`` one obstacle point, ``d = |q - q_obs|`` the distance to that point,
``rho = |q - q_goal|`` the distance to the goal, ``zeta`` and ``eta`` the attractive and
repulsive gains, ``d0`` the influence distance of an obstacle.

Attraction (eq. 1, 2)::

    U_att(q) = 1/2 zeta rho^2                       (eq. 1)
    F_att(q) = -grad U_att = -zeta (q - q_goal)     (eq. 2, a vector pointing to the goal)

Classic repulsion of one obstacle point (eq. 4, 5), summed over the points (eq. 3)::

    U_rep,i(q) = 1/2 eta (1/d - 1/d0)^2   if d < d0, else 0               (eq. 4)
    F_rep,i(q) = eta (1/d - 1/d0) (1/d^2) (q - q_obs) / d   if d < d0      (eq. 5)

(the printed eq. 5 shows ``q`` in place of the gain ``eta``; the form above is the exact
negative gradient of eq. 4, using ``grad d = (q - q_obs) / d``).

Total field (eq. 6-8)::

    U = U_att + U_rep,    F = -grad U = F_att + F_rep

Modified repulsion (eq. 9-12), which multiplies eq. 4 by ``rho^n`` (n > 0) so that the goal is
the global minimum of ``U_att + U_rep`` even when an obstacle lies near it::

    U_rep,i(q) = 1/2 eta (1/d - 1/d0)^2 rho^n   if d < d0, else 0          (eq. 9)

Derivation of its force. With ``g = 1/d - 1/d0``, ``grad g = -(q - q_obs) / d^3`` and
``grad rho^n = n rho^(n-1) (q - q_goal) / rho``, the product rule gives::

    grad U_rep,i = eta g rho^n grad g + 1/2 eta g^2 grad rho^n
                 = -eta g (rho^n / d^2) (q - q_obs)/d
                   + (n/2) eta g^2 rho^(n-1) (q - q_goal)/rho

so ``F_rep,i = -grad U_rep,i = F_rep1 + F_rep2`` (eq. 10) with::

    F_rep1 = eta (1/d - 1/d0) (rho^n / d^2)        * (q - q_obs) / d       (eq. 11)
    F_rep2 = (n/2) eta (1/d - 1/d0)^2 rho^(n-1)   * (q_goal - q) / rho    (eq. 12)

``F_rep1`` points from the obstacle to the robot and ``F_rep2`` from the robot to the goal, as
the paper's text says. Differences from the printed equations: eq. 11 and 12 print magnitudes
without their unit direction vectors; eq. 11 prints garbled arguments ``d(q_0 q_0ol)`` and
``d(q - q_0bs)`` for ``rho`` and ``d``; eq. 12 prints ``(1/d - 1/d0)`` to the first power
where the gradient gives its square, and a leading minus sign, which belongs to the direction
``(q - q_goal)`` and becomes a plus with the direction ``(q_goal - q)`` used here.

Numerical safety (all force functions return finite values):

* ``d >= d0`` contributes exactly zero (potential and force), as eq. 4 and 9 say for ``d > d0``
  (at ``d = d0`` both forms are zero anyway).
* ``d`` below :data:`MIN_OBSTACLE_DISTANCE` (1 mm) is evaluated at 1 mm along the actual
  direction: the force is capped there at its 1 mm value (about ``eta * 1e9`` N for eq. 5),
  large but finite. If the robot sits exactly on a point the direction is undefined and +x
  is used.
* ``F_rep2`` at ``rho = 0`` exactly has no direction and is taken as zero.

Our additions (not in the paper)
--------------------------------

Passage rule (off unless ``passage`` is given; the ``fuzzy_apf`` planner uses it): an
obstacle point outside the strip the robot would sweep going straight on (its lateral offset
from the line through ``q`` along the direction of travel ``u`` exceeds ``half_width``) keeps
only the sideways part of its ``F_rep1``: the component along ``-u`` of its unit vector is
removed. Two walls of a corridor or the two sides of a gap then centre the robot without
holding it back, while a point inside the strip, which a straight run would hit, still pushes
back in full. The field is then no longer the gradient of a potential (the potentials above
are unchanged); with ``passage`` None every force is the exact gradient.

Far-goal capping (off by default in the functions, used by the planner): beyond
``d_att`` the attraction is conic, ``U_att = zeta d_att rho - 1/2 zeta d_att^2`` with force
``-zeta d_att (q - q_goal)/rho``; value and gradient are continuous with eq. 1-2 at
``rho = d_att`` and eq. 1-2 stay exact inside. For the modified repulsion the goal factor uses
``min(rho, goal_distance_cap)``, so ``F_rep2 = 0`` beyond the cap and ``F_rep1`` carries
``cap^n``: the ratio of repulsion to attraction far away is then the one at the cap, instead
of growing like ``rho^n``. The goal stays the global minimum.
"""

from dataclasses import dataclass, field
import math

import numpy as np

from fuzzy_apf_nav.basics.checks import check_fields
from fuzzy_apf_nav.basics.schema import check_settings, setting
from fuzzy_apf_nav.basics.kinematics import wrap_angle

#: Distances to an obstacle point below this (m) are evaluated at this value (force cap).
MIN_OBSTACLE_DISTANCE = 1e-3

#: Planner variants: the modified repulsion of eq. 9-12, or the classic one of eq. 4-5.
VARIANTS = ('modified_apf', 'apf')

_FALLBACK_DIRECTION = np.array([1.0, 0.0])


def _as_point(q):
    """Return ``q`` as a float array of shape (2,)."""
    return np.asarray(q, dtype=float).reshape(2)


def _as_points(obstacle_points):
    """Return obstacle points as a float array of shape (N, 2) (N may be 0)."""
    return np.asarray(obstacle_points, dtype=float).reshape(-1, 2)


def _obstacle_geometry(q, obstacle_points):
    """Return ``(d, d_eff, unit)`` for every obstacle point, as arrays (N,), (N,), (N, 2).

    ``d`` is the distance ``|q - q_obs|``, ``d_eff`` the same clamped below at
    :data:`MIN_OBSTACLE_DISTANCE`, ``unit`` the unit vector ``(q - q_obs) / d`` (+x where
    ``d = 0``). The influence mask ``d < d0`` is applied by the caller.
    """
    offsets = q - _as_points(obstacle_points)
    distances = np.hypot(offsets[:, 0], offsets[:, 1])
    units = np.empty((len(distances), 2))
    units[:] = _FALLBACK_DIRECTION
    nonzero = distances > 0.0
    units[nonzero] = offsets[nonzero] / distances[nonzero, None]
    return distances, np.maximum(distances, MIN_OBSTACLE_DISTANCE), units


def passage_units(q, obstacle_points, units, passage):
    """Return ``units`` with the passage rule of the module docstring applied.

    ``passage`` is ``(u, half_width)``, ``u`` the direction of travel (any length, not zero)
    or None (``units`` returned unchanged).
    """
    if passage is None:
        return units
    direction, half_width = passage
    u = _as_point(direction)
    norm = float(np.hypot(u[0], u[1]))
    if not norm > 0.0:
        return units
    u = u / norm
    offsets = _as_points(obstacle_points) - q
    lateral = np.abs(offsets[:, 0] * u[1] - offsets[:, 1] * u[0])
    backward = np.minimum(units @ u, 0.0)
    outside = lateral > half_width
    adjusted = units.copy()
    adjusted[outside] -= backward[outside, None] * u
    return adjusted


def attractive_potential(q, goal, zeta, d_att=math.inf):
    """Return the attractive potential of eq. 1, ``U_att = 1/2 zeta rho^2``.

    Here ``rho = |q - q_goal|``.
    Beyond ``d_att`` (default: never) the conic continuation
    ``zeta d_att rho - 1/2 zeta d_att^2`` is used (see the module docstring).
    """
    rho = float(np.linalg.norm(_as_point(q) - _as_point(goal)))
    if rho <= d_att:
        return 0.5 * zeta * rho * rho
    return zeta * d_att * rho - 0.5 * zeta * d_att * d_att


def attractive_force(q, goal, zeta, d_att=math.inf):
    """Return the attractive force of eq. 2, ``F_att = -zeta (q - q_goal)``.

    The result is a (2,) vector pointing to the goal.
    Beyond ``d_att`` (default: never) its magnitude is held at ``zeta d_att``.
    """
    offset = _as_point(q) - _as_point(goal)
    rho = float(np.hypot(offset[0], offset[1]))
    if rho <= d_att:
        return -zeta * offset
    return -zeta * d_att * (offset / rho)     # the unit vector first: no overflow far away


def repulsive_potential(q, obstacle_points, eta, d0):
    """Return the classic repulsive potential summed over the points, eq. 3-4.

    ``U_rep = sum_i 1/2 eta (1/d_i - 1/d0)^2`` over the points with ``d_i < d0``.
    """
    distances, d_eff, _ = _obstacle_geometry(_as_point(q), obstacle_points)
    inside = distances < d0
    g = 1.0 / d_eff[inside] - 1.0 / d0
    return float(0.5 * eta * np.sum(g * g))


def repulsive_force(q, obstacle_points, eta, d0, passage=None):
    """Return the classic repulsive force summed over the points, eq. 3 and 5.

    ``F_rep = sum_i eta (1/d_i - 1/d0) (1/d_i^2) (q - q_obs,i)/d_i`` over ``d_i < d0``
    (``passage``: see :func:`passage_units`).
    """
    q = _as_point(q)
    distances, d_eff, units = _obstacle_geometry(q, obstacle_points)
    units = passage_units(q, obstacle_points, units, passage)
    inside = distances < d0
    d = d_eff[inside]
    magnitudes = eta * (1.0 / d - 1.0 / d0) / (d * d)
    return np.sum(magnitudes[:, None] * units[inside], axis=0).reshape(2)


def modified_repulsive_potential(q, goal, obstacle_points, eta, d0, n,
                                 goal_distance_cap=math.inf):
    """Return the modified repulsive potential summed over the points, eq. 3 and 9.

    ``U_rep = sum_i 1/2 eta (1/d_i - 1/d0)^2 rho^n`` over ``d_i < d0``, with ``rho`` replaced
    by ``min(rho, goal_distance_cap)`` (default: no cap).
    """
    q = _as_point(q)
    rho = min(float(np.linalg.norm(q - _as_point(goal))), goal_distance_cap)
    distances, d_eff, _ = _obstacle_geometry(q, obstacle_points)
    g = 1.0 / d_eff[distances < d0] - 1.0 / d0
    return float(0.5 * eta * np.sum(g * g) * rho ** n)


def modified_repulsive_force_components(q, goal, obstacle_points, eta, d0, n,
                                        goal_distance_cap=math.inf, passage=None):
    """Return ``(F_rep1, F_rep2)`` of eq. 11-12, each a (2,) vector summed over the points.

    ``F_rep1 = sum_i eta (1/d_i - 1/d0) (rho^n / d_i^2) (q - q_obs,i)/d_i`` (away from the
    obstacles) and ``F_rep2 = sum_i (n/2) eta (1/d_i - 1/d0)^2 rho^(n-1) (q_goal - q)/rho``
    (toward the goal); see the module docstring for the derivation, the cap and ``passage``.
    """
    q = _as_point(q)
    to_goal = _as_point(goal) - q
    rho = float(np.hypot(to_goal[0], to_goal[1]))
    distances, d_eff, units = _obstacle_geometry(q, obstacle_points)
    units = passage_units(q, obstacle_points, units, passage)
    inside = distances < d0
    d = d_eff[inside]
    g = 1.0 / d - 1.0 / d0
    rho_factor = min(rho, goal_distance_cap)
    f_rep1 = np.sum((eta * g * rho_factor ** n / (d * d))[:, None] * units[inside], axis=0)
    if 0.0 < rho < goal_distance_cap:
        f_rep2 = 0.5 * n * eta * float(np.sum(g * g)) * rho ** (n - 1.0) * (to_goal / rho)
    else:
        f_rep2 = np.zeros(2)
    return f_rep1.reshape(2), f_rep2


def modified_repulsive_force(q, goal, obstacle_points, eta, d0, n,
                             goal_distance_cap=math.inf, passage=None):
    """Return the modified repulsive force of eq. 10, ``F_rep1 + F_rep2`` (a (2,) vector)."""
    f_rep1, f_rep2 = modified_repulsive_force_components(
        q, goal, obstacle_points, eta, d0, n, goal_distance_cap, passage)
    return f_rep1 + f_rep2


@dataclass(frozen=True)
class APFParams:
    """Parameters of the APF planner (defaults of docs/architecture.md).

    The gains and ``d0``, ``n`` are the paper's (eq. 1, 4, 9); the speed law is the one of
    :class:`APFPlanner`; ``d_att`` is the distance of the far-goal capping (ours, module
    docstring). Invalid values raise ``ValueError`` naming the field.
    """

    zeta: float = setting(1.0, 'attractive gain zeta (eq. 1)', low=1e-6, high=1e3)
    eta: float = setting(1.0, 'repulsive gain eta (eq. 4, 9)', low=0.0, high=1e3)
    d0: float = setting(1.0, 'obstacle influence distance d0', 'm', low=1e-3, high=20.0)
    n: float = setting(2.0, 'goal-distance exponent n of eq. 9', low=1e-3, high=10.0)
    max_speed: float = setting(1.0, 'highest desired speed', 'm/s', low=0.0, high=10.0)
    min_speed: float = setting(0.1, 'lowest desired speed away from the goal', 'm/s',
                               low=0.0, high=10.0)
    slow_radius: float = setting(1.0, 'distance to the goal where slowing starts', 'm',
                                 low=0.0, high=50.0)
    obstacle_slow_radius: float = setting(
        0.6, 'distance of the nearest obstacle point where slowing starts', 'm',
        low=0.01, high=20.0)
    d_att: float = setting(2.0, 'distance beyond which the attraction is conic and the '
                           "modified repulsion's goal factor is capped", 'm')
    variant: str = setting('modified_apf',
                           'repulsive potential: apf (eq. 4) or modified_apf (eq. 9)',
                           choices=('apf', 'modified_apf'))

    def __post_init__(self):
        """Refuse values outside their schema; also ``min_speed > max_speed`` and zero radii.

        ``max_speed``, ``slow_radius`` and ``d_att`` must be > 0 (a schema's low is inclusive).
        """
        check_settings(self)
        check_fields(self, positive=('max_speed', 'slow_radius', 'd_att'))
        if not self.min_speed <= self.max_speed:
            raise ValueError(f'APFParams.min_speed must be in [0, max_speed={self.max_speed}],'
                             f' got {self.min_speed!r}')


@dataclass(frozen=True)
class Setpoint:
    """Planner output: desired heading (rad, odom) and speed (m/s), and the forces (2,)."""

    heading: float
    speed: float
    force: np.ndarray = field(repr=True)
    attractive: np.ndarray = field(repr=True)
    repulsive: np.ndarray = field(repr=True)


def total_potential(q, goal, obstacle_points, params):
    """Return the total potential of eq. 6, ``U = U_att + U_rep``, as the planner uses it."""
    u_att = attractive_potential(q, goal, params.zeta, params.d_att)
    if params.variant == 'apf':
        return u_att + repulsive_potential(q, obstacle_points, params.eta, params.d0)
    return u_att + modified_repulsive_potential(
        q, goal, obstacle_points, params.eta, params.d0, params.n, params.d_att)


def total_force(q, goal, obstacle_points, params, passage=None):
    """Return the total force of eq. 7-8 as ``(F, F_att, F_rep)``, ``F = F_att + F_rep``.

    ``passage`` (``(u, half_width)`` or None): the passage rule of the module docstring.
    """
    f_att = attractive_force(q, goal, params.zeta, params.d_att)
    if params.variant == 'apf':
        f_rep = repulsive_force(q, obstacle_points, params.eta, params.d0, passage)
    else:
        f_rep = modified_repulsive_force(
            q, goal, obstacle_points, params.eta, params.d0, params.n, params.d_att, passage)
    return f_att + f_rep, f_att, f_rep


class APFPlanner:
    """Turn the robot pose, the goal and the sensed obstacle points into a Setpoint.

    The obstacle points are in the ``odom`` frame and are the robot's own sensed range
    returns (see ``kinematics.range_readings_to_points``): the planner knows only what was
    sensed. Rows with non-finite coordinates are ignored.

    Heading: the direction of the total force ``F`` (eq. 8); when ``|F|`` is zero the current
    yaw is kept. Speed, with ``rho`` the goal distance, ``tol`` the goal tolerance and
    ``d_min`` the distance to the closest obstacle point::

        rho <= tol:  speed = 0
        otherwise:   v_goal = max_speed * min(1, (rho - tol) / slow_radius)
                     v_obs  = max_speed * min(1, d_min / obstacle_slow_radius)
                     speed  = max(min_speed, min(v_goal, v_obs))

    ``obstacle_slow_radius`` (0.6 m) is shorter than the repulsion's ``d0`` (1 m): the robot
    slows for what is within 0.4 m of its rim, and closer in the fuzzy controller and the
    range bound of ``additions/speed_bounds.py`` slow it further (docs/navigation.md, "Speed
    along the path").

    The ramp ``v_goal`` alone would reach 0 at the tolerance circle and approach it only
    asymptotically; the floor ``min_speed`` makes the robot enter it, and because
    ``min_speed`` times a control period (5 mm at the defaults) is far below the tolerance,
    the robot stops inside it rather than overshooting.
    """

    def __init__(self, params=None):
        """Create a planner with ``params`` (an :class:`APFParams`, defaults if None)."""
        self.params = params if params is not None else APFParams()

    def speed(self, pose, goal, obstacle_points):
        """Return the desired speed of the class docstring for ``pose`` and ``goal (x, y, tol)``.

        ``obstacle_points`` must be finite (N, 2) rows in odom.
        """
        p = self.params
        q = np.array([pose[0], pose[1]], dtype=float)
        rho = float(np.hypot(goal[0] - q[0], goal[1] - q[1]))
        tolerance = float(goal[2])
        if rho <= tolerance:
            return 0.0
        v_goal = p.max_speed * min(1.0, (rho - tolerance) / p.slow_radius)
        points = _as_points(obstacle_points)
        if len(points):
            d_min = float(np.min(np.hypot(*(points - q).T)))
            v_obs = p.max_speed * min(1.0, d_min / p.obstacle_slow_radius)
        else:
            v_obs = p.max_speed
        return max(p.min_speed, min(v_goal, v_obs))

    def plan(self, pose, goal, obstacle_points, passage_half_width=None):
        """Return the :class:`Setpoint` for ``pose (x, y, yaw)`` and ``goal (x, y, tol)``.

        ``passage_half_width`` (m): apply the passage rule (module docstring) with the
        direction to ``goal`` as the direction of travel; None: the paper's field.
        """
        p = self.params
        q = np.array([pose[0], pose[1]], dtype=float)
        goal_xy = np.array([goal[0], goal[1]], dtype=float)
        points = _as_points(obstacle_points)
        points = points[np.all(np.isfinite(points), axis=1)]

        passage = None
        if passage_half_width is not None and np.any(goal_xy != q):
            passage = (goal_xy - q, float(passage_half_width))
        force, f_att, f_rep = total_force(q, goal_xy, points, p, passage)
        force_norm = float(np.hypot(force[0], force[1]))
        if force_norm > 0.0:
            heading = math.atan2(force[1], force[0])
        else:
            heading = wrap_angle(float(pose[2]))

        speed = self.speed(pose, goal, points)
        return Setpoint(heading=heading, speed=speed, force=force,
                        attractive=f_att, repulsive=f_rep)
