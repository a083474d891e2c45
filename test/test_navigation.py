"""Property tests (hypothesis) of the navigation steps the nodes and the in-process loop share.

The potentials and forces themselves are tested in ``test_apf.py`` (finite everywhere, away from
the obstacle inside ``d0``, zero beyond, the goal the global minimum of eq. 9) and the rule table
in ``test_fuzzy.py``; here: the compiled fuzzy evaluator equals scikit-fuzzy on any inputs, the
commands and setpoints are finite and within the robot's limits for any inputs, and the sensed
repulsion takes the nearest point per sector, in front of the robot's way only.
"""

import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from fuzzy_apf_nav.method.apf import APFParams
from fuzzy_apf_nav.method.fuzzy import build_control_system, FuzzyParams
from fuzzy_apf_nav.method.fuzzy_compiled import (CompiledFuzzySystem, max_difference,
                                                 reference_batch)
from fuzzy_apf_nav.additions.heading_rules import slide_heading
from fuzzy_apf_nav.additions.sectors import nearest_per_sector
from fuzzy_apf_nav.additions.approach_alarm import ApproachAlarm, ApproachSettings
from fuzzy_apf_nav.additions.speed_bounds import contact_speed, speed_floor, SpeedBoundSettings
from fuzzy_apf_nav.pipeline.avoidance_step import (avoidance_settings, CollisionAvoidanceStep,
                                                   HandOverSettings, TrackerSettings)
from fuzzy_apf_nav.pipeline.planner_step import PlannerStep
from fuzzy_apf_nav.robot.geometry import RobotGeometry

# scikit-fuzzy 0.5.0 calls np.maximum with a positional output array (deprecated in numpy 2).
pytestmark = pytest.mark.filterwarnings('ignore:Passing more than 2 positional arguments')

SYSTEM = build_control_system(FuzzyParams())
COMPILED = CompiledFuzzySystem.from_control_system(SYSTEM)
coordinate = st.floats(-20.0, 20.0, allow_nan=False)
reading = st.one_of(st.floats(0.0, 3.0), st.just(math.inf), st.just(-math.inf),
                    st.floats(3.0, 100.0))
RANGE_SETS = st.fixed_dictionaries({'front': reading, 'left': reading, 'right': reading})
MAX_OMEGA = TrackerSettings().max_omega
STRAIGHT_ON_TURN = HandOverSettings().straight_on_turn


def avoidance(mode='fuzzy', **options):
    """Return a CollisionAvoidanceStep of ``mode`` with node parameters ``options`` set."""
    return CollisionAvoidanceStep(mode=mode, **avoidance_settings(options))


def input_column(index):
    """Values for one fuzzy input: inside its universe, at its ends, or beyond them."""
    low, high = float(COMPILED.low[index]), float(COMPILED.high[index])
    return st.one_of(st.floats(low, high), st.sampled_from([low, high]),
                     st.floats(high, high + 10.0), st.floats(low - 10.0, low))


@settings(max_examples=8, deadline=None)        # each example builds a skfuzzy simulation
@given(st.lists(st.tuples(*[input_column(a) for a in range(len(COMPILED.input_names))]),
                min_size=1, max_size=60))
def test_compiled_fuzzy_equals_scikit_fuzzy_and_is_bounded(rows):
    """Any batch of inputs: compiled == scikit-fuzzy (to 1e-9), outputs finite in [-1, 1]."""
    inputs = {name: np.array([row[a] for row in rows])
              for a, name in enumerate(COMPILED.input_names)}
    got = COMPILED.evaluate_batch(inputs)
    assert max_difference(reference_batch(SYSTEM, inputs), got) < 1e-9
    for values in got.values():
        assert np.all(np.isfinite(values)) and np.all(np.abs(values) <= 1.0)


@settings(max_examples=60, deadline=None)
@given(mode=st.sampled_from(['fuzzy', 'follow']), vx=coordinate, vy=coordinate,
       yaw=st.floats(-10.0, 10.0), ranges=RANGE_SETS)
