"""Closed loop in-process: fuzzy_apf reaches the paper's worlds and the three traps, no collision.

Also pins what the baselines do on the traps (the reason the escape behaviour exists): both APF
baselines stop in front of the collinear obstacle, classic APF stops short of the goal in GNRON,
both APF baselines stay in the U.
"""

from dataclasses import replace
import math

import pytest

from fuzzy_apf_nav.evaluation.navigation_bench import wheel_gains
from fuzzy_apf_nav.method.apf import APFParams
from fuzzy_apf_nav.harness.closed_loop import run_world
from fuzzy_apf_nav.additions.escape import EscapeParams
from fuzzy_apf_nav.pipeline.planner_step import PlannerConfig
from fuzzy_apf_nav.additions.sensed_map import MapParams
from fuzzy_apf_nav.evaluation.suites import discs_world
from sim_world.world import load_world

WORLDS = ('paper_static', 'paper_dynamic', 'trap_collinear', 'trap_gnron', 'trap_u')


@pytest.mark.parametrize('name', WORLDS)
def test_fuzzy_apf_reaches_without_collision(name):
    world = load_world(name)
    record = run_world(world, controller='fuzzy_apf')
    m = record.metrics
    assert m['outcome'] == 'reached', m
    assert m['collisions'] == 0 and m['min_clearance_m'] > 0.0
    x, y = record.poses[-1][1:3]
    assert (x - world.goal.x) ** 2 + (y - world.goal.y) ** 2 <= world.goal.tolerance ** 2


@pytest.mark.parametrize('name,controller', [('trap_collinear', 'apf'),
                                             ('trap_collinear', 'modified_apf'),
                                             ('trap_gnron', 'apf'), ('trap_u', 'apf'),
                                             ('trap_u', 'modified_apf')])
def test_baselines_are_trapped(name, controller):
    m = run_world(load_world(name), controller=controller).metrics
    assert m['outcome'] == 'timeout', m


def test_escape_engages_in_the_u_and_ends():
    record = run_world(load_world('trap_u'), controller='fuzzy_apf')
    entries = sum(1 for a, b in zip(record.modes, record.modes[1:]) if (a, b) == ('apf', 'escape'))
    assert 1 <= entries <= 2                # engaged, and no chattering between the modes
    assert record.modes[-1] == 'apf'


def test_unknown_controller_is_refused():
    with pytest.raises(KeyError):
        run_world(load_world('trap_gnron'), controller='dwa', max_ticks=1)


#: The settings the trajectories of the tests below were recorded with: the speed floor and
#: the approach alarm off, the speed law slowing from d0 (1 m) of the nearest point, every
#: map point kept ``ttl`` (no brief life for unconfirmed ones), and the escape pricing unseen
#: cells as seen ones (``unknown_cost`` 1). Today's defaults take these worlds other ways.
NO_FLOOR = {'floor_gap': 0.0, 'approach_speed': 0.0}
RECORDED_SPEED_LAW = APFParams(obstacle_slow_radius=1.0)
RECORDED_PLANNER = PlannerConfig(map=MapParams(confirm_hits=0),
                                 escape=EscapeParams(unknown_cost=1.0))
#: The fuzzy controller at today's defaults (the speed floor on).
TODAYS_AVOIDANCE = {}


def discs_metrics(seed, planner_config=RECORDED_PLANNER, avoidance_options=NO_FLOOR,
                  apf_params=RECORDED_SPEED_LAW):
    """Return the metrics of fuzzy_apf on ``discs_<seed>`` with the graph's PID gains.

    The tests that use it pin a mechanism on a recorded trajectory, so the speed floor, the
    speed law and the map are by default those it was recorded with.
    """
    return run_world(discs_world(seed), apf_params=apf_params, controller='fuzzy_apf',
                     wheel_gains=wheel_gains(), planner_config=planner_config,
                     avoidance_options=avoidance_options).metrics


