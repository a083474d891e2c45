"""A planar laser scan, ROS-free: its ray layout and the readings taken from it.

The shared convention (``scan_angles``): a full-circle scan (``fov >= 2*pi``) has ``rays``
rays at ``-pi + k * 2*pi / rays`` relative to its mount; a narrower one has ``rays`` rays
evenly from ``-fov/2`` to ``+fov/2``, both ends included (one ray: just ``0``). A
``sensor_msgs/LaserScan`` carries ``angle_min`` (the first angle), ``angle_increment`` (the
spacing, ``0.0`` for one ray), ``angle_max`` (the last angle), ``range_min``/``range_max`` and
REP 117 ranges (``+inf`` nothing within ``range_max``, ``-inf`` closer than ``range_min``, NaN
invalid).
"""

from dataclasses import dataclass
import math

import numpy as np

#: A fov at least this wide is a full circle (its last ray is not its first one again).
FULL_CIRCLE = 2.0 * math.pi - 1e-9


def scan_angles(params):
    """Return the ray angles (rad, relative to the mount) of a scan with ``params``.

    ``params`` is anything with ``fov`` (rad) and ``rays`` (int >= 1), e.g. ``ScanParams``.
    Full circle (``fov >= 2*pi - 1e-9``): ``-pi + k * 2*pi / rays``, ``k = 0 .. rays-1``;
    otherwise ``rays`` angles evenly from ``-fov/2`` to ``+fov/2`` inclusive; one ray: ``[0]``.
    """
    rays = int(params.rays)
    fov = float(params.fov)
    if rays < 1:
        raise ValueError(f'scan_angles: expected rays >= 1, got {rays!r}')
    if fov >= FULL_CIRCLE:
        return -math.pi + np.arange(rays) * (2.0 * math.pi / rays)
    if rays == 1:
        return np.zeros(1)
    return np.linspace(-fov / 2.0, fov / 2.0, rays)


@dataclass
class Scan:
    """One scan, as a ``LaserScan`` carries it, with its mount in ``base_link``.

    ``ranges[k]`` is the REP 117 reading (m) of the ray at ``angle_min + k * angle_increment``
    (rad, relative to the mount); ``mount`` is ``(x, y, yaw)`` of the scan frame in
    ``base_link`` (m, m, rad).
    """

    angle_min: float
    angle_increment: float
    ranges: np.ndarray
    range_min: float
    range_max: float
    mount: tuple = (0.0, 0.0, 0.0)
