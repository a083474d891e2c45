"""``make bench``: every speed figure of the project from one run on this machine.

Each part keeps its own ``benchmark()`` (returning a dict of figures); this module runs them in
turn, prints each as it comes, and can write them all as JSON. Figures, not pass/fail: speed
targets are read here, never asserted in unit tests.
"""

import argparse
import importlib
import json
import os
import platform
import statistics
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


#: The worlds of the in-process figures: the paper's static one and 250 small posts.
LOOP_WORLDS = ('paper_static', 'posts_250')


def load_note():
    """Return the machine's 1-minute load average as text (figures vary with it)."""
    try:
        return f'load {os.getloadavg()[0]:.2f}'
    except OSError:
        return 'load unknown'


def closed_loop_benchmark(worlds=LOOP_WORLDS, repeats=3):
    """Run each of ``worlds`` in-process ``repeats`` times; return simulated s per wall s.

    Per world: the fastest and the median run (a shared machine's load slows some runs; the
    fastest is the figure a quiet machine gives), and the load average beside them. The runs
    are the graph's: the PID gains of config/pid_gains.yaml (``navigation_bench.wheel_gains``),
    and the escape's modules imported first, as the planner node does at start.
    """
    from fuzzy_apf_nav.additions.escape import load_planning_modules
    from fuzzy_apf_nav.evaluation.navigation_bench import wheel_gains
    from fuzzy_apf_nav.harness.closed_loop import run_world
    from sim_world.world import load_world
    load_planning_modules()
    gains = wheel_gains()
    figures = {}
    for world in worlds:
        loaded = load_world(world)
        run_world(loaded, max_ticks=1, wheel_gains=gains)   # the fuzzy system, built untimed
        walls = []
        for _ in range(repeats):
            start = time.perf_counter()
            record = run_world(loaded, wheel_gains=gains)
            walls.append(time.perf_counter() - start)
        sim_time = record.metrics['sim_time_s']
        best, median = min(walls), statistics.median(walls)
        figures[world] = {'outcome': record.metrics['outcome'], 'sim_time_s': sim_time,
                          'ticks': len(record.commands), 'wall_time_s': best,
                          'median_wall_time_s': median,
                          'sim_seconds_per_wall_second': sim_time / best,
                          'median_sim_seconds_per_wall_second': sim_time / median,
                          'load': load_note()}
        print(f"  {world}: {sim_time:.2f} s simulated ({len(record.commands)} ticks) in "
              f"{best:.3f} s wall -> {sim_time / best:.1f}x real time (median of {repeats}: "
              f"{sim_time / median:.1f}x; {load_note()})")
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
    from fuzzy_apf_nav.evaluation.speed.before_after import report
    print('== issue 29: before, now and the targets', flush=True)
    results['before_after'] = report(results['figures'])
    if args.json:
        with open(args.json, 'w') as out:
            json.dump(results, out, indent=2, default=str)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