def test_collision_avoidance_command_is_finite_and_within_limits(mode, vx, vy, yaw, ranges):
    """cmd_vel: finite, |v| <= the setpoint's speed capped at max_speed, omega bounded."""
    geometry = RobotGeometry()
    step = CollisionAvoidanceStep(geometry=geometry, mode=mode)
    v, omega = step((vx, vy), yaw, ranges)
    assert math.isfinite(v) and math.isfinite(omega)
    assert abs(v) <= geometry.max_speed + 1e-12
    if mode == 'follow':
        assert 0.0 <= v <= math.hypot(vx, vy) + 1e-12
    assert abs(omega) <= max(step.tracker.max_omega, 2.0 * geometry.max_speed
                             / geometry.wheel_separation) + 1e-12


@settings(max_examples=60, deadline=None)
@given(position=st.tuples(coordinate, coordinate),
       points=st.lists(st.tuples(coordinate, coordinate), max_size=40),
       radius=st.floats(0.1, 5.0), sectors=st.integers(1, 32),
       ahead=st.one_of(st.none(), st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0))))
def test_nearest_per_sector_keeps_one_nearest_point_per_sector_ahead(
        position, points, radius, sectors, ahead):
    """Kept points: from the input, inside radius, ahead, at most one per sector, the nearest."""
    cloud = np.array(points, dtype=float).reshape(-1, 2)
    kept = nearest_per_sector(position, cloud, radius, sectors, ahead)
    assert len(kept) <= sectors
    offsets = kept - np.asarray(position)
    distances = np.hypot(offsets[:, 0], offsets[:, 1])
    assert np.all(distances < radius)
    if ahead is not None:
        assert np.all(offsets @ np.asarray(ahead) > 0.0)
    candidates = nearest_per_sector(position, cloud, radius, 1, ahead)
    if len(cloud) and len(candidates):
        nearest = np.min(np.hypot(*(candidates - np.asarray(position)).T))
        assert np.min(distances) == nearest          # the overall nearest point always stays
    for point in kept:
        assert any(np.array_equal(point, c) for c in cloud)


@settings(max_examples=40, deadline=None)
@given(x=coordinate, y=coordinate, yaw=st.floats(-4.0, 4.0), ranges=RANGE_SETS,
       goal=st.tuples(coordinate, coordinate), variant=st.sampled_from(['apf', 'modified_apf']))
def test_planner_setpoint_is_finite_bounded_and_zero_at_the_goal(x, y, yaw, ranges, goal,
                                                                 variant):
    """Setpoint: finite, speed <= max_speed; exactly zero inside the goal tolerance."""
    step = PlannerStep(APFParams(variant=variant))
    vx, vy = step((x, y, yaw), ranges, goal + (0.3,), 0.0)
    assert math.isfinite(vx) and math.isfinite(vy)
    assert math.hypot(vx, vy) <= APFParams().max_speed + 1e-9
    assert step((goal[0], goal[1], yaw), ranges, goal + (0.3,), 0.05) == (0.0, 0.0)


def test_setpoint_behind_turns_the_tracker_way_even_near_obstacles():
    """Setpoint behind-left, left side blocked: the turn is the tracker's, not cancelled."""
    step = CollisionAvoidanceStep(mode='fuzzy')
    ranges = {'front': 0.3, 'left': 0.25, 'right': math.inf}
    v, omega = step((math.cos(2.8), math.sin(2.8)), 0.0, ranges)
    assert step.info['collision_possibility'] > 0.9       # the fuzzy rules are in charge
    assert omega == pytest.approx(MAX_OMEGA)              # the tracker: clip(3 * 2.8) = +4
    assert abs(v) < 0.2


