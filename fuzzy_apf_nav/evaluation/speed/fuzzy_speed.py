"""Speed and accuracy of the compiled fuzzy evaluator against scikit-fuzzy (``make bench``)."""

import math
import time

import numpy as np

from fuzzy_apf_nav.method.fuzzy import build_control_system, FuzzyParams
from fuzzy_apf_nav.method.fuzzy_compiled import (CompiledFuzzySystem, max_difference,
                                                 random_inputs, reference_batch,
                                                 reference_evaluate)


def benchmark(n=10000, seed=0, single_reference_runs=20, single_runs=2000):
    """Compare the compiled system with scikit-fuzzy on the controller's rule base.

    Accuracy: ``n`` random and edge-case inputs (``random_inputs``) through scikit-fuzzy's
    array mode, the first ``single_reference_runs`` of them also through one
    ``ControlSystemSimulation.compute`` each, against ``evaluate_batch`` and ``evaluate``.
    Speed: median time of one ``compute`` on fresh inputs (its cache never hits) against the
    median of ``evaluate`` on single inputs. Returns a dict with ``n``, ``max_diff``,
    ``speedup``, ``reference_seconds``, ``compiled_seconds`` and ``batch_seconds`` (per input).
    """
    from skfuzzy.control import ControlSystemSimulation

    ctrl_system = build_control_system(FuzzyParams())
    compiled = CompiledFuzzySystem.from_control_system(ctrl_system)
    inputs = random_inputs(compiled, n, np.random.default_rng(seed))
    start = time.perf_counter()
    batch = compiled.evaluate_batch(inputs)
    batch_seconds = (time.perf_counter() - start) / n
    max_diff = max_difference(reference_batch(ctrl_system, inputs), batch)
    simulation = ControlSystemSimulation(ctrl_system)
    reference_times, compiled_times = [], []
    for i in range(single_reference_runs):
        sample = {name: float(values[i]) for name, values in inputs.items()}
        t0 = time.perf_counter()
        expected = reference_evaluate(simulation, sample)
        reference_times.append(time.perf_counter() - t0)
        got = compiled.evaluate(**sample)
        max_diff = max(max_diff, max_difference(
            {k: expected.get(k, math.nan) for k in compiled.output_names}, got))
    for i in range(single_runs):
        sample = {name: float(values[i % n]) for name, values in inputs.items()}
        t0 = time.perf_counter()
        compiled.evaluate(**sample)
        compiled_times.append(time.perf_counter() - t0)
    reference_seconds = float(np.median(reference_times))
    compiled_seconds = float(np.median(compiled_times))
    print(f'  {n} inputs: max |diff| {max_diff:.2e}; '
          f'one inference {compiled_seconds * 1e6:.0f} us '
          f'vs scikit-fuzzy {reference_seconds * 1e3:.0f} ms -> '
          f'{reference_seconds / compiled_seconds:.0f}x; batch {batch_seconds * 1e6:.1f} us/input')
    return {'n': n, 'max_diff': max_diff, 'speedup': reference_seconds / compiled_seconds,
            'reference_seconds': reference_seconds, 'compiled_seconds': compiled_seconds,
            'batch_seconds': batch_seconds}
