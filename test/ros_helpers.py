"""Shared helpers that keep ROS 2 tests isolated from each other and from the machine.

- :func:`reserve_domain_id` / :func:`ros_env`: a ``ROS_DOMAIN_ID`` no other test run on this
  machine holds (an exclusive lock file per id), discovery limited to localhost, logs under the
  test's temporary folder.
- :class:`ManagedProcess`: a node started as ``python -m <module> --ros-args ...`` with its
  output in a file, always stopped (SIGINT, then SIGTERM, then SIGKILL) and reaped.
- :class:`RosTestNode`: an rclpy context, node and executor inside the test process on the same
  domain, with :meth:`RosTestNode.spin_until`.
- pytest fixtures :func:`ros_domain` and :func:`ros_processes` (import them into a
  ``conftest.py`` or a test module to use them).
- :func:`colcon_build` / :func:`installed_env`: the package built by colcon from a copy of its
  sources (conftest.py's session fixture ``colcon_install`` builds it once per test session) and
  the environment of that install, sourced.

rclpy is imported lazily, so tests that only need processes or environments do not load it.
"""

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fuzzy_apf_nav.harness.ros_domains import release_domain_id, reserve_domain_id  # noqa: F401

#: The repository root (the folder holding ``fuzzy_apf_nav``), put on child processes' path.
REPO_ROOT = Path(__file__).resolve().parent.parent