def test_setpoint_behind_turns_in_place_instead_of_driving_the_fuzzy_speed():
    """Front free, right side touching, setpoint behind-right (a dynamic-suite collision):
    the fuzzy rules ask for speed while turning left, away from the right side; with the
    tracker's turn to the right that speed drove into the obstacle. Now: turn in place."""
    step = CollisionAvoidanceStep(mode='fuzzy')
    ranges = {'front': 1.0, 'left': 0.25, 'right': 0.06}
    v, omega = step((0.4 * math.cos(-1.65), 0.4 * math.sin(-1.65)), 0.0, ranges)
    fuzzy_speed, _, info = step.controller.command(ranges, -1.65, 0.4)
    assert fuzzy_speed > 0.3 and info['collision_possibility'] > 0.9   # the fuzzy rules alone
    assert v == 0.0 and omega < 0.0                   # in place, toward the setpoint


def test_contact_speed_is_range_over_time_gap_and_closing_factor():
    """Front cone: v <= (r - margin) / gap; side cones (60 deg mount, 30 deg half width):
    the nearest ray is 30 deg off the heading, so the bound is divided by cos 30 deg. NaN (no
    valid reading) is an obstacle at the rim: the bound is 0."""
    geometry = RobotGeometry()
    free = {'front': math.inf, 'left': math.inf, 'right': math.inf}
    assert contact_speed(free, geometry, 0.3) == math.inf
    assert contact_speed(dict(free, right=math.nan), geometry, 0.3) == 0.0
    assert contact_speed(dict(free, front=math.nan), geometry, 0.3, 0.06) == 0.0
    assert contact_speed(dict(free, front=0.36), geometry, 0.3, 0.06) == pytest.approx(1.0)
    assert contact_speed(dict(free, left=0.3), geometry, 0.5) == pytest.approx(
        0.3 / (0.5 * math.cos(math.radians(30.0))))
    assert contact_speed(dict(free, right=-math.inf), geometry, 0.3) == 0.0   # REP 117: touching
    assert contact_speed(dict(free, right=0.04), geometry, 0.3, 0.06) == 0.0
    backward = RobotGeometry(mounts={'front': math.pi, 'left': 2.2, 'right': -2.2})
    assert contact_speed({'front': 0.1, 'left': 0.1, 'right': 0.1}, backward, 0.3) == math.inf


def test_a_post_on_the_goal_side_is_not_driven_into_at_the_fuzzy_speed():
    """Recorded in discs_16: setpoint 88 deg left, a post 45 deg left at 0.07 m in the left
    cone, front free. The rules for "goal left" and "obstacle left" cancel into straight on at
    0.6 m/s, which hit the post; the range bound slows the robot to a crawl instead, and with
    the fuzzy rules steering straight on, the tracker turns it toward the setpoint (with the
    fuzzy turn's full share it did not turn, and stood between two posts for good)."""
    ranges = {'front': 1.31, 'left': 0.07, 'right': 0.65}
    desired = (0.27 * math.cos(math.radians(88.0)), 0.27 * math.sin(math.radians(88.0)))
    unbounded = avoidance(time_gap=0.0)
    v_old, omega_old = unbounded(desired, 0.0, ranges)
    assert v_old > 0.5 and abs(omega_old) < 0.1
    v, omega = CollisionAvoidanceStep(mode='fuzzy')(desired, 0.0, ranges)
    assert v == pytest.approx((0.07 - 0.06) / (0.3 * math.cos(math.radians(30.0))))
    assert omega > 0.75 * MAX_OMEGA                      # toward the setpoint
    with pytest.raises(ValueError, match='time_gap'):
        avoidance(time_gap=-1.0)
    with pytest.raises(ValueError, match='contact_margin'):
        avoidance(contact_margin=math.nan)


