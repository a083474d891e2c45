"""Discrete PID (the paper's eq. 13) and the two-loop wheel voltage controller of its Fig. 6.

Eq. 13, ``u(t) = Kp e(t) + Kd de/dt + Ki int_0^t e dt`` with ``e = ref - y``, is sampled every
``dt`` as::

    e_k = ref_k - y_k
    I_k = I_{k-1} + e_k dt                          (backward-Euler integral)
    D_k = -(y_k - y_{k-1}) / dt                     (derivative on measurement, 0 at k = 0)
    Df_k = a Df_{k-1} + (1 - a) D_k,  a = tau_f / (tau_f + dt)   (optional low-pass)
    u_k = clip(Kp e_k + Ki I_k + Kd Df_k, u_min, u_max)

Taking the derivative of ``-y`` instead of ``e`` gives the same value as ``de/dt`` while the
reference is constant, and no derivative kick when the reference steps.

Anti-windup by conditional integration (clamping): when the output computed with the increment
``e_k dt`` saturates in the direction the increment pushes (``Ki e_k > 0`` at the upper limit,
``< 0`` at the lower), the integral advances only as far as puts the output on the limit, and
not at all if the output is already there without it. The integral is therefore frozen while
the actuator is saturated by the error and resumes as soon as the error reverses or the output
leaves the limit.

Default gains (hand-set for the motor model of docs/architecture.md: ``tau`` 0.1 s, ``K``
2 rad/s per V, ``r`` 0.05 m, ``L`` 0.3 m, at ``dt`` 0.05 s). With an exact feedforward the
velocity loop sees the sampled plant ``v_{k+1} = a v_k + b u_v`` with ``a = exp(-dt/tau)`` =
0.607 and ``b = r K (1 - a)`` = 0.039 m/s per V. A proportional gain ``kp`` places the pole at
``a - b kp``: 0.21 for ``kp`` = 10 (no ringing; deadbeat at ``a/b`` = 15.4, unstable beyond
``(1 + a)/b`` = 41). The integral is only there to remove the residual of a model error; ``ki``
is kept small (5 V/m) because it also integrates the transient error of every step, which it
must then unwind (step overshoot 1.5 % at ``ki`` = 5, 3 % at 10). The angle loop's plant has
``b = 2 r K (1 - a) / L`` = 0.262 rad/s per V, so its gains are the velocity gains times
0.039 / 0.262 = 0.15, for the same poles. The paper's Table 2 gains were tuned for its own
plant; on this one its ``Kp1`` = 110 puts the velocity pole at ``a - b Kp1`` = -3.7 (a loop
held only by the voltage limit), so they are kept as a reference, not as defaults.
"""

from dataclasses import dataclass
import math
from typing import NamedTuple

from fuzzy_apf_nav.basics.checks import require_positive
from fuzzy_apf_nav.basics.kinematics import body_to_wheels
from fuzzy_apf_nav.basics.schema import check_settings, setting


def _gain(default, term, loop, unit):
    """Return the setting of one gain: >= 0, changeable while a node runs."""
    return setting(default, f'{term} gain of the {loop} loop (eq. 13), changeable live', unit,
                   low=0.0, high=1e4)


@dataclass(frozen=True)
class WheelGains:
    """The hand-set gains of the two loops for the default motor model (the module text).

    Velocity loop: kp V/(m/s), ki V/m, kd V s^2/m; angle (yaw-rate) loop: kp V/(rad/s),
    ki V/rad, kd V s^2/rad. The pid_controller's parameters ``velocity_kp`` ... ``angle_kd``.
    """

    velocity_kp: float = _gain(10.0, 'kp', 'velocity', 'V s/m')
    velocity_ki: float = _gain(5.0, 'ki', 'velocity', 'V/m')
    velocity_kd: float = _gain(0.0, 'kd', 'velocity', 'V s^2/m')
    angle_kp: float = _gain(1.5, 'kp', 'angle', 'V s/rad')
    angle_ki: float = _gain(0.75, 'ki', 'angle', 'V/rad')
    angle_kd: float = _gain(0.0, 'kd', 'angle', 'V s^2/rad')

    def __post_init__(self):
        """Refuse gains outside the schemas' ranges."""
        check_settings(self)

    @property
    def velocity(self):
        """Return the velocity loop's ``(kp, ki, kd)``."""
        return (self.velocity_kp, self.velocity_ki, self.velocity_kd)

    @property
    def angle(self):
        """Return the angle loop's ``(kp, ki, kd)``."""
        return (self.angle_kp, self.angle_ki, self.angle_kd)


#: Hand-set velocity loop gains (kp, ki, kd) for the default motor model (:class:`WheelGains`).
DEFAULT_VELOCITY_GAINS = WheelGains().velocity
#: Hand-set angle (yaw-rate) loop gains (kp, ki, kd) (:class:`WheelGains`).
DEFAULT_ANGLE_GAINS = WheelGains().angle


