"""Tests of fuzzy_apf_nav.method.apf against closed forms and finite differences."""

import math

from hypothesis import assume, given, settings, strategies as st
import numpy as np
import pytest

from fuzzy_apf_nav.method import apf
from fuzzy_apf_nav.method.apf import APFParams, APFPlanner

coordinate = st.floats(-3.0, 3.0, allow_nan=False)
point = st.tuples(coordinate, coordinate)
obstacle_sets = st.lists(point, min_size=0, max_size=5)
gain = st.floats(0.1, 5.0)
influence = st.floats(0.5, 3.0)
exponent = st.floats(1.0, 4.0)

STEP = 1e-5


def numeric_gradient(potential, q):
    """Central-difference gradient of a scalar function of a 2-D point."""
    q = np.asarray(q, dtype=float)
    grad = np.zeros(2)
    for axis in range(2):
        offset = np.zeros(2)
        offset[axis] = STEP
        grad[axis] = (potential(q + offset) - potential(q - offset)) / (2.0 * STEP)
    return grad


def assert_force_is_minus_gradient(force, potential, q):
    """Check ``force(q) == -grad potential(q)`` to a relative 1e-5."""
    expected = -numeric_gradient(potential, q)
    actual = force(np.asarray(q, dtype=float))
    scale = max(1.0, float(np.linalg.norm(expected)))
    np.testing.assert_allclose(actual, expected, rtol=1e-5, atol=1e-5 * scale)


def far_enough(q, obstacles, margin=0.1, d0=None):
    """Return True when q is ``margin`` from every point and (if given) 1 mm off ``d = d0``.

    The potentials are C1 but not C2 at ``d = d0``; central differences straddling that
    circle carry an O(step) error, so such samples are skipped.
    """
    return all(math.dist(q, o) >= margin and (d0 is None or abs(math.dist(q, o) - d0) > 1e-3)
               for o in obstacles)


@settings(max_examples=150, deadline=None)
@given(q=point, goal=point, zeta=gain, capped=st.booleans())
def test_attractive_force_is_minus_gradient_of_eq1(q, goal, zeta, capped):
    """Eq. 2 (and its conic continuation) is minus the gradient of eq. 1."""
    d_att = 2.0 if capped else math.inf
    assume(abs(math.dist(q, goal) - d_att) > 1e-3)
    assume(math.dist(q, goal) > 1e-3)
    assert_force_is_minus_gradient(
        lambda x: apf.attractive_force(x, goal, zeta, d_att),
        lambda x: apf.attractive_potential(x, goal, zeta, d_att), q)


@settings(max_examples=150, deadline=None)
@given(q=point, obstacles=obstacle_sets, eta=gain, d0=influence)
def test_classic_repulsive_force_is_minus_gradient_of_eq4(q, obstacles, eta, d0):
    """Eq. 5 summed (eq. 3) is minus the gradient of eq. 4 summed."""
    assume(far_enough(q, obstacles, d0=d0))
    assert_force_is_minus_gradient(
        lambda x: apf.repulsive_force(x, obstacles, eta, d0),
        lambda x: apf.repulsive_potential(x, obstacles, eta, d0), q)


@settings(max_examples=200, deadline=None)
@given(q=point, goal=point, obstacles=obstacle_sets, eta=gain, d0=influence, n=exponent,
       capped=st.booleans())
def test_modified_repulsive_force_is_minus_gradient_of_eq9(q, goal, obstacles, eta, d0, n,
                                                           capped):
    """The derived eq. 10-12 are minus the gradient of eq. 9 (with and without the cap)."""
    cap = 2.0 if capped else math.inf
    assume(far_enough(q, obstacles, d0=d0))
    assume(math.dist(q, goal) > 0.05)
    assume(abs(math.dist(q, goal) - cap) > 1e-3)
    assert_force_is_minus_gradient(
        lambda x: apf.modified_repulsive_force(x, goal, obstacles, eta, d0, n, cap),
        lambda x: apf.modified_repulsive_potential(x, goal, obstacles, eta, d0, n, cap), q)


@settings(max_examples=100, deadline=None)
@given(q=point, goal=point, obstacles=obstacle_sets,
       variant=st.sampled_from(apf.VARIANTS))