def test_a_return_in_the_possible_band_slows_the_robot_no_lower_than_the_floor():
    """Setpoint 60 degrees left at 0.8 m/s (tracker speed 0.4), a post 0.4 m off in the right
    cone, front free: the fuzzy rules turn left and slow to 0.15 m/s; the floor keeps
    ``min(0.4, (0.4 - 0.06) / (1 s cos 30 deg))``. Closer than ``possible_full`` (0.25 m) the
    fuzzy rules alone set the speed, and the floor never exceeds the tracker's speed. A NaN
    reading (an obstacle at the rim) leaves no floor."""
    heading = math.radians(60.0)

    def setpoint(speed):
        return speed * math.cos(heading), speed * math.sin(heading)

    beside = {'front': math.inf, 'left': math.inf, 'right': 0.4}
    v_rules, _ = avoidance(floor_gap=0.0)(setpoint(0.8), 0.0, beside)
    floor = (0.4 - 0.06) / (1.0 * math.cos(math.radians(30.0)))
    assert v_rules < floor - 0.2                        # the rules alone crawl past the post
    v, _ = CollisionAvoidanceStep(mode='fuzzy')(setpoint(0.8), 0.0, beside)
    assert v == pytest.approx(floor)
    near = dict(beside, right=0.2)
    assert CollisionAvoidanceStep(mode='fuzzy')(setpoint(0.8), 0.0, near) == \
        avoidance(floor_gap=0.0)(setpoint(0.8), 0.0, near)
    tracker = 0.2 * math.cos(heading)
    assert CollisionAvoidanceStep(mode='fuzzy')(setpoint(0.2), 0.0, beside)[0] == \
        pytest.approx(tracker)
    bound, geometry = SpeedBoundSettings(), RobotGeometry()
    assert speed_floor(bound, 0.4, beside, geometry, 0.25) == pytest.approx(floor)
    blind = dict(beside, left=math.nan)
    assert speed_floor(bound, 0.4, blind, geometry, 0.25) == -math.inf
    assert CollisionAvoidanceStep(mode='fuzzy')(setpoint(0.8), 0.0, blind)[0] <= 0.0   # bound 0
    with pytest.raises(ValueError, match='floor_gap'):
        avoidance(floor_gap=-0.5)


def test_approach_alarm_rises_for_a_reading_falling_faster_than_the_command_explains():
    """Commanded to stand, a left reading falling 0.5 m/s from 1.2 m: the alarm rises once the
    window (0.3 s) holds a fall of 0.15 m > 0.05 m, holds for 1 s after the last such fall,
    then ends. The same fall while commanded to drive at 0.5 m/s is explained: no alarm. A
    time that goes back starts afresh."""
    settings = ApproachSettings(approach_margin=0.05, approach_hold=1.0)

    def run(alarm, commanded, ticks, t0=0.0, fall=0.5):
        raised = []
        for k in range(ticks):
            t = t0 + 0.05 * k
            alarm.commanded = commanded
            ranges = {'left': 1.2 - fall * 0.05 * k, 'right': math.inf}
            raised.append(alarm.update(t, 0.0, ranges, settings))
        return raised

    standing = ApproachAlarm(0.2)
    raised = run(standing, 0.0, 10)
    assert raised.index(True) == 6 and all(raised[6:])     # t = 0.3 s: 0.15 m fallen
    still = {'left': 1.2 - 0.5 * 0.45, 'right': math.inf}    # the mover stopped
    assert standing.update(0.45 + 1.0, 0.0, still, settings)
    assert not standing.update(0.45 + 1.05, 0.0, still, settings)
    assert not any(run(ApproachAlarm(0.2), 0.5, 10))       # driving toward it: explained
    assert not any(run(standing, 0.0, 3, t0=0.0))          # time back at 0: a new record


