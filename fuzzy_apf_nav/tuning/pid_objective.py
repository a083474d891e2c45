"""The PID tuning problem of section VI: plant, reference profiles and the eq. 14 fitness.

Everything is vectorised over a batch of gain vectors (a PSO swarm) and a batch of reference
profiles, so that one call simulates every particle on every profile at once. The arrays have
the shape ``(particles, profiles)``.

- Plant: :class:`BatchRobot` is ``sim_world.dynamics.DiffDriveRobot`` (the simulator's two
  first-order-lag motors with saturated voltages and the exact per-step integration) written over
  numpy arrays, operation for operation; ``test/test_pid_tuning.py`` checks that both agree step
  for step. The voltages are held over the ``control_period / physics_dt`` physics steps of a
  control tick, as ``sim_world.simulation.Simulation.step`` does.
- Controller: :class:`BatchWheelController` is ``fuzzy_apf_nav.method.pid.WheelVelocityController``
  (the two loops of Fig. 6 with feedforward, clamping anti-windup, wheel-saturation anti-windup)
  over arrays, also checked step for step. It measures ``(v, omega)`` from the wheel speeds of the
  tick through ``basics.kinematics.wheels_to_body``, as the pid_controller node does.
- Gain vector (6 dimensions, the paper's order): ``[Kp1, Ki1, Kd1, Kp2, Ki2, Kd2]``, velocity loop
  then angle (yaw-rate) loop.
- Fitness, eq. 14: ``MSE(e_theta) + MSE(e_v)`` over every physics-step sample of every profile.
  ``e_v = v_ref - v`` (m/s). ``e_theta`` is the yaw-rate error ``omega_ref - omega`` (rad/s):
  our angle loop regulates the rate that ``/cmd_vel`` carries, while the heading itself is closed
  upstream (the fuzzy controller turns the heading error into that rate every tick). Scoring the
  heading error instead (the integral of the rate error) would charge the inner loop for heading
  lost during saturation and reward it for winning that heading back later, which is the outer
  loop's job and would favour a large rate integral. The heading error is still computed
  (:attr:`Responses.heading_error`) and reported beside the fitness.

Reference profiles (:func:`default_profiles`), each 2 s from rest, references held per tick:

==================  =====================================================================
speed_step          v: 0 -> 0.5 m/s at t = 0
speed_step_down     v: 0.8 m/s, then 0.2 m/s from t = 1 s
speed_ramp          v: ramp 0 -> 1.0 m/s over 1.5 s, then held
yaw_rate_step       omega: 0 -> 1.5 rad/s at t = 0
yaw_rate_ramp       omega: ramp 0 -> 2.0 rad/s over 1.5 s, then held
turn_while_driving  v 0.6 m/s; omega +1 rad/s from 0.5 s, -1 rad/s from 1.25 s
saturating_speed_steps  v: 0 -> 1.1 m/s, 0.3 m/s from t = 1 s; the feedforward alone is
                    11 V, so the loop saturates the 12 V wheels on both edges (anti-windup)
==================  =====================================================================
"""

from dataclasses import dataclass
import math

import numpy as np

from fuzzy_apf_nav.method.pid import (DEFAULT_ANGLE_GAINS, DEFAULT_VELOCITY_GAINS,
                                      PAPER_TABLE2_GAINS)
from fuzzy_apf_nav.robot.body import RobotParams

