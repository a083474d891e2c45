"""Tests of fuzzy_apf_nav.method.pso: known minima, the inertia schedule, clamping and bounds."""

import numpy as np
import pytest

from fuzzy_apf_nav.method.pso import inertia, minimise, PSOSettings


def sphere(x):
    """Sum of squares, minimum 0 at the origin."""
    return np.sum(x ** 2, axis=1)


def rosenbrock(x):
    """Rosenbrock's valley, minimum 0 at (1, ..., 1)."""
    return np.sum(100.0 * (x[:, 1:] - x[:, :-1] ** 2) ** 2 + (1.0 - x[:, :-1]) ** 2, axis=1)


def test_table1_defaults():
    """Swarm 100, 200 iterations, c1 = c2 = 2, inertia 0.9 -> 0.3."""
    settings = PSOSettings()
    assert (settings.swarm_size, settings.iterations) == (100, 200)
    assert (settings.c1, settings.c2, settings.w_max, settings.w_min) == (2.0, 2.0, 0.9, 0.3)


def test_inertia_falls_linearly_from_w_max_to_w_min():
    """First iteration 0.9, last 0.3, equal steps in between."""
    weights = [inertia(k, 200) for k in range(200)]
    assert weights[0] == 0.9 and weights[-1] == pytest.approx(0.3)
    steps = np.diff(weights)
    assert np.allclose(steps, -0.6 / 199)
    assert inertia(50, 101, 1.0, 0.0) == pytest.approx(0.5)


def test_sphere_minimum_found():
    """6-D sphere on [-5, 5]: the optimum to 1e-8 with a fixed seed."""
    result = minimise(sphere, -5.0 * np.ones(6), 5.0 * np.ones(6), seed=3)
    assert result.fitness < 1e-8
    assert np.allclose(result.position, 0.0, atol=1e-4)


def test_rosenbrock_minimum_found():
    """2-D Rosenbrock on [-2, 2]: (1, 1) to 1e-3 with a fixed seed."""
    result = minimise(rosenbrock, [-2.0, -2.0], [2.0, 2.0], seed=3)
    assert result.fitness < 1e-6
    assert np.allclose(result.position, 1.0, atol=1e-3)


def test_history_is_best_so_far_and_run_is_reproducible():
    """The history never rises, ends at the result; the same seed gives the same run."""
    settings = PSOSettings(swarm_size=20, iterations=30)
    first = minimise(rosenbrock, [-2.0] * 3, [2.0] * 3, settings, seed=7)
    again = minimise(rosenbrock, [-2.0] * 3, [2.0] * 3, settings, seed=7)
    other = minimise(rosenbrock, [-2.0] * 3, [2.0] * 3, settings, seed=8)
    assert len(first.history) == 30 and first.evaluations == 600
    assert np.all(np.diff(first.history) <= 0.0)
    assert first.history[-1] == first.fitness
    assert np.array_equal(first.position, again.position)
    assert not np.array_equal(first.position, other.position)


def test_whole_swarm_per_call_inside_bounds_with_clamped_steps():
    """One call per iteration with the whole swarm, always in the box, steps <= v_max."""
    lower, upper = np.array([0.0, -1.0]), np.array([1.0, 3.0])
    settings = PSOSettings(swarm_size=15, iterations=25, velocity_fraction=0.1)
    calls = []

    def record(positions):
        calls.append(positions.copy())
        return np.sum((positions - np.array([2.0, -2.0])) ** 2, axis=1)   # outside the box

    result = minimise(record, lower, upper, settings, seed=0)
    assert len(calls) == 25 and all(c.shape == (15, 2) for c in calls)
    assert all(np.all(c >= lower) and np.all(c <= upper) for c in calls)
    v_max = 0.1 * (upper - lower)
    for before, after in zip(calls, calls[1:]):
        assert np.all(np.abs(after - before) <= v_max + 1e-12)
    # The constrained optimum is the corner nearest (2, -2), reached on the walls.
    assert np.allclose(result.position, [1.0, -1.0])


def test_nan_fitness_counts_as_worst():
    """A particle whose fitness is NaN never becomes the best."""
    def half_nan(x):
        values = sphere(x)
        return np.where(x[:, 0] < 0.0, np.nan, values)

    result = minimise(half_nan, [-1.0, -1.0], [1.0, 1.0], PSOSettings(30, 40), seed=1)
    assert np.isfinite(result.fitness) and result.position[0] >= 0.0


def test_settings_and_bounds_are_validated():
    """Empty swarms and inverted boxes are refused."""
    with pytest.raises(ValueError, match='swarm_size'):
        PSOSettings(swarm_size=0)
    with pytest.raises(ValueError, match='lower'):
        minimise(sphere, [1.0], [0.0])