def test_approach_alarm_keeps_the_speed_up_while_the_front_is_clear():
    """After the alarm (the left reading falling to 0.5 m) a setpoint 34 degrees left, which
    the fuzzy rules slow to 0.21 m/s with a post 0.2 m off in the right cone, is driven at
    ``min(approach_speed, cap)``; not with the front within 0.5 m,
    not without the tick's time, not with ``approach_speed`` 0, not in mode ``follow``."""
    setpoint = (0.8 * math.cos(0.6), 0.8 * math.sin(0.6))

    def last_speed(front, **options):
        step = avoidance(**options)
        for k in range(8):          # the left reading falls 0.6 m/s: something comes closer
            ranges = {'front': front, 'left': 0.71 - 0.03 * k, 'right': 0.2}
            v, _ = step(setpoint, 0.0, ranges, 0.05 * k)
        return v, ranges

    v, ranges = last_speed(math.inf, mode='fuzzy')
    quiet, _ = last_speed(math.inf, mode='fuzzy', approach_speed=0.0)
    nan_front, _ = last_speed(math.nan, mode='fuzzy')
    cap = (0.2 - 0.06) / (0.3 * math.cos(math.radians(30.0)))     # the right cone's bound
    assert quiet < 0.3 and v == pytest.approx(min(0.6, cap))
    assert nan_front <= 0.0                        # NaN: an obstacle at the rim, no speed
    assert last_speed(0.45, mode='fuzzy')[0] < 0.3
    step = CollisionAvoidanceStep(mode='fuzzy')
    assert step(setpoint, 0.0, ranges) == avoidance(approach_speed=0.0)(setpoint, 0.0, ranges)
    assert last_speed(math.inf, mode='follow')[0] == pytest.approx(
        CollisionAvoidanceStep(mode='follow')(setpoint, 0.0, ranges)[0])


def test_held_by_the_bound_a_fuzzy_turn_away_keeps_its_share():
    """Recorded in clutter_180 (a wall beside the left sensor): the fuzzy rules turn right,
    away from it, hard; held by the bound, the robot turns their way, not the tracker's (left,
    toward the setpoint and the wall)."""
    step = CollisionAvoidanceStep(mode='fuzzy')
    ranges = {'front': 0.14, 'left': 0.03, 'right': 1.48}
    error = math.radians(36.0)
    _, fuzzy_turn, _ = step.controller.command(ranges, error, 0.32)
    assert fuzzy_turn < -STRAIGHT_ON_TURN
    v, omega = step((0.32 * math.cos(error), 0.32 * math.sin(error)), 0.0, ranges)
    assert v == 0.0 and omega < -0.5


def test_stopped_by_the_fuzzy_rules_the_robot_turns_toward_the_setpoint():
    """Setpoint just inside 90 degrees to the right, left side near (a traced clutter deadlock).

    The fuzzy rules stop the robot and turn it left, away from the left side, past 90 degrees,
    where the tracker turned it back right: it stood there for the rest of the run. Stopped,
    the turn is now the tracker's (toward the setpoint); driving, the fuzzy turn keeps its share.
    The blend is checked without the speed floor (tested on its own above).
    """
    step = avoidance(floor_gap=0.0)
    ranges = {'front': 0.35, 'left': 0.5, 'right': 0.36}
    error = -1.55
    fuzzy_speed, fuzzy_turn, info = step.controller.command(ranges, error, 0.5)
    assert fuzzy_speed < 0.05 and fuzzy_turn > 0.3 and info['collision_possibility'] > 0.7
    v, omega = step((0.5 * math.cos(error), 0.5 * math.sin(error)), 0.0, ranges)
    assert omega < -0.5 * MAX_OMEGA                      # toward the setpoint, not away
    assert v == pytest.approx(fuzzy_speed * info['collision_possibility']
                              + (1 - info['collision_possibility']) * 0.5 * math.cos(error))
    with pytest.raises(ValueError, match='turn_speed'):
        avoidance(turn_speed=0.0)
    with pytest.raises(ValueError, match='not a collision-avoidance setting: turn_sped'):
        avoidance(turn_sped=0.3)


