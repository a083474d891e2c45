"""Fixtures shared by the test modules: ROS domain isolation, node processes, colcon, a run.

``make test`` runs the suite on two pytest-xdist workers (``--dist loadfile``: a module's tests,
and so its module fixtures, on one worker). The session's colcon build and its ``paper_static``
run are made once for all workers (:func:`made_once`), not once per worker.
"""

import fcntl
import json
import os
from pathlib import Path
import subprocess
import sys

import pytest

from ros_helpers import colcon_build, release_domain_id, reserve_domain_id, ros_env
from ros_helpers import ros_domain, ros_processes  # noqa: F401

#: Every child process a test starts prints its Python threads' stacks if a fatal signal ends
#: it: a SIGSEGV in a node is otherwise only the exit code -11 in the report.
os.environ.setdefault('PYTHONFAULTHANDLER', '1')


def made_once(tmp_path_factory, name, make):
    """Return ``make(folder)`` (JSON-able), made once by whichever worker of the run asks first.

    The workers of one xdist run share the parent of their base temporary folders; the first
    takes an exclusive lock there, makes the value in ``folder`` and writes it beside; the
    others wait on the lock and read it. Without xdist the value is made here, as before. A
    ``make`` that fails writes nothing, so the next worker tries again (and fails the same).
    """
    base = tmp_path_factory.getbasetemp()
    root = base.parent if os.environ.get('PYTEST_XDIST_WORKER') else base
    folder, made = root / name, root / f'{name}.json'
    with open(root / f'{name}.lock', 'w') as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if made.exists():
            return json.loads(made.read_text())
        folder.mkdir(exist_ok=True)
        value = make(folder)
        made.write_text(json.dumps(value))
        return value


@pytest.fixture(scope='session')
def colcon_install(tmp_path_factory):
    """Build the package with colcon once per test run; return the install base."""
    return Path(made_once(tmp_path_factory, 'colcon', lambda base: str(colcon_build(base))))


@pytest.fixture(scope='session')
def paper_static_run(tmp_path_factory):
    """Run ``fuzzy-apf-nav run paper_static`` (``make demo``) once per test run.

    Returns ``(completed process, run folder)``; the tests that read it must not change it
    but for folders of their own inside it (the report's ``report/``).
    """
    def make(runs):
        domain_id = reserve_domain_id()
        try:
            result = subprocess.run(
                [sys.executable, '-m', 'fuzzy_apf_nav.cli', 'run', 'paper_static',
                 '--runs-dir', str(runs), '--wall-timeout', '300'],
                env=ros_env(runs, domain_id), capture_output=True, text=True, timeout=420)
        finally:
            release_domain_id(domain_id)
        folders = sorted(p for p in runs.iterdir() if p.name.startswith('paper_static-'))
        assert len(folders) == 1, result.stdout + result.stderr
        return {'args': result.args, 'returncode': result.returncode, 'stdout': result.stdout,
                'stderr': result.stderr, 'run_dir': str(folders[0])}

    made = made_once(tmp_path_factory, 'paper_static_run', make)
    result = subprocess.CompletedProcess(made['args'], made['returncode'], made['stdout'],
                                         made['stderr'])
    return result, Path(made['run_dir'])