class LoopGains(NamedTuple):
    """Gains ``(kp, ki, kd)`` of the velocity loop and of the angle loop."""

    velocity: tuple
    angle: tuple


#: Table 2 of the paper (PSO-tuned for its own robot model): velocity (Kp1, Ki1, Kd1) and
#: angle (Kp2, Ki2, Kd2). ``PAPER_TABLE2_GAINS.velocity`` or ``gv, ga = PAPER_TABLE2_GAINS``.
PAPER_TABLE2_GAINS = LoopGains(velocity=(110.44, 50.24, 1.0022), angle=(60.0, 100.59, 2.213))


class PID:
    """Discrete PID controller of eq. 13 with derivative on measurement and anti-windup."""

    def __init__(self, kp, ki, kd, dt, output_limits=(-math.inf, math.inf),
                 derivative_filter_tau=0.0):
        """Create a controller; ``dt`` > 0 is the sample period (s), limits are (low, high)."""
        low, high = output_limits
        if not dt > 0.0:
            raise ValueError(f'PID.dt must be > 0, got {dt!r}')
        if not low < high:
            raise ValueError(f'PID.output_limits must be (low, high) with low < high, '
                             f'got {output_limits!r}')
        if not derivative_filter_tau >= 0.0:
            raise ValueError(f'PID.derivative_filter_tau must be >= 0, '
                             f'got {derivative_filter_tau!r}')
        self.kp, self.ki, self.kd, self.dt = float(kp), float(ki), float(kd), float(dt)
        self.output_limits = (float(low), float(high))
        self.derivative_filter_tau = float(derivative_filter_tau)
        self.reset()

    def reset(self):
        """Forget the integral, the previous measurement and the derivative filter state."""
        self.integral = 0.0
        self.filtered_derivative = 0.0
        self._previous_measurement = None
        self._previous_integral = 0.0
        self._proportional = 0.0
        self._derivative = 0.0
        self._error = 0.0

    def set_gains(self, kp, ki, kd):
        """Change the gains while running, bumpless: the integral term ``ki I`` is kept.

        The stored integral is rescaled by ``ki_old / ki_new`` (when both are non-zero), and
        restarts from 0 when the integral action is switched on (its term was 0), so the
        output does not jump when only ``ki`` changes.
        """
        kp, ki, kd = float(kp), float(ki), float(kd)
        scale = 0.0 if self.ki == 0.0 else (self.ki / ki if ki != 0.0 else 1.0)
        self.integral *= scale
        self._previous_integral *= scale
        self.kp, self.ki, self.kd = kp, ki, kd

    def _clip(self, u):
        """Return ``u`` clipped to the output limits."""
        low, high = self.output_limits
        return min(max(u, low), high)

    def _unsaturated(self, integral):
        """Return the output before clipping for the stored P and D terms and ``integral``."""
        return self._proportional + self.ki * integral + self._derivative

    def update(self, setpoint, measurement):
        """Advance one sample with ``setpoint`` and ``measurement``; return the output ``u_k``."""
        error = setpoint - measurement
        if self._previous_measurement is None:
            raw_derivative = 0.0
        else:
            raw_derivative = -(measurement - self._previous_measurement) / self.dt
        self._previous_measurement = measurement
        a = self.derivative_filter_tau / (self.derivative_filter_tau + self.dt)
        self.filtered_derivative = a * self.filtered_derivative + (1.0 - a) * raw_derivative

        self._error = error
        self._proportional = self.kp * error
        self._derivative = self.kd * self.filtered_derivative
        self._previous_integral = self.integral
        candidate = self.integral + error * self.dt
        u = self._unsaturated(candidate)
        low, high = self.output_limits
        push = self.ki * error
        if (u > high and push > 0.0) or (u < low and push < 0.0):
            # Clamp: integrate only up to the integral value that puts the output on the
            # limit, and not at all if the output is already there without this increment.
            limit = high if push > 0.0 else low
            on_limit = (limit - self._proportional - self._derivative) / self.ki
            if candidate > self.integral:
                candidate = min(candidate, max(self.integral, on_limit))
            else:
                candidate = max(candidate, min(self.integral, on_limit))
            u = self._unsaturated(candidate)
        self.integral = candidate
        return self._clip(u)

    def integration_direction(self):
        """Return the sign (+1, -1, 0) in which the last update's increment moved the output."""
        step = self.ki * (self.integral - self._previous_integral)
        return int(step > 0.0) - int(step < 0.0)

    def discard_last_integration(self):
        """Undo the last update's integral increment (external anti-windup); return new output.

        For a controller whose output is saturated further downstream (after mixing), so the
        clamping test inside :meth:`update` cannot see it.
        """
        self.integral = self._previous_integral
        return self._clip(self._unsaturated(self.integral))