def sigint_default():
    """Reset SIGINT to its default action: a ``preexec_fn`` for a child a test sends Ctrl-C to.

    A child of a background job in a non-interactive shell (CI) inherits SIGINT as ignored,
    and a Python child then never raises KeyboardInterrupt.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def ros_env(tmp_path, domain_id: int | None = None) -> dict:
    """Return an environment for child processes isolated on their own ROS domain.

    ``domain_id`` defaults to a fresh :func:`reserve_domain_id`. The child's log folder is
    ``tmp_path/ros_log`` and the repository root is first on its ``PYTHONPATH``.
    """
    if domain_id is None:
        domain_id = reserve_domain_id()
    env = dict(os.environ)
    for stale in ('ROS_LOCALHOST_ONLY', 'ROS_STATIC_PEERS', 'FASTRTPS_DEFAULT_PROFILES_FILE',
                  'FASTDDS_DEFAULT_PROFILES_FILE', 'ROS_DISCOVERY_SERVER'):
        env.pop(stale, None)
    log_dir = Path(tmp_path) / 'ros_log'
    log_dir.mkdir(parents=True, exist_ok=True)
    python_path = [str(REPO_ROOT)] + [p for p in env.get('PYTHONPATH', '').split(os.pathsep) if p]
    env.update({
        'ROS_DOMAIN_ID': str(domain_id),
        'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
        'ROS_LOG_DIR': str(log_dir),
        'PYTHONUNBUFFERED': '1',
        'RMW_IMPLEMENTATION': 'rmw_fastrtps_cpp',
        'PYTHONPATH': os.pathsep.join(python_path),
    })
    return env


#: The package's name, as colcon and the ament index know it.
PACKAGE = 'fuzzy_apf_nav'
#: What a colcon workspace's ``src/fuzzy_apf_nav`` holds: the package, without the tests.
PACKAGE_SOURCES = ('package.xml', 'setup.py', 'setup.cfg', 'resource', 'fuzzy_apf_nav',
                   'sim_world', 'config', 'launch')


def colcon_build(base) -> Path:
    """Build a copy of the package with colcon in workspace ``base``; return the install base.

    The sources are copied into ``base/src/fuzzy_apf_nav``; the build uses the colcon beside
    this Python (the venv's). Fails the calling test with colcon's output if the build fails.
    """
    base = Path(base)
    src = base / 'src' / PACKAGE
    src.mkdir(parents=True, exist_ok=True)
    for name in PACKAGE_SOURCES:
        origin = REPO_ROOT / name
        if origin.is_dir():
            shutil.copytree(origin, src / name,
                            ignore=shutil.ignore_patterns('__pycache__', '*.egg-info'))
        elif origin.exists():
            shutil.copy2(origin, src / name)
    colcon = Path(sys.executable).with_name('colcon')
    result = subprocess.run(
        [str(colcon), '--log-base', str(base / 'log'), 'build', '--base-paths', str(base / 'src'),
         '--build-base', str(base / 'build'), '--install-base', str(base / 'install')],
        cwd=base, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    return base / 'install'


def installed_env(install, tmp_path, domain_id, inherit: bool = False) -> dict:
    """Return the environment of a sourced colcon ``install`` on ``domain_id`` (:func:`ros_env`).

    ``inherit`` false: the ament index and Python path of the install only (what ``ros2 run``
    needs). True, as ``source install/setup.bash`` over an environment that already has ROS: the
    install first, then this environment's ``AMENT_PREFIX_PATH`` and ``PYTHONPATH`` (without the
    repository root) and the ament index of this Python's prefix (the venv's ROS wheels), where
    there is one.
    """
    env = ros_env(tmp_path, domain_id)
    prefix = Path(install) / PACKAGE
    site = next(prefix.glob('lib/python3*/site-packages'))
    ament, python = [str(prefix)], [str(site)]
    if inherit:
        ament += [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
        if (Path(sys.prefix) / 'share' / 'ament_index').is_dir() and sys.prefix not in ament:
            ament.append(sys.prefix)
        python += [p for p in os.environ.get('PYTHONPATH', '').split(os.pathsep)
                   if p and Path(p).resolve() != REPO_ROOT]
    env['AMENT_PREFIX_PATH'] = os.pathsep.join(ament)
    env['PYTHONPATH'] = os.pathsep.join(python)
    return env


def format_param(name: str, value) -> str:
    """Format one ``-p`` argument value as ``name:=value`` (YAML, so lists and bools work)."""
    if isinstance(value, bool):
        text = 'true' if value else 'false'
    elif isinstance(value, str):
        text = value
    elif isinstance(value, (list, tuple)):
        items = []
        for item in value:
            if isinstance(item, str):
                items.append("'" + item.replace("'", "''") + "'")
            elif isinstance(item, bool):
                items.append('true' if item else 'false')
            else:
                items.append(repr(item))
        text = '[' + ', '.join(items) + ']'
    else:
        text = repr(value)
    return f'{name}:={text}'


def param_args(params: dict) -> list:
    """Turn ``{name: value}`` into ``['-p', 'name:=value', ...]`` for ``--ros-args``."""
    args = []
    for name, value in params.items():
        args += ['-p', format_param(name, value)]
    return args


class ManagedProcess:
    """A child Python module run as a ROS node, which is always stopped and reaped.

    The command is ``[sys.executable, '-m', module, *args, '--ros-args', *ros_args]`` (with
    ``-p`` entries made from ``params``); stdout and stderr go to ``log_path``.
    """

    def __init__(self, module: str, env: dict, log_path, *, args=(), ros_args=(),
                 params: dict | None = None, cwd=None):
        """Prepare (not start) the process."""
        self.module = module
        self.env = env
        self.log_path = Path(log_path)
        self.cwd = cwd if cwd is not None else str(REPO_ROOT)
        self.command = [sys.executable, '-m', module, *args, '--ros-args',
                        *param_args(params or {}), *ros_args]
        self.process = None
        self._log_file = None

    def start(self) -> 'ManagedProcess':
        """Start the process (once)."""
        if self.process is not None:
            raise RuntimeError(f'{self.module}: already started')
        self.log_path.parent.mkdir(parents=True, exist_ok=True)
        self._log_file = open(self.log_path, 'wb')
        self.process = subprocess.Popen(
            self.command, env=self.env, cwd=self.cwd, stdin=subprocess.DEVNULL,
            stdout=self._log_file, stderr=subprocess.STDOUT)
        return self

    @property
    def pid(self) -> int:
        """Return the child's process id."""
        return self.process.pid

    @property
    def returncode(self):
        """Return the exit code, or None while it runs."""
        return None if self.process is None else self.process.poll()

    def is_running(self) -> bool:
        """Tell whether the child is started and not yet exited."""
        return self.process is not None and self.process.poll() is None

    def output(self) -> str:
        """Return everything the child printed so far."""
        if not self.log_path.exists():
            return ''
        return self.log_path.read_text(encoding='utf-8', errors='replace')

    def send_signal(self, signum) -> None:
        """Send ``signum`` to the child if it still runs."""
        if self.is_running():
            self.process.send_signal(signum)

    def wait(self, timeout: float):
        """Wait up to ``timeout`` s for the exit; return the exit code (None if still running)."""
        try:
            return self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            return None

    def wait_for_output(self, text: str, timeout: float) -> bool:
        """Wait until ``text`` appears in the output (False on timeout or early exit)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if text in self.output():
                return True
            if not self.is_running():
                return text in self.output()
            time.sleep(0.05)
        return False

    def stop(self, sigint_timeout: float = 10.0, sigterm_timeout: float = 5.0,
             sigkill_timeout: float = 5.0):
        """Stop the child: SIGINT, then SIGTERM, then SIGKILL, each with its timeout; reap it.

        Returns the exit code (negative for a signal, as in ``subprocess``).
        """
        if self.process is None:
            return None
        try:
            for signum, timeout in ((signal.SIGINT, sigint_timeout),
                                    (signal.SIGTERM, sigterm_timeout),
                                    (signal.SIGKILL, sigkill_timeout)):
                if self.process.poll() is not None:
                    break
                self.process.send_signal(signum)
                if self.wait(timeout) is not None:
                    break
            return self.process.wait(timeout=sigkill_timeout)
        finally:
            if self._log_file is not None:
                self._log_file.close()
                self._log_file = None

    def __enter__(self):
        """Start the child."""
        return self.start()

    def __exit__(self, exc_type, exc, traceback):
        """Stop and reap the child, whatever happened in the block."""
        self.stop()
        return False


class RosTestNode:
    """An rclpy context, node and executor in the test process on ``domain_id``.

    Entering sets ``ROS_DOMAIN_ID``, ``ROS_AUTOMATIC_DISCOVERY_RANGE`` and
    ``RMW_IMPLEMENTATION`` in ``os.environ`` (as :func:`ros_env` does for children) and calls
    ``rclpy.init(context=Context(), domain_id=...)`` without signal handlers; leaving destroys
    everything and restores the environment.
    """

    _ENV_KEYS = ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE', 'RMW_IMPLEMENTATION')

    def __init__(self, domain_id: int, node_name: str = 'test_node'):
        """Prepare (not start) the context."""
        self.domain_id = int(domain_id)
        self.node_name = node_name
        self.context = None
        self.node = None
        self.executor = None
        self._saved_env = {}

    def __enter__(self):
        """Create the context, the node and a single-threaded executor."""
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions

        self._saved_env = {key: os.environ.get(key) for key in self._ENV_KEYS}
        os.environ.update({
            'ROS_DOMAIN_ID': str(self.domain_id),
            'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
            'RMW_IMPLEMENTATION': 'rmw_fastrtps_cpp',
        })
        self.context = Context()
        rclpy.init(context=self.context, domain_id=self.domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(self.node_name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        return self

    def spin_once(self, timeout_sec: float = 0.01) -> None:
        """Run at most one ready callback, waiting up to ``timeout_sec``."""
        self.executor.spin_once(timeout_sec=timeout_sec)

    def spin_for(self, duration_sec: float) -> None:
        """Spin for ``duration_sec`` of wall time."""
        deadline = time.monotonic() + duration_sec
        while time.monotonic() < deadline:
            self.spin_once(min(0.01, max(0.0, deadline - time.monotonic())))

    def spin_until(self, predicate, timeout_sec: float, interval_sec: float = 0.01) -> bool:
        """Spin until ``predicate()`` is true (True) or ``timeout_sec`` passes (False)."""
        deadline = time.monotonic() + timeout_sec
        while True:
            if predicate():
                return True
            if time.monotonic() >= deadline:
                return bool(predicate())
            self.spin_once(interval_sec)

    def call(self, client, request, timeout_sec: float = 60.0, resend_sec: float = 5.0):
        """Call an idempotent service through ``client``; return the response (None: none).

        The request is sent again every ``resend_sec`` until one answer arrives. A service
        can take a request before its reply writer has matched this client's reply reader;
        rmw_fastrtps then waits 100 ms and drops the reply ("client will not receive
        response"). That happened with six nodes starting at once on two cores. Only use
        this for requests that may be served twice: parameter reads and sets, and the
        simulator's pause, resume and reset (a second reset only publishes tick 0 again).
        """
        deadline = time.monotonic() + timeout_sec
        if not self.spin_until(client.service_is_ready, timeout_sec):
            return None
        futures = []
        while time.monotonic() < deadline:
            futures.append(client.call_async(request))
            answered = self.spin_until(lambda: any(f.done() for f in futures),
                                       min(resend_sec, max(0.0, deadline - time.monotonic())))
            if answered:
                return next(f for f in futures if f.done()).result()
        return None

    def __exit__(self, exc_type, exc, traceback):
        """Destroy node and executor, shut the context down, restore the environment."""
        try:
            if self.executor is not None:
                self.executor.shutdown(timeout_sec=1.0)
            if self.node is not None:
                self.node.destroy_node()
            if self.context is not None:
                self.context.try_shutdown()
        finally:
            for key, value in self._saved_env.items():
                if value is None:
                    os.environ.pop(key, None)
                else:
                    os.environ[key] = value
        return False


@pytest.fixture
def ros_domain():
    """Yield a domain id reserved for this test, released afterwards."""
    domain_id = reserve_domain_id()
    try:
        yield domain_id
    finally:
        release_domain_id(domain_id)


@pytest.fixture
def ros_processes(tmp_path, ros_domain):
    """Yield ``start(module, **kwargs) -> ManagedProcess`` on the test's domain.

    Keyword arguments are those of :class:`ManagedProcess` (``env`` and ``log_path`` default to
    the test's isolated environment and ``tmp_path/<module>-<n>.log``). Every process started is
    stopped and reaped at teardown, also when the test failed.
    """
    started = []
    env = ros_env(tmp_path, ros_domain)

    def start(module, **kwargs):
        kwargs.setdefault('env', env)
        kwargs.setdefault('log_path', tmp_path / f'{module.rsplit(".", 1)[-1]}-{len(started)}.log')
        process = ManagedProcess(module, **kwargs)
        started.append(process)
        return process.start()

    start.env = env
    start.domain_id = ros_domain
    try:
        yield start
    finally:
        for process in reversed(started):
            process.stop()


class SimStatus:
    """``/sim/status`` as a test sees it: the simulator's values and each goal's record.

    ``simulator`` holds the status ``simulator``'s values with ``outcome`` (its message);
    ``goals`` maps each goal number to its record (status ``goal N``) with ``outcome``.
    """

    def __init__(self, ros):
        """Subscribe ``/sim/status`` on the :class:`RosTestNode` ``ros``."""
        from diagnostic_msgs.msg import DiagnosticArray

        from fuzzy_apf_nav.ros.node_tools import RELIABLE_QOS

        self.ros = ros
        self.simulator, self.goals = {}, {}
        ros.node.create_subscription(DiagnosticArray, '/sim/status', self.on_status,
                                     RELIABLE_QOS)

    def on_status(self, msg):
        """Keep the simulator's values and every goal's record (outcome = message)."""
        from fuzzy_apf_nav.reporting.run_summary import parse_value

        for status in msg.status:
            values = {kv.key: parse_value(kv.value) for kv in status.values}
            values['outcome'] = status.message
            if status.name == 'simulator':
                self.simulator = values
            elif status.name.startswith('goal '):
                self.goals[int(status.name.split()[1])] = values
