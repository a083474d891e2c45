"""Where the package's data files are: params files and worlds, installed or in a source tree.

Also :func:`import_in_background`: a library a process will need later, loaded while it waits.
"""

import importlib
from pathlib import Path
import threading

PACKAGE = 'fuzzy_apf_nav'
SOURCE_ROOT = Path(__file__).resolve().parents[2]


def import_in_background(*modules):
    """Import ``modules`` in a daemon thread, in order; return the thread.

    For a library a process needs later but not to start (the planner's scipy for its first
    escape, the launcher's matplotlib for the plot): the process starts without waiting for
    it, and a later ``import`` of the same module waits until this one is done (Python's
    per-module import lock), so nothing is imported twice or used half-loaded.
    """
    def load():
        for module in modules:
            importlib.import_module(module)

    thread = threading.Thread(target=load, name='import_in_background', daemon=True)
    thread.start()
    return thread


def share_directory():
    """Return the package's share directory when installed with colcon/ament, else None."""
    try:
        from ament_index_python.packages import get_package_share_directory, \
            PackageNotFoundError
    except ImportError:
        return None
    try:
        return Path(get_package_share_directory(PACKAGE))
    except (PackageNotFoundError, ValueError, LookupError, OSError):
        return None


def config_file(name):
    """Path of ``config/<name>.yaml``: the source tree's when present, else the installed one."""
    candidates = [SOURCE_ROOT / 'config' / f'{name}.yaml']
    share = share_directory()
    if share is not None:
        candidates.append(share / 'config' / f'{name}.yaml')
    for path in candidates:
        if path.is_file():
            return path
    raise FileNotFoundError(f'params file {name}.yaml not found in: '
                            + ', '.join(str(p.parent) for p in candidates))