#: The order of the six tuned gains (paper section VI).
GAIN_NAMES = ('velocity_kp', 'velocity_ki', 'velocity_kd', 'angle_kp', 'angle_ki', 'angle_kd')
#: Search box of the PSO, per gain (lower, upper), from the sampled plant of ``method.pid``: a
#: P-only velocity loop is unstable beyond ``(1 + a) / b`` = 41 V/(m/s), so ``Kp1`` < 40; ``Ki1``
#: and ``Kd1`` up to 200 V/m and 1 V s^2/m (``Ki1 dt``, ``Kd1 / dt`` both 10 to 20 V/(m/s), the
#: same order as ``Kp1``). The angle loop's plant gain is 6.7 times larger (``b`` = 0.262 against
#: 0.039), so its box is the velocity box times 0.15. Most of a wider box (Table 2's values
#: included) is unstable and only slows the swarm down; Table 2 is evaluated as a preset.
VELOCITY_BOUNDS = ((0.0, 40.0), (0.0, 200.0), (0.0, 1.0))
GAIN_BOUNDS = VELOCITY_BOUNDS + tuple((0.15 * low, 0.15 * high) for low, high in VELOCITY_BOUNDS)
#: Hand-set defaults and the paper's Table 2 as 6-vectors.
DEFAULT_GAINS = tuple(DEFAULT_VELOCITY_GAINS) + tuple(DEFAULT_ANGLE_GAINS)
TABLE2_GAINS = tuple(PAPER_TABLE2_GAINS.velocity) + tuple(PAPER_TABLE2_GAINS.angle)


def wrap_angles(angle):
    """Wrap angles (array) to (-pi, pi] exactly as ``sim_world.dynamics.wrap_angle``."""
    wrapped = np.fmod(angle + math.pi, 2.0 * math.pi)
    wrapped = np.where(wrapped <= 0.0, wrapped + 2.0 * math.pi, wrapped)
    return wrapped - math.pi


class BatchRobot:
    """``DiffDriveRobot`` over arrays: every element is one robot, all stepped together."""

    def __init__(self, params=RobotParams(), shape=(1,)):
        """Place ``shape`` robots at rest at the origin facing +x."""
        self.params = params
        zeros = np.zeros(shape)
        self.x, self.y, self.yaw = zeros.copy(), zeros.copy(), zeros.copy()
        self.w_left, self.w_right = zeros.copy(), zeros.copy()
        self.angle_left, self.angle_right = zeros.copy(), zeros.copy()
        self.distance_travelled = zeros.copy()

    def saturate(self, voltage):
        """Clip wheel voltages to ``+-max_voltage``."""
        limit = self.params.max_voltage
        return np.minimum(np.maximum(voltage, -limit), limit)

    def wheel_to_body(self, w_left, w_right):
        """Return ``(v, omega)`` for wheel speeds, as the robot computes them."""
        r = self.params.wheel_radius
        return (r * (w_right + w_left) / 2.0,
                r * (w_right - w_left) / self.params.wheel_separation)

    def step(self, u_left, u_right, dt, pose=True):
        """Advance every robot by ``dt`` holding its (saturated) wheel voltages.

        With ``pose=False`` only the wheel speeds advance (the pose, wheel angles and distance
        are left as they are): the same motor arithmetic, for a fitness that needs no pose.
        """
        gain = self.params.motor_gain
        tau = self.params.motor_time_constant
        decay = 1.0 - math.exp(-dt / tau)
        target_left = gain * self.saturate(u_left)
        target_right = gain * self.saturate(u_right)
        if not pose:
            self.w_left = self.w_left + (target_left - self.w_left) * decay
            self.w_right = self.w_right + (target_right - self.w_right) * decay
            return
        mean_left = target_left + (self.w_left - target_left) * tau / dt * decay
        mean_right = target_right + (self.w_right - target_right) * tau / dt * decay
        self.w_left = self.w_left + (target_left - self.w_left) * decay
        self.w_right = self.w_right + (target_right - self.w_right) * decay
        self.angle_left = self.angle_left + mean_left * dt
        self.angle_right = self.angle_right + mean_right * dt
        v, omega = self.wheel_to_body(mean_left, mean_right)
        turn = omega * dt
        straight = np.abs(turn) < 1e-9
        heading = self.yaw + 0.5 * turn
        radius = v / np.where(straight, 1.0, omega)
        self.x = np.where(straight, self.x + v * dt * np.cos(heading),
                          self.x + radius * (np.sin(self.yaw + turn) - np.sin(self.yaw)))
        self.y = np.where(straight, self.y + v * dt * np.sin(heading),
                          self.y - radius * (np.cos(self.yaw + turn) - np.cos(self.yaw)))
        self.yaw = wrap_angles(self.yaw + turn)
        self.distance_travelled = self.distance_travelled + np.abs(v) * dt


