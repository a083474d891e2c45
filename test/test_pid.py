"""Tests of fuzzy_apf_nav.method.pid: hand-computed sequences, anti-windup, closed loop."""

import math

import pytest

from fuzzy_apf_nav.basics.kinematics import wheels_to_body
from fuzzy_apf_nav.method.pid import (DEFAULT_ANGLE_GAINS, DEFAULT_VELOCITY_GAINS,
                                      PAPER_TABLE2_GAINS, PID, WheelVelocityController)

R, L, DT = 0.05, 0.3, 0.05


class MotorModel:
    """The first-order motor lag of docs/architecture.md, 10 substeps of 5 ms per period."""

    def __init__(self, gain=2.0, tau=0.1, max_voltage=12.0):
        """Create two wheels at rest with motor ``gain`` (rad/s per V) and lag ``tau`` (s)."""
        self.gain, self.tau, self.max_voltage = gain, tau, max_voltage
        self.w_left = self.w_right = 0.0

    def body(self):
        """Return the measured ``(v, omega)``."""
        return wheels_to_body(self.w_left, self.w_right, R, L)

    def step(self, u_left, u_right):
        """Hold the voltages for one control period."""
        u_left = min(max(u_left, -self.max_voltage), self.max_voltage)
        u_right = min(max(u_right, -self.max_voltage), self.max_voltage)
        decay = 1.0 - math.exp(-0.005 / self.tau)
        for _ in range(10):
            self.w_left += (self.gain * u_left - self.w_left) * decay
            self.w_right += (self.gain * u_right - self.w_right) * decay


def closed_loop(controller, motor, references, ticks):
    """Run ``ticks`` periods; ``references(k)`` gives (v_ref, omega_ref); return [(t, v, w)]."""
    history = []
    for k in range(ticks):
        v, omega = motor.body()
        history.append((k * DT, v, omega))
        motor.step(*controller.update(*references(k), v, omega))
    v, omega = motor.body()
    history.append((ticks * DT, v, omega))
    return history


def test_pid_hand_computed_sequence():
    """Hand values: kp 2, ki 1, kd 0.5, dt 0.1, setpoint 1, measurements 0, 0.2, 0.5."""
    pid = PID(2.0, 1.0, 0.5, 0.1)
    # k0: e 1,   I 0.1,  D 0           -> 2.0 + 0.1 + 0
    # k1: e 0.8, I 0.18, D -2 (x 0.5)  -> 1.6 + 0.18 - 1.0
    # k2: e 0.5, I 0.23, D -3 (x 0.5)  -> 1.0 + 0.23 - 1.5
    for measurement, expected in ((0.0, 2.1), (0.2, 0.78), (0.5, -0.27)):
        assert pid.update(1.0, measurement) == pytest.approx(expected)
    assert pid.integral == pytest.approx(0.23)
    pid.reset()
    assert pid.update(1.0, 0.0) == pytest.approx(2.1)


def test_pid_filtered_derivative_sequence():
    """Filter tau 0.1 = dt: a = 0.5, so Df = -1 then -2 for raw -2 then -3."""
    pid = PID(2.0, 1.0, 0.5, 0.1, derivative_filter_tau=0.1)
    outputs = [pid.update(1.0, y) for y in (0.0, 0.2, 0.5)]
    assert outputs == [pytest.approx(2.1), pytest.approx(1.28), pytest.approx(0.23)]


def test_pid_no_derivative_kick_on_setpoint_step():
    """Derivative on measurement: a setpoint step with a constant measurement is pure P + I."""
    pid = PID(1.0, 0.0, 10.0, 0.1)
    assert pid.update(0.0, 0.3) == pytest.approx(-0.3)
    assert pid.update(5.0, 0.3) == pytest.approx(4.7)


def test_pid_clamping_anti_windup_hand_sequence():
    """Clamping with ki 1, dt 1, limits +-1: the integral stops at the limit, unwinds at once."""
    pid = PID(0.0, 1.0, 0.0, 1.0, output_limits=(-1.0, 1.0))
    assert pid.update(0.6, 0.0) == pytest.approx(0.6)       # I 0.6
    assert pid.update(0.6, 0.0) == pytest.approx(1.0)       # I would be 1.2: held at 1.0
    assert pid.integral == pytest.approx(1.0)
    for _ in range(20):
        assert pid.update(0.6, 0.0) == pytest.approx(1.0)
    assert pid.integral == pytest.approx(1.0)               # frozen, not 13.2
    assert pid.update(-0.3, 0.0) == pytest.approx(0.7)      # unwinds on the first reversal