def test_total_force_is_minus_gradient_of_eq6(q, goal, obstacles, variant):
    """The planner's total force (eq. 8) is minus the gradient of its total potential."""
    params = APFParams(variant=variant)
    rho = math.dist(q, goal)
    assume(far_enough(q, obstacles, d0=params.d0))
    assume(rho > 0.05 and abs(rho - params.d_att) > 1e-3)
    assert_force_is_minus_gradient(
        lambda x: apf.total_force(x, goal, obstacles, params)[0],
        lambda x: apf.total_potential(x, goal, obstacles, params), q)


def test_hand_computed_forces():
    """Forces and potentials at a hand-worked configuration."""
    # q = (0, 0), obstacle (1, 0), goal (0, 2): d = 1, rho = 2, g = 1 - 1/1.5 = 1/3.
    q, obstacles, goal = [0.0, 0.0], [[1.0, 0.0]], [0.0, 2.0]
    g = 1.0 / 3.0
    np.testing.assert_allclose(apf.attractive_force(q, goal, 0.5), [0.0, 1.0])
    assert apf.attractive_potential(q, goal, 0.5) == pytest.approx(1.0)
    np.testing.assert_allclose(apf.repulsive_force(q, obstacles, 1.0, 1.5), [-g, 0.0])
    assert apf.repulsive_potential(q, obstacles, 1.0, 1.5) == pytest.approx(0.5 * g * g)
    f_rep1, f_rep2 = apf.modified_repulsive_force_components(q, goal, obstacles, 1.0, 1.5, 2.0)
    np.testing.assert_allclose(f_rep1, [-g * 4.0, 0.0])         # eta g rho^n / d^2
    np.testing.assert_allclose(f_rep2, [0.0, g * g * 2.0])      # (n/2) eta g^2 rho^(n-1)
    assert apf.modified_repulsive_potential(q, goal, obstacles, 1.0, 1.5, 2.0) == \
        pytest.approx(0.5 * g * g * 4.0)


def test_conic_attraction_is_continuous_at_d_att():
    """The conic attraction joins eq. 1-2 continuously at d_att and is capped beyond."""
    goal = [0.0, 0.0]
    inside, outside = [2.0 - 1e-9, 0.0], [2.0 + 1e-9, 0.0]
    assert apf.attractive_potential(inside, goal, 1.5, 2.0) == pytest.approx(
        apf.attractive_potential(outside, goal, 1.5, 2.0), abs=1e-7)
    np.testing.assert_allclose(apf.attractive_force(inside, goal, 1.5, 2.0),
                               apf.attractive_force(outside, goal, 1.5, 2.0), atol=1e-7)
    # Far away the magnitude is held at zeta d_att; inside it is eq. 2 exactly.
    np.testing.assert_allclose(apf.attractive_force([30.0, 40.0], goal, 1.5, 2.0),
                               [-1.5 * 2.0 * 0.6, -1.5 * 2.0 * 0.8])
    # ... even at the end of the float range (the fuzz of the planner node hit an overflow).
    with np.errstate(over='raise'):
        np.testing.assert_allclose(apf.attractive_force([6e307, 8e307], goal, 1.5, 2.0),
                                   [-1.5 * 2.0 * 0.6, -1.5 * 2.0 * 0.8])
    np.testing.assert_allclose(apf.attractive_force([1.0, 1.0], goal, 1.5, 2.0), [-1.5, -1.5])


@settings(max_examples=150, deadline=None)
@given(q=point, goal=point, eta=gain, d0=influence, n=exponent,
       bearing=st.floats(-math.pi, math.pi), fraction=st.floats(0.05, 0.99))
def test_repulsion_points_away_inside_d0(q, goal, eta, d0, n, bearing, fraction):
    """Classic and F_rep1 point away from the obstacle, F_rep2 toward the goal."""
    distance = max(0.05, fraction * d0)
    obstacle = (q[0] + distance * math.cos(bearing), q[1] + distance * math.sin(bearing))
    d = math.dist(q, obstacle)
    assume(math.dist(q, goal) > 0.05)
    away = (np.asarray(q) - np.asarray(obstacle)) / d
    classic = apf.repulsive_force(q, [obstacle], eta, d0)
    assert np.dot(classic, away) > 0.0
    np.testing.assert_allclose(classic, eta * (1 / d - 1 / d0) / d**2 * away, rtol=1e-9)
    f_rep1, f_rep2 = apf.modified_repulsive_force_components(q, goal, [obstacle], eta, d0, n)
    assert np.dot(f_rep1, away) > 0.0
    assert abs(away[0] * f_rep1[1] - away[1] * f_rep1[0]) <= 1e-9 * np.linalg.norm(f_rep1)
    to_goal = np.asarray(goal) - np.asarray(q)
    assert np.dot(f_rep2, to_goal) > 0.0