class BatchPID:
    """``method.pid.PID`` over arrays of gains and states (no derivative filter state sharing)."""

    def __init__(self, kp, ki, kd, dt, shape, output_limits, derivative_filter_tau=0.0):
        """Gains broadcast against ``shape``; ``output_limits`` is (low, high)."""
        self.kp, self.ki, self.kd = (np.broadcast_to(np.asarray(g, dtype=float), shape)
                                     for g in (kp, ki, kd))
        self.dt = float(dt)
        self.low, self.high = map(float, output_limits)
        self.filter_a = derivative_filter_tau / (derivative_filter_tau + self.dt)
        self.shape = shape
        self.reset()

    def reset(self):
        """Forget integrals, previous measurements and filter states."""
        self.integral = np.zeros(self.shape)
        self.filtered_derivative = np.zeros(self.shape)
        self.previous_integral = np.zeros(self.shape)
        self.previous_measurement = None
        self.proportional = np.zeros(self.shape)
        self.derivative = np.zeros(self.shape)

    def _clip(self, u):
        return np.minimum(np.maximum(u, self.low), self.high)

    def update(self, setpoint, measurement):
        """Advance one sample; return the outputs (see ``PID.update``)."""
        error = setpoint - measurement
        if self.previous_measurement is None:
            raw_derivative = np.zeros(self.shape)
        else:
            raw_derivative = -(measurement - self.previous_measurement) / self.dt
        self.previous_measurement = measurement
        a = self.filter_a
        self.filtered_derivative = a * self.filtered_derivative + (1.0 - a) * raw_derivative
        self.proportional = self.kp * error
        self.derivative = self.kd * self.filtered_derivative
        self.previous_integral = self.integral
        candidate = self.integral + error * self.dt
        u = self.proportional + self.ki * candidate + self.derivative
        push = self.ki * error
        clamp = ((u > self.high) & (push > 0.0)) | ((u < self.low) & (push < 0.0))
        if np.any(clamp):
            limit = np.where(push > 0.0, self.high, self.low)
            safe_ki = np.where(clamp, self.ki, 1.0)
            on_limit = (limit - self.proportional - self.derivative) / safe_ki
            rising = np.minimum(candidate, np.maximum(self.integral, on_limit))
            falling = np.maximum(candidate, np.minimum(self.integral, on_limit))
            clamped = np.where(candidate > self.integral, rising, falling)
            candidate = np.where(clamp, clamped, candidate)
            u = np.where(clamp, self.proportional + self.ki * candidate + self.derivative, u)
        self.integral = candidate
        return self._clip(u)

    def integration_direction(self):
        """Return the sign (+1, -1, 0) of the output change due to the last integral step."""
        return np.sign(self.ki * (self.integral - self.previous_integral))

    def discard_last_integration(self, where):
        """Undo the last integral increment where ``where``; return the outputs."""
        self.integral = np.where(where, self.previous_integral, self.integral)
        return self._clip(self.proportional + self.ki * self.integral + self.derivative)


