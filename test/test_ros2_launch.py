"""On a full ROS 2 command line: ``ros2 launch``, ``ros2 topic pub``, ``ros2 param get``, Ctrl-C.

What a ROS user does with the package, step by step, with the upstream Jazzy ``ros2`` CLI (the
venv's, installed by ``make setup`` from ``../shared/ros2-cli`` when that folder exists, or a
``ros2`` on PATH; the test skips, saying so, when there is neither):

1. the package built by colcon (the session's build, conftest.py) and its install sourced;
2. ``ros2 launch fuzzy_apf_nav navigation.launch.py world:=open_floor.yaml real_time_factor:=1.0``
   in a working directory holding only that world (an open floor), SIGINT at its default as
   from a terminal;
3. once the graph is up, goal 1 and then goal 2 sent by ``ros2 topic pub --once`` with its
   default QoS (reliable, volatile; ``-w`` the number of ``/goal_pose`` subscribers, so it
   publishes once the planner and the recorder both matched): each is reached (``goal N`` on
   ``/sim/status``);
   goal 3, under way, is cancelled by an empty ``frame_id`` sent the same way, goal 4 by
   ``ros2 service call /cancel_goal std_srvs/srv/Trigger``;
4. ``ros2 param get /pid_controller velocity_kp`` and ``angle_kp`` print the tuned gains of
   config/pid_gains.yaml;
5. SIGINT (Ctrl-C): ``ros2 launch`` exits 0, every node finished cleanly and none is left, and the
   bag ``rosbag2_<date>-<time>`` in the working directory is finalized: metadata.yaml, the four
   goals and the cancel on ``/goal_pose``, their outcomes on ``/sim/status``, ``/tf`` and
   ``/tf_static``.

``ros2 param`` gets ``--no-daemon`` and the domain's ``ros2 daemon`` is stopped at the end, so
nothing outlives the test.
"""

import os
from pathlib import Path
import re
import shutil
import signal
import subprocess
import sys

import pytest
import yaml

from ros_helpers import (installed_env, release_domain_id, REPO_ROOT, reserve_domain_id,
                         RosTestNode, sigint_default, SimStatus)

pytestmark = [pytest.mark.ros, pytest.mark.e2e, pytest.mark.realtime]

ROS2_CLI = REPO_ROOT.parent / 'shared' / 'ros2-cli'
WORLD = """\
name: open_floor
description: an open floor for goals from the ros2 command line
start: {x: 0.0, y: 0.0, yaw: 0.0}
goal: {x: 1.5, y: 0.0, tolerance: 0.25}
time_limit: 20.0
bounds: {x_min: -5.5, x_max: 6.0, y_min: -3.0, y_max: 4.0, walls: true}
obstacles: []
"""
GOALS = [(1.5, 0.0), (1.5, 1.5)]
#: Goals 3 and 4, cancelled while under way (an empty frame, then the cancel_goal service).
CANCELLED = [(-4.0, 1.5), (4.5, -1.5)]    # 5 m and more away: cancelled long before reached
#: Simulated seconds per wall second of the session. At 2.0 on two loaded cores the nodes'
#: staleness checks trip while a ``ros2`` command starts, and the paths wander (once a collision).
RATE = 1.0
#: The tuned gains read back, with the file they come from.
GAINS = ('velocity_kp', 'angle_kp')
GAINS_FILE = REPO_ROOT / 'config' / 'pid_gains.yaml'
NODES = ('recorder', 'simulator', 'planner', 'fuzzy_controller', 'pid_controller')


def ros2_executable():
    """Return the ``ros2`` to use (the venv's, else PATH's), or None."""
    beside = Path(sys.executable).with_name('ros2')
    if beside.is_file() and os.access(beside, os.X_OK):
        return str(beside)
    return shutil.which('ros2')


