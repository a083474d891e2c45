"""colcon builds the package, and every executable resolves and starts as ``ros2 run`` would.

``ros2 run PKG EXE`` looks up PKG's prefix in the ament index (AMENT_PREFIX_PATH) and runs
``<prefix>/lib/PKG/EXE``. This test does the same with ``ament_index_python`` on a fresh colcon
install of a copy of the sources.
"""

import os
from pathlib import Path
import signal
import subprocess
import sys

import pytest

from ros_helpers import installed_env, PACKAGE, release_domain_id, reserve_domain_id, RosTestNode

NODE_EXECUTABLES = ['planner', 'fuzzy_controller', 'pid_controller', 'simulator', 'recorder',
                    'live_view']
CLI_EXECUTABLES = ['navigate', 'fuzzy-apf-nav']


@pytest.fixture
def install(colcon_install):
    """Return the install base of the session's colcon build (conftest.py)."""
    return colcon_install


def resolve(install, executable):
    """Resolve an executable the way ``ros2 run`` does, through the ament index."""
    code = ('import sys; from ament_index_python.packages import get_package_prefix; '
            f'print(get_package_prefix("{PACKAGE}"))')
    env = dict(os.environ, AMENT_PREFIX_PATH=str(install / PACKAGE))
    prefix = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True,
                            text=True, check=True).stdout.strip()
    return Path(prefix) / 'lib' / PACKAGE / executable


def test_install_layout(install):
    """The index marker, package.xml, params files and worlds land in share/."""
    share = install / PACKAGE / 'share'
    assert (share / 'ament_index' / 'resource_index' / 'packages' / PACKAGE).is_file()
    assert (share / PACKAGE / 'package.xml').is_file()
    assert (share / PACKAGE / 'config' / 'planner.yaml').is_file()
    assert (share / PACKAGE / 'worlds' / 'paper_static.yaml').is_file()


@pytest.mark.parametrize('executable', NODE_EXECUTABLES)
def test_node_executable_starts(install, tmp_path, executable):
    """Each node resolves, joins the graph under its name, and exits cleanly on Ctrl-C."""
    path = resolve(install, executable)
    assert path.is_file() and os.access(path, os.X_OK), path
    domain_id = reserve_domain_id()
    args = [str(path)]
    if executable == 'recorder':
        args += ['--ros-args', '-p', f'output:={tmp_path / "bag"}']
    if executable == 'live_view':   # a free port: the default one may be taken
        args += ['--ros-args', '-p', 'port:=0']
    log = open(tmp_path / 'out.log', 'wb')
    proc = subprocess.Popen(args, env=installed_env(install, tmp_path, domain_id),
                            cwd=tmp_path, stdout=log, stderr=subprocess.STDOUT)
    try:
        with RosTestNode(domain_id) as ros:
            joined = ros.spin_until(
                lambda: executable in ros.node.get_node_names() or proc.poll() is not None,
                60.0)
        assert joined and proc.poll() is None, (tmp_path / 'out.log').read_text()
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=15) == 0, (tmp_path / 'out.log').read_text()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        log.close()
        release_domain_id(domain_id)


@pytest.mark.parametrize('executable', CLI_EXECUTABLES)
def test_cli_executable_starts(install, tmp_path, executable):
    """The launcher and the umbrella CLI resolve and answer --help."""
    path = resolve(install, executable)
    args = [str(path)] + (['run', '--help'] if executable == 'fuzzy-apf-nav' else ['--help'])
    result = subprocess.run(args, env=installed_env(install, tmp_path, reserve_domain_id()),
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert 'world' in result.stdout