@settings(max_examples=100, deadline=None)
@given(q=point, goal=point, eta=gain, d0=influence, n=exponent,
       bearing=st.floats(-math.pi, math.pi), extra=st.floats(0.0, 5.0))
def test_repulsion_is_exactly_zero_at_and_beyond_d0(q, goal, eta, d0, n, bearing, extra):
    """No potential and no force from a point at or beyond d0."""
    distance = d0 + extra
    obstacle = (q[0] + distance * math.cos(bearing), q[1] + distance * math.sin(bearing))
    assume(math.dist(q, obstacle) >= d0)        # rounding may move it just inside
    assert np.all(apf.repulsive_force(q, [obstacle], eta, d0) == 0.0)
    assert apf.repulsive_potential(q, [obstacle], eta, d0) == 0.0
    assert np.all(apf.modified_repulsive_force(q, goal, [obstacle], eta, d0, n) == 0.0)
    assert apf.modified_repulsive_potential(q, goal, [obstacle], eta, d0, n) == 0.0


def test_exactly_at_d0_along_an_axis():
    """A point exactly at d0 (exact in floating point) exerts no force."""
    assert np.all(apf.repulsive_force([0.0, 0.0], [[1.5, 0.0]], 1.0, 1.5) == 0.0)
    assert np.all(apf.modified_repulsive_force([0.0, 0.0], [1, 1], [[0.0, -1.5]],
                                               1.0, 1.5, 2.0) == 0.0)


def test_no_obstacles_gives_zero_repulsion():
    """An empty (0, 2) obstacle array gives a (2,) zero force."""
    empty = np.zeros((0, 2))
    assert np.all(apf.repulsive_force([1.0, 2.0], empty, 1.0, 1.5) == 0.0)
    assert apf.repulsive_potential([1.0, 2.0], [], 1.0, 1.5) == 0.0
    assert np.all(apf.modified_repulsive_force([1.0, 2.0], [0, 0], [], 1.0, 1.5, 2.0) == 0.0)
    assert apf.modified_repulsive_force([1.0, 2.0], [0, 0], [], 1.0, 1.5, 2.0).shape == (2,)


@settings(max_examples=150, deadline=None)
@given(goal=point, obstacles=st.lists(point, min_size=1, max_size=5), q=point,
       n=st.floats(0.5, 4.0), capped=st.booleans())
def test_goal_is_global_minimum_of_modified_field(goal, obstacles, q, n, capped):
    """With eq. 9 the total potential is 0 at the goal and positive elsewhere."""
    params = APFParams(n=n, d_att=2.0 if capped else 1e6)
    assume(far_enough(goal, obstacles, 0.01))
    assert apf.total_potential(goal, goal, obstacles, params) == 0.0
    if math.dist(q, goal) > 1e-6:        # closer, 1/2 zeta rho^2 underflows
        assert apf.total_potential(q, goal, obstacles, params) > 0.0


def test_goal_near_obstacle_classic_vs_modified():
    """Goal near an obstacle: classic field is not minimal at the goal, eq. 9 is."""
    # GNRON (Fig. 4): an obstacle 0.5 m from the goal. The classic field is not at its
    # minimum at the goal (it has a force pushing away); the modified field is (eq. 9).
    goal, obstacles = [0.0, 0.0], [[0.5, 0.0]]
    classic, modified = APFParams(variant='apf'), APFParams(variant='modified_apf')
    assert apf.total_potential(goal, goal, obstacles, classic) > 0.0
    assert np.linalg.norm(apf.total_force(goal, goal, obstacles, classic)[0]) > 1.0
    assert apf.total_potential(goal, goal, obstacles, modified) == 0.0
    assert np.all(apf.total_force(goal, goal, obstacles, modified)[0] == 0.0)