@pytest.fixture
def ros2():
    """Return the ``ros2`` executable; skip when there is no ROS 2 command line here."""
    found = ros2_executable()
    if found is None:
        if not ROS2_CLI.is_dir():
            pytest.skip('no ROS 2 command line: ../shared/ros2-cli is absent beside the '
                        'repository and no ros2 is on PATH')
        pytest.fail(f'{ROS2_CLI} exists but the venv has no ros2: run make setup')
    return found


def goal_yaml(x, y):
    """Return the goal as ``ros2 topic pub`` takes it (YAML)."""
    return (f'{{header: {{frame_id: odom}}, pose: {{position: {{x: {x}, y: {y}}}, '
            'orientation: {w: 1.0}}}')


def goal_subscribers(ros):
    """Return the names of the nodes subscribing ``/goal_pose`` with volatile durability."""
    from rclpy.qos import DurabilityPolicy

    return sorted(info.node_name for info in ros.node.get_subscriptions_info_by_topic('/goal_pose')
                  if info.qos_profile.durability == DurabilityPolicy.VOLATILE)


def started_pids(log_text):
    """Return ``{node: pid}`` from ``ros2 launch``'s ``process started with pid [N]`` lines."""
    return {name: int(pid) for name, pid in
            re.findall(r'\[INFO\] \[(\w+)-\d+\]: process started with pid \[(\d+)\]', log_text)}


def alive(pid):
    """Tell whether process ``pid`` exists and is not a zombie."""
    try:
        state = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return False
    return state != 'Z'


def run_cli(ros2, args, env, cwd, timeout=60.0):
    """Run ``ros2 ARGS``; return the CompletedProcess (output as text)."""
    return subprocess.run([ros2, *args], env=env, cwd=cwd, stdin=subprocess.DEVNULL,
                          capture_output=True, text=True, timeout=timeout)


def param_get(ros2, env, cwd, node, name, attempts=3):
    """Return ``ros2 param get NODE NAME``'s output; retried (a read) if it hangs or fails."""
    result = None
    for _ in range(attempts):
        try:
            result = run_cli(ros2, ['param', 'get', '--no-daemon', '--timeout', '10', node, name],
                             env, cwd, timeout=30.0)
        except subprocess.TimeoutExpired:
            continue
        if result.returncode == 0 and 'value is:' in result.stdout:
            return result.stdout.strip()
    raise AssertionError(f'ros2 param get {node} {name}: {result}')


def cancel_goal(ros2, env, cwd, cancelled, attempts=3):
    """Call ``ros2 service call /cancel_goal std_srvs/srv/Trigger``; return its output.

    Called again if it hangs (a reply can be dropped when its writer had not matched the
    client yet) unless ``cancelled()`` says the first request was served.
    """
    for _ in range(attempts):
        try:
            result = run_cli(ros2, ['service', 'call', '/cancel_goal', 'std_srvs/srv/Trigger'],
                             env, cwd, timeout=30.0)
        except subprocess.TimeoutExpired:
            if cancelled():
                return 'timed out after the goal was cancelled'
            continue
        assert result.returncode == 0, result
        return result.stdout
    raise AssertionError('ros2 service call /cancel_goal: no answer')


def start_launch(ros2, colcon_install, tmp_path, *arguments):
    """Start ``ros2 launch fuzzy_apf_nav navigation.launch.py world:=open_floor.yaml ARGS``.

    In ``tmp_path/work`` holding only the world, SIGINT at its default as from a terminal, the
    output to ``tmp_path/launch.log``. Return ``(work, env, domain, log path, log, process)``.
    """
    work = tmp_path / 'work'
    work.mkdir()
    (work / 'open_floor.yaml').write_text(WORLD)
    domain = reserve_domain_id()
    env = installed_env(colcon_install, tmp_path, domain, inherit=True)
    log_path = tmp_path / 'launch.log'
    log = open(log_path, 'wb')
    proc = subprocess.Popen(
        [ros2, 'launch', 'fuzzy_apf_nav', 'navigation.launch.py', 'world:=open_floor.yaml',
         *arguments],
        env=env, cwd=work, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
        start_new_session=True,
        preexec_fn=sigint_default)
    return work, env, domain, log_path, log, proc


