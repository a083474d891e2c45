"""The robot's range sensors: what each cone is (mount, width, range limits, rays, noise).

The paper's robot carries three range sensors, front, left and right (Fig. 8, Fig. 9). Each is
a cone of width ``fov`` mounted on the rim of the disc at ``mount_angle`` in ``base_link``;
readings follow REP 117 (``+inf`` nothing within ``max_range``, ``-inf`` closer than
``min_range``). The simulator casts ``rays`` rays across the cone; ``noise`` and
``publish_every`` are the simulator's too.
"""

from dataclasses import dataclass
import math

#: The three cones' names, in the order the navigation reads them.
SENSOR_NAMES = ('front', 'left', 'right')


@dataclass(frozen=True)
class RangeSensorParams:
    """One range cone: name, mount angle in ``base_link`` (rad), width, range limits, rays."""

    name: str
    mount_angle: float = 0.0
    fov: float = math.pi / 3.0
    min_range: float = 0.02
    max_range: float = 3.0
    rays: int = 9
    noise: float = 0.0
    publish_every: int = 1

    def __post_init__(self):
        """Refuse impossible parameters."""
        if not 0.0 <= self.fov <= 2.0 * math.pi:
            raise ValueError(f'RangeSensorParams.fov: expected 0..2 pi, got {self.fov!r}')
        if not 0.0 <= self.min_range < self.max_range:
            raise ValueError('RangeSensorParams: expected 0 <= min_range < max_range, got '
                             f'{self.min_range!r}, {self.max_range!r}')
        for name in ('rays', 'publish_every'):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise ValueError(f'RangeSensorParams.{name}: expected an integer >= 1, got '
                                 f'{value!r}')
        if not (math.isfinite(self.noise) and self.noise >= 0.0):
            raise ValueError('RangeSensorParams.noise: expected a number >= 0, got '
                             f'{self.noise!r}')


def default_sensors():
    """Return the three default sensors: front (0), left (+pi/3), right (-pi/3)."""
    return (RangeSensorParams('front', 0.0),
            RangeSensorParams('left', math.pi / 3.0),
            RangeSensorParams('right', -math.pi / 3.0))
