"""Robot dynamics: motor lag vs the analytic exponential, kinematics vs closed-form arcs."""

import math

import pytest

from fuzzy_apf_nav.basics.kinematics import wrap_angle
from sim_world.dynamics import DiffDriveRobot, simulator_wrap_angle
from fuzzy_apf_nav.robot.body import RobotParams

P = RobotParams()
K, TAU, R, L = P.motor_gain, P.motor_time_constant, P.wheel_radius, P.wheel_separation


def run(robot, u_left, u_right, duration, dt):
    """Step ``robot`` for ``duration`` seconds with constant voltages."""
    for _ in range(int(round(duration / dt))):
        robot.step(u_left, u_right, dt)
    return robot


def test_defaults_are_the_architecture_table():
    """The defaults of docs/architecture.md."""
    assert (P.radius, P.wheel_radius, P.wheel_separation, P.max_speed) == (0.2, 0.05, 0.3, 1.0)
    assert (P.motor_gain, P.motor_time_constant, P.max_voltage, P.physics_dt) == (
        2.0, 0.1, 12.0, 0.005)


def test_params_refuse_non_positive_values():
    """A zero time constant cannot be integrated."""
    with pytest.raises(ValueError, match='motor_time_constant'):
        RobotParams(motor_time_constant=0.0)


@pytest.mark.parametrize('angle, expected', [
    (0.0, 0.0), (math.pi, math.pi), (-math.pi, math.pi), (3 * math.pi / 2, -math.pi / 2),
    (7.0, 7.0 - 2 * math.pi), (-7.0, -7.0 + 2 * math.pi)])
def test_simulator_wrap_angle(angle, expected):
    """Angles land in (-pi, pi]."""
    assert simulator_wrap_angle(angle) == pytest.approx(expected)


def test_the_simulator_s_wrap_is_its_own():
    """It rounds through yaw + pi, unlike ``basics.kinematics.wrap_angle``.

    An in-range yaw of a run comes back changed in its last bits, which the other returns as it
    is: the two are not exchangeable.
    """
    yaw = 1.0001377761727537
    assert wrap_angle(yaw) == yaw
    assert simulator_wrap_angle(yaw) == 1.0001377761727532


@pytest.mark.parametrize('dt', [0.005, 0.05, 0.3])
def test_motor_step_response_is_the_exact_exponential(dt):
    """From rest, w(t) = K u (1 - exp(-t / tau)) and angle(t) = K u (t - tau (1 - exp(-t/tau)))."""
    u = 3.0
    robot = run(DiffDriveRobot(), u, -u, 0.6, dt)
    t = 0.6
    w_expected = K * u * (1.0 - math.exp(-t / TAU))
    angle_expected = K * u * (t - TAU * (1.0 - math.exp(-t / TAU)))
    assert robot.w_left == pytest.approx(w_expected, rel=1e-12)
    assert robot.w_right == pytest.approx(-w_expected, rel=1e-12)
    assert robot.angle_left == pytest.approx(angle_expected, rel=1e-12)
    assert robot.angle_right == pytest.approx(-angle_expected, rel=1e-12)


def test_motor_from_moving_state_decays_to_new_target():
    """With w0 != K u the exponential runs from w0: w = K u + (w0 - K u) exp(-t / tau)."""
    robot = DiffDriveRobot()
    robot.w_left = 10.0
    run(robot, 1.0, 1.0, 0.25, 0.005)
    assert robot.w_left == pytest.approx(2.0 + 8.0 * math.exp(-2.5), rel=1e-12)


def test_voltage_saturates():
    """100 V acts as 12 V: steady speed K * 12 = 24 rad/s; -100 V as -12 V."""
    robot = run(DiffDriveRobot(), 100.0, -100.0, 3.0, 0.005)
    assert robot.w_left == pytest.approx(24.0, rel=1e-9)
    assert robot.w_right == pytest.approx(-24.0, rel=1e-9)


