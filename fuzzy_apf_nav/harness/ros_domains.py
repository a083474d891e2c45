"""ROS domain ids for runs and tests: each one held by one process on this machine at a time.

Parallel runs must never cross-talk, so a run (or a test) takes a ``ROS_DOMAIN_ID`` that no other
process on the machine holds: an exclusive, non-blocking ``flock`` on a lock file per id, kept
until released or the process ends.
"""

import fcntl
import os
from pathlib import Path
import random
import tempfile

#: Domain ids handed out: 1..101 (0 is everyone's default; Linux allows up to 101 here).
DOMAIN_ID_MIN = 1
DOMAIN_ID_MAX = 101

_LOCK_DIR = Path(tempfile.gettempdir()) / 'fuzzy_apf_nav_domains'
_held_domain_locks = {}


def reserve_domain_id() -> int:
    """Return a domain id that no other process on this machine holds, and hold it.

    The start is drawn from the pid and a random number, then ids are tried in turn until an
    exclusive, non-blocking ``flock`` succeeds. The lock lasts until :func:`release_domain_id`
    or the end of this process.
    """
    _LOCK_DIR.mkdir(parents=True, exist_ok=True)
    span = DOMAIN_ID_MAX - DOMAIN_ID_MIN + 1
    start = (os.getpid() + random.randint(DOMAIN_ID_MIN, DOMAIN_ID_MAX)) % span
    for offset in range(span):
        domain_id = DOMAIN_ID_MIN + (start + offset) % span
        if domain_id in _held_domain_locks:
            continue
        lock_file = open(_LOCK_DIR / f'{domain_id}.lock', 'w')
        try:
            fcntl.flock(lock_file, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            lock_file.close()
            continue
        _held_domain_locks[domain_id] = lock_file
        return domain_id
    raise RuntimeError('every ROS domain id 1..101 is held by another test run')


def release_domain_id(domain_id: int) -> None:
    """Give back a domain id taken by :func:`reserve_domain_id` (unknown ids are ignored)."""
    lock_file = _held_domain_locks.pop(domain_id, None)
    if lock_file is not None:
        fcntl.flock(lock_file, fcntl.LOCK_UN)
        lock_file.close()
