"""Lockstep determinism: the same world twice through the ROS graph, and once in-process.

A short world (3 m, one disc beside the line, so the range sensors matter) runs twice with the
launcher, every node its own process; the two bags' ``/odom`` must be identical to the bit. The
in-process loop ``fuzzy_apf_nav.core.closed_loop.run_world`` on the same world must give the same
trajectory: positions bit for bit, the yaw as the odometry quaternion carries it.
"""

import subprocess
import sys

import pytest
import yaml

from fuzzy_apf_nav.bag import read_bag_rosbags
from fuzzy_apf_nav.core.closed_loop import run_world
from fuzzy_apf_nav.core.kinematics import quaternion_from_yaw
from fuzzy_apf_nav.resources import config_file
from fuzzy_apf_nav.tune_pid import load_gains
from ros_helpers import release_domain_id, reserve_domain_id, ros_env
from sim_world.world import load_world

pytestmark = [pytest.mark.ros, pytest.mark.e2e]

SHORT_WORLD = {
    'name': 'lockstep_short',
    'description': 'three metres past one disc beside the straight line',
    'start': {'x': 0.0, 'y': 0.0, 'yaw': 0.3},
    'goal': {'x': 3.0, 'y': 0.4, 'tolerance': 0.3},
    'time_limit': 30.0,
    'obstacles': [{'shape': 'circle', 'center': [1.6, -0.35], 'radius': 0.3}],
}


def odom_rows(bag_dir):
    """Return the bag's ``/odom`` as tuples (stamp ns, x, y, qz, qw, v, omega)."""
    rows = []
    for _, msg in read_bag_rosbags(bag_dir)['/odom']:
        pose, twist = msg.pose.pose, msg.twist.twist
        rows.append((msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec,
                     pose.position.x, pose.position.y, pose.orientation.z, pose.orientation.w,
                     twist.linear.x, twist.angular.z))
    return rows


@pytest.fixture(scope='module')
def graph_runs(tmp_path_factory):
    """Run the short world twice through the graph; return (world file, [odom rows, ...])."""
    folder = tmp_path_factory.mktemp('lockstep')
    world_file = folder / 'lockstep_short.yaml'
    world_file.write_text(yaml.safe_dump(SHORT_WORLD))
    runs = []
    for attempt in range(2):
        runs_dir = folder / f'runs{attempt}'
        domain_id = reserve_domain_id()
        try:
            result = subprocess.run(
                [sys.executable, '-m', 'fuzzy_apf_nav.cli', 'run', str(world_file),
                 '--runs-dir', str(runs_dir), '--wall-timeout', '120'],
                env=ros_env(runs_dir, domain_id), capture_output=True, text=True, timeout=240)
        finally:
            release_domain_id(domain_id)
        assert result.returncode == 0, result.stdout + result.stderr
        (run_dir,) = runs_dir.glob('lockstep_short-*')
        runs.append(odom_rows(run_dir / 'bag'))
    return world_file, runs


def test_two_graph_runs_give_identical_odometry(graph_runs):
    """Every /odom of run 1 equals run 2's, stamps and floats alike."""
    _, (first, second) = graph_runs
    assert len(first) > 20
    assert first == second


def test_in_process_loop_gives_the_graph_trajectory(graph_runs):
    """run_world's per-tick poses are the graph's /odom: x, y bit for bit, yaw as quaternion."""
    world_file, (graph, _) = graph_runs
    record = run_world(load_world(world_file), wheel_gains=load_gains(config_file('pid_gains')))
    assert record.metrics['outcome'] == 'reached'
    assert len(record.poses) == len(graph)
    for (t, x, y, yaw), row in zip(record.poses, graph):
        qz, qw = quaternion_from_yaw(yaw)[2:]
        assert (round(t * 1e9), x, y, qz, qw) == row[:5]