def test_pid_anti_windup_with_proportional_saturation():
    """When P alone saturates, the integral does not move at all in that direction."""
    pid = PID(1.0, 10.0, 0.0, 0.1, output_limits=(-1.0, 1.0))
    for _ in range(10):
        assert pid.update(5.0, 0.0) == 1.0
    assert pid.integral == 0.0
    # Error -0.5: P -0.5, I -0.05 (x 10) -> -1.0: negative at once.
    assert pid.update(0.0, 0.5) == pytest.approx(-1.0)
    unclamped = PID(1.0, 10.0, 0.0, 0.1)
    for _ in range(10):
        unclamped.update(5.0, 0.0)
    assert unclamped.update(0.0, 0.5) > 0.0                 # a wound-up integral would lag


def test_pid_validates_arguments():
    """Bad period, limits or filter constant are refused."""
    with pytest.raises(ValueError, match='dt'):
        PID(1, 0, 0, 0.0)
    with pytest.raises(ValueError, match='output_limits'):
        PID(1, 0, 0, 0.1, output_limits=(1.0, -1.0))
    with pytest.raises(ValueError, match='derivative_filter_tau'):
        PID(1, 0, 0, 0.1, derivative_filter_tau=-1.0)


def test_feedforward_and_mixing_hand_values():
    """Feedforward w/K and mixing u_r = ff_r + u_v + u_w, u_l = ff_l + u_v - u_w."""
    controller = WheelVelocityController((2.0, 10.0, 0.0), (3.0, 20.0, 0.0), dt=0.1)
    # v 0.5, omega 1: wheels 7 and 13 rad/s, feedforward 3.5 and 6.5 V.
    assert controller.feedforward(0.5, 1.0) == (pytest.approx(3.5), pytest.approx(6.5))
    assert controller.update(0.5, 1.0, 0.5, 1.0) == (pytest.approx(3.5), pytest.approx(6.5))
    controller.reset()
    # e_v 0.1: u_v = 2 (0.1) + 10 (0.01) = 0.3; e_w 0.2: u_w = 3 (0.2) + 20 (0.02) = 1.0.
    u_left, u_right = controller.update(0.5, 1.0, 0.4, 0.8)
    assert u_left == pytest.approx(3.5 + 0.3 - 1.0)
    assert u_right == pytest.approx(6.5 + 0.3 + 1.0)


def test_output_is_saturated():
    """Voltages never leave +-max_voltage."""
    controller = WheelVelocityController(max_voltage=12.0)
    u_left, u_right = controller.update(2.0, 3.0, 0.0, 0.0)
    assert u_right == 12.0 and -12.0 <= u_left <= 12.0
    assert max(map(abs, controller.update(-2.0, 0.0, 0.0, 0.0))) == 12.0


def settle_metrics(history, index, reference):
    """Return (relative overshoot, max |error| for t >= 0.5 s, values after the peak)."""
    values = [sample[index] for sample in history]
    peak = max(range(len(values)), key=lambda k: values[k])
    late = [abs(v - reference) for (t, *_), v in zip(history, values) if t >= 0.5 - 1e-9]
    return (values[peak] - reference) / reference, max(late), values[peak:]


@pytest.mark.parametrize('v_ref, omega_ref', [(0.5, 0.0), (0.0, 1.0), (0.5, 1.0)])
def test_default_gains_step_settles_within_half_a_second(v_ref, omega_ref):
    """Nominal motor: a step settles within 2 % by 0.5 s, overshoot < 2 %, no oscillation."""
    history = closed_loop(WheelVelocityController(), MotorModel(),
                          lambda k: (v_ref, omega_ref), 100)
    for index, reference in ((1, v_ref), (2, omega_ref)):
        if reference == 0.0:
            assert max(abs(sample[index]) for sample in history) < 1e-9
            continue
        overshoot, late_error, after_peak = settle_metrics(history, index, reference)
        assert overshoot < 0.02
        assert late_error <= 0.02 * reference
        assert all(b <= a + 1e-12 for a, b in zip(after_peak, after_peak[1:]))
        # The integral's share of the transient decays slowly (pole near 1), within 1 % at 5 s.
        assert history[-1][index] == pytest.approx(reference, rel=1e-2)


