"""colcon builds the package, and every executable resolves and starts as ``ros2 run`` would.

``ros2 run PKG EXE`` looks up PKG's prefix in the ament index (AMENT_PREFIX_PATH) and runs
``<prefix>/lib/PKG/EXE``. This test does the same with ``ament_index_python`` on a fresh colcon
install of a copy of the sources.
"""

import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys

import pytest

from ros_helpers import (REPO_ROOT, release_domain_id, reserve_domain_id, ros_env,
                         RosTestNode)

PACKAGE = 'fuzzy_apf_nav'
NODE_EXECUTABLES = ['planner', 'fuzzy_controller', 'pid_controller', 'simulator', 'recorder',
                    'live_view']
CLI_EXECUTABLES = ['navigate', 'fuzzy-apf-nav']
SOURCES = ['package.xml', 'setup.py', 'setup.cfg', 'resource', 'fuzzy_apf_nav', 'sim_world',
           'config', 'launch']


@pytest.fixture(scope='module')
def install(tmp_path_factory):
    """Build a copy of the package with colcon; return the install prefix."""
    base = tmp_path_factory.mktemp('colcon')
    src = base / 'src' / PACKAGE
    for name in SOURCES:
        origin = REPO_ROOT / name
        if origin.is_dir():
            shutil.copytree(origin, src / name,
                            ignore=shutil.ignore_patterns('__pycache__', '*.egg-info'))
        elif origin.exists():
            src.mkdir(parents=True, exist_ok=True)
            shutil.copy2(origin, src / name)
    colcon = Path(sys.executable).with_name('colcon')
    result = subprocess.run(
        [str(colcon), '--log-base', str(base / 'log'), 'build', '--base-paths', str(base / 'src'),
         '--build-base', str(base / 'build'), '--install-base', str(base / 'install')],
        cwd=base, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    return base / 'install'


def installed_env(install, tmp_path, domain_id):
    """Environment of a sourced install: ament index and Python path of the install only."""
    env = ros_env(tmp_path, domain_id)
    prefix = install / PACKAGE
    site = next(prefix.glob('lib/python3*/site-packages'))
    env['AMENT_PREFIX_PATH'] = str(prefix)
    env['PYTHONPATH'] = str(site)
    return env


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