class WheelVelocityController:
    """The two PID loops of Fig. 6 with a feedforward, producing the wheel voltages.

    Loops: the velocity loop regulates ``v`` (``e_v = v_ref - v_meas``); the angle loop
    regulates the rate of the robot's angle, ``e = omega_ref - omega_meas``, because
    ``/cmd_vel`` carries a yaw rate, not an angle (the heading itself is closed upstream by the
    planner and the fuzzy controller through the angle error).

    Feedforward: ``(v_ref, omega_ref)`` go through the wheel inverse kinematics
    ``w_{l,r} = (v_ref -+ omega_ref L / 2) / r`` to the steady-state voltages
    ``ff_{l,r} = w_{l,r} / K`` of the motor ``tau dw/dt = K u - w``, so the loops only correct
    the residual (model error, transients, disturbances).

    Mixing: the velocity output moves both wheels alike, the angle output moves them apart::

        u_right = ff_r + u_v + u_omega
        u_left  = ff_l + u_v - u_omega

    both clipped to ``+-max_voltage``. With the default motor, ``u_v`` = 1 V changes ``v`` by
    ``r K`` = 0.1 m/s and ``u_omega`` = 1 V changes ``omega`` by ``2 r K / L`` = 0.67 rad/s at
    steady state. Anti-windup sees the wheel saturation: a loop's integral increment is
    discarded when it pushes a saturated wheel further into its limit (``+u_v`` pushes both
    wheels up, ``+u_omega`` the right wheel up and the left down).
    """

    def __init__(self, gains_velocity=DEFAULT_VELOCITY_GAINS, gains_angle=DEFAULT_ANGLE_GAINS,
                 dt=0.05, max_voltage=12.0, wheel_radius=0.05, wheel_separation=0.3,
                 motor_gain=2.0, derivative_filter_tau=0.0):
        """Create the controller; gains are ``(kp, ki, kd)`` triples, ``dt`` the period (s)."""
        for name, value in (('dt', dt), ('max_voltage', max_voltage),
                            ('wheel_radius', wheel_radius),
                            ('wheel_separation', wheel_separation), ('motor_gain', motor_gain)):
            require_positive(f'WheelVelocityController.{name}', value)
        self.dt = float(dt)
        self.max_voltage = float(max_voltage)
        self.wheel_radius = float(wheel_radius)
        self.wheel_separation = float(wheel_separation)
        self.motor_gain = float(motor_gain)
        limits = (-self.max_voltage, self.max_voltage)
        self.velocity_pid = PID(*gains_velocity, dt, limits, derivative_filter_tau)
        self.angle_pid = PID(*gains_angle, dt, limits, derivative_filter_tau)

    def set_gains(self, velocity=None, angle=None):
        """Change the ``(kp, ki, kd)`` of either loop while running (bumpless, see PID)."""
        if velocity is not None:
            self.velocity_pid.set_gains(*velocity)
        if angle is not None:
            self.angle_pid.set_gains(*angle)

    def gains(self):
        """Return the current :class:`LoopGains`."""
        return LoopGains(*((p.kp, p.ki, p.kd) for p in (self.velocity_pid, self.angle_pid)))

    def reset(self):
        """Reset both loops."""
        self.velocity_pid.reset()
        self.angle_pid.reset()

    def feedforward(self, v_ref, omega_ref):
        """Return the steady-state voltages ``(ff_left, ff_right)`` for ``(v_ref, omega_ref)``."""
        w_left, w_right = body_to_wheels(v_ref, omega_ref, self.wheel_radius,
                                         self.wheel_separation)
        return w_left / self.motor_gain, w_right / self.motor_gain

    def update(self, v_ref, omega_ref, v_meas, omega_meas):
        """Advance one period; return the wheel voltages ``(u_left, u_right)`` in V."""
        ff_left, ff_right = self.feedforward(v_ref, omega_ref)
        u_v = self.velocity_pid.update(v_ref, v_meas)
        u_omega = self.angle_pid.update(omega_ref, omega_meas)

        raw_left = ff_left + u_v - u_omega
        raw_right = ff_right + u_v + u_omega
        limit = self.max_voltage
        sat_left = int(raw_left > limit) - int(raw_left < -limit)
        sat_right = int(raw_right > limit) - int(raw_right < -limit)
        if sat_left or sat_right:
            push_v = self.velocity_pid.integration_direction()
            if push_v and (push_v == sat_left or push_v == sat_right):
                u_v = self.velocity_pid.discard_last_integration()
            push_omega = self.angle_pid.integration_direction()
            if push_omega and (push_omega == sat_right or -push_omega == sat_left):
                u_omega = self.angle_pid.discard_last_integration()
            raw_left = ff_left + u_v - u_omega
            raw_right = ff_right + u_v + u_omega
        u_left = min(max(raw_left, -limit), limit)
        u_right = min(max(raw_right, -limit), limit)
        return u_left, u_right