def test_escape_detours_round_a_sensed_wall_and_returns_when_the_line_is_free():
    """A sensed wall across the straight line starts the detour at once; a free line ends it."""
    from fuzzy_apf_nav.additions.escape import Escape, EscapeParams
    wall = np.array([[2.0, y] for y in np.arange(-1.0, 1.01, 0.1)])
    escape = Escape(EscapeParams())
    target = escape.target((0.0, 0.0), (5.0, 0.0), wall, 0.0)
    assert escape.state == 'escape' and escape.entry_reason == 'detour'
    assert abs(target[1]) > 0.3                          # the carrot leads round the wall's end
    assert escape.target((0.0, 0.0), (5.0, 0.0), wall[:0], 0.5) == (5.0, 0.0)
    assert escape.state == 'apf'                         # line free again: back to the field
    off = Escape(EscapeParams(detour=False))
    assert off.target((0.0, 0.0), (5.0, 0.0), wall, 0.0) == (5.0, 0.0)
    assert off.state == 'apf'                            # without detour: only a stall enters


def test_escape_plans_toward_a_far_goal_on_a_bounded_grid():
    """A goal 10,000 km away: the detour plans toward a point 50 m along the line (no huge
    grid; the planner fuzz test once found a goal that far asking for tens of GB)."""
    from fuzzy_apf_nav.additions.escape import Escape, EscapeParams
    wall = np.array([[2.0, y] for y in np.arange(-1.0, 1.01, 0.1)])
    escape = Escape(EscapeParams())
    target = escape.target((0.0, 0.0), (1e7, 0.0), wall, 0.0)
    assert escape.state == 'escape' and abs(target[1]) > 0.3
    assert max(abs(v[0]) for v in escape.path) <= 50.0 + 1.0


def test_escape_keeps_its_path_past_a_far_block_and_repairs_a_near_one():
    """The path is searched again only when its next ``commit_reach`` metres are blocked; a
    block beyond that (a far return, placed by a guess across its cone) leaves it as it is."""
    from fuzzy_apf_nav.additions.escape import Escape, EscapeParams
    wall = np.array([[2.0, y] for y in np.arange(-1.0, 1.01, 0.1)])
    escape = Escape(EscapeParams())
    escape.target((0.0, 0.0), (6.0, 0.0), wall, 0.0)
    path = escape.path
    vertices = np.array(path)
    beyond = vertices[np.hypot(*vertices.T) > 3.0][0]     # a vertex far along the path
    far = np.vstack([wall, beyond[None, :]])
    escape.target((0.0, 0.0), (6.0, 0.0), far, 0.5)
    assert escape.path is path                            # kept: the block is far along
    first = np.array(path[1]) * 0.5                       # half way to the first vertex
    near = np.vstack([wall, first[None, :]])
    escape.target((0.0, 0.0), (6.0, 0.0), near, 1.0)
    assert escape.path is not path                        # searched again round the block
    grid_free = [math.hypot(v[0] - first[0], v[1] - first[1]) for v in escape.path]
    assert min(grid_free) > EscapeParams().squeeze


def test_escape_reports_stuck_after_standing_still_and_not_while_moving():
    """In the escape, ``unstick_time`` seconds within ``unstick_radius`` of one point set
    ``stuck``; moving farther clears it, and ``unstick_time`` 0 never sets it."""
    from fuzzy_apf_nav.additions.escape import Escape, EscapeParams
    wall = np.array([[2.0, y] for y in np.arange(-1.0, 1.01, 0.1)])
    escape = Escape(EscapeParams(unstick_time=1.5, unstick_radius=0.05))
    for k in range(30):                                  # 1.45 s, creeping 1 mm a tick
        escape.target((0.001 * k, 0.0), (5.0, 0.0), wall, 0.05 * k)
        assert escape.state == 'escape' and not escape.stuck
    escape.target((0.03, 0.0), (5.0, 0.0), wall, 1.5)
    assert escape.stuck                                  # 1.5 s within 5 cm
    escape.target((0.1, 0.0), (5.0, 0.0), wall, 1.55)
    assert not escape.stuck                              # moved: a new anchor
    never = Escape(EscapeParams(unstick_time=0.0))
    for k in range(100):
        never.target((0.0, 0.0), (5.0, 0.0), wall, 0.05 * k)
    assert never.state == 'escape' and not never.stuck