@pytest.mark.parametrize('distance', [0.0, 1e-300, 1e-12, 1e-4, 1e-3, 0.01])
def test_forces_stay_finite_and_large_near_an_obstacle(distance):
    """As d -> 0 the forces stay finite, large and bounded by the 1 mm cap."""
    q, goal, obstacle = np.array([0.0, 0.0]), [2.0, 2.0], [[distance, 0.0]]
    for force in (apf.repulsive_force(q, obstacle, 1.0, 1.5),
                  apf.modified_repulsive_force(q, goal, obstacle, 1.0, 1.5, 2.0)):
        assert np.all(np.isfinite(force))
        assert np.linalg.norm(force) > 1e3
        assert np.linalg.norm(force) <= 1e10        # the 1 mm cap
    assert math.isfinite(apf.repulsive_potential(q, obstacle, 1.0, 1.5))
    if distance > 0.0:
        assert apf.repulsive_force(q, obstacle, 1.0, 1.5)[0] < 0.0    # away: -x


@settings(max_examples=100, deadline=None)
@given(q=point, goal=point, obstacles=obstacle_sets, n=st.floats(0.5, 4.0))
def test_forces_finite_everywhere(q, goal, obstacles, n):
    """Forces and potentials are finite even with a point on the robot."""
    obstacles = obstacles + [q]                      # including a point on the robot
    params = APFParams(n=n)
    for variant in apf.VARIANTS:
        params = APFParams(n=n, variant=variant)
        force, f_att, f_rep = apf.total_force(q, goal, obstacles, params)
        assert np.all(np.isfinite(force)) and force.shape == (2,)
        assert math.isfinite(apf.total_potential(q, goal, obstacles, params))


def test_params_are_validated():
    """Invalid parameters are refused naming the field."""
    with pytest.raises(ValueError, match='d0'):
        APFParams(d0=0.0)
    with pytest.raises(ValueError, match='min_speed'):
        APFParams(min_speed=2.0)
    with pytest.raises(ValueError, match='variant'):
        APFParams(variant='fuzzy')
    with pytest.raises(ValueError, match='zeta'):
        APFParams(zeta=math.nan)


def test_planner_heads_to_goal_in_free_space():
    """Free space: heading to the goal, full speed, capped attraction."""
    planner = APFPlanner()
    setpoint = planner.plan((0.0, 0.0, 1.0), (6.0, 14.0, 0.3), np.zeros((0, 2)))
    assert setpoint.heading == pytest.approx(math.atan2(14.0, 6.0))
    assert setpoint.speed == pytest.approx(1.0)
    norm = np.linalg.norm(setpoint.attractive)
    assert norm == pytest.approx(2.0)                 # conic: zeta * d_att
    np.testing.assert_array_equal(setpoint.repulsive, [0.0, 0.0])
    np.testing.assert_array_equal(setpoint.force, setpoint.attractive)


def test_planner_turns_away_from_a_sensed_obstacle_and_slows():
    """An obstacle ahead-left bends the heading right and scales the speed by d / 0.6 m."""
    planner = APFPlanner(APFParams(variant='apf'))
    # Goal straight ahead (+x), obstacle point ahead-left: heading bends to the right.
    setpoint = planner.plan((0.0, 0.0, 0.0), (10.0, 0.0, 0.3), [[0.4, 0.2]])
    assert setpoint.heading < 0.0
    d = math.hypot(0.4, 0.2)
    assert setpoint.speed == pytest.approx(d / APFParams().obstacle_slow_radius)
    expected = apf.total_force([0, 0], [10, 0], [[0.4, 0.2]], planner.params)[0]
    np.testing.assert_allclose(setpoint.force, expected)
    assert setpoint.heading == pytest.approx(math.atan2(expected[1], expected[0]))


def test_planner_ignores_non_finite_points():
    """Non-finite obstacle rows do not change the setpoint."""
    planner = APFPlanner()
    clean = planner.plan((0.0, 0.0, 0.0), (5.0, 0.0, 0.3), [[1.0, 0.5]])
    dirty = planner.plan((0.0, 0.0, 0.0), (5.0, 0.0, 0.3),
                         [[1.0, 0.5], [math.inf, 0.0], [math.nan, 1.0]])
    assert clean.heading == dirty.heading and clean.speed == dirty.speed


