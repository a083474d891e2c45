"""The launcher: a world through the whole ROS graph, recorded and summarised.

Each node runs as its own process on a domain of its own with localhost-only discovery; what
runs, with which params files and parameters, is ``fuzzy_apf_nav.harness.graph`` (the launch file
reads the same table). Two modes:

- ``run`` (``fuzzy-apf-nav run WORLD``): one goal. The launcher sends the world's goal, resumes
  the simulator, waits for the outcome (reached, collided, timeout) or a node's death, stops
  every process. Exit status 0 only when the goal was reached.
- ``session`` (``fuzzy-apf-nav session WORLD``): interactive. The simulator runs in real time
  and waits for goal after goal on ``/goal_pose`` (RViz, Foxglove, ``ros2 topic pub``, the
  live view); each goal's end is printed as it comes. Ctrl-C (or ``--duration``) ends it: exit
  status 0, unless a node died (1).

Either leaves ``runs/<world>-<stamp>/`` with the bag, ``summary.json`` (``goals``: every goal's
outcome, time and path) and ``trajectory.png``. With ``--live`` (the default of a session) the
``live_view`` node serves the graph to Foxglove over its WebSocket protocol.

Failures (docs/safety.md): a node that exits is noticed within 0.05 s,
the others are stopped (SIGINT to all at once, then SIGTERM, then SIGKILL) and reaped, the
recorder with 15 s to drain and finalize the bag (no node publishes while it stops), and the
summary says ``failed`` with ``failed_node`` and ``exit_code``; exit 1.
SIGINT or SIGTERM to the launcher ends the run the same way with outcome ``interrupted`` (exit
128 + signal). Each child gets SIGTERM if the launcher itself dies (``PR_SET_PDEATHSIG``). The
run folder holds ``pids.json`` (every process id) and a lock: a second launcher on the same
folder is refused, and a folder that holds a run is never written again.

``--robot NAME`` puts the robot profile ``config/robots/NAME.yaml`` (``robot_profiles``) over
the params files, ``--params FILE`` (a ROS params file, e.g. ``tune-nav``'s result) goes over the
profile, and ``--set`` wins over both. ``--set simulator.KEY=VALUE`` of the robot's
description (``KEY`` starting ``robot.``, ``motor.`` or ``sensors.``) or of ``control_period``,
and a profile's, is given to every node that declares ``KEY`` too
(``robot_profiles.with_shared_description``), so the navigation nodes drive the robot that is
simulated, at its tick.
"""

import argparse
import ctypes
import fcntl
import gc
import json
import math
import os
from pathlib import Path
import re
import signal
import subprocess
import sys
import time

import yaml

from fuzzy_apf_nav.basics.resources import import_in_background
from fuzzy_apf_nav.pipeline.presets import CONTROLLERS
from fuzzy_apf_nav.harness.dds_profile import PROFILE_VARIABLE, profile_environment
from fuzzy_apf_nav.harness.ros_domains import release_domain_id, reserve_domain_id
from fuzzy_apf_nav.harness.graph import (graph_parameters, GRAPH_NODES, LIVE_NODE, NODES,
                                         parameter_text, params_files)
from fuzzy_apf_nav.harness.parameter_overrides import CONTROLLER_OWNED, params_file_values
from fuzzy_apf_nav.harness.recorder_ready import recorder_lacking
from fuzzy_apf_nav.harness.robot_profiles import (DEFAULT_PROFILE, node_overrides,
                                                  params_file_triples, profile_names,
                                                  with_profile)
from fuzzy_apf_nav.robot.scan import sensor_topics
from fuzzy_apf_nav.robot.sensors import SENSOR_NAMES
from sim_world.world import load_world, WorldError

#: Parameters the launcher sets from the world, the mode and the run folder (``drive``).
WORLD_AND_RUN_OWNED = {
    'simulator': ('world', 'start_paused', 'session', 'start_subscribers'),
    'planner': ('goal_tolerance', 'world'),
    'recorder': ('output', 'custom_data'),
    LIVE_NODE: ('address', 'port'),
}
#: Parameters the launcher sets itself, from the world, the run folder and ``--controller``
#: (``parameter_overrides.CONTROLLER_OWNED``, shared with the in-process loop): not for ``--set``.
LAUNCHER_OWNED = {node: WORLD_AND_RUN_OWNED.get(node, ()) + CONTROLLER_OWNED.get(node, ())
                  for node in NODES}
