"""Sector reduction of the sensed points (ours, not the paper's): one obstacle per sector.

The paper sums eq. 3 over the obstacles; the sensed map holds many points per surface, so a
wall's repulsion would grow with the number of returns it gave. :func:`nearest_per_sector`
keeps, of the points within the influence distance, the nearest one in each of ``sectors``
equal angular sectors around the robot, so each sector acts as one obstacle of eq. 3; points
behind the robot's way to its target (more than 90 degrees off) are left out.
"""

import math

import numpy as np


def nearest_per_sector(position, points, radius, sectors, ahead=None):
    """Return the nearest point of ``points`` within ``radius`` in each angular sector.

    With ``ahead`` (a direction (x, y)), only points less than 90 degrees off it count: an
    obstacle already passed (behind the robot's way to its target) no longer repels.
    """
    if not len(points):
        return points
    offsets = points - np.asarray(position, dtype=float)
    distances = np.hypot(offsets[:, 0], offsets[:, 1])
    inside = distances < radius
    if ahead is not None:
        inside &= offsets @ np.asarray(ahead, dtype=float) > 0.0
    if not np.any(inside):
        return points[:0]
    offsets, distances, candidates = offsets[inside], distances[inside], points[inside]
    sector = np.floor((np.arctan2(offsets[:, 1], offsets[:, 0]) + math.pi)
                      / (2.0 * math.pi) * sectors).astype(int) % sectors
    order = np.lexsort((distances, sector))
    first = np.ones(len(order), dtype=bool)
    first[1:] = sector[order][1:] != sector[order][:-1]
    return candidates[order[first]]
