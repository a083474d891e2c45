"""The dynamic-window baseline: rollout geometry, window limits, free space, close returns."""

import math

import pytest

from fuzzy_apf_nav.pipeline.dwa import DWA, DWAParams, rollouts
from fuzzy_apf_nav.harness.closed_loop import run_dwa_world
from sim_world.world import world_from_dict

FREE = {'front': math.inf, 'left': math.inf, 'right': math.inf}


def test_rollouts_follow_exact_unicycle_arcs():
    centres, yaws = rollouts((1.0, 2.0, 0.0), [1.0, 1.0], [0.0, math.pi / 2], 1.0, 0.1)
    assert centres.shape == (2, 10, 2)
    assert centres[0, -1] == pytest.approx((2.0, 2.0))
    radius = 2.0 / math.pi                 # quarter circle of length 1
    assert centres[1, -1] == pytest.approx((1.0 + radius, 2.0 + radius))
    assert yaws == pytest.approx((0.0, math.pi / 2))


def test_window_respects_acceleration_limits_around_the_last_command():
    dwa = DWA(DWAParams(max_accel=1.0, max_alpha=2.0), control_period=0.1)
    dwa.command = (0.5, 0.0)
    v, w = dwa.window(goal_distance=10.0)
    assert v.min() == pytest.approx(0.4) and v.max() == pytest.approx(0.6)
    assert w.min() == pytest.approx(-0.2) and w.max() == pytest.approx(0.2)
    v, _ = dwa.window(goal_distance=0.02)  # near the goal: sqrt(2 a d) = 0.2 caps the speed
    assert v.max() == pytest.approx(0.2)


def test_goes_straight_and_speeds_up_in_free_space():
    dwa = DWA()
    for k in range(30):
        v, w = dwa((0.0, 0.0, 0.0), FREE, (10.0, 0.0, 0.3), 0.05 * k)
    assert v == pytest.approx(1.0)
    assert abs(w) < 1e-9


@pytest.mark.parametrize('left,right,side', [(math.inf, 2.5, 1.0), (1.0, math.inf, -1.0)])
def test_turns_away_from_a_close_front_return(left, right, side):
    dwa = DWA()
    dwa.command = (0.5, 0.0)                # cruising toward a return 0.35 m from the centre
    ranges = {'front': 0.15, 'left': left, 'right': right}
    commands = [dwa((0.0, 0.0, 0.0), ranges, (10.0, 0.0, 0.3), 0.05 * k) for k in range(10)]
    assert all(v < 0.1 for v, _ in commands)            # stops short of the return
    assert side * commands[0][1] > 0.5                  # and turns toward the freer side
    assert all(side * w > 0.0 for _, w in commands)


def test_no_goal_stops():
    assert DWA()((0.0, 0.0, 0.0), FREE, None) == (0.0, 0.0)


def test_bad_params_are_refused():
    with pytest.raises(ValueError, match='v_samples'):
        DWAParams(v_samples=1)
    with pytest.raises(ValueError, match='horizon'):
        DWAParams(horizon=0.0)


def test_reaches_a_goal_across_an_empty_world_in_a_near_straight_line():
    world = world_from_dict({
        'name': 'empty', 'description': '', 'start': {'x': 0.0, 'y': 0.0, 'yaw': 0.0},
        'goal': {'x': 4.0, 'y': 0.0, 'tolerance': 0.3}, 'time_limit': 20.0, 'obstacles': []})
    record = run_dwa_world(world)
    m = record.metrics
    assert m['outcome'] == 'reached' and m['collisions'] == 0
    assert m['path_length_m'] == pytest.approx(3.7, rel=0.03)
    assert max(abs(p[2]) for p in record.poses) < 0.05