@pytest.mark.parametrize('seed', [16, 45])
def test_fuzzy_apf_does_not_hit_the_posts_it_hit_before_the_speed_bound(seed):
    """Two ``discs`` worlds where fuzzy_apf drove into a post (docs/experiments.md),
    with the speed law of the recording and with today's."""
    for speed_law in (RECORDED_SPEED_LAW, APFParams()):
        metrics = discs_metrics(seed, avoidance_options=TODAYS_AVOIDANCE, apf_params=speed_law)
        assert metrics['collisions'] == 0 and metrics['min_clearance_m'] > 0.0


def test_fuzzy_apf_with_the_speed_floor_gets_through_a_field_it_crawled_in():
    """``discs_160``: without the speed floor the fuzzy rules slowed the robot beside each post
    and it wandered 12.8 m to the time limit (34 s); with it, the robot reaches the goal in
    about half that time, touching nothing (both with the speed law of the recording)."""
    before = discs_metrics(160)
    assert before['outcome'] == 'timeout'
    after = discs_metrics(160, avoidance_options=TODAYS_AVOIDANCE)
    assert after['outcome'] == 'reached' and after['collisions'] == 0
    assert after['sim_time_s'] < 0.6 * before['sim_time_s']


def test_fuzzy_apf_standing_still_in_the_escape_heads_for_the_path():
    """``discs_44``: the forces balanced to a heading straight at a post 0.26 m ahead and the
    robot stood there from 9 s to the end; heading for the carrot when stuck, it gets through."""
    stays = replace(RECORDED_PLANNER, escape=replace(RECORDED_PLANNER.escape, unstick_time=0.0))
    before = discs_metrics(44, planner_config=stays)
    assert before['outcome'] == 'timeout' and before['stalled']
    after = discs_metrics(44)
    assert after['outcome'] == 'reached' and after['collisions'] == 0


def test_fuzzy_apf_held_by_the_speed_bound_turns_toward_the_setpoint():
    """``discs_16``: between two posts the fuzzy rules steer straight on, the speed bound
    stops the robot, and with the fuzzy turn's full share nothing turned it: it stood still
    after 3.3 m of path to the end (where it was recorded; the last bits of the libraries'
    floating point differ between CPUs, and on others the run wanders to the time limit
    instead). With the tracker's turn it gets through."""
    after = discs_metrics(16)
    assert after['outcome'] == 'reached' and after['collisions'] == 0
    every_turn_keeps_it = dict(NO_FLOOR, straight_on_turn=0.0)
    before = discs_metrics(16, avoidance_options=every_turn_keeps_it)
    assert before['outcome'] == 'timeout'


def test_fuzzy_apf_planning_its_escape_on_the_true_obstacles_crosses_a_field_it_wandered_in():
    """``escape_source: map`` (comparison only): discs_18 reached, no contact, a short path.

    With the sensed map the robot wandered 10 m there without reaching (the bench's discs
    suite, at the defaults); with the same loop planning its escape through the true outlines
    it reaches in 24 s over 8.1 m (the straight line is 7.07 m). docs/experiments.md has the
    sweep this stands for.
    """
    world = discs_world(18)
    record = run_world(world, wheel_gains=wheel_gains(),
                       planner_config=PlannerConfig(escape_source='map'))
    metrics = record.metrics
    assert metrics['outcome'] == 'reached' and metrics['collisions'] == 0
    straight = math.hypot(world.goal.x - world.start.x, world.goal.y - world.start.y)
    assert metrics['path_length_m'] < 1.4 * straight


