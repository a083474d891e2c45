"""Tests of fuzzy_apf_nav.tuning.pid_objective: the batch plant and controller are the real ones.

The batch robot must be ``sim_world.dynamics.DiffDriveRobot`` and the batch controller
``core.pid.WheelVelocityController``, step for step; then the fitness and the tuning itself.
"""

import math

import numpy as np
import pytest

from fuzzy_apf_nav.pipeline.wheel_step import WheelControlStep
from fuzzy_apf_nav.method.pid import PID, WheelVelocityController
from fuzzy_apf_nav.tuning.pid_objective import (BatchPID, BatchRobot, BatchWheelController,
                                                DEFAULT_GAINS, default_profiles, GAIN_BOUNDS,
                                                TABLE2_GAINS, TuningProblem)
from fuzzy_apf_nav.method.pso import PSOSettings
from fuzzy_apf_nav.tuning.tune_pid import tune
from sim_world.dynamics import DiffDriveRobot
from fuzzy_apf_nav.robot.body import RobotParams

STATE = ('x', 'y', 'yaw', 'w_left', 'w_right', 'angle_left', 'angle_right',
         'distance_travelled')


def test_batch_robot_matches_diff_drive_robot_step_for_step():
    """Random voltages (saturating ones too), straight lines and turns: equal to 1e-12."""
    rng = np.random.default_rng(5)
    count, steps, dt = 6, 400, RobotParams().physics_dt
    voltages = rng.uniform(-15.0, 15.0, (steps // 10, 2, count)).repeat(10, axis=0)
    voltages[:, 1, 0] = voltages[:, 0, 0]                   # robot 0 drives straight
    batch = BatchRobot(shape=(count,))
    robots = [DiffDriveRobot() for _ in range(count)]
    for u_left, u_right in voltages:
        batch.step(u_left, u_right, dt)
        for i, robot in enumerate(robots):
            robot.step(u_left[i], u_right[i], dt)
        for name in STATE:
            expected = [getattr(robot, name) for robot in robots]
            np.testing.assert_allclose(getattr(batch, name), expected, rtol=0, atol=1e-12,
                                       err_msg=name)
    assert np.ptp([r.yaw for r in robots]) > 1.0            # the robots really turned


def test_batch_robot_without_pose_has_the_same_wheel_speeds():
    """The fitness path (pose=False) advances the motors identically."""
    full, wheels_only = BatchRobot(shape=(3,)), BatchRobot(shape=(3,))
    u = np.array([[3.0, -20.0, 7.5], [12.0, 4.0, -1.0]])
    for _ in range(50):
        full.step(u[0], u[1], 0.005)
        wheels_only.step(u[0], u[1], 0.005, pose=False)
    assert np.array_equal(full.w_left, wheels_only.w_left)
    assert np.array_equal(full.w_right, wheels_only.w_right)
    assert np.all(wheels_only.x == 0.0)


def test_batch_pid_matches_pid_with_clamping_and_filter():
    """Saturating outputs and a derivative filter: the same sequence as core.pid.PID."""
    rng = np.random.default_rng(2)
    gains = [(2.0, 5.0, 0.3), (0.0, 40.0, 0.0), (30.0, 0.0, 1.0), (1.0, 10.0, 0.05)]
    scalar = [PID(*g, 0.05, (-1.0, 1.5), derivative_filter_tau=0.02) for g in gains]
    batch = BatchPID(*np.array(gains).T, 0.05, (len(gains),), (-1.0, 1.5), 0.02)
    for _ in range(200):
        setpoint, measurement = rng.uniform(-1.0, 1.0, (2, len(gains)))
        out = batch.update(setpoint, measurement)
        expected = [p.update(s, m) for p, s, m in zip(scalar, setpoint, measurement)]
        np.testing.assert_allclose(out, expected, rtol=0, atol=1e-12)
        np.testing.assert_allclose(batch.integral, [p.integral for p in scalar], atol=1e-12)


def test_batch_controller_matches_wheel_controller_in_closed_loop():
    """Each gain vector's closed loop (scalar controller + DiffDriveRobot) is reproduced."""
    rng = np.random.default_rng(9)
    params = RobotParams()
    lower, upper = np.array(GAIN_BOUNDS).T
    gains = np.vstack([DEFAULT_GAINS, TABLE2_GAINS, lower + rng.random((4, 6)) * (upper - lower)])
    n = len(gains)
    batch_robot = BatchRobot(params, (n,))
    batch = BatchWheelController(gains, (n,), 0.05, params)
    robots = [DiffDriveRobot(params) for _ in range(n)]
    steps = [WheelControlStep(0.05, g[:3], g[3:]) for g in gains]
    saturated = 0
    for k in range(120):
        v_ref, omega_ref = (1.1, 2.0) if k < 40 else (0.3 * math.sin(0.2 * k), -1.0)
        measured = batch.measure(batch_robot.w_left, batch_robot.w_right)
        u_left, u_right = batch.update(v_ref, omega_ref, *measured)
        expected = np.array([step((v_ref, omega_ref), (robot.w_left, robot.w_right))
                             for step, robot in zip(steps, robots)])
        np.testing.assert_allclose(np.column_stack([u_left, u_right]), expected,
                                   rtol=0, atol=1e-12, err_msg=f'tick {k}')
        saturated += int(np.sum(np.abs(expected) == params.max_voltage))
        for _ in range(10):
            batch_robot.step(u_left, u_right, params.physics_dt)
            for robot, (ul, ur) in zip(robots, expected):
                robot.step(ul, ur, params.physics_dt)
    assert saturated > 50                                   # the anti-windup paths ran


def scalar_fitness(gains, problem):
    """Eq. 14 computed one profile at a time with the scalar controller and robot."""
    squares_theta, squares_v, samples = 0.0, 0.0, 0
    controller_gains = (tuple(gains[:3]), tuple(gains[3:]))
    for v_refs, omega_refs in zip(problem.profiles.v_ref, problem.profiles.omega_ref):
        robot = DiffDriveRobot(problem.params)
        controller = WheelVelocityController(*controller_gains, dt=problem.control_period)
        for v_ref, omega_ref in zip(v_refs, omega_refs):
            v, omega = 0.5 * 0.05 * (robot.w_right + robot.w_left), \
                0.05 * (robot.w_right - robot.w_left) / 0.3
            u = controller.update(v_ref, omega_ref, v, omega)
            for _ in range(problem.substeps):
                robot.step(*u, problem.params.physics_dt)
                v, omega = robot.body_velocity()
                squares_v += (v_ref - v) ** 2
                squares_theta += (omega_ref - omega) ** 2
                samples += 1
    return squares_theta / samples + squares_v / samples


def test_fitness_is_eq14_on_the_scalar_loop():
    """The batch fitness of the defaults and of Table 2 equals the scalar computation."""
    problem = TuningProblem()
    batch = problem.fitness(np.array([DEFAULT_GAINS, TABLE2_GAINS]))
    expected = [scalar_fitness(DEFAULT_GAINS, problem), scalar_fitness(TABLE2_GAINS, problem)]
    np.testing.assert_allclose(batch, expected, rtol=1e-10)
    # Table 2 rings on this plant: far worse than the hand-set defaults.
    assert batch[1] > 10 * batch[0]


def test_profiles_are_steps_and_ramps_in_speed_and_yaw_rate():
    """The documented profiles: 2 s each, at the control period, one saturating."""
    profiles = default_profiles()
    assert profiles.names == ('speed_step', 'speed_step_down', 'speed_ramp', 'yaw_rate_step',
                              'yaw_rate_ramp', 'turn_while_driving', 'saturating_speed_steps')
    assert profiles.v_ref.shape == profiles.omega_ref.shape == (7, 40)
    ramp = profiles.v_ref[2]
    assert ramp[0] == 0.0 and ramp[-1] == 1.0 and np.all(np.diff(ramp) >= 0.0)
    assert np.max(profiles.v_ref) / (0.05 * 2.0) == pytest.approx(11.0)   # 11 V feedforward


def test_heading_error_is_the_integrated_rate_error():
    """With no turning profile error the heading error is zero; on a yaw-rate step it lags."""
    problem = TuningProblem()
    responses = problem.simulate(np.array([DEFAULT_GAINS]))
    index = problem.profiles.names.index('yaw_rate_step')
    assert np.all(responses.heading_error[0, 0] == 0.0)
    lag = responses.heading_error[0, index]
    assert lag[5] > 0.0
    assert np.isnan(problem.simulate(np.array([DEFAULT_GAINS]), heading=False).heading_error).all()


def test_small_pso_run_beats_the_defaults():
    """A 12-particle, 10-iteration swarm already finds gains better than the hand-set ones."""
    problem = TuningProblem()
    result, tuned, _ = tune(seed=1, settings=PSOSettings(swarm_size=12, iterations=10),
                            problem=problem, progress=False)
    defaults, tuned_fitness = problem.fitness(np.array([DEFAULT_GAINS, tuned]))
    assert tuned_fitness < defaults
    assert all(low <= g <= high for g, (low, high) in zip(tuned, GAIN_BOUNDS))
    assert result.fitness == pytest.approx(tuned_fitness, rel=1e-4)