#: Wall seconds for every node to start and discover the others (slow on a loaded machine).
GRAPH_UP_TIMEOUT = 120.0
#: Wall seconds between two sends of a run's goal until the planner shows it on /apf/goal.
GOAL_RESEND = 1.0
#: Wall seconds to wait after the outcome for the chain's answer to the last tick (the wheel
#: command stamped with it), so the bag holds the whole last tick.
LAST_ANSWER_TIMEOUT = 1.0
#: Subscriptions that must be matched before the first tick: topic -> number of subscribers.
READY_SUBSCRIBERS = {
    '/odom': 3, '/range/front': 3, '/range/left': 3, '/range/right': 3,
    '/apf/desired_velocity': 2, '/cmd_vel': 2, '/joint_states': 2, '/wheel_command': 2,
    '/goal_pose': 2, '/clock': 4,
}
#: The simulator's topics among the subscriptions above (its ``start_subscribers``).
SIMULATOR_TOPICS = ('/clock', '/odom', '/joint_states', '/scan', '/sim/status') + tuple(
    f'/range/{name}' for name in SENSOR_NAMES)
#: Default address of the live view (Foxglove WebSocket server).
LIVE_ADDRESS = '127.0.0.1:8765'


def run_environment(domain_id, log_dir):
    """Environment of every child: isolated domain, localhost discovery, logs in the run.

    Also the run's Fast DDS profile (``dds_profile``: quicker discovery), in ``log_dir``.
    """
    env = dict(os.environ)
    env.update({
        'ROS_DOMAIN_ID': str(domain_id),
        'ROS_AUTOMATIC_DISCOVERY_RANGE': env.get('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST'),
        'ROS_LOG_DIR': str(Path(log_dir) / 'ros'),
        'PYTHONUNBUFFERED': '1',
    })
    return profile_environment(env, log_dir)


#: The lock file a launcher holds in its run folder for as long as it runs.
RUN_LOCK = '.launcher.lock'


class RunDirError(RuntimeError):
    """A run folder that cannot be used: held by another launcher, or holding a run."""


def lock_run_dir(path):
    """Create (if needed) and lock run folder ``path``; return the open lock file.

    Refused (:class:`RunDirError`) when another launcher holds the folder or it already holds
    anything but the lock: a run folder is never overwritten.
    """
    path = Path(path)
    path.mkdir(parents=True, exist_ok=True)
    lock = open(path / RUN_LOCK, 'a')
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        lock.close()
        raise RunDirError(f'{path}: another launcher is running in this folder') from None
    others = sorted(p.name for p in path.iterdir() if p.name != RUN_LOCK)
    if others:
        lock.close()
        raise RunDirError(f'{path}: holds a run already ({", ".join(others[:3])}); '
                          'a run folder is never overwritten')
    return lock


def release_freed_memory():
    """Collect garbage, then give the C heap's free pages back to the system; True if it could.

    A run frees much of what it allocates (the bag decoded for the summary and the trajectory
    figure, the plot, an rclpy context and its DDS participant), but the C allocator keeps the
    freed pages, scattered among live ones, for later use: a process that runs run after run
    (``make soak``, a ``--backend ros`` sweep) grew by about 1-3 MB a run with nothing live
    growing (Python objects and traced memory flat; docs/experiments.md, soak). glibc's
    ``malloc_trim(0)`` returns them; elsewhere (no glibc) only the garbage is collected.
    """
    gc.collect()
    try:
        trim = ctypes.CDLL(None).malloc_trim
    except (OSError, AttributeError):
        return False
    trim(0)
    return True