def end_launch(ros2, proc, log, env, work, domain, pids=None):
    """Leave nothing behind: Ctrl-C (the bag finalized), then kill; stop the daemon."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    for pid in (pids or {}).values():
        if alive(pid):
            os.kill(pid, signal.SIGKILL)
    log.close()
    try:
        run_cli(ros2, ['daemon', 'stop'], env, work, timeout=30.0)
    finally:
        release_domain_id(domain)


def test_ros2_launch_goals_cancel_param_get_ctrl_c(ros2, colcon_install, tmp_path):
    """ros2 launch, goals by ros2 topic pub, two cancels, ros2 param get, Ctrl-C and the bag."""
    from fuzzy_apf_nav.ros.bag import read_bag_rosbags

    work, env, domain, log_path, log, proc = start_launch(
        ros2, colcon_install, tmp_path, f'real_time_factor:={RATE}')
    output = log_path.read_text
    pids = {}
    try:
        with RosTestNode(domain) as ros:
            status = SimStatus(ros)
            # 2. the graph is up: the simulator's status arrives, planner and recorder listen
            assert ros.spin_until(
                lambda: proc.poll() is not None or (
                    status.simulator and {'planner', 'recorder'} <= set(goal_subscribers(ros))),
                90.0), (status.simulator, goal_subscribers(ros), output())
            assert proc.poll() is None, output()
            assert status.simulator['outcome'] == 'idle' and status.goals == {}, status.simulator
            listeners = len(goal_subscribers(ros))
            pids = started_pids(output())
            assert sorted(pids) == sorted(NODES), output()

            def pub(values):
                """ros2 topic pub --once a PoseStamped on /goal_pose, default QoS."""
                result = run_cli(ros2, ['topic', 'pub', '--once', '-w', str(listeners),
                                        '--keep-alive', '2', '--max-wait-time-secs', '30',
                                        '/goal_pose',
                                        'geometry_msgs/msg/PoseStamped', values], env, work)
                assert result.returncode == 0 and 'publishing #1' in result.stdout, result

            def wait_goal(number, done, seconds):
                """Spin until goal ``number``'s record satisfies ``done``; return the record."""
                ros.spin_until(lambda: done(status.goals.get(number, {}))
                               or proc.poll() is not None, seconds)
                return status.goals.get(number, {})

            # 3. goal after goal by ros2 topic pub --once, default QoS (reliable, volatile)
            for number, (x, y) in enumerate(GOALS, start=1):
                pub(goal_yaml(x, y))
                record = wait_goal(number, lambda r: r.get('outcome') not in (None, 'running'),
                                   60.0)
                assert record.get('outcome') == 'reached', (status.goals, output())
                assert (record['x'], record['y']) == (x, y)
                assert record['time_s'] < 20.0 and record['path_m'] > 1.0, record

            # goal 3 cancelled by an empty frame, goal 4 by the cancel_goal service
            def under_way(record):
                return record.get('outcome') == 'running' and record['path_m'] > 0.1

            pub(goal_yaml(*CANCELLED[0]))
            assert wait_goal(3, under_way, 30.0).get('outcome') == 'running', status.goals
            pub("{header: {frame_id: ''}}")
            assert wait_goal(3, lambda r: r['outcome'] != 'running', 10.0)['outcome'] == \
                'cancelled', status.goals
            pub(goal_yaml(*CANCELLED[1]))
            assert wait_goal(4, under_way, 30.0).get('outcome') == 'running', status.goals
            call = cancel_goal(ros2, env, work, lambda: status.goals[4]['outcome'] != 'running')
            assert wait_goal(4, lambda r: r['outcome'] != 'running', 10.0)['outcome'] == \
                'cancelled', (status.goals, call)

        # 4. the tuned gains, read back by ros2 param get
        tuned = yaml.safe_load(GAINS_FILE.read_text())['pid_controller']['ros__parameters']
        printed = {name: param_get(ros2, env, work, '/pid_controller', name) for name in GAINS}
        for name in GAINS:
            label, _, value = printed[name].partition(':')
            assert label == 'Double value is' and float(value) == tuned[name], printed

        # 5. Ctrl-C: exit 0, every node finished cleanly, none left
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=60) == 0, output()
        text = output()
        for name, pid in pids.items():
            assert f'process has finished cleanly [pid {pid}]' in text, (name, text)
        assert [name for name, pid in pids.items() if alive(pid)] == [], pids
    finally:
        end_launch(ros2, proc, log, env, work, domain, pids)

    # the bag: one timestamped folder in the working directory, finalized
    bags = sorted(work.glob('rosbag2_*'))
    assert len(bags) == 1, sorted(work.iterdir())
    assert re.fullmatch(r'rosbag2_\d{4}_\d{2}_\d{2}-\d{2}_\d{2}_\d{2}', bags[0].name)
    assert (bags[0] / 'metadata.yaml').is_file()
    assert f'bag {bags[0].name} finalized' in text
    bag = read_bag_rosbags(bags[0])
    goals = [(msg.pose.position.x, msg.pose.position.y) for _, msg in bag['/goal_pose']
             if msg.header.frame_id == 'odom']
    assert goals == GOALS + CANCELLED, bag['/goal_pose']
    assert [msg.header.frame_id for _, msg in bag['/goal_pose']].count('') >= 1
    outcomes = {}
    for _, msg in bag['/sim/status']:
        for entry in msg.status:
            if entry.name.startswith('goal '):
                outcomes[entry.name] = entry.message
    assert outcomes == {'goal 1': 'reached', 'goal 2': 'reached', 'goal 3': 'cancelled',
                        'goal 4': 'cancelled'}, outcomes
    assert bag['/tf'] and bag['/tf_static'], sorted(bag)


