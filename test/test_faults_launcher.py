"""Faults of a whole run, for real: launcher processes, node processes, signals, a shared machine.

Two launchers run at once on two worlds, each on its own domain:

- run A (``paper_static``, real time): the test joins its domain, engages the emergency stop
  while the robot drives (it must come to rest; the stopping distance is printed), releases it,
  freezes the fuzzy controller with SIGSTOP (the pid controller must stop the wheels on the stale
  ``cmd_vel``), thaws it, then kills the planner with SIGKILL: the launcher must end the run with
  outcome ``failed``, ``failed_node`` planner and exit code -9, exit 1, leave no process behind
  and a bag that both readers read;
- run B (``corridor``, real time at a quarter speed, so that it is still running when run A's
  faults are done: in lockstep the corridor is reached in under 20 s of wall time, with the
  live view on a free port) gets SIGTERM: outcome ``interrupted``, exit 143, no process left
  (the live view's neither), bag readable;
- a third launcher on run A's folder is refused (exit 2), and each bag holds only its own world.
"""

import json
import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from nav_msgs.msg import Odometry
import pytest
from std_msgs.msg import Bool

from fuzzy_apf_nav.ros.bag import read_bag_mcap, read_bag_rosbags
from fuzzy_apf_nav.ros.node_tools import LATCHED_QOS, RELIABLE_QOS
from fuzzy_apf_nav.evaluation.soak import alive
from ros_helpers import release_domain_id, reserve_domain_id, ros_env, RosTestNode
from sim_world.world import load_world

pytestmark = [pytest.mark.ros, pytest.mark.e2e, pytest.mark.realtime]


def launcher(world, run_dir, env, *options):
    """Start ``fuzzy-apf-nav run`` as a process; return the Popen."""
    log = open(Path(str(run_dir) + '.out'), 'wb')
    return subprocess.Popen(
        [sys.executable, '-m', 'fuzzy_apf_nav.cli', 'run', world, '--run-dir', str(run_dir),
         '--wall-timeout', '300', *options], env=env, stdout=log, stderr=subprocess.STDOUT,
        stdin=subprocess.DEVNULL)


def wait_for_file(path, process, seconds=180.0):
    """Wait until ``path`` exists (False when ``process`` ended first or time ran out)."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and process.poll() is None:
        if Path(path).is_file():
            return True
        time.sleep(0.2)
    return Path(path).is_file()


def wait_for_text(path, text, process, seconds=180.0):
    """Wait until file ``path`` holds ``text`` (False when ``process`` ended first)."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and process.poll() is None:
        if Path(path).is_file() and text in Path(path).read_text(errors='replace'):
            return True
        time.sleep(0.2)
    return False


class Robot:
    """The test's view of run A: odometry, and the emergency stop publisher."""

    def __init__(self, ros):
        """Subscribe ``/odom`` and create the latched ``/emergency_stop`` publisher."""
        self.ros = ros
        self.odom = None
        ros.node.create_subscription(Odometry, '/odom', self.on_odom, RELIABLE_QOS)
        self.estop = ros.node.create_publisher(Bool, '/emergency_stop', LATCHED_QOS)

    def on_odom(self, msg):
        """Keep the latest odometry."""
        self.odom = msg

    def t(self):
        """Return the simulated time of the latest odometry (s)."""
        s = self.odom.header.stamp
        return s.sec + s.nanosec * 1e-9

    def speed(self):
        """Return the latest linear speed (m/s)."""
        return abs(self.odom.twist.twist.linear.x) if self.odom else 0.0

    def position(self):
        """Return the latest (x, y)."""
        p = self.odom.pose.pose.position
        return p.x, p.y

    def until(self, predicate, sim_seconds, wall_seconds=120.0):
        """Spin until ``predicate()``; False after ``sim_seconds`` simulated (or wall) seconds."""
        start = None
        deadline = time.monotonic() + wall_seconds
        while time.monotonic() < deadline:
            self.ros.spin_once(0.01)
            if self.odom is None:
                continue
            start = self.t() if start is None else start
            if predicate():
                return True
            if self.t() - start > sim_seconds:
                return False
        return False


def bag_worlds(bag):
    """Return the world names the bag's /sim/status messages carry."""
    return {s.hardware_id for _, msg in bag['/sim/status'] for s in msg.status}


def assert_cleanly_ended(run_dir, outcome):
    """Summary with ``outcome``, both readers read the bag, no node process left."""
    summary = json.loads((run_dir / 'summary.json').read_text())
    assert summary['outcome'] == outcome, summary
    pids = json.loads((run_dir / 'pids.json').read_text())
    assert [name for name, pid in pids.items() if alive(pid)] == []
    bag = read_bag_rosbags(run_dir / 'bag')
    assert len(read_bag_mcap(run_dir / 'bag')['/odom']) == len(bag['/odom']) > 0
    return summary, bag


