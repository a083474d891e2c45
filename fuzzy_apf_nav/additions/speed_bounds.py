"""The speed bound and the speed floor of the collision avoidance (ours, not in the paper).

Both act in mode ``fuzzy`` of ``pipeline/avoidance_step.py`` on the forward speed of the
section VII blend, from the three cones' readings:

- the bound (:func:`speed_cap`): ``v`` at most :func:`contact_speed` with ``time_gap``: no cone's
  return is closed on within ``time_gap`` seconds (up to ``contact_margin``);
- the floor (:func:`speed_floor`): while no cone reads within the fuzzy set's
  ``possible_full``, ``v`` at least the tracker's speed, up to :func:`contact_speed` with
  ``floor_gap``.

A NaN reading is an obstacle at the rim (``robot.sensors.reading_or_rim``): it bounds the speed
to 0 and defeats the floor.
"""

from dataclasses import dataclass
import math

from fuzzy_apf_nav.basics.schema import check_settings, setting
from fuzzy_apf_nav.robot.sensors import reading_or_rim, SENSOR_NAMES


@dataclass(frozen=True)
class SpeedBoundSettings:
    """The time gaps and the margin of the speed bound and the speed floor."""

    time_gap: float = setting(
        0.3, 'mode fuzzy: forward speed at most range / time_gap toward what any cone sees '
        '(0: off)', 's', low=0.0, high=10.0)
    contact_margin: float = setting(
        0.06, 'mode fuzzy: the speed bound keeps this far from what a cone reads', 'm',
        low=0.0, high=1.0)
    floor_gap: float = setting(
        1.0, 'mode fuzzy: while no cone reads within possible_full, the speed stays at least '
        "the tracker's, up to range / floor_gap (0: off)", 's', low=0.0, high=10.0)

    def __post_init__(self):
        """Refuse values outside the schemas' ranges."""
        check_settings(self)


def contact_speed(ranges, geometry, time_gap, margin=0.0):
    """Return the highest forward speed that closes on no cone's return within ``time_gap``.

    A return at range ``r`` in a cone mounted at ``m`` (width ``fov``) may lie anywhere across
    the cone; driving forward at ``v`` closes on it at most at ``v cos(max(0, |m| - fov/2))``
    (``v`` for the front cone, ``0.87 v`` for the side cones at 60 degrees). So
    ``v <= (r - margin) / (time_gap cos(...))`` keeps the robot ``time_gap`` seconds from
    coming within ``margin`` of what any cone sees. The margin is for what the cone's reading
    overstates: a post touching the body between two cones is seen by neither cone's nearest
    ray, only by rays that hit its side farther out. REP 117: ``-inf`` (closer than the
    minimum range) and NaN (no valid reading, :func:`reading_or_rim`) count as 0, ``+inf``
    (nothing in range) sets no bound, nor does a cone that looks backward
    (``|m| - fov/2 >= 90`` degrees). ``inf`` when nothing bounds the speed.
    """
    cap = math.inf
    for name in SENSOR_NAMES:
        reading = reading_or_rim(ranges[name])
        if reading == math.inf:
            continue
        nearest = max(0.0, abs(math.remainder(geometry.mounts[name], 2.0 * math.pi))
                      - 0.5 * geometry.fov)
        if nearest >= 0.5 * math.pi:
            continue
        cap = min(cap, max(0.0, reading - margin) / (time_gap * math.cos(nearest)))
    return cap


def speed_cap(settings, ranges, geometry):
    """Return the speed bound: :func:`contact_speed` with ``time_gap`` (``inf`` with 0: off)."""
    if settings.time_gap <= 0.0:
        return math.inf
    return contact_speed(ranges, geometry, settings.time_gap, settings.contact_margin)


def speed_floor(settings, tracker_speed, ranges, geometry, possible_full):
    """Return the speed floor (-inf when off or a cone reads below ``possible_full``).

    ``min(tracker_speed, contact_speed(ranges, floor_gap))``; a NaN reading counts as 0, so
    it too leaves no floor.
    """
    if settings.floor_gap <= 0.0:
        return -math.inf
    for name in SENSOR_NAMES:
        if reading_or_rim(ranges[name]) < possible_full:     # -inf and NaN too
            return -math.inf
    return min(tracker_speed, contact_speed(ranges, geometry, settings.floor_gap,
                                            settings.contact_margin))
