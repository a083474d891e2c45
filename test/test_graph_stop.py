"""The launcher's ``Graph.stop``: every process gets SIGINT at once, each has its own time.

Real child processes stand in for nodes: each writes the time it got SIGINT; one then keeps
running until SIGTERM, as a node that hangs in its shutdown would.
"""

import signal
import subprocess
import sys
import time

from fuzzy_apf_nav.harness.launcher import Graph
from ros_helpers import sigint_default

CHILD = '''
import signal, sys, time
def on_int(signum, frame):
    open(sys.argv[1], "w").write(repr(time.time()))
    if sys.argv[2] == "quick":
        sys.exit(0)
signal.signal(signal.SIGINT, on_int)
open(sys.argv[1] + ".up", "w").write("up")
while True:
    time.sleep(0.01)
'''


def test_stop_signals_every_process_at_once_and_terms_the_one_that_hangs(tmp_path):
    """SIGINT reaches both together; the hanging one gets SIGTERM after its own timeout."""
    graph = Graph({}, tmp_path)
    for name, kind in (('recorder', 'quick'), ('simulator', 'hangs')):
        out = open(tmp_path / f'{name}.log', 'wb')
        proc = subprocess.Popen([sys.executable, '-c', CHILD, str(tmp_path / name), kind],
                                stdout=out, stderr=subprocess.STDOUT,
                                preexec_fn=sigint_default)
        graph.procs[name] = (proc, out)
    deadline = time.monotonic() + 30.0
    while not all((tmp_path / f'{n}.up').exists() for n in graph.procs):
        assert time.monotonic() < deadline, 'children did not start'
        time.sleep(0.01)
    started = time.monotonic()
    graph.stop(timeouts={'recorder': 5.0}, timeout=0.5)
    took = time.monotonic() - started
    interrupted = {n: float((tmp_path / n).read_text()) for n in graph.procs}
    assert abs(interrupted['recorder'] - interrupted['simulator']) < 0.3, interrupted
    assert graph.exit_codes() == {'recorder': 0, 'simulator': -signal.SIGTERM}
    assert 0.5 <= took < 3.0, took