def test_a_stuck_planner_heads_for_the_carrot_instead_of_the_force():
    """A robot that stands still with a post close in front: once the escape reports it
    stuck, the setpoint points at the carrot instead of along the APF force."""
    step = PlannerStep()
    ranges = {'front': 0.25, 'left': 0.5, 'right': 0.4}
    headings = []
    for k in range(200):
        vx, vy = step((0.0, 0.0, 0.0), ranges, (5.0, 5.0, 0.3), 0.05 * k)
        headings.append(math.atan2(vy, vx))
        if step.escape.stuck:
            break
    assert step.escape.stuck and step.escape.state == 'escape'
    carrot = math.atan2(step.target[1], step.target[0])
    assert headings[-1] == pytest.approx(carrot)
    assert abs(math.remainder(headings[-2] - carrot, 2 * math.pi)) > 0.05


def test_the_carrot_is_lookahead_along_the_path_between_vertices():
    """Pure pursuit: the carrot sits exactly ``lookahead`` along the polyline, not at the next
    vertex beyond it (which, past a corner, would pull the robot across the corner)."""
    from fuzzy_apf_nav.additions.escape import carrot_on
    corner = [(0.0, 0.0), (0.6, 0.0), (0.6, 3.0)]        # a right-angle bend 0.6 m ahead
    assert carrot_on(corner, 1.0) == pytest.approx((0.6, 0.4))
    assert carrot_on(corner, 0.3) == pytest.approx((0.3, 0.0))
    assert carrot_on(corner, 0.6) == pytest.approx((0.6, 0.0))
    assert carrot_on(corner, 10.0) == (0.6, 3.0)          # shorter than lookahead: its end
    repeated = [(0.0, 0.0), (0.0, 0.0), (0.0, 2.0)]      # a zero-length first step is skipped
    assert carrot_on(repeated, 0.5) == pytest.approx((0.0, 0.5))


@pytest.mark.parametrize('values, key', [({'squeeze': 0.7}, 'squeeze'),
                                         ({'route_bias': 1.0}, 'route_bias'),
                                         ({'proximity_weight': -1.0}, 'proximity_weight'),
                                         ({'commit_reach': 0.0}, 'commit_reach'),
                                         ({'unstick_time': -1.0}, 'unstick_time'),
                                         ({'unstick_radius': 0.0}, 'unstick_radius')])
def test_escape_params_refuse_values_naming_the_key(values, key):
    from fuzzy_apf_nav.additions.escape import EscapeParams
    with pytest.raises(ValueError, match=key):
        EscapeParams(**values)


def test_slide_drops_only_the_force_against_the_way():
    """A force pointing back-left of the way (+x) slides to straight left; one with a forward
    part, or exactly opposed, keeps its heading."""
    assert slide_heading((-1.0, 1.0), (2.0, 0.0), 2.356) == pytest.approx(math.pi / 2)
    assert slide_heading((-1.0, -0.2), (2.0, 0.0), 0.0) == pytest.approx(-math.pi / 2)
    assert slide_heading((1.0, 1.0), (2.0, 0.0), 0.785) == 0.785       # not against: as is
    assert slide_heading((-1.0, 0.0), (2.0, 0.0), 3.14) == 3.14        # exactly opposed
    assert slide_heading((-1.0, 1.0), (0.0, 0.0), 2.356) == 2.356      # no way to go


