"""Lockstep parity: a world through the ROS graph gives the in-process loop's trajectory.

``paper_static`` runs once with the launcher (conftest's ``paper_static_run``), every node its
own process. The in-process loop ``fuzzy_apf_nav.harness.closed_loop.run_world`` on the same
world, with the PID gains the graph's pid_controller loads (config/pid_gains.yaml), must give
the same trajectory: positions bit for bit, the yaw as the odometry quaternion carries it. The
in-process loop is a pure function of the world, so equality also shows the graph
deterministic. ``test_navigation_graph.py`` checks the same on ``trap_u`` and ``paper_dynamic``
with the helpers here.
"""

import json
import subprocess
import sys

import pytest

from fuzzy_apf_nav.ros.bag import read_bag_rosbags
from fuzzy_apf_nav.harness.closed_loop import run_world
from fuzzy_apf_nav.basics.kinematics import quaternion_from_yaw
from fuzzy_apf_nav.basics.resources import config_file
from fuzzy_apf_nav.tuning.tune_pid import load_gains
from ros_helpers import release_domain_id, reserve_domain_id, ros_env
from sim_world.world import load_world

pytestmark = [pytest.mark.ros, pytest.mark.e2e]


def odom_rows(bag_dir):
    """Return the bag's ``/odom`` as tuples (stamp ns, x, y, qz, qw, v, omega)."""
    rows = []
    for _, msg in read_bag_rosbags(bag_dir)['/odom']:
        pose, twist = msg.pose.pose, msg.twist.twist
        rows.append((msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec,
                     pose.position.x, pose.position.y, pose.orientation.z, pose.orientation.w,
                     twist.linear.x, twist.angular.z))
    return rows


def one_row_per_tick(rows):
    """Return ``rows`` with a tick the simulator published again (lockstep timeout) once.

    The simulator re-publishes a tick whose wheel command did not come in time (a loaded
    machine); the copies must be identical, and count once.
    """
    ticks = {}
    for row in rows:
        assert ticks.setdefault(row[0], row) == row, f'two different /odom at stamp {row[0]}'
    return list(ticks.values())


def graph_run(world, runs_dir, controller='fuzzy_apf'):
    """Run ``world`` with ``fuzzy-apf-nav run``; return (summary dict, /odom rows)."""
    domain_id = reserve_domain_id()
    try:
        result = subprocess.run(
            [sys.executable, '-m', 'fuzzy_apf_nav.cli', 'run', str(world),
             '--controller', controller, '--runs-dir', str(runs_dir), '--wall-timeout', '240'],
            env=ros_env(runs_dir, domain_id), capture_output=True, text=True, timeout=400)
    finally:
        release_domain_id(domain_id)
    (run_dir,) = [p for p in runs_dir.iterdir() if (p / 'summary.json').is_file()]
    summary = json.loads((run_dir / 'summary.json').read_text())
    assert result.returncode in (0, 1), result.stdout + result.stderr
    return summary, odom_rows(run_dir / 'bag')


def assert_in_process_equals(world_name, graph_rows, controller='fuzzy_apf'):
    """Assert run_world's poses are ``graph_rows``: x, y bit for bit, yaw as its quaternion."""
    record = run_world(load_world(world_name), controller=controller,
                       wheel_gains=load_gains(config_file('pid_gains')))
    graph_rows = one_row_per_tick(graph_rows)
    assert len(record.poses) == len(graph_rows)
    for (t, x, y, yaw), row in zip(record.poses, graph_rows):
        qz, qw = quaternion_from_yaw(yaw)[2:]
        assert (round(t * 1e9), x, y, qz, qw) == row[:5]
    return record


def test_paper_static_graph_equals_in_process(paper_static_run):
    """The graph reaches paper_static on exactly the in-process trajectory.

    The run is conftest's ``paper_static_run`` (``fuzzy-apf-nav run paper_static``, the
    default controller fuzzy_apf), shared with test_end_to_end and test_report.
    """
    _, run_dir = paper_static_run
    summary = json.loads((run_dir / 'summary.json').read_text())
    rows = odom_rows(run_dir / 'bag')
    assert summary['controller'] == 'fuzzy_apf', summary
    assert summary['outcome'] == 'reached' and summary['collisions'] == 0, summary
    assert len(rows) > 100
    assert_in_process_equals('paper_static', rows)
