"""The robot's range sensors: what each cone is (mount, width, range limits, rays, noise).

The paper's robot carries three range sensors, front, left and right (Fig. 8, Fig. 9). Each is
a cone of width ``fov`` mounted on the rim of the disc at ``mount_angle`` in ``base_link``;
readings follow REP 117 (``+inf`` nothing within ``max_range``, ``-inf`` closer than
``min_range``). The simulator casts ``rays`` rays across the cone; ``noise`` and
``publish_every`` are the simulator's too.

Each field's schema (``basics/schema.py``) is also its node parameter, declared per cone as
``sensors.<name>.<field>`` (``ros/robot_parameters.py``), the cone's own values the defaults.

A robot may also carry a planar laser scanner (:class:`ScanParams`, off by default): ``rays``
rays over ``fov`` from a mount in ``base_link``, laid out by ``robot.scan.scan_angles``, its
node parameters ``sensors.scan.<field>``.
"""

from dataclasses import dataclass
import math

from fuzzy_apf_nav.basics.schema import check_settings, setting

#: The three cones' names, in the order the navigation reads them.
SENSOR_NAMES = ('front', 'left', 'right')


@dataclass(frozen=True)
class RangeSensorParams:
    """One range cone: name, mount angle in ``base_link`` (rad), width, range limits, rays."""

    name: str
    mount_angle: float = setting(0.0, 'direction of the cone in base_link', 'rad',
                                 low=-math.pi, high=math.pi, read_only=True)
    fov: float = setting(math.pi / 3.0, 'width of the cone', 'rad', low=0.0,
                         high=2.0 * math.pi, read_only=True)
    min_range: float = setting(0.02, 'below this the reading is -inf', 'm', low=0.0,
                               high=100.0, read_only=True)
    max_range: float = setting(3.0, 'beyond this the reading is +inf', 'm', low=0.001,
                               high=100.0, read_only=True)
    rays: int = setting(9, 'rays cast across the cone', low=1, high=1000, read_only=True)
    noise: float = setting(0.0, 'std of Gaussian noise on a finite return, 0 = none', 'm',
                           low=0.0, high=10.0, read_only=True)
    publish_every: int = setting(1, 'publish on every k-th tick', low=1, high=1000,
                                 read_only=True)

    def __post_init__(self):
        """Refuse a value outside its schema, and a ``min_range`` not below ``max_range``."""
        check_settings(self)
        if not self.min_range < self.max_range:
            raise ValueError('RangeSensorParams: expected min_range < max_range, got '
                             f'{self.min_range!r}, {self.max_range!r}')


@dataclass(frozen=True)
class ScanParams:
    """A planar laser scanner (``sensor_msgs/LaserScan``): mount, field of view, rays, limits.

    ``enabled`` False (the default): the robot has none. The scan frame ``frame_id`` sits at
    ``(mount_x, mount_y)`` in ``base_link``, its x axis at ``mount_angle``; ranges are measured
    from that point. The rays' angles relative to the mount are ``robot.scan.scan_angles``
    (a full circle for ``fov`` >= 2 pi). REP 117 as the cones'; ``noise`` and
    ``publish_every`` are the simulator's.
    """

    enabled: bool = setting(False, 'simulate and publish a LaserScan on scan', read_only=True)
    mount_x: float = setting(0.0, 'x of the scan frame in base_link', 'm', low=-10.0,
                             high=10.0, read_only=True)
    mount_y: float = setting(0.0, 'y of the scan frame in base_link', 'm', low=-10.0,
                             high=10.0, read_only=True)
    mount_angle: float = setting(0.0, 'direction of the scan frame\'s x axis in base_link',
                                 'rad', low=-math.pi, high=math.pi, read_only=True)
    fov: float = setting(2.0 * math.pi, 'field of view (2 pi: a full circle)', 'rad',
                         low=0.0, high=2.0 * math.pi, read_only=True)
    rays: int = setting(360, 'rays per scan', low=1, high=10000, read_only=True)
    min_range: float = setting(0.05, 'below this the reading is -inf', 'm', low=0.0,
                               high=100.0, read_only=True)
    max_range: float = setting(3.5, 'beyond this the reading is +inf', 'm', low=0.001,
                               high=100.0, read_only=True)
    noise: float = setting(0.0, 'std of Gaussian noise on a finite return, 0 = none', 'm',
                           low=0.0, high=10.0, read_only=True)
    publish_every: int = setting(1, 'publish on every k-th tick', low=1, high=1000,
                                 read_only=True)
    frame_id: str = setting('scan', 'frame of the LaserScan (at the mount)', read_only=True)

    def __post_init__(self):
        """Refuse a value outside its schema, ``min_range`` not below ``max_range``, no frame."""
        check_settings(self)
        if not self.min_range < self.max_range:
            raise ValueError('ScanParams: expected min_range < max_range, got '
                             f'{self.min_range!r}, {self.max_range!r}')
        if not self.frame_id.strip():
            raise ValueError('ScanParams.frame_id: expected a frame name, got '
                             f'{self.frame_id!r}')


def default_sensors():
    """Return the three default sensors: front (0), left (+pi/3), right (-pi/3)."""
    return (RangeSensorParams('front', 0.0),
            RangeSensorParams('left', math.pi / 3.0),
            RangeSensorParams('right', -math.pi / 3.0))


def reading_or_rim(reading):
    """Return a REP 117 range reading (m) with NaN read as 0: unsafe, an obstacle at the rim.

    NaN is a reading that says nothing (an invalid message, ``ros.node_tools.rep117_range``).
    Every controller reads it alike: as a return touching the rim, which bounds the speed to 0
    and makes the cone count as blocked. ``+inf``, ``-inf`` and finite readings are returned
    as they are (as floats).
    """
    reading = float(reading)
    return 0.0 if math.isnan(reading) else reading
