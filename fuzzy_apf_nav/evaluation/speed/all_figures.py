"""``make bench``: every speed figure of the project from one run on this machine.

Each part keeps its own ``benchmark()`` (returning a dict of figures); this module runs them in
turn, prints each as it comes, and can write them all as JSON. Figures, not pass/fail: speed
targets are read here, never asserted in unit tests.
"""

import argparse
import importlib
import json
import platform
import sys
import time

#: (label, module, function) of each benchmark, in the order they run.
SPEED = 'fuzzy_apf_nav.evaluation.speed.'
BENCHMARKS = [
    ('fuzzy evaluator vs scikit-fuzzy', SPEED + 'fuzzy_speed', 'benchmark'),
    ('simulator: bare physics and the full graph in lockstep', SPEED + 'simulator_speed',
     'benchmark'),
    ('simulated laser scan: ticks per second without and with 360 and 720 rays',
     SPEED + 'scan_speed', 'benchmark'),
    ('in-process closed loop', SPEED + 'all_figures', 'closed_loop_benchmark'),
    ('node callbacks: control-step cost', SPEED + 'callback_speed', 'benchmark'),
    ('PSO tuning (Table 1)', SPEED + 'pso_speed', 'benchmark'),
]


def closed_loop_benchmark(world='paper_static'):
    """Run ``world`` in-process; return simulated seconds per wall second."""
    from fuzzy_apf_nav.harness.closed_loop import run_world
    from sim_world.world import load_world
    loaded = load_world(world)
    run_world(loaded, max_ticks=1)            # build the fuzzy system outside the timing
    start = time.perf_counter()
    record = run_world(loaded)
    wall = time.perf_counter() - start
    sim_time = record.metrics['sim_time_s']
    figures = {'world': world, 'outcome': record.metrics['outcome'], 'sim_time_s': sim_time,
               'wall_time_s': wall, 'sim_seconds_per_wall_second': sim_time / wall}
    print(f"  {world}: {sim_time:.2f} s simulated in {wall:.2f} s wall -> "
          f"{sim_time / wall:.1f}x real time")
    return figures


def main(argv=None):
    """Run the benchmarks (all, or those whose label contains --only); print and save them."""
    parser = argparse.ArgumentParser(prog='make bench', description=__doc__)
    parser.add_argument('--only', help='run only benchmarks whose label contains this text')
    parser.add_argument('--json', help='write every figure to this JSON file')
    args = parser.parse_args(argv)
    results = {'machine': platform.platform(), 'python': sys.version.split()[0],
               'date': time.strftime('%Y-%m-%d %H:%M'), 'figures': {}}
    for label, module_name, function in BENCHMARKS:
        if args.only and args.only not in label:
            continue
        print(f'== {label}', flush=True)
        try:
            module = importlib.import_module(module_name)
            run = getattr(module, function)
        except (ImportError, AttributeError) as error:
            print(f'  not available yet: {error}')
            continue
        results['figures'][label] = run()
    if args.json:
        with open(args.json, 'w') as out:
            json.dump(results, out, indent=2, default=str)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
