"""Fixtures shared by the test modules: ROS domain isolation, node processes, colcon, a run.

Also the grouping ``make test`` runs the suite with on two workers (pytest-xdist,
``--dist loadgroup``): the tests of one module go to one worker, so a module's fixtures are made
once, and every test that takes one of :data:`SHARED_FIXTURES` goes to that fixture's group, so
the session's colcon build and its ``paper_static`` run are made once too.
"""

import subprocess
import sys

import pytest

from ros_helpers import colcon_build, release_domain_id, reserve_domain_id, ros_env
from ros_helpers import ros_domain, ros_processes  # noqa: F401

#: Session fixtures too costly to make once per worker: the tests taking one share its group.
SHARED_FIXTURES = ('colcon_install', 'paper_static_run')


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """Give every test its xdist group: a shared fixture's name, else its module's name."""
    for item in items:
        shared = [name for name in SHARED_FIXTURES if name in item.fixturenames]
        item.add_marker(pytest.mark.xdist_group(shared[0] if shared else item.module.__name__))


@pytest.fixture(scope='session')
def colcon_install(tmp_path_factory):
    """Build the package with colcon once per test session; return the install base."""
    return colcon_build(tmp_path_factory.mktemp('colcon'))


@pytest.fixture(scope='session')
def paper_static_run(tmp_path_factory):
    """Run ``fuzzy-apf-nav run paper_static`` (``make demo``) once per test session.

    Returns ``(completed process, run folder)``; the tests that read it must not change it
    but for folders of their own inside it (the report's ``report/``).
    """
    runs = tmp_path_factory.mktemp('runs')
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
    return result, folders[0]
