"""Fixtures shared by the test modules: ROS domain isolation, managed node processes, colcon."""

import pytest

from ros_helpers import colcon_build, ros_domain, ros_processes  # noqa: F401


@pytest.fixture(scope='session')
def colcon_install(tmp_path_factory):
    """Build the package with colcon once per test session; return the install base."""
    return colcon_build(tmp_path_factory.mktemp('colcon'))