def fence_world(gap, post_radius=0.15, second=None):
    """Return a world whose only ways to the goal are gaps in a fence of posts.

    The fence runs across the straight line at x = 3 m, posts ``post_radius`` apart by 0.3 m
    (closed for the 0.4 m robot) except a ``gap`` metres wide around y = 0 and, with
    ``second`` = (centre y > 0, width), a second gap above it, from wall to wall.
    """
    from sim_world.world import bounds_walls, Circle, Goal, Pose2D, World
    bounds = {'x_min': -1.0, 'x_max': 7.0, 'y_min': -4.0, 'y_max': 4.0, 'walls': True}
    step, rows = 2.0 * post_radius + 0.3, []

    def row(y, sign, until=math.inf):
        """Posts from ``y`` outward while they stay below ``until`` (the last ones overlap
        the walls)."""
        while y - post_radius < bounds['y_max'] and y + post_radius <= until:
            rows.append(sign * y)
            y += step

    row(0.5 * gap + post_radius, -1.0)
    if second is None:
        row(0.5 * gap + post_radius, 1.0)
    else:
        low, high = second[0] - 0.5 * second[1], second[0] + 0.5 * second[1]
        row(0.5 * gap + post_radius, 1.0, until=low)
        rows.append(low - post_radius)
        row(high + post_radius, 1.0)
    posts = [Circle((3.0, y), post_radius) for y in rows]
    return World(name=f'fence_{gap}', description='a fence of posts with one gap',
                 start=Pose2D(0.0, 0.0, 0.0), goal=Goal(6.0, 0.0, 0.3), time_limit=60.0,
                 obstacles=tuple(posts) + tuple(bounds_walls(bounds)), bounds=bounds)


def test_a_wider_robot_s_path_keeps_out_of_a_gap_it_cannot_pass():
    """A 0.6 m robot, a 0.55 m gap on the straight line and a 1.2 m one 3 m aside: the escape's
    distances move with the radius (EscapeParams.for_radius), so the path goes to the wide gap
    at once: reached in 12.8 s, never within 1.1 m of the narrow gap. With the distances of the
    0.4 m robot the path led into the narrow one first (0.69 m from its centre, 21.2 s)."""
    from fuzzy_apf_nav.robot.body import RobotParams
    assert EscapeParams().for_radius(0.2) == EscapeParams()
    assert EscapeParams().for_radius(0.3).squeeze == pytest.approx(0.32)
    world = fence_world(0.55, second=(3.0, 1.2))
    record = run_world(world, robot=RobotParams(radius=0.3))
    assert record.metrics['outcome'] == 'reached' and record.metrics['collisions'] == 0
    assert record.metrics['time_to_goal_s'] < 16.0
    assert min(math.hypot(x - 3.0, y) for _, x, y, _ in record.poses) > 1.0


@pytest.mark.parametrize('gap', [0.7, 0.8])
def test_fuzzy_apf_gets_through_the_one_gap_of_a_fence_of_posts(gap):
    """Gaps of 0.7 m and more (15 cm each side of the 0.4 m robot) are driven through without
    contact; docs/experiments.md ("Narrow gaps") has the narrower ones, which are driven
    through in some runs and not in others."""
    metrics = run_world(fence_world(gap), controller='fuzzy_apf').metrics
    assert metrics['outcome'] == 'reached' and metrics['collisions'] == 0, metrics
    assert metrics['min_clearance_m'] < 0.5 * (gap - 0.4) + 0.05      # through the gap itself


def test_paper_static_on_a_360_degree_scan_reaches_the_goal():
    """The map on the scan's returns and the fuzzy inputs on its cone sectors (sensor_input
    scan, robot/scan.py): paper_static reached without contact, in 18.84 s over 16.20 m with
    the tuned gains (docs/experiments.md, "Reading a laser scan")."""
    from fuzzy_apf_nav.robot.sensors import ScanParams
    world = load_world('paper_static')
    record = run_world(world, wheel_gains=wheel_gains(), scan=ScanParams(enabled=True),
                       sensor_input='scan')
    m = record.metrics
    assert m['outcome'] == 'reached' and m['collisions'] == 0, m
    x, y = record.poses[-1][1:3]
    assert math.hypot(x - world.goal.x, y - world.goal.y) <= world.goal.tolerance
    with pytest.raises(ValueError, match='needs an enabled scan'):
        run_world(world, sensor_input='scan', max_ticks=1)


def test_a_scan_the_steps_do_not_read_leaves_the_run_as_it_was():
    """sensor_input ranges (the default) with a scan simulated: the same run tick for tick."""
    from fuzzy_apf_nav.robot.sensors import ScanParams
    world = load_world('trap_gnron')
    plain = run_world(world)
    scanned = run_world(world, scan=ScanParams(enabled=True))
    assert scanned.poses == plain.poses and scanned.commands == plain.commands
    assert scanned.metrics == plain.metrics