def test_ros2_launch_robot_profile_reaches_every_node(ros2, colcon_install, tmp_path):
    """``ros2 launch ... robot:=jackal``: the installed profile's description in the planner and
    the PID (ros2 param get), the scan the navigation reads, a 541-ray 270 degree /scan on the
    graph, a goal reached by ``ros2 topic pub``; Ctrl-C ends it cleanly."""
    import math

    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import LaserScan

    work, env, domain, log_path, log, proc = start_launch(
        ros2, colcon_install, tmp_path, 'robot:=jackal', 'record:=false')
    try:
        with RosTestNode(domain) as ros:
            status, scans = SimStatus(ros), []
            ros.node.create_subscription(LaserScan, '/scan', scans.append,
                                         qos_profile_sensor_data)
            assert ros.spin_until(lambda: proc.poll() is not None or (
                scans and status.simulator and 'planner' in goal_subscribers(ros)), 90.0), \
                log_path.read_text()
            assert len(scans[-1].ranges) == 541 and scans[-1].header.frame_id == 'scan'
            assert math.degrees(scans[-1].angle_max - scans[-1].angle_min) == pytest.approx(
                270.0, abs=0.01)
            result = run_cli(ros2, ['topic', 'pub', '--once', '-w', '1', '--keep-alive', '2',
                                    '--max-wait-time-secs', '30', '/goal_pose',
                                    'geometry_msgs/msg/PoseStamped', goal_yaml(1.5, 0.0)],
                             env, work)
            assert result.returncode == 0, result
            assert ros.spin_until(lambda: status.goals.get(1, {}).get('outcome') == 'reached',
                                  60.0), (status.goals, log_path.read_text())
        for node, name, value in (('/planner', 'robot.radius', 'Double value is: 0.33'),
                                  ('/pid_controller', 'robot.wheel_radius',
                                   'Double value is: 0.098'),
                                  ('/fuzzy_controller', 'sensor_input', 'String value is: scan')):
            assert param_get(ros2, env, work, node, name) == value, (node, name)
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=60) == 0, log_path.read_text()
    finally:
        end_launch(ros2, proc, log, env, work, domain)