def test_body_velocity_formula():
    """V = r (w_r + w_l) / 2, omega = r (w_r - w_l) / L."""
    robot = DiffDriveRobot()
    robot.w_left, robot.w_right = 4.0, 10.0
    v, omega = robot.body_velocity()
    assert v == pytest.approx(0.05 * 14.0 / 2.0)
    assert omega == pytest.approx(0.05 * 6.0 / 0.3)


def at_steady_state(u_left, u_right, x=0.0, y=0.0, yaw=0.0):
    """Return a robot already turning its wheels at K u (no transient)."""
    robot = DiffDriveRobot(P, x, y, yaw)
    robot.w_left, robot.w_right = K * u_left, K * u_right
    return robot


@pytest.mark.parametrize('dt', [0.005, 0.1, 2.0])
def test_steady_arc_matches_the_closed_form_circle(dt):
    """Constant (v, omega): the centre runs on the circle of radius v / omega, for any dt."""
    u_left, u_right, yaw0, x0, y0 = 4.0, 8.0, 0.7, 1.0, -2.0
    robot = run(at_steady_state(u_left, u_right, x0, y0, yaw0), u_left, u_right, 4.0, dt)
    v = R * K * (u_left + u_right) / 2.0
    omega = R * K * (u_right - u_left) / L
    t = 4.0
    turning_radius = v / omega
    assert robot.x == pytest.approx(x0 + turning_radius * (math.sin(yaw0 + omega * t)
                                                           - math.sin(yaw0)), abs=1e-9)
    assert robot.y == pytest.approx(y0 - turning_radius * (math.cos(yaw0 + omega * t)
                                                           - math.cos(yaw0)), abs=1e-9)
    assert robot.yaw == pytest.approx(simulator_wrap_angle(yaw0 + omega * t), abs=1e-9)
    assert robot.distance_travelled == pytest.approx(v * t, rel=1e-12)


def test_straight_line_and_spin_in_place():
    """Equal voltages go straight; opposite voltages turn on the spot."""
    robot = run(at_steady_state(5.0, 5.0, yaw=math.pi / 6), 5.0, 5.0, 2.0, 0.005)
    distance = R * K * 5.0 * 2.0
    assert (robot.x, robot.y) == pytest.approx(
        (distance * math.cos(math.pi / 6), distance * math.sin(math.pi / 6)), abs=1e-12)
    assert robot.yaw == pytest.approx(math.pi / 6, abs=1e-15)
    spin = run(at_steady_state(-3.0, 3.0), -3.0, 3.0, 1.0, 0.005)
    assert (spin.x, spin.y) == pytest.approx((0.0, 0.0), abs=1e-12)
    assert spin.yaw == pytest.approx(simulator_wrap_angle(R * K * 6.0 / L), abs=1e-12)


def test_heading_is_exact_during_the_motor_transient():
    """Yaw is linear in the wheel angles: yaw = r (angle_r - angle_l) / L exactly, from rest."""
    robot = run(DiffDriveRobot(), 2.0, 6.0, 0.5, 0.005)
    assert robot.yaw == pytest.approx(R * (robot.angle_right - robot.angle_left) / L, abs=1e-12)


def test_transient_position_converges_at_second_order():
    """From straight driving into a turn, v / omega varies: the error shrinks as dt squared."""
    def cruising():
        robot = DiffDriveRobot()
        robot.w_left = robot.w_right = 16.0
        return robot

    reference = run(cruising(), 2.0, 7.0, 1.0, 0.00005)
    errors = []
    for dt in (0.05, 0.005):
        robot = run(cruising(), 2.0, 7.0, 1.0, dt)
        errors.append(math.hypot(robot.x - reference.x, robot.y - reference.y))
        assert robot.yaw == pytest.approx(reference.yaw, abs=1e-12)
    assert errors[1] < 1e-5
    assert 50.0 < errors[0] / errors[1] < 200.0
