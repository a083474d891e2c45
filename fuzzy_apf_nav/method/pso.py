"""Particle swarm optimisation (paper section VI, Table 1), the whole swarm evaluated at once.

Global-best PSO (Kennedy and Eberhart; inertia weight of Shi and Eberhart). Particle ``i`` at
iteration ``k`` holds a position ``x_i`` and a velocity ``v_i``; after the swarm is evaluated::

    v_i <- w_k v_i + c1 r1 (pbest_i - x_i) + c2 r2 (gbest - x_i)      r1, r2 ~ U(0, 1) per dim
    v_i <- clip(v_i, -v_max, v_max)                                   velocity clamping
    x_i <- x_i + v_i, then bound handling

- inertia ``w_k`` falls linearly from ``w_max`` (first iteration) to ``w_min`` (last one),
  :func:`inertia`;
- ``v_max = velocity_fraction * (upper - lower)`` per dimension;
- bound handling ("absorbing walls"): a coordinate that leaves ``[lower, upper]`` is put back on
  the bound it crossed and its velocity component is set to zero, so the particle stays
  feasible and does not keep pushing out;
- ``fitness`` receives the whole swarm as an ``(n, dims)`` array and returns ``n`` values: one call
  per iteration, which a vectorised fitness turns into one batch simulation;
- all randomness comes from one ``numpy.random.Generator`` (``seed``), so a run is reproducible.

Table 1 defaults: swarm 100, 200 iterations, c1 = c2 = 2, w from 0.9 to 0.3 (the dimension,
6 for the two PID loops, is given by the bounds).
"""

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class PSOSettings:
    """The PSO's constants; defaults are the paper's Table 1."""

    swarm_size: int = 100
    iterations: int = 200
    c1: float = 2.0
    c2: float = 2.0
    w_max: float = 0.9
    w_min: float = 0.3
    velocity_fraction: float = 0.2

    def __post_init__(self):
        """Refuse settings that cannot run."""
        if self.swarm_size < 1 or self.iterations < 1:
            raise ValueError(f'PSOSettings: swarm_size and iterations must be >= 1, got '
                             f'{self.swarm_size}, {self.iterations}')
        if not (self.c1 >= 0.0 and self.c2 >= 0.0 and self.velocity_fraction > 0.0):
            raise ValueError('PSOSettings: c1, c2 must be >= 0 and velocity_fraction > 0')


@dataclass
class PSOResult:
    """Outcome of a run: the best position, its fitness, and the best fitness per iteration."""

    position: np.ndarray
    fitness: float
    history: np.ndarray
    evaluations: int
    settings: PSOSettings = field(default_factory=PSOSettings)


def inertia(iteration, iterations, w_max=0.9, w_min=0.3):
    """Return the inertia weight of ``iteration`` (0-based): linear from w_max to w_min."""
    if iterations <= 1:
        return w_max
    return w_max - (w_max - w_min) * iteration / (iterations - 1)


def minimise(fitness, lower, upper, settings=PSOSettings(), seed=None, on_iteration=None):
    """Minimise ``fitness`` over the box ``[lower, upper]``; return a :class:`PSOResult`.

    ``fitness(positions)`` maps an ``(n, dims)`` array to ``n`` values (NaN counts as +inf).
    ``on_iteration(k, best_fitness)`` is called after each iteration (progress display).
    """
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    if lower.shape != upper.shape or lower.ndim != 1 or not np.all(lower < upper):
        raise ValueError('minimise: lower and upper must be 1-D of equal length, lower < upper')
    rng = np.random.default_rng(seed)
    n, dims = settings.swarm_size, lower.size
    span = upper - lower
    v_max = settings.velocity_fraction * span
    positions = lower + rng.random((n, dims)) * span
    velocities = rng.uniform(-v_max, v_max, (n, dims))
    best_positions = positions.copy()
    best_values = np.full(n, np.inf)
    global_position, global_value = positions[0].copy(), np.inf
    history = np.empty(settings.iterations)
    for k in range(settings.iterations):
        values = np.asarray(fitness(positions), dtype=float).reshape(n)
        values = np.where(np.isnan(values), np.inf, values)
        improved = values < best_values
        best_values[improved] = values[improved]
        best_positions[improved] = positions[improved]
        leader = int(np.argmin(best_values))
        if best_values[leader] < global_value:
            global_value = float(best_values[leader])
            global_position = best_positions[leader].copy()
        history[k] = global_value
        if on_iteration is not None:
            on_iteration(k, global_value)
        if k == settings.iterations - 1:
            break
        w = inertia(k, settings.iterations, settings.w_max, settings.w_min)
        r1 = rng.random((n, dims))
        r2 = rng.random((n, dims))
        velocities = (w * velocities + settings.c1 * r1 * (best_positions - positions)
                      + settings.c2 * r2 * (global_position - positions))
        velocities = np.clip(velocities, -v_max, v_max)
        positions = positions + velocities
        outside = (positions < lower) | (positions > upper)
        positions = np.clip(positions, lower, upper)
        velocities[outside] = 0.0
    return PSOResult(global_position, global_value, history, n * settings.iterations, settings)
