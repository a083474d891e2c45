"""End to end: ``fuzzy-apf-nav run paper_static`` through the whole graph, bag read back.

Every node runs as its own process (the launcher starts them). The bag is read with ``rosbags``
and its counts compared with what the simulator says it published, tick by tick.
"""

import json
import subprocess
import sys

import pytest

from fuzzy_apf_nav.bag import read_bag_rosbags
from ros_helpers import release_domain_id, reserve_domain_id, ros_env

pytestmark = [pytest.mark.ros, pytest.mark.e2e]

TICK_TOPICS = ['/clock', '/odom', '/range/front', '/range/left', '/range/right',
               '/joint_states']
ANSWER_TOPICS = ['/apf/desired_velocity', '/cmd_vel', '/wheel_command']


@pytest.fixture(scope='module')
def paper_static_run(tmp_path_factory):
    """Run paper_static once with the launcher; return (exit code, run folder, output)."""
    runs = tmp_path_factory.mktemp('runs')
    domain_id = reserve_domain_id()
    try:
        env = ros_env(runs, domain_id)
        result = subprocess.run(
            [sys.executable, '-m', 'fuzzy_apf_nav.cli', 'run', 'paper_static',
             '--runs-dir', str(runs), '--wall-timeout', '300'],
            env=env, capture_output=True, text=True, timeout=420)
    finally:
        release_domain_id(domain_id)
    folders = sorted(p for p in runs.iterdir() if p.name.startswith('paper_static-'))
    assert len(folders) == 1, result.stdout + result.stderr
    return result, folders[0]


def test_run_reaches_goal_without_collision(paper_static_run):
    """Exit 0, outcome reached, no collision, the summary carries every required key."""
    result, run_dir = paper_static_run
    assert result.returncode == 0, result.stdout + result.stderr
    summary = json.loads((run_dir / 'summary.json').read_text())
    for key in ('world', 'controller', 'outcome', 'time_to_goal_s', 'path_length_m',
                'min_clearance_m', 'collisions', 'sim_time_s', 'wall_time_s'):
        assert key in summary
    assert summary['outcome'] == 'reached'
    assert summary['collisions'] == 0
    assert summary['min_clearance_m'] > 0
    assert summary['time_to_goal_s'] == pytest.approx(summary['sim_time_s'])
    # the straight line is 15.2 m; a path through the obstacles cannot be shorter
    assert 15.2 <= summary['path_length_m'] < 25.0
    assert (run_dir / 'trajectory.png').stat().st_size > 10_000
    assert 'reached' in result.stdout


def test_bag_holds_every_topic_with_matching_counts(paper_static_run):
    """Every tick topic holds one message per tick; every node answered every tick.

    A tick the simulator had to publish again (no wheel command within its step timeout: at
    start-up, before every node has joined, or on a loaded machine) is counted in the
    summary's ``ticks`` (publications) and ``ticks_republished``; the bag holds it once or
    twice (once when the first copy went out before the recorder subscribed), and so the
    nodes' answers to it: the counts allow exactly those.
    """
    _, run_dir = paper_static_run
    summary = json.loads((run_dir / 'summary.json').read_text())
    ticks = summary['ticks']                     # publications, the repeated ones included
    again = summary['ticks_republished']
    assert 0 <= again < ticks // 10
    distinct = ticks - again
    bag = read_bag_rosbags(run_dir / 'bag')
    for topic in TICK_TOPICS:
        assert distinct <= len(bag[topic]) <= ticks, topic
    # the final tick (the goal reached) is answered too, unless the graph stopped first
    for topic in ANSWER_TOPICS:
        assert distinct - 1 <= len(bag[topic]) <= ticks, topic
    assert len(bag['/goal_pose']) == 1
    assert len(bag['/sim/status']) >= distinct
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _, m in bag['/odom']]
    assert stamps == sorted(stamps) and len(set(stamps)) == distinct
    # the bag's time is simulated time: the last odometry sits at the run's end
    assert stamps[-1] * 1e-9 == pytest.approx(summary['sim_time_s'], abs=1e-6)
    assert distinct <= summary['message_counts']['/odom'] <= ticks
