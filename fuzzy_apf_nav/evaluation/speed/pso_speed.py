"""The time of the full Table 1 PSO tuning run (paper section VI, ``make bench``)."""

import numpy as np

from fuzzy_apf_nav.method.pso import PSOSettings
from fuzzy_apf_nav.tuning.pid_objective import DEFAULT_GAINS, TuningProblem
from fuzzy_apf_nav.tuning.tune_pid import evaluate_presets, tune


def benchmark(seed=1):
    """Time the full Table 1 PSO run (no files written); return and print its figures."""
    problem = TuningProblem()
    problem.fitness(np.array([DEFAULT_GAINS]))              # warm-up outside the timing
    result, tuned, wall = tune(seed, PSOSettings(), problem, progress=False)
    presets, _ = evaluate_presets(problem, tuned)
    figures = {'wall_time_s': wall, 'evaluations': result.evaluations,
               'swarm_evaluations_per_s': result.settings.iterations / wall,
               'fitness_tuned': presets['tuned'][1], 'fitness_defaults': presets['defaults'][1],
               'fitness_table2': presets['table2'][1]}
    print(f"  Table 1 PSO (seed {seed}): {wall:.1f} s, fitness tuned "
          f"{figures['fitness_tuned']:.4g}, defaults {figures['fitness_defaults']:.4g}, "
          f"Table 2 {figures['fitness_table2']:.4g}")
    return figures