@pytest.mark.parametrize('motor_gain', [1.6, 2.4])
def test_integral_removes_a_motor_gain_error(motor_gain):
    """With a 20 % wrong motor gain the feedforward alone misses; the loops reach the reference."""
    history = closed_loop(WheelVelocityController(), MotorModel(gain=motor_gain),
                          lambda k: (0.5, 1.0), 400)
    assert history[-1][1] == pytest.approx(0.5, rel=5e-3)
    assert history[-1][2] == pytest.approx(1.0, rel=5e-3)
    proportional_only = WheelVelocityController((10.0, 0.0, 0.0), (1.5, 0.0, 0.0))
    history = closed_loop(proportional_only, MotorModel(gain=motor_gain),
                          lambda k: (0.5, 1.0), 400)
    assert abs(history[-1][1] - 0.5) > 0.01                 # the P-only loop keeps an offset


def test_wheel_anti_windup_during_infeasible_command():
    """5 s of an infeasible command (13 V needed), then a feasible step settles in 0.5 s."""
    controller = WheelVelocityController()
    motor = MotorModel()
    closed_loop(controller, motor, lambda k: (1.0, 2.0), 100)
    # The saturated loops did not wind up: their integral terms stay small (< 0.1 V).
    assert abs(controller.velocity_pid.ki * controller.velocity_pid.integral) < 0.1
    assert abs(controller.angle_pid.ki * controller.angle_pid.integral) < 0.1
    v_start, omega_start = motor.body()
    history = closed_loop(controller, motor, lambda k: (0.5, 0.0), 40)
    # Within 2 % of the step size from 0.5 s on, as for a step from rest.
    assert max(abs(v - 0.5) for t, v, _ in history if t >= 0.5) <= 0.02 * abs(v_start - 0.5)
    assert max(abs(w) for t, _, w in history if t >= 0.5) <= 0.02 * abs(omega_start)


def test_paper_table2_gains_ring_on_this_motor():
    """The paper's Table 2 gains (tuned for its plant) oscillate on ours: why defaults differ."""
    assert PAPER_TABLE2_GAINS.velocity == (110.44, 50.24, 1.0022)
    assert PAPER_TABLE2_GAINS.angle == (60.0, 100.59, 2.213)
    controller = WheelVelocityController(*PAPER_TABLE2_GAINS)
    history = closed_loop(controller, MotorModel(), lambda k: (0.5, 0.0), 40)
    errors = [v - 0.5 for _, v, _ in history[5:]]
    sign_changes = sum(1 for a, b in zip(errors, errors[1:]) if a * b < 0.0)
    assert sign_changes > 10
    assert DEFAULT_VELOCITY_GAINS != PAPER_TABLE2_GAINS.velocity
    assert DEFAULT_ANGLE_GAINS != PAPER_TABLE2_GAINS.angle


def test_set_gains_is_bumpless_for_the_integral_term():
    """Changing ki keeps ki * I; the new gains act from the next update on."""
    pid = PID(1.0, 2.0, 0.0, 0.1)
    for _ in range(5):
        pid.update(1.0, 0.5)                                # I = 0.25, ki I = 0.5
    pid.set_gains(3.0, 4.0, 0.0)
    assert pid.ki * pid.integral == pytest.approx(0.5)
    # next: e 0.5 -> P 1.5, I 0.125 + 0.05 -> ki I 0.7
    assert pid.update(1.0, 0.5) == pytest.approx(1.5 + 0.7)
    pid.set_gains(3.0, 0.0, 0.0)                            # integral off: no division
    assert pid.update(1.0, 0.5) == pytest.approx(1.5)
    pid.set_gains(3.0, 1.0, 0.0)                            # back on: the term restarts at 0
    assert pid.update(1.0, 0.5) == pytest.approx(1.5 + 0.05)
