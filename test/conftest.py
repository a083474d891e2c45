"""Fixtures shared by the test modules: ROS domain isolation, node processes, colcon, a run."""

import subprocess
import sys

import pytest

from ros_helpers import colcon_build, release_domain_id, reserve_domain_id, ros_env
from ros_helpers import ros_domain, ros_processes  # noqa: F401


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