def test_planner_speed_profile_near_goal():
    """Speed: 0 inside the tolerance, linear ramp, min_speed floor, max far away."""
    planner = APFPlanner()
    goal = (0.0, 0.0, 0.3)
    assert planner.plan((0.2, 0.0, 0.0), goal, []).speed == 0.0
    assert planner.plan((0.3, 0.0, 0.0), goal, []).speed == 0.0
    assert planner.plan((0.8, 0.0, 0.0), goal, []).speed == pytest.approx(0.5)
    assert planner.plan((0.35, 0.0, 0.0), goal, []).speed == pytest.approx(0.1)   # floor
    assert planner.plan((5.0, 0.0, 0.0), goal, []).speed == pytest.approx(1.0)


def test_planner_speed_falls_within_the_obstacle_slow_radius():
    """Far from the goal: full speed beyond ``obstacle_slow_radius`` (0.6 m) of the nearest
    point, ``max_speed d_min / 0.6`` within it, and never below ``min_speed``."""
    planner = APFPlanner()
    goal = (10.0, 0.0, 0.3)
    assert planner.speed((0.0, 0.0, 0.0), goal, [[0.0, 0.7]]) == pytest.approx(1.0)
    assert planner.speed((0.0, 0.0, 0.0), goal, [[0.0, 0.3], [0.0, -0.9]]) == \
        pytest.approx(0.5)
    assert planner.speed((0.0, 0.0, 0.0), goal, [[0.05, 0.0]]) == pytest.approx(0.1)
    wider = APFPlanner(APFParams(obstacle_slow_radius=1.2))
    assert wider.speed((0.0, 0.0, 0.0), goal, [[0.0, 0.3]]) == pytest.approx(0.25)
    with pytest.raises(ValueError, match='obstacle_slow_radius'):
        APFParams(obstacle_slow_radius=0.0)


def test_planner_keeps_yaw_when_force_vanishes():
    """At the goal the force vanishes and the heading is the current yaw."""
    setpoint = APFPlanner().plan((1.0, 2.0, 0.7), (1.0, 2.0, 0.3), [])
    assert setpoint.heading == pytest.approx(0.7) and setpoint.speed == 0.0


@pytest.mark.parametrize('variant', apf.VARIANTS)
def test_point_robot_reaches_goal_without_overshoot(variant):
    """A point robot following the setpoints enters the tolerance and stops."""
    planner = APFPlanner(APFParams(variant=variant))
    goal = (3.0, 4.0, 0.3)
    q, dt = np.zeros(2), 0.05
    distances = []
    for _ in range(400):
        setpoint = planner.plan((q[0], q[1], 0.0), goal, [])
        if setpoint.speed == 0.0:
            break
        q = q + setpoint.speed * dt * np.array([math.cos(setpoint.heading),
                                                math.sin(setpoint.heading)])
        distances.append(math.dist(q, goal[:2]))
    assert setpoint.speed == 0.0
    assert math.dist(q, goal[:2]) <= 0.3
    assert math.dist(q, goal[:2]) > 0.3 - 0.1 * dt - 1e-12     # stopped on entering
    assert all(b < a for a, b in zip(distances, distances[1:]))


def test_passage_rule_keeps_only_the_sideways_push_of_points_beside_the_run():
    """A point beside the straight run pushes sideways only; one in the run pushes back too."""
    q, goal = (0.0, 0.0), (10.0, 0.0)
    beside = [[0.5, 0.5]]                       # 0.5 m left of the run: outside a 0.3 m strip
    full = apf.repulsive_force(q, beside, 1.0, 1.0)
    assert full[0] < 0.0 and full[1] < 0.0      # the paper's force: back and right
    side = apf.repulsive_force(q, beside, 1.0, 1.0, passage=((1.0, 0.0), 0.3))
    assert side[0] == pytest.approx(0.0, abs=1e-12) and side[1] == pytest.approx(full[1])
    ahead = [[0.5, 0.1]]                        # inside the strip: a straight run would hit it
    np.testing.assert_allclose(apf.repulsive_force(q, ahead, 1.0, 1.0, passage=((1, 0), 0.3)),
                               apf.repulsive_force(q, ahead, 1.0, 1.0))
    # The planner applies it toward its goal; the modified field keeps F_rep2 (to the goal).
    params = APFParams()
    plain = APFPlanner(params).plan((0.0, 0.0, 0.0), (goal[0], goal[1], 0.3), beside)
    passage = APFPlanner(params).plan((0.0, 0.0, 0.0), (goal[0], goal[1], 0.3), beside, 0.3)
    assert passage.repulsive[0] > plain.repulsive[0]
    assert passage.repulsive[1] == pytest.approx(plain.repulsive[1])
