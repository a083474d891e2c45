"""The nodes' executor (``ros.executor``), the e-stop's two subscriptions under it, and Ctrl-C.

The e-stop input is checked with real publishers, latched and volatile, on a domain of its
own, the node spinning on the executor the package's nodes spin on. Ctrl-C and SIGTERM are
sent to real processes at each stage of a node's life (``ros.node_signals``, ``nodes.entry``).
"""

import os
import signal
import subprocess
import sys
import time

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Bool

from fuzzy_apf_nav.ros.executor import make_executor, takes_events
from fuzzy_apf_nav.ros.lean_node import LeanNode
from fuzzy_apf_nav.ros.node_tools import EmergencyStop
from ros_helpers import release_domain_id, reserve_domain_id, ros_env, sigint_default

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
VOLATILE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


@pytest.fixture()
def context():
    """An rclpy context on a domain of its own."""
    domain = reserve_domain_id()
    context = rclpy.Context()
    rclpy.init(args=[], context=context, domain_id=domain,
               signal_handler_options=SignalHandlerOptions.NO)
    try:
        yield context
    finally:
        rclpy.try_shutdown(context=context)
        release_domain_id(domain)


def test_the_nodes_spin_on_the_events_executor_but_where_it_cannot(context):
    """Nodes without guard conditions or message-info callbacks take the events executor."""
    plain = LeanNode('plain', context=context)
    EmergencyStop(plain)
    assert takes_events(plain)
    assert type(make_executor(context)).__name__ != 'SingleThreadedExecutor'
    with_info = LeanNode('with_info', context=context)
    with_info.create_subscription(Bool, 'x', lambda msg, info: None, VOLATILE)
    assert not takes_events(with_info)
    guarded = LeanNode('guarded', context=context)
    guarded.create_guard_condition(lambda: None)
    assert not takes_events(guarded)
    assert isinstance(make_executor(context, events=False), SingleThreadedExecutor)
    for node in (plain, with_info, guarded):
        node.destroy_node()