class BatchWheelController:
    """``method.pid.WheelVelocityController`` over arrays: gains ``(..., 6)`` per element."""

    def __init__(self, gains, shape, dt=0.05, params=RobotParams(), derivative_filter_tau=0.0):
        """Create both loops for ``shape`` controllers; ``gains[..., :]`` broadcast to it."""
        gains = np.asarray(gains, dtype=float)
        self.dt = float(dt)
        self.max_voltage = float(params.max_voltage)
        self.wheel_radius = float(params.wheel_radius)
        self.wheel_separation = float(params.wheel_separation)
        self.motor_gain = float(params.motor_gain)
        limits = (-self.max_voltage, self.max_voltage)
        self.velocity_pid = BatchPID(gains[..., 0], gains[..., 1], gains[..., 2], dt, shape,
                                     limits, derivative_filter_tau)
        self.angle_pid = BatchPID(gains[..., 3], gains[..., 4], gains[..., 5], dt, shape,
                                  limits, derivative_filter_tau)

    def measure(self, w_left, w_right):
        """Return ``(v, omega)`` from wheel speeds as ``basics.kinematics.wheels_to_body``."""
        v = 0.5 * self.wheel_radius * (w_right + w_left)
        omega = self.wheel_radius * (w_right - w_left) / self.wheel_separation
        return v, omega

    def feedforward(self, v_ref, omega_ref):
        """Return the steady-state voltages as ``basics.kinematics.body_to_wheels`` / K."""
        half_track_rate = 0.5 * omega_ref * self.wheel_separation
        w_left = (v_ref - half_track_rate) / self.wheel_radius
        w_right = (v_ref + half_track_rate) / self.wheel_radius
        return w_left / self.motor_gain, w_right / self.motor_gain

    def update(self, v_ref, omega_ref, v_meas, omega_meas):
        """Advance one period; return the wheel voltages ``(u_left, u_right)``."""
        ff_left, ff_right = self.feedforward(v_ref, omega_ref)
        u_v = self.velocity_pid.update(v_ref, v_meas)
        u_omega = self.angle_pid.update(omega_ref, omega_meas)
        limit = self.max_voltage
        raw_left = ff_left + u_v - u_omega
        raw_right = ff_right + u_v + u_omega
        sat_left = np.sign(raw_left - np.clip(raw_left, -limit, limit))
        sat_right = np.sign(raw_right - np.clip(raw_right, -limit, limit))
        push_v = self.velocity_pid.integration_direction()
        discard_v = (push_v != 0) & ((push_v == sat_left) | (push_v == sat_right))
        push_omega = self.angle_pid.integration_direction()
        discard_omega = (push_omega != 0) & ((push_omega == sat_right)
                                             | (-push_omega == sat_left))
        if np.any(discard_v):
            u_v = self.velocity_pid.discard_last_integration(discard_v)
        if np.any(discard_omega):
            u_omega = self.angle_pid.discard_last_integration(discard_omega)
        raw_left = ff_left + u_v - u_omega
        raw_right = ff_right + u_v + u_omega
        return (np.minimum(np.maximum(raw_left, -limit), limit),
                np.minimum(np.maximum(raw_right, -limit), limit))


@dataclass(frozen=True)
class Profiles:
    """Reference profiles: names and per-tick references ``v_ref``, ``omega_ref`` (M, T)."""

    names: tuple
    v_ref: np.ndarray
    omega_ref: np.ndarray
    control_period: float

    @property
    def ticks(self):
        """Return the number of control ticks per profile."""
        return self.v_ref.shape[1]


def default_profiles(control_period=0.05, duration=2.0):
    """Return the documented step and ramp profiles (module docstring) at ``control_period``."""
    ticks = int(round(duration / control_period))
    t = np.arange(ticks) * control_period

    def ramp(final, over):
        return final * np.minimum(t / over, 1.0)

    zero = np.zeros(ticks)
    table = {
        'speed_step': (np.full(ticks, 0.5), zero),
        'speed_step_down': (np.where(t < 1.0 - 1e-9, 0.8, 0.2), zero),
        'speed_ramp': (ramp(1.0, 1.5), zero),
        'yaw_rate_step': (zero, np.full(ticks, 1.5)),
        'yaw_rate_ramp': (zero, ramp(2.0, 1.5)),
        'turn_while_driving': (np.full(ticks, 0.6),
                               np.select([t < 0.5 - 1e-9, t < 1.25 - 1e-9], [0.0, 1.0], -1.0)),
        'saturating_speed_steps': (np.where(t < 1.0 - 1e-9, 1.1, 0.3), zero),
    }
    return Profiles(tuple(table), np.array([v for v, _ in table.values()]),
                    np.array([w for _, w in table.values()]), float(control_period))


