"""The robot's body and motors: the constants the simulator and the nodes both read.

Defaults are the robot of docs/architecture.md: a disc of radius 0.2 m on two wheels of radius
0.05 m, 0.3 m apart, each driven by a first-order-lag motor ``tau dw/dt = K u - w`` (gain K,
time constant tau, voltage saturated to +-``max_voltage``). ``max_speed`` is the navigation's
speed limit, not enforced by the physics. ``physics_dt``, ``voltage_noise`` and ``noise_seed``
are the simulator's.

Each field's schema (``basics/schema.py``) is also its node parameter: ``robot.*`` and
``motor.*`` as every node that uses them declares them, ``physics_dt`` and ``noise_seed`` the
simulator's own names.
"""

from dataclasses import dataclass

from fuzzy_apf_nav.basics.schema import check_settings, setting


@dataclass(frozen=True)
class RobotParams:
    """Physical parameters of the robot (defaults of docs/architecture.md), SI units."""

    radius: float = setting(0.2, 'radius of the robot disc', 'm', low=0.01, high=5.0,
                            read_only=True, name='robot.radius')
    wheel_radius: float = setting(0.05, 'wheel radius', 'm', low=0.001, high=1.0,
                                  read_only=True, name='robot.wheel_radius')
    wheel_separation: float = setting(0.3, 'distance between the wheels', 'm', low=0.01,
                                      high=5.0, read_only=True, name='robot.wheel_separation')
    max_speed: float = setting(1.0, 'speed limit of the navigation, not enforced by the physics',
                               'm/s', low=0.01, high=10.0, read_only=True,
                               name='robot.max_speed')
    motor_gain: float = setting(2.0, 'motor gain K: steady wheel speed per volt', 'rad/s/V',
                                low=0.001, high=1000.0, read_only=True, name='motor.gain')
    motor_time_constant: float = setting(0.1, 'motor lag tau', 's', low=1e-4, high=10.0,
                                         read_only=True, name='motor.time_constant')
    max_voltage: float = setting(12.0, 'voltage saturation +-', 'V', low=0.01, high=1000.0,
                                 read_only=True, name='motor.max_voltage')
    physics_dt: float = setting(0.005, 'physics integration step', 's', low=1e-4, high=0.1,
                                read_only=True, name='physics_dt')
    voltage_noise: float = setting(0.0, 'std of Gaussian noise added to each wheel voltage each '
                                   'physics step, 0 = none', 'V', low=0.0, high=100.0,
                                   read_only=True, name='motor.voltage_noise')
    noise_seed: int = setting(0, 'seed of the motor and sensor noise', low=0, high=2**31 - 1,
                              read_only=True, name='noise_seed')

    def __post_init__(self):
        """Refuse a value outside its schema (ValueError naming ``RobotParams.<field>``)."""
        check_settings(self)
