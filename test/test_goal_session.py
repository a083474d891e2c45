"""Goal after goal on one simulation (sim_world.goal_session), against physics and clock."""

import math

import pytest

from sim_world.goal_session import GoalSession, SessionGoal
from sim_world.simulation import Simulation
from sim_world.world import Circle, Goal, Pose2D, World


def open_world(time_limit=5.0, obstacles=()):
    """Return an open world (no walls) with the given time limit."""
    return World(name='open', description='', start=Pose2D(0.0, 0.0, 0.0),
                 goal=Goal(10.0, 0.0, 0.2), time_limit=time_limit, obstacles=tuple(obstacles))


def drive(sim, session, seconds, volts=(6.0, 6.0)):
    """Step ``seconds`` with constant wheel voltages; return the goal records that ended."""
    ended = []
    for _ in range(int(round(seconds / sim.control_period))):
        sim.step(*volts)
        record = session.after_step()
        if record:
            ended.append(record)
    return ended


def test_idle_robot_waits_past_the_time_limit_and_a_goal_counts_from_its_arrival():
    """No goal: nothing ends however long; a goal's timeout is time_limit after its arrival."""
    sim = Simulation(open_world(time_limit=5.0), goal=None)
    session = GoalSession(sim)
    assert sim.outcome == 'idle'
    assert drive(sim, session, 12.0, volts=(0.0, 0.0)) == []
    assert sim.outcome == 'idle' and sim.time == pytest.approx(12.0)
    session.start(SessionGoal(0.0, 8.0, 0.2))       # behind: a straight drive never gets there
    [ended] = drive(sim, session, 6.0)
    assert ended['outcome'] == 'timeout'
    assert ended['started_s'] == pytest.approx(12.0)
    assert ended['ended_s'] == pytest.approx(17.0) and ended['time_s'] == pytest.approx(5.0)
    assert sim.outcome == 'idle'                    # waiting for the next goal


def test_reached_preempted_and_cancelled_goals_keep_their_time_and_path():
    """Each record's path is the odometer's growth meanwhile; outcomes in order."""
    sim = Simulation(open_world(time_limit=30.0), goal=None)
    session = GoalSession(sim)
    assert session.start(SessionGoal(1.0, 0.0, 0.1)) is None
    [reached] = drive(sim, session, 3.0)
    assert reached['outcome'] == 'reached'
    assert reached['path_m'] == pytest.approx(0.9, abs=0.02)   # its centre within 0.1 m
    travelled = sim.robot.distance_travelled
    session.start(SessionGoal(9.0, 0.0, 0.1))
    drive(sim, session, 1.0)
    preempted = session.start(SessionGoal(9.5, 0.0, 0.1))
    assert preempted['outcome'] == 'preempted' and preempted['goal'] == 2
    assert preempted['path_m'] == pytest.approx(sim.robot.distance_travelled - travelled)
    drive(sim, session, 0.5)
    cancelled = session.cancel()
    assert cancelled['outcome'] == 'cancelled' and cancelled['time_s'] == pytest.approx(0.5)
    assert session.cancel() is None                 # nothing under way
    assert [r['outcome'] for r in session.records()] == ['reached', 'preempted', 'cancelled']
    assert sim.outcome == 'idle' and session.current is None


def test_a_goal_where_the_robot_stands_is_reached_at_once():
    """A goal within tolerance of the robot ends reached when given, with zero time."""
    sim = Simulation(open_world(), goal=None)
    session = GoalSession(sim)
    session.start(SessionGoal(0.05, 0.0, 0.2))
    [record] = session.records()
    assert record['outcome'] == 'reached' and record['time_s'] == 0.0 and record['path_m'] == 0.0


def test_collision_ends_the_goal_and_a_contact_while_idle_ends_nothing():
    """Hitting a post ends the goal collided; without a goal contacts are only counted."""
    post = Circle(center=(1.0, 0.0), radius=0.2)
    sim = Simulation(open_world(time_limit=30.0, obstacles=[post]), goal=None)
    session = GoalSession(sim)
    session.start(SessionGoal(3.0, 0.0, 0.1))
    [collided] = drive(sim, session, 3.0)
    assert collided['outcome'] == 'collided' and collided['collisions'] == 1
    assert sim.outcome == 'idle'
    drive(sim, session, 1.0)                        # pushing on, in contact, no goal
    assert sim.outcome == 'idle' and session.records() == [collided]


def test_a_one_goal_run_stays_ended():
    """Without keep_going (``fuzzy-apf-nav run``) the world's goal is goal 1 and the run ends."""
    world = open_world(time_limit=30.0)
    sim = Simulation(world)
    session = GoalSession(sim, keep_going=False)
    assert session.current['goal'] == 1 and session.current['x'] == world.goal.x
    drive(sim, session, 20.0)
    [record] = session.records()
    assert record['outcome'] == sim.outcome == 'reached'
    assert math.isclose(record['time_s'], sim.time_to_goal)
    x = sim.robot.x
    drive(sim, session, 1.0)
    assert sim.robot.x == x                         # ended: step does nothing