@dataclass
class Responses:
    """Batch simulation result, arrays ``(particles, profiles, samples)`` at physics steps."""

    time: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    v_ref: np.ndarray
    omega_ref: np.ndarray
    heading_error: np.ndarray

    def fitness(self):
        """Return eq. 14 per particle: MSE of the yaw-rate error plus MSE of the speed error."""
        e_theta = self.omega_ref - self.omega
        e_v = self.v_ref - self.v
        return np.mean(e_theta ** 2, axis=(1, 2)) + np.mean(e_v ** 2, axis=(1, 2))


class TuningProblem:
    """The fitness of gain vectors on the simulator's robot over a set of reference profiles."""

    def __init__(self, params=RobotParams(), profiles=None, control_period=0.05):
        """Use robot ``params``, ``profiles`` (default :func:`default_profiles`), the period."""
        substeps = control_period / params.physics_dt
        if abs(substeps - round(substeps)) > 1e-9 or round(substeps) < 1:
            raise ValueError(f'control_period: expected a multiple of physics_dt, '
                             f'got {control_period!r}')
        self.params = params
        self.control_period = float(control_period)
        self.substeps = int(round(substeps))
        self.profiles = profiles or default_profiles(control_period)
        self.lower = np.array([low for low, _ in GAIN_BOUNDS])
        self.upper = np.array([high for _, high in GAIN_BOUNDS])

    def simulate(self, gains, heading=True):
        """Run every gain vector (``(n, 6)``) on every profile; return :class:`Responses`.

        ``heading=False`` skips the pose (and leaves ``heading_error`` as NaN): the fitness does
        not need it.
        """
        gains = np.atleast_2d(np.asarray(gains, dtype=float))
        n, m, ticks = gains.shape[0], len(self.profiles.names), self.profiles.ticks
        shape = (n, m)
        robot = BatchRobot(self.params, shape)
        controller = BatchWheelController(gains[:, None, :], shape, self.control_period,
                                          self.params)
        dt = self.params.physics_dt
        samples = ticks * self.substeps
        heading_error = np.full((n, m, samples), np.nan)
        v_ref = np.repeat(self.profiles.v_ref, self.substeps, axis=1)
        omega_ref = np.repeat(self.profiles.omega_ref, self.substeps, axis=1)
        heading_ref = np.cumsum(omega_ref * dt, axis=1)
        w_left = np.empty((samples, n, m))     # sample-major: each step writes one block
        w_right = np.empty((samples, n, m))
        index = 0
        for k in range(ticks):
            measured = controller.measure(robot.w_left, robot.w_right)
            u_left, u_right = controller.update(self.profiles.v_ref[:, k],
                                                self.profiles.omega_ref[:, k], *measured)
            for _ in range(self.substeps):
                robot.step(u_left, u_right, dt, pose=heading)
                w_left[index] = robot.w_left
                w_right[index] = robot.w_right
                if heading:
                    heading_error[:, :, index] = wrap_angles(heading_ref[:, index] - robot.yaw)
                index += 1
        v, omega = (np.moveaxis(x, 0, -1) for x in controller.measure(w_left, w_right))
        time = dt * np.arange(1, samples + 1)
        return Responses(time, v, omega, np.broadcast_to(v_ref, v.shape),
                         np.broadcast_to(omega_ref, omega.shape), heading_error)

    def fitness(self, gains):
        """Return eq. 14 for each gain vector of ``gains`` (``(n, 6)`` -> ``(n,)``)."""
        return self.simulate(gains, heading=False).fitness()
