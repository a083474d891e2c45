"""Where the package's data files are: params files and worlds, installed or in a source tree."""

from pathlib import Path

PACKAGE = 'fuzzy_apf_nav'
SOURCE_ROOT = Path(__file__).resolve().parents[2]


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