def spin_until(executor, predicate, seconds):
    """Spin ``executor`` until ``predicate()`` or ``seconds`` pass; return the predicate."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and not predicate():
        executor.spin_once(timeout_sec=0.05)
    return predicate()


def test_emergency_stop_on_the_events_executor_latched_and_volatile(context):
    """A late node learns a latched True; a latched publisher's quick False, True, False
    (each sample taken twice) give exactly those changes, none undone by a late copy; a
    volatile publisher engages and releases it too."""
    source = rclpy.create_node('estop_source', context=context)
    latched = source.create_publisher(Bool, 'emergency_stop', LATCHED)
    latched.publish(Bool(data=True))
    node = LeanNode('estop_reader', context=context)
    changes = []
    estop = EmergencyStop(node, on_change=changes.append)
    executor = make_executor(context)
    executor.add_node(node)
    executor.add_node(source)
    try:
        assert spin_until(executor, lambda: estop.engaged, 20.0), 'latched state not learnt'
        assert spin_until(executor, lambda: latched.get_subscription_count() >= 2, 20.0)
        latched.publish(Bool(data=False))
        latched.publish(Bool(data=True))
        latched.publish(Bool(data=False))
        spin_until(executor, lambda: False, 1.0)
        assert not estop.engaged and changes == [True, False, True, False]
        volatile = source.create_publisher(Bool, 'emergency_stop', VOLATILE)
        assert spin_until(executor, lambda: volatile.get_subscription_count() >= 1, 20.0)
        volatile.publish(Bool(data=True))
        assert spin_until(executor, lambda: estop.engaged, 5.0)
        volatile.publish(Bool(data=False))
        assert spin_until(executor, lambda: not estop.engaged, 5.0)
        assert changes == [True, False, True, False, True, False]
    finally:
        executor.shutdown()
        node.destroy_node()
        source.destroy_node()


def _ctrl_c(command, env, gaps=(), first_line=None):
    """Start ``command`` with SIGINT at its default, and once it printed its first line (which
    must be ``first_line`` if given) send SIGINT, then one more after each of ``gaps``
    seconds; return its exit code and its whole output."""
    node = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, preexec_fn=sigint_default)
    try:
        line = node.stdout.readline()
        assert line if first_line is None else line == first_line, line
        node.send_signal(signal.SIGINT)
        for gap in gaps:
            time.sleep(gap)
            node.send_signal(signal.SIGINT)
        output = line + node.communicate(timeout=20.0)[0]
    finally:
        node.kill()
    return node.returncode, output


def _env_with_module(tmp_path, name, text):
    """Return a child environment (``ros_env``) in which module ``name`` holds ``text``."""
    (tmp_path / f'{name}.py').write_text(text)
    env = ros_env(tmp_path)
    env['PYTHONPATH'] = os.pathsep.join([str(tmp_path), env['PYTHONPATH']])
    return env


@pytest.mark.parametrize('gap', [0.0, 0.03, 0.1])
def test_a_node_pressed_ctrl_c_twice_still_exits_0(tmp_path, gap):
    """Two SIGINTs ``gap`` seconds apart (a second Ctrl-C, or a launcher's beside the
    terminal's) end a real node process with exit code 0 and no traceback; before, the second
    one, coming during the shutdown, ended it by SIGINT (-2)."""
    code, output = _ctrl_c([sys.executable, '-m', 'fuzzy_apf_nav.nodes.pid_controller'],
                           ros_env(tmp_path), gaps=[gap])
    assert code == 0, output
    assert 'Traceback' not in output, output


#: A node spun until a timer raises KeyboardInterrupt (as Ctrl-C does), then sent SIGTERM and
#: SIGINT: they must change nothing once the spin has ended.
_SIGNALS_AFTER_THE_SPIN = '''
import os, signal, time
import rclpy
from fuzzy_apf_nav.ros.executor import spin_until_shutdown
from fuzzy_apf_nav.ros.lean_node import LeanNode

rclpy.init()
node = LeanNode('quiet_after_spin')

def interrupt():
    raise KeyboardInterrupt

node.create_timer(0.05, interrupt)
try:
    spin_until_shutdown(node)
except KeyboardInterrupt:
    print('spin ended by KeyboardInterrupt')
os.kill(os.getpid(), signal.SIGTERM)
os.kill(os.getpid(), signal.SIGINT)
time.sleep(0.3)
print('context ok:', rclpy.ok())
'''


def test_once_the_spin_ends_signals_no_longer_reach_rclpy(tmp_path):
    """After :func:`spin_until_shutdown` ends, a SIGTERM or SIGINT does nothing: rclpy's signal
    thread, which would trigger the executor's guard condition while the executor is freed (a
    SIGSEGV now and then), has ended. Before, the SIGTERM reached it and it shut the context
    down, and the SIGINT raised KeyboardInterrupt."""
    done = subprocess.run([sys.executable, '-c', _SIGNALS_AFTER_THE_SPIN], env=ros_env(tmp_path),
                          capture_output=True, text=True, timeout=30.0)
    output = done.stdout + done.stderr
    assert done.returncode == 0, output
    assert 'spin ended by KeyboardInterrupt' in output
    assert 'context ok: True' in output, output


#: A node module whose construction is interrupted inside a string ``exec``, as a Ctrl-C is
#: while a dataclass or a named tuple is built.
_INTERRUPTED_NODE = '''
import sys
from fuzzy_apf_nav.ros.lean_node import LeanNode
from fuzzy_apf_nav.ros.node_tools import run


class Interrupted(LeanNode):
    def __init__(self):
        super().__init__('interrupted')
        exec('raise KeyboardInterrupt')


if __name__ == '__main__':
    sys.exit(run(Interrupted))
'''


def test_a_ctrl_c_inside_a_string_exec_still_exits_0_under_python_m(tmp_path):
    """``python -m``: CPython 3.12 records a KeyboardInterrupt leaving a string ``exec`` as
    unhandled even though ``run`` handles it, and ended the process by SIGINT (-2) after it
    returned 0."""
    done = subprocess.run([sys.executable, '-m', 'interrupted_node'],
                          env=_env_with_module(tmp_path, 'interrupted_node', _INTERRUPTED_NODE),
                          capture_output=True, text=True, timeout=30.0)
    assert done.returncode == 0, done.stdout + done.stderr
    assert 'Traceback' not in done.stderr, done.stderr


#: A node module whose import takes long (as the planner's scipy does), saying when it began.
_SLOW_TO_IMPORT = '''
import sys
import time
print('importing', flush=True)
time.sleep(30.0)


def main(args=None):
    return 3
'''


def test_a_ctrl_c_while_a_node_still_imports_exits_0(tmp_path):
    """A node's console script (``nodes.entry``, as ``ros2 run`` starts it) stopped by Ctrl-C
    while it still imports the node's modules exits 0 with no traceback; a script that imported
    the node's module itself printed the import's traceback and died by SIGINT (-2)."""
    script = ('import sys\nfrom fuzzy_apf_nav.nodes.entry import node_entry\n'
              "sys.exit(node_entry('slow_node')())\n")
    code, output = _ctrl_c([sys.executable, '-c', script],
                           _env_with_module(tmp_path, 'slow_node', _SLOW_TO_IMPORT),
                           first_line='importing\n')
    assert code == 0, output
    assert 'Traceback' not in output, output


#: Ctrl-C and SIGTERM at each stage of a node's life, without rclpy: each line says what
#: happened.
_SIGNAL_STAGES = '''
import os, signal, time
from fuzzy_apf_nav.ros.node_signals import interrupt_once, quiet_signals, settle_before_exit

def send(*signums):
    for signum in signums:
        os.kill(os.getpid(), signum)
    time.sleep(0.1)

interrupt_once()
for attempt in range(2):
    try:
        send(signal.SIGINT)
        print('SIGINT raised nothing')
    except KeyboardInterrupt:
        print('SIGINT raised KeyboardInterrupt')
quiet_signals()
send(signal.SIGINT, signal.SIGTERM)
print('quiet: still running')
settle_before_exit()
send(signal.SIGINT, signal.SIGTERM)
print('settled: still running', signal.getsignal(signal.SIGINT) is signal.SIG_IGN)
'''


def test_only_the_first_ctrl_c_raises_and_a_quieted_node_takes_every_signal(tmp_path):
    """The first SIGINT raises KeyboardInterrupt and a second one nothing; once quieted,
    SIGINT and SIGTERM change nothing, and after the settling they are ignored, with nothing
    written to stderr (a second SIGINT pending when SIGINT was set to SIG_IGN printed "Signal 2
    ignored due to race condition")."""
    done = subprocess.run([sys.executable, '-c', _SIGNAL_STAGES], capture_output=True, text=True,
                          timeout=30.0)
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.splitlines() == [
        'SIGINT raised KeyboardInterrupt', 'SIGINT raised nothing', 'quiet: still running',
        'settled: still running True'], done.stdout + done.stderr
    assert done.stderr == ''