@pytest.fixture(scope='module')
def faults(tmp_path_factory):
    """Run both launchers with their faults; return what was observed."""
    folder = tmp_path_factory.mktemp('faults')
    domain = reserve_domain_id()
    seen = {'run_a': folder / 'run_a', 'run_b': folder / 'run_b'}
    env = ros_env(folder, domain)
    a = launcher('paper_static', seen['run_a'], env, '--realtime', '1.0',
                 '--domain-id', str(domain))
    own_domain = {k: v for k, v in env.items() if k != 'ROS_DOMAIN_ID'}
    b = launcher('corridor', seen['run_b'], own_domain, '--realtime', '0.25',
                 '--live', '127.0.0.1:0')
    try:
        assert wait_for_file(seen['run_a'] / 'pids.json', a), 'run A did not start'
        second = subprocess.run(
            [sys.executable, '-m', 'fuzzy_apf_nav.cli', 'run', 'paper_static', '--run-dir',
             str(seen['run_a'])], env=env, capture_output=True, text=True, timeout=120)
        seen['second'] = second
        pids = json.loads((seen['run_a'] / 'pids.json').read_text())
        with RosTestNode(domain, 'fault_injector') as ros:
            robot = Robot(ros)
            seen['moving'] = robot.until(lambda: robot.speed() > 0.3, 30.0, 240.0)
            x0, y0 = robot.position()
            robot.estop.publish(Bool(data=True))
            seen['estop_stopped'] = robot.until(lambda: robot.speed() < 0.005, 3.0)
            x1, y1 = robot.position()
            seen['stopping_distance'] = math.hypot(x1 - x0, y1 - y0)
            robot.until(lambda: False, 1.0)
            x2, y2 = robot.position()
            seen['creep_while_stopped'] = math.hypot(x2 - x1, y2 - y1)
            robot.estop.publish(Bool(data=False))
            seen['resumed_after_estop'] = robot.until(lambda: robot.speed() > 0.3, 5.0)
            os.kill(pids['fuzzy_controller'], signal.SIGSTOP)
            seen['stale_stopped'] = robot.until(lambda: robot.speed() < 0.005, 3.0)
            os.kill(pids['fuzzy_controller'], signal.SIGCONT)
            seen['resumed_after_stale'] = robot.until(lambda: robot.speed() > 0.3, 5.0)
        killed = time.monotonic()
        os.kill(pids['planner'], signal.SIGKILL)
        seen['code_a'] = a.wait(timeout=120)
        seen['a_exit_after_kill_s'] = time.monotonic() - killed
        assert wait_for_text(seen['run_b'] / 'logs' / 'simulator.log', 'first tick', b), \
            'run B did not start'
        b.send_signal(signal.SIGTERM)
        seen['code_b'] = b.wait(timeout=120)
    finally:
        for process in (a, b):
            if process.poll() is None:
                process.kill()
                process.wait()
        release_domain_id(domain)
    print(f"\nfaults: e-stop stopping distance {seen['stopping_distance']:.3f} m, creep "
          f"{seen['creep_while_stopped']:.4f} m; launcher ended "
          f"{seen['a_exit_after_kill_s']:.1f} s after the planner was killed")
    return seen


def test_emergency_stop_brings_the_robot_to_rest_and_release_resumes(faults):
    """E-stop while driving: rest within 3 s simulated, no creep, motion after release."""
    assert faults['moving']
    assert faults['estop_stopped'] and faults['stopping_distance'] < 0.5
    assert faults['creep_while_stopped'] < 0.01
    assert faults['resumed_after_estop']


def test_a_frozen_fuzzy_controller_stops_the_wheels(faults):
    """SIGSTOP on the fuzzy controller: the pid controller stops the robot; SIGCONT resumes."""
    assert faults['stale_stopped'] and faults['resumed_after_stale']


def test_a_killed_node_fails_the_run_cleanly(faults):
    """SIGKILL on the planner: outcome failed naming it, exit code -9, exit 1, nothing left."""
    assert faults['code_a'] == 1
    summary, bag = assert_cleanly_ended(faults['run_a'], 'failed')
    assert (summary['failed_node'], summary['exit_code']) == ('planner', -9)
    assert bag_worlds(bag) == {'paper_static'}


def test_sigterm_interrupts_the_run_cleanly(faults):
    """SIGTERM on the launcher: outcome interrupted, exit 143, bag finalized, nothing left."""
    assert faults['code_b'] == 128 + signal.SIGTERM
    summary, bag = assert_cleanly_ended(faults['run_b'], 'interrupted')
    assert summary['failed_node'] is None
    assert 'live_view' in json.loads((faults['run_b'] / 'pids.json').read_text())
    printed = Path(str(faults['run_b']) + '.out').read_text()
    assert 'live view on ws://127.0.0.1:' in printed and ':0\n' not in printed, printed
    start = load_world('corridor').start
    first = bag['/odom'][0][1].pose.pose.position
    assert bag_worlds(bag) == {'corridor'}
    assert (first.x, first.y) == pytest.approx((start.x, start.y))


def test_a_second_launcher_on_a_run_folder_is_refused(faults):
    """The same run folder while it runs: exit 2 with the reason; the run goes on."""
    second = faults['second']
    assert second.returncode == 2, second.stdout + second.stderr
    assert 'another launcher' in second.stderr
