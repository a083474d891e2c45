"""The approach alarm of the collision avoidance (ours, not in the paper).

A side cone whose reading falls faster than the commanded motion explains raises it
(:class:`ApproachAlarm`); while it holds, mode ``fuzzy`` of ``pipeline/avoidance_step.py``
keeps the forward speed at least ``min(approach_speed, speed bound)``
(:func:`keeps_speed`). It is meant for a mover coming closer by itself, which hits a
slow robot from the side or from behind where no cone looks. It also rises while the robot
brakes beside a surface (its speed lags the command, so the surface closes faster than the
command says) and when a turn sweeps a cone onto a nearer surface; docs/experiments.md has
what it does on the bench.
"""

from dataclasses import dataclass
import math

from fuzzy_apf_nav.basics.schema import check_settings, setting


@dataclass(frozen=True)
class ApproachSettings:
    """When the approach alarm rises, how long it holds and the speed it keeps."""

    approach_speed: float = setting(
        0.6, 'mode fuzzy: for approach_hold after a side reading fell faster than the commanded '
        'motion explains, drive at least this fast, up to the speed bound (0: off)', 'm/s',
        low=0.0, high=10.0)
    approach_margin: float = setting(
        0.05, "mode fuzzy: a side reading's fall beyond what the commanded motion explains that "
        'raises the approach alarm', 'm', low=0.0, high=3.0)
    approach_hold: float = setting(1.0, 'mode fuzzy: how long the approach alarm holds',
                                   's', low=0.0, high=60.0)
    approach_window: float = setting(
        0.3, "mode fuzzy: the approach alarm compares a side cone's reading with the one this "
        'long before', 's', low=0.0, high=10.0)
    approach_reach: float = setting(
        1.5, 'mode fuzzy: only side readings nearer than this raise the approach alarm', 'm',
        low=0.0, high=20.0)
    approach_front: float = setting(
        0.5, 'mode fuzzy: the approach alarm speeds the robot up only while the front cone '
        'reads beyond this', 'm', low=0.0, high=20.0)

    def __post_init__(self):
        """Refuse values outside the schemas' ranges."""
        check_settings(self)


class ApproachAlarm:
    """Whether a side cone's reading falls faster than the commanded motion explains.

    Keeps, per tick, the side cones' readings and the most a static surface would have come
    closer since the tick before if the robot drove as commanded: ``commanded * dt + radius
    |d yaw|`` (``commanded``, set by the caller, is the forward speed it sent last). The alarm
    rises when a reading nearer than ``approach_reach`` is lower than the one
    ``approach_window`` seconds before by more than the sum of those over the window plus
    ``approach_margin``, and holds for ``approach_hold`` seconds. A time that does not increase
    starts the record afresh. Readings that are not finite (``+-inf``, NaN) raise nothing.
    """

    SIDES = ('left', 'right')

    def __init__(self, radius):
        """Start with no record, for a robot of ``radius`` (m: the sensors' rim)."""
        self.radius = float(radius)
        self.commanded = 0.0
        self.history = []      # (t, {side: reading}, most a static surface closed since before)
        self.until = -math.inf
        self._last = None      # (t, yaw) of the previous tick

    def update(self, t, yaw, ranges, settings):
        """Add the tick at time ``t`` (s); return True while the alarm holds.

        ``settings`` is an :class:`ApproachSettings` (read every tick: a change applies at once).
        """
        t = float(t)
        if self._last is None or not t > self._last[0]:
            self.history.clear()
            self.until = -math.inf
            closed = 0.0
        else:
            closed = (abs(self.commanded) * (t - self._last[0])
                      + self.radius * abs(math.remainder(yaw - self._last[1], 2.0 * math.pi)))
        self._last = (t, yaw)
        self.history.append((t, {side: float(ranges[side]) for side in self.SIDES}, closed))
        window = settings.approach_window
        while len(self.history) > 1 and t - self.history[1][0] >= window - 1e-9:
            self.history.pop(0)
        then, before, _ = self.history[0]
        if t - then >= window - 1e-9:
            own = sum(h[2] for h in self.history[1:])
            now = self.history[-1][1]
            for side in self.SIDES:
                if (math.isfinite(before[side]) and math.isfinite(now[side])
                        and now[side] < settings.approach_reach
                        and before[side] - now[side] > own + settings.approach_margin):
                    self.until = t + settings.approach_hold
        return t <= self.until + 1e-9


def keeps_speed(settings, desired, ranges):
    """Return True if a holding alarm keeps the speed up this tick.

    That is while the setpoint ``desired`` (vx, vy) asks for motion and the front cone reads
    beyond ``approach_front`` (NaN does not); the speed kept is then at least
    ``min(approach_speed, speed bound)``.
    """
    return (math.hypot(desired[0], desired[1]) > 0.0
            and float(ranges['front']) > settings.approach_front)