def die_with_parent():
    """Ask the kernel to SIGTERM this (child) process when its parent dies (Linux)."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def sensor_input(node, overrides):
    """Return what ``node`` reads (``sensor_input``): its ``--set``, else its params file's.

    ``overrides`` is the launcher's ``[(node, name, text), ...]``; a node without the
    parameter reads the three ranges.
    """
    value = params_file_values(node).get('sensor_input')
    for node_name, name, text in overrides:
        if (node_name, name) == (node, 'sensor_input'):
            value = yaml.safe_load(text) if isinstance(text, str) else text
    return value or 'ranges'


def ready_subscribers(overrides):
    """Return the subscriptions to match before the first tick: topic -> subscribers.

    ``READY_SUBSCRIBERS`` counts the planner and the fuzzy controller on the three Range
    topics; each reads the topics of its ``sensor_input`` (:func:`sensor_input`,
    ``robot.scan.sensor_topics``): ``/scan`` instead of them, or beside them.
    """
    ready = dict(READY_SUBSCRIBERS)
    for node in ('planner', 'fuzzy_controller'):
        reads = sensor_topics(sensor_input(node, overrides))
        for name in SENSOR_NAMES:
            if name not in reads:
                ready[f'/range/{name}'] -= 1
        if 'scan' in reads:
            ready['/scan'] = ready.get('/scan', 0) + 1
    return ready


def start_subscribers(overrides):
    """Return the simulator's ``start_subscribers``: its writers' readers in the graph.

    Those of :func:`ready_subscribers` that the simulator writes, and ``/sim/status`` (the
    recorder and this launcher's observer, which reads the outcome there).
    """
    ready = ready_subscribers(overrides)
    ready['/sim/status'] = 2
    return ','.join(f'{topic}={ready[topic]}' for topic in SIMULATOR_TOPICS
                    if ready.get(topic))


def node_command(name, params):
    """Return the command line of node ``name``: its params files, then ``-p`` for ``params``.

    The params files are ``graph.params_files`` (the tuned PID gains over the PID's own file);
    ``params`` (``{name: value}``) is given as ``-p NAME:=VALUE``, in order, winning over them.
    """
    cmd = [sys.executable, '-m', NODES[name][0], '--ros-args']
    for path in params_files(name):
        cmd += ['--params-file', str(path)]
    for key, value in params.items():
        cmd += ['-p', f'{key}:={parameter_text(value)}']
    return cmd


def make_run_dir(runs_dir, world_name):
    """Create a new ``<runs_dir>/<world>-<stamp>`` folder; never reuse an existing one."""
    stamp = time.strftime('%Y%m%d-%H%M%S')
    for suffix in [''] + [f'-{i}' for i in range(1, 100)]:
        path = Path(runs_dir) / f'{world_name}-{stamp}{suffix}'
        try:
            path.mkdir(parents=True)
            return path
        except FileExistsError:
            continue
    raise RuntimeError(f'no free run folder for {world_name} in {runs_dir}')


class Graph:
    """The node processes of one run: start them, watch them, stop them all."""

    def __init__(self, env, log_dir):
        """Keep the environment and the folder for each process's output."""
        self.env = env
        self.log_dir = Path(log_dir)
        self.procs = {}

    def start(self, name, params):
        """Start node ``name`` (:func:`node_command`) with ``params`` beside its params files."""
        cmd = node_command(name, params)
        out = open(self.log_dir / f'{name}.log', 'wb')
        self.procs[name] = (subprocess.Popen(cmd, env=self.env, stdout=out,
                                             stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                             preexec_fn=die_with_parent), out)

    def pids(self):
        """Process id of every node."""
        return {name: proc.pid for name, (proc, _) in self.procs.items()}

    def dead(self):
        """(name, exit code) of the first process that ended, else None."""
        for name, (proc, _) in self.procs.items():
            code = proc.poll()
            if code is not None:
                return name, code
        return None

    def stop(self, timeouts=None, timeout=5.0):
        """SIGINT every process at once, then SIGTERM and SIGKILL the ones that do not end.

        Each process has ``timeout`` seconds after SIGINT, or its own in ``timeouts``
        (``{name: seconds}``: the recorder drains and finalizes its bag meanwhile); 2 s
        after SIGTERM and after SIGKILL. All are reaped and their logs closed.
        """
        timeouts = timeouts or {}
        procs = {name: proc for name, (proc, _) in self.procs.items()}
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            alive = {name: proc for name, proc in procs.items() if proc.poll() is None}
            if not alive:
                break
            for proc in alive.values():
                proc.send_signal(sig)
            started = time.monotonic()
            for name, proc in alive.items():
                wait = timeouts.get(name, timeout) if sig == signal.SIGINT else 2.0
                try:
                    proc.wait(max(0.0, started + wait - time.monotonic()))
                except subprocess.TimeoutExpired:
                    pass
        for _, out in self.procs.values():
            out.close()

    def exit_codes(self):
        """Exit code of every process (None while running)."""
        return {name: proc.poll() for name, (proc, _) in self.procs.items()}


class RunSession:
    """One run or session: the graph's processes, an observer node, the goals and the folder."""

    def __init__(self, world, args):
        """Prepare a run of ``world`` with the command-line options ``args`` (``args.mode``)."""
        self.world = world
        self.args = args
        #: the robot profile's parameters, then --params files', then --set's:
        #: [(node, name, value), ...]
        self.overrides = with_profile(args.robot, given_parameters(args))
        self.session = args.mode == 'session'
        self.status = {}
        self.goals = {}
        self.interrupted = None
        self.dead_node = None
        #: stamps (ns) of the latest simulator status and of the latest wheel command
        self.status_stamp = self.answered = -1

    def on_signal(self, signum, frame):
        """Ctrl-C or SIGTERM: end the run cleanly, keep the bag."""
        self.interrupted = signal.Signals(signum).name

    def on_status(self, msg):
        """Keep the simulator's latest status and every goal's record; print goals that end."""
        from fuzzy_apf_nav.reporting.run_summary import parse_value
        from fuzzy_apf_nav.ros.node_tools import stamp_ns
        for status in msg.status:
            if status.name == 'simulator':
                self.status = {kv.key: kv.value for kv in status.values}
                self.status['outcome'] = status.message
                self.status_stamp = stamp_ns(msg.header)
            elif status.name.startswith('goal '):
                number = int(status.name.split()[1])
                record = {'goal': number, 'outcome': status.message}
                record.update({kv.key: parse_value(kv.value) for kv in status.values})
                previous = self.goals.get(number, {}).get('outcome', 'running')
                self.goals[number] = record
                if self.session and previous == 'running' and record['outcome'] != 'running':
                    print(f"goal {number} ({record['x']:.2f}, {record['y']:.2f}): "
                          f"{record['outcome']} after {record['time_s']:.2f} s, "
                          f"path {record['path_m']:.2f} m", flush=True)

    def on_wheel_command(self, msg):
        """Keep the stamp of the latest wheel command (the chain's answer to a tick)."""
        from fuzzy_apf_nav.ros.node_tools import stamp_ns
        self.answered = max(self.answered, stamp_ns(msg.header))

    def execute(self):
        """Run the world; return the process exit code."""
        started = time.monotonic()
        try:
            if self.args.run_dir:
                run_dir = Path(self.args.run_dir)
                lock = lock_run_dir(run_dir)
            else:
                run_dir = make_run_dir(self.args.runs_dir, self.world.name)
                lock = lock_run_dir(run_dir)
        except RunDirError as error:
            print(f'error: {error}', file=sys.stderr)
            return 2
        try:
            return self.execute_in(run_dir, started)
        finally:
            lock.close()
            release_freed_memory()

    def execute_in(self, run_dir, started):
        """Run the world in the locked, empty ``run_dir``; return the process exit code."""
        log_dir = run_dir / 'logs'
        log_dir.mkdir()
        domain = self.args.domain_id or reserve_domain_id()
        env = run_environment(domain, log_dir)
        graph = Graph(env, log_dir)
        previous = {s: signal.signal(s, self.on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
        failure = None
        try:
            failure = self.drive(graph, env, domain, run_dir)
        finally:
            import_in_background('fuzzy_apf_nav.reporting.plots')   # matplotlib, while nodes stop
            graph.stop(timeouts={'recorder': 15.0})
            for sig, handler in previous.items():
                signal.signal(sig, handler)
            release_domain_id(domain)
        summary = self.summarise(run_dir, failure, time.monotonic() - started, domain)
        if self.session:
            print(f"{summary['world']}: session {summary['outcome']} after "
                  f"{summary['sim_time_s']} s simulated ({summary['wall_time_s']:.1f} s wall), "
                  f"{len(summary['goals'])} goals: "
                  + (', '.join(f"{g['goal']} {g['outcome']}" for g in summary['goals'])
                     or 'none') + f' -> {run_dir}')
        else:
            print(f"{summary['world']}: {summary['outcome']} in {summary['sim_time_s']} s "
                  f"simulated ({summary['wall_time_s']:.1f} s wall), path "
                  f"{summary['path_length_m']} m, min clearance {summary['min_clearance_m']} m, "
                  f"{summary['collisions']} collisions -> {run_dir}")
        if failure and not (self.session and failure.startswith('interrupted')):
            print(f'failure: {failure}', file=sys.stderr)
        if self.session:
            return 1 if summary['outcome'] == 'failed' else 0
        if summary['outcome'] == 'interrupted':
            return 128 + signal.Signals[self.interrupted].value
        return 0 if summary['outcome'] == 'reached' else 1

    def node_parameters(self, world_file, run_dir):
        """Return ``{node: {name: value}}`` of every node to start: the graph's, then --set."""
        nodes = GRAPH_NODES + ((LIVE_NODE,) if self.args.live else ())
        params = graph_parameters(
            self.args.controller, world_file, self.world.goal.tolerance, self.args.mode,
            self.args.realtime, nodes=nodes)
        notes = [f'world={world_file}', f'controller={self.args.controller}',
                 f'robot={self.args.robot}', f'mode={self.args.mode}'] + [
                     f'params={path}' for path, _ in self.args.params] + [
                     f'{n}.{k}={v}' for n, k, v in self.args.overrides]
        params['recorder'].update(output=str(run_dir / 'bag'), custom_data=json.dumps(notes))
        params['simulator']['start_subscribers'] = start_subscribers(self.overrides)
        if not self.session:
            params['simulator']['start_paused'] = True
        if self.args.live:
            host, _, port = self.args.live.rpartition(':')
            params[LIVE_NODE].update(address=host, port=int(port))
        for name, values in node_overrides(self.overrides).items():
            if name in params:
                params[name].update(values)
        return params

    def drive(self, graph, env, domain, run_dir):
        """Start the nodes, send the goal (a run), wait for the end; return a failure or None."""
        import rclpy
        from rclpy.signals import SignalHandlerOptions
        from diagnostic_msgs.msg import DiagnosticArray
        from sensor_msgs.msg import JointState
        from std_srvs.srv import Trigger
        from fuzzy_apf_nav.ros.executor import make_executor
        from fuzzy_apf_nav.ros.lean_node import LeanNode
        from fuzzy_apf_nav.ros.node_tools import RELIABLE_QOS

        # The observer's participant comes first: each node, starting, then finds it at once.
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = env['ROS_AUTOMATIC_DISCOVERY_RANGE']
        if PROFILE_VARIABLE in env:
            os.environ[PROFILE_VARIABLE] = env[PROFILE_VARIABLE]
        context = rclpy.Context()
        rclpy.init(args=[], context=context, domain_id=domain,
                   signal_handler_options=SignalHandlerOptions.NO)
        node = LeanNode('navigate', context=context)
        executor = make_executor(context)
        executor.add_node(node)
        try:
            node.create_subscription(DiagnosticArray, '/sim/status', self.on_status,
                                     RELIABLE_QOS)
            node.create_subscription(JointState, '/wheel_command', self.on_wheel_command,
                                     RELIABLE_QOS)
            resume = node.create_client(Trigger, '/sim/resume')
            self.start_nodes(graph, run_dir)
            wait, missing = self.waiters(graph, node, executor, resume, run_dir)
            ready = wait(lambda: not missing(), GRAPH_UP_TIMEOUT)
            failure = self.check(graph)
            if failure or not ready:
                return failure or (f'the graph did not come up within {GRAPH_UP_TIMEOUT} s: '
                                   'missing ' + ', '.join(missing()))
            if self.session:
                return self.attend(graph, wait, run_dir)
            if self.args.live:
                print(f'live view on {self.live_url(run_dir)}', flush=True)
            failure = self.send_goal(graph, node, wait)
            if failure:
                return failure
            # The counts above are this node's view of the graph; the other nodes match the
            # same endpoints later. The simulator holds tick 0 until its own writers have
            # matched their readers (start_subscribers: with a fixed 0.25 s wait here instead,
            # the recorder's /odom reader was matched 24 ticks into a loaded run), and missing()
            # has waited for the recorder's side of its matches (recorder_ready).
            resume.call_async(Trigger.Request())
            finished = wait(lambda: self.status.get('outcome', 'running') != 'running',
                            self.args.wall_timeout)
            failure = self.check(graph)
            if not failure and not finished:
                failure = f'no outcome within {self.args.wall_timeout} s wall time'
            wait(lambda: self.answered >= self.status_stamp, LAST_ANSWER_TIMEOUT)
            return failure
        finally:
            executor.shutdown()
            node.destroy_node()
            rclpy.try_shutdown(context=context)

    def start_nodes(self, graph, run_dir):
        """Start every node of the graph with its parameters; write ``pids.json``."""
        world_file = self.args.world
        if Path(world_file).is_file():
            world_file = str(Path(world_file).resolve())
        for name, params in self.node_parameters(world_file, run_dir).items():
            graph.start(name, params)
        (run_dir / 'pids.json').write_text(
            json.dumps({'launcher': os.getpid(), **graph.pids()}, indent=2) + '\n')

    def waiters(self, graph, node, executor, resume, run_dir):
        """Return ``(wait, missing)``: spin until a predicate holds; what the graph still lacks.

        ``wait(predicate, seconds)`` returns True as soon as the predicate holds, the run is
        interrupted or a node died, False after ``seconds``.
        """
        def wait(predicate, seconds):
            deadline = time.monotonic() + seconds
            while time.monotonic() < deadline:
                if self.interrupted or graph.dead() or predicate():
                    return True
                executor.spin_once(timeout_sec=0.05)
            return False

        ready = ready_subscribers(self.overrides)
        ready['/wheel_command'] += 1      # this observer's own subscription (the last answer)

        recorder_log = Path(run_dir) / 'logs' / 'recorder.log'

        def missing():
            lacking = [f'{t} ({node.count_subscribers(t)}/{n} subscribers)'
                       for t, n in ready.items() if node.count_subscribers(t) < n]
            if 'recorder' in graph.procs:       # its own side of each match (recorder_ready)
                text = recorder_log.read_text(errors='replace') if recorder_log.is_file() else ''
                lacking += recorder_lacking(text, node.count_publishers)
            if not resume.service_is_ready():
                lacking.append('/sim/resume service')
            if self.args.live and not self.live_url(run_dir):
                lacking.append(f'the live view listening ({LIVE_NODE}.log)')
            return lacking

        return wait, missing

    def send_goal(self, graph, node, wait):
        """Publish the world's goal until the planner echoes it; return a failure or None."""
        from geometry_msgs.msg import PoseStamped
        from rclpy.qos import QoSProfile
        from fuzzy_apf_nav.ros.node_tools import LATCHED_QOS

        goal_pub = node.create_publisher(PoseStamped, '/goal_pose', LATCHED_QOS)
        goal = PoseStamped()
        goal.header.frame_id = 'odom'
        goal.pose.position.x = float(self.world.goal.x)
        goal.pose.position.y = float(self.world.goal.y)
        goal.pose.orientation.w = 1.0
        taken = []
        echoes = QoSProfile(depth=10, reliability=LATCHED_QOS.reliability,
                            durability=LATCHED_QOS.durability)   # every echo, not the last
        node.create_subscription(
            PoseStamped, '/apf/goal', lambda msg: taken.append(
                msg.header.frame_id == 'odom'
                and (msg.pose.position.x, msg.pose.position.y)
                == (goal.pose.position.x, goal.pose.position.y)), echoes)
        # A volatile reader gets no sample sent before it matched this new writer: wait for
        # the match (counted on this writer's side), not for a resend.
        wanted = ready_subscribers(self.overrides)['/goal_pose']
        wait(lambda: goal_pub.get_subscription_count() >= wanted, GOAL_RESEND)
        sent = 0
        for _ in range(int(GRAPH_UP_TIMEOUT / GOAL_RESEND)):   # until the planner took it
            goal_pub.publish(goal)
            sent += 1
            if wait(lambda: any(taken), GOAL_RESEND):
                break
        # A slow planner takes each goal sent, each a preemption that restarts its escape: no
        # tick before it echoed them all, or one would come between two ticks. (An echo sent
        # before this reader matched is only replayed as the last one: hence the bound.)
        wait(lambda: sum(taken) >= sent, GOAL_RESEND * sent)
        failure = self.check(graph)
        if failure or not any(taken):
            return failure or f'the planner did not take the goal within {GRAPH_UP_TIMEOUT} s'
        return None

    @staticmethod
    def live_url(run_dir):
        """Return the URL the live view logged it listens on (``live view: ws://...``), or ''."""
        log = Path(run_dir) / 'logs' / f'{LIVE_NODE}.log'
        text = log.read_text(errors='replace') if log.is_file() else ''
        found = re.search(r'live view: (ws://\S+)', text)
        return found.group(1) if found else ''

    def attend(self, graph, wait, run_dir):
        """Session: say how to drive it, then wait for Ctrl-C, ``--duration`` or a node's end."""
        print(f"session of '{self.world.name}' ready: send goals on /goal_pose (frame odom)"
              + (f'; live view on {self.live_url(run_dir)}' if self.args.live else '')
              + '; Ctrl-C ends it', flush=True)
        wait(lambda: False, self.args.duration or math.inf)   # --duration out: a normal end
        return self.check(graph)

    def check(self, graph):
        """Return a failure text for an interruption or a dead node, else None."""
        if self.interrupted:
            return f'interrupted by {self.interrupted}'
        dead = graph.dead()
        if dead:
            if self.dead_node is None:
                print(f'node {dead[0]} exited with code {dead[1]}: stopping the run',
                      file=sys.stderr, flush=True)
            self.dead_node = dead
            return f'node {dead[0]} exited with code {dead[1]}'
        return None

    def summarise(self, run_dir, failure, wall_time, domain):
        """Write ``summary.json`` and ``trajectory.png``; return the summary."""
        from fuzzy_apf_nav.reporting.run_summary import run_summary
        extra = {'failed_node': None, 'exit_code': None}
        if self.dead_node and not self.interrupted:
            extra = {'failed_node': self.dead_node[0], 'exit_code': self.dead_node[1]}
        extra['parameters'] = {f'{node}.{name}': value
                               for node, name, value in given_parameters(self.args)}
        extra['params_files'] = [path for path, _ in self.args.params]
        extra['mode'] = self.args.mode
        extra['robot'] = self.args.robot
        extra['goals'] = [self.goals[n] for n in sorted(self.goals)]
        if self.session:
            ended = failure is None or failure.startswith('interrupted')
            extra['outcome'] = 'ended' if ended else 'failed'
        return run_summary(self.world, run_dir, self.status, failure, wall_time,
                           controller=self.args.controller, domain_id=domain, extra=extra)


def check_settable(node, name):
    """Refuse (ArgumentTypeError) ``use_sim_time`` and what the launcher sets itself.

    Those are the world's and ``--controller``'s (``LAUNCHER_OWNED``).
    """
    if name == 'use_sim_time' or name in LAUNCHER_OWNED.get(node, ()):
        raise argparse.ArgumentTypeError(
            f'{node}.{name} is set by the launcher (from the world and --controller)')


def node_parameter(text):
    """Parse a ``--set`` value ``NODE.NAME=VALUE``; return ``(node, name, value)``.

    Refused (argparse reports the message): no ``=`` or no ``.`` before it, a node the graph
    does not run, an empty name or value, ``use_sim_time`` or a parameter the launcher sets
    from the world and ``--controller`` (:func:`check_settable`). The node itself checks the
    value and refuses it at start with a message naming the parameter (the run then ends
    ``failed``, with that node as ``failed_node``).
    """
    target, sep, value = text.partition('=')
    node, dot, name = target.partition('.')
    if not sep or not dot:
        raise argparse.ArgumentTypeError(f'expected NODE.NAME=VALUE, got {text!r}')
    if node not in NODES:
        raise argparse.ArgumentTypeError(f'node {node!r} is not one of {", ".join(NODES)}')
    if not name or not value.strip():
        raise argparse.ArgumentTypeError(f'expected a parameter name and a value, got {text!r}')
    check_settable(node, name)
    return node, name, value


def params_file(text):
    """Parse ``--params FILE``, a ROS params file of the graph's nodes; return ``(FILE, triples)``.

    ``triples`` are ``robot_profiles.params_file_triples`` of the file. Refused (argparse
    reports the message, naming the file): what that function refuses, and a parameter
    ``--set`` may not set (:func:`check_settable`).
    """
    try:
        triples = params_file_triples(text)
        for node, name, _ in triples:
            check_settable(node, name)
    except (ValueError, argparse.ArgumentTypeError) as error:
        raise argparse.ArgumentTypeError(f'{text}: {error}') from error
    return text, triples


def given_parameters(args):
    """Return the ``--params`` files' triples in turn, then ``--set``'s (the last one wins)."""
    return [triple for _, triples in args.params for triple in triples] + list(args.overrides)


def add_params_option(parser):
    """Add ``--params FILE`` (repeatable) to ``parser``: files of parameters, under ``--set``."""
    parser.add_argument('--params', action='append', default=[], type=params_file,
                        metavar='FILE', help='a ROS params file (node: ros__parameters: ...) '
                        'over the nodes\' own and the robot profile, under --set; e.g. the '
                        'best.yaml of tune-nav (repeatable, a later file wins)')


def live_address(text):
    """Parse ``--live HOST:PORT``; return it as given. Refused: no port or a port out of range."""
    host, sep, port = text.rpartition(':')
    if not sep or not host or not port.isdigit() or not 0 <= int(port) <= 65535:
        raise argparse.ArgumentTypeError(f'expected HOST:PORT (port 0-65535), got {text!r}')
    return text


def parse_args(argv=None, mode='run'):
    """Command line of ``fuzzy-apf-nav run`` (``mode`` run) or ``fuzzy-apf-nav session``."""
    session = mode == 'session'
    description = ('an interactive session: the graph waits in real time for goal after goal'
                   if session else __doc__.split('\n')[0])
    parser = argparse.ArgumentParser(prog=f'fuzzy-apf-nav {mode}', description=description)
    parser.add_argument('world', help='an installed world name or a world YAML file')
    parser.add_argument('--controller', default='fuzzy_apf', choices=sorted(CONTROLLERS),
                        help='navigation method (default fuzzy_apf, the paper\'s)')
    parser.add_argument('--runs-dir', default='runs', help='where run folders go (default runs)')
    parser.add_argument('--run-dir', metavar='DIR',
                        help='the run folder itself (created; refused when it holds anything)')
    if session:
        parser.add_argument('--realtime', type=float, default=1.0, metavar='FACTOR',
                            help='simulated seconds per wall second (default 1.0)')
        parser.add_argument('--duration', type=float, metavar='SECONDS',
                            help='end the session after this many wall seconds (default: '
                                 'at Ctrl-C)')
        parser.add_argument('--live', default=LIVE_ADDRESS, type=live_address,
                            metavar='HOST:PORT', help='address of the live view (Foxglove '
                            f'WebSocket; default {LIVE_ADDRESS})')
        parser.add_argument('--no-live', dest='live', action='store_const', const=None,
                            help='no live view')
    else:
        parser.add_argument('--realtime', nargs='?', const=1.0, type=float, metavar='FACTOR',
                            help='real-time mode at FACTOR (default 1.0) instead of lockstep')
        parser.add_argument('--wall-timeout', type=float, default=600.0,
                            help='give up after this many wall seconds (default 600)')
        parser.add_argument('--live', nargs='?', const=LIVE_ADDRESS, type=live_address,
                            metavar='HOST:PORT', help='serve the graph to Foxglove over its '
                            f'WebSocket protocol (default address {LIVE_ADDRESS})')
    parser.add_argument('--robot', default=DEFAULT_PROFILE, choices=profile_names(),
                        help='robot profile, config/robots/NAME.yaml (default paper: the '
                             "paper's robot, three range cones)")
    parser.add_argument('--domain-id', type=int, choices=range(1, 102), metavar='1..101',
                        help='ROS domain of the run (default: one no other run here holds)')
    parser.add_argument('--set', dest='overrides', action='append', default=[],
                        type=node_parameter, metavar='NODE.NAME=VALUE',
                        help='set one node parameter over its params file, e.g. '
                             'planner.escape_source=map (repeatable)')
    add_params_option(parser)
    args = parser.parse_args(argv)
    args.mode = mode
    return args


def main(argv=None, mode='run'):
    """Run one world through the graph (exit 0 only when the goal was reached), or a session."""
    args = parse_args(argv, mode)
    try:
        world = load_world(args.world)
    except WorldError as error:
        print(f'error: {error}', file=sys.stderr)
        return 2
    return RunSession(world, args).execute()


def session_main(argv=None):
    """``fuzzy-apf-nav session WORLD``: the interactive graph; exit 0 unless a node died."""
    return main(argv, mode='session')


if __name__ == '__main__':
    raise SystemExit(main())
