"""The robot's body and motors: the constants the simulator and the nodes both read.

Defaults are the robot of docs/architecture.md: a disc of radius 0.2 m on two wheels of radius
0.05 m, 0.3 m apart, each driven by a first-order-lag motor ``tau dw/dt = K u - w`` (gain K,
time constant tau, voltage saturated to +-``max_voltage``). ``max_speed`` is the navigation's
speed limit, not enforced by the physics. ``physics_dt``, ``voltage_noise`` and ``noise_seed``
are the simulator's.
"""

from dataclasses import dataclass, fields
import math


@dataclass(frozen=True)
class RobotParams:
    """Physical parameters of the robot (defaults of docs/architecture.md), SI units."""

    radius: float = 0.2
    wheel_radius: float = 0.05
    wheel_separation: float = 0.3
    max_speed: float = 1.0
    motor_gain: float = 2.0
    motor_time_constant: float = 0.1
    max_voltage: float = 12.0
    physics_dt: float = 0.005
    voltage_noise: float = 0.0
    noise_seed: int = 0

    def __post_init__(self):
        """Refuse non-positive parameters (the noise may be 0, the seed any integer >= 0)."""
        for item in fields(self):
            value = getattr(self, item.name)
            if item.name == 'noise_seed':
                if not (isinstance(value, int) and value >= 0):
                    raise ValueError(f'RobotParams.noise_seed: expected an integer >= 0, got '
                                     f'{value!r}')
                continue
            low_ok = value >= 0 if item.name == 'voltage_noise' else value > 0
            if not (isinstance(value, (int, float)) and math.isfinite(value) and low_ok):
                expected = 'a number >= 0' if item.name == 'voltage_noise' else 'a positive number'
                raise ValueError(f'RobotParams.{item.name}: expected {expected}, got {value!r}')
