"""Differential-drive robot dynamics: two first-order-lag motors and exact unicycle kinematics.

The robot of the paper's Fig. 6 block diagram (plant driven by the two PID loops of eq. 13):
each wheel motor obeys ``tau dw/dt = K u - w`` with the voltage ``u`` saturated to
``+-max_voltage``; the wheel speeds give the body velocity
``v = r (w_r + w_l) / 2`` and ``omega = r (w_r - w_l) / L``, and the pose follows the unicycle
``x' = v cos(yaw)``, ``y' = v sin(yaw)``, ``yaw' = omega``.

One ``step(u_left, u_right, dt)`` holds the voltages over ``dt`` and integrates both parts in
closed form:

- motor: ``w(dt) = K u + (w0 - K u) exp(-dt / tau)``, i.e. ``w += (K u - w)(1 - exp(-dt/tau))``;
- the wheel angle advances by the exact integral of ``w`` over the step, ``w_mean dt`` with
  ``w_mean = K u + (w0 - K u) (tau / dt) (1 - exp(-dt / tau))``;
- the pose moves along the arc of the constant ``(v, omega)`` made of the mean wheel speeds:
  ``x += v / omega (sin(yaw + omega dt) - sin(yaw))``,
  ``y -= v / omega (cos(yaw + omega dt) - cos(yaw))``, ``yaw += omega dt``, and along the straight
  line ``x += v dt cos(yaw)``, ``y += v dt sin(yaw)`` when ``|omega dt|`` is negligible.

Heading and travelled distance are then exact (both are linear in the wheel speeds); only the
position during a motor transient carries the (second-order) arc approximation. ``max_speed`` is
the navigation's speed limit, not enforced by the physics (12 V gives 1.2 m/s).

Saturation: the motor is voltage driven, so the only hard limit is ``|u| <= max_voltage``. It
bounds the wheel speed to ``K max_voltage`` (24 rad/s, 1.2 m/s at the rim by default) and the
wheel acceleration to ``(K max_voltage + |w|) / tau``; the torque is implicit in the lag
(``tau dw/dt`` is torque over inertia) and is not limited separately.

Noise (optional, ``voltage_noise`` > 0): each physics step adds a Gaussian draw of standard
deviation ``voltage_noise`` (V) to each wheel's commanded voltage before saturation. The draws come
from a ``numpy`` generator seeded with ``noise_seed``, so a noisy run is repeatable; with the
default 0 no random number is drawn at all.
"""

import math

import numpy as np

from fuzzy_apf_nav.robot.body import RobotParams


def simulator_wrap_angle(angle):
    """Wrap ``angle`` (rad) to (-pi, pi] as the simulator does: ``fmod(angle + pi, 2 pi) - pi``.

    The simulator's own wrap, not ``basics.kinematics.wrap_angle``: this one always rounds
    through ``angle + pi``, so it changes the last bits of many yaws already in (-pi, pi],
    which the other returns unchanged. Every simulated pose depends on those bits, so the
    simulated runs are those of this arithmetic; ``tuning.pid_objective.wrap_angles`` is its
    array twin.
    """
    wrapped = math.fmod(angle + math.pi, 2.0 * math.pi)
    if wrapped <= 0.0:
        wrapped += 2.0 * math.pi
    return wrapped - math.pi


class DiffDriveRobot:
    """The state of the robot and its exact per-step integration."""

    def __init__(self, params=RobotParams(), x=0.0, y=0.0, yaw=0.0):
        """Place the robot at rest at ``(x, y, yaw)``."""
        self.params = params
        self.x = float(x)
        self.y = float(y)
        self.yaw = simulator_wrap_angle(float(yaw))
        self.w_left = 0.0
        self.w_right = 0.0
        self.angle_left = 0.0
        self.angle_right = 0.0
        self.distance_travelled = 0.0
        self._noise = (np.random.default_rng(params.noise_seed)
                       if params.voltage_noise > 0.0 else None)

    def pose(self):
        """Return ``(x, y, yaw)``."""
        return (self.x, self.y, self.yaw)

    def saturate(self, voltage):
        """Clip a wheel voltage to ``+-max_voltage``."""
        limit = self.params.max_voltage
        return min(max(float(voltage), -limit), limit)

    def wheel_to_body(self, w_left, w_right):
        """Return ``(v, omega)`` for wheel speeds: ``r (w_r + w_l) / 2``, ``r (w_r - w_l) / L``."""
        r = self.params.wheel_radius
        return (r * (w_right + w_left) / 2.0,
                r * (w_right - w_left) / self.params.wheel_separation)

    def body_velocity(self):
        """Return the current ``(v, omega)`` from the current wheel speeds."""
        return self.wheel_to_body(self.w_left, self.w_right)

    def step(self, u_left, u_right, dt):
        """Advance by ``dt`` seconds holding the wheel voltages (saturated) constant."""
        gain = self.params.motor_gain
        tau = self.params.motor_time_constant
        if self._noise is not None:
            noise_left, noise_right = self._noise.normal(0.0, self.params.voltage_noise, 2)
            u_left, u_right = u_left + noise_left, u_right + noise_right
        decay = 1.0 - math.exp(-dt / tau)
        target_left = gain * self.saturate(u_left)
        target_right = gain * self.saturate(u_right)
        mean_left = target_left + (self.w_left - target_left) * tau / dt * decay
        mean_right = target_right + (self.w_right - target_right) * tau / dt * decay
        self.w_left += (target_left - self.w_left) * decay
        self.w_right += (target_right - self.w_right) * decay
        self.angle_left += mean_left * dt
        self.angle_right += mean_right * dt
        v, omega = self.wheel_to_body(mean_left, mean_right)
        turn = omega * dt
        if abs(turn) < 1e-9:
            heading = self.yaw + 0.5 * turn
            self.x += v * dt * math.cos(heading)
            self.y += v * dt * math.sin(heading)
        else:
            radius = v / omega
            self.x += radius * (math.sin(self.yaw + turn) - math.sin(self.yaw))
            self.y -= radius * (math.cos(self.yaw + turn) - math.cos(self.yaw))
        self.yaw = simulator_wrap_angle(self.yaw + turn)
        self.distance_travelled += abs(v) * dt