def test_true_surface_points_lie_on_every_surface_and_nowhere_else():
    """escape_source map: points within spacing/2 of each surface, and none missing a surface."""
    from sim_world import geometry
    from sim_world.world import Circle, Polygon, Segment
    from sim_world.obstacle_truth import true_surface_points

    shapes = [Circle(center=(1.0, 2.0), radius=0.15),
              Polygon(points=((3.0, 0.0), (4.0, 0.0), (4.0, 0.5), (3.0, 0.5))),
              Segment(start=(-2.0, -1.0), end=(2.0, -1.0))]
    spacing = 0.05
    points = true_surface_points(shapes, spacing)
    distance = np.min([np.abs(geometry.signed_distances(points, s)) for s in shapes], axis=0)
    assert np.all(distance <= 0.5 * spacing + 1e-12)
    angles = np.linspace(0.0, 2.0 * math.pi, 72, endpoint=False)
    rim = np.column_stack([1.0 + 0.15 * np.cos(angles), 2.0 + 0.15 * np.sin(angles)])
    samples = np.concatenate([rim, [[3.5, 0.0], [4.0, 0.25], [3.0, 0.4], [0.0, -1.0]]])
    gaps = np.min(np.hypot(*(samples[:, None, :] - points[None, :, :]).transpose(2, 0, 1)),
                  axis=1)
    assert np.all(gaps <= spacing)
    assert true_surface_points([], spacing).shape == (0, 2)


def test_escape_source_is_checked_and_map_needs_the_world():
    """A wrong escape_source is refused by name; 'map' without the world too."""
    from fuzzy_apf_nav.pipeline.planner_step import PlannerConfig

    with pytest.raises(ValueError, match='escape_source'):
        PlannerConfig(escape_source='oracle')
    with pytest.raises(ValueError, match="escape_source 'map' needs the world"):
        PlannerStep(config=PlannerConfig(escape_source='map'))


def test_escape_source_map_plans_through_the_true_obstacles_at_the_tick_time():
    """The escape's points are the sensed map by default, the true surfaces with 'map'."""
    from sim_world import geometry
    from sim_world.obstacle_truth import TrueObstacles
    from sim_world.world import obstacles_at
    from fuzzy_apf_nav.evaluation import suites
    from fuzzy_apf_nav.pipeline.planner_step import PlannerConfig

    world = suites.dynamic_world(1000)
    movers = [o for o in world.obstacles if o.motion is not None]
    assert movers
    sensed = PlannerStep(config=PlannerConfig(), truth=TrueObstacles(world))
    assert sensed.escape_points(0.0) is sensed.map.points()
    oracle = PlannerStep(config=PlannerConfig(escape_source='map'), truth=TrueObstacles(world))
    for t in (0.0, 4.0):
        points = oracle.escape_points(t)
        now = obstacles_at(world.obstacles, t)      # the bounds walls among them
        distance = np.min([np.abs(geometry.signed_distances(points, o)) for o in now], axis=0)
        assert np.all(distance <= 0.025 + 1e-9), t
        for mover in obstacles_at(movers, t):      # each mover is where it is at time t
            assert np.any(np.abs(geometry.signed_distances(points, mover)) <= 0.025)
    assert len(PlannerStep(config=PlannerConfig(escape_source='map'),
                           truth=TrueObstacles(suites.static_part(world))).escape_points(0.0)) \
        < len(oracle.escape_points(0.0))


def test_true_obstacle_points_give_each_obstacle_and_wall_one_closest_point():
    """obstacle_source 'map': one point per obstacle at the tick time, on its surface; the
    bounds walls (among world.obstacles) once each, not twice."""
    from sim_world import geometry
    from sim_world.world import bounds_walls, obstacles_at
    from fuzzy_apf_nav.evaluation import suites
    from sim_world.obstacle_truth import true_obstacle_points

    world = suites.WORLD_BUILDERS['dynamic'](1000)
    walls = list(bounds_walls(world.bounds))
    assert len(walls) == 4 and all(w in world.obstacles for w in walls)
    position = (world.start.x + 0.5, world.start.y + 0.3)
    for t in (0.0, 3.0):
        points = true_obstacle_points(world, position, t)
        assert points.shape == (len(world.obstacles), 2)
        for point, obstacle in zip(points, obstacles_at(world.obstacles, t)):
            assert geometry.signed_distances(point[None, :], obstacle)[0] == \
                pytest.approx(0.0, abs=1e-9)
            assert np.hypot(*(point - position)) == pytest.approx(
                geometry.signed_distances(np.array([position]), obstacle)[0], abs=1e-9)
