"""Speed of the simulator: bare physics steps per second, and the real-time factor of the graph.

``benchmark()`` returns (and prints) both figures:

- ``physics_steps_per_s``: ``Simulation.step`` on a 200-obstacle cluttered world (generated,
  seed 0, in a walled 20 m x 20 m square) with constant wheel voltages (2 V, 4 V: a 0.45 m
  circle at 0.3 m/s inside the clear zone round the start, so no contact); no sensor reads.
  ``ticks_with_ranges_per_s`` adds the three range reads per
  control tick, as the simulator node does.
- ``graph_rtf``: one lockstep run of ``paper_static`` through the whole graph with the launcher
  (every node its own process): simulated seconds over the wall seconds between the simulator's
  "first tick published" and "outcome" log lines, so start-up and shutdown are left out.
"""

from dataclasses import replace
import json
from pathlib import Path
import re
import subprocess
import sys
import tempfile
import time

from sim_world.generator import generate_world
from sim_world.simulation import Simulation

LOG_LINE = re.compile(r'\[(?P<stamp>\d+\.\d+)\] \[simulator\]: (?P<text>.*)')


def cluttered_world(count=200, seed=0):
    """Return a generated world with exactly ``count`` obstacles plus its four walls."""
    world = generate_world(seed, density=0.3, size_range=(0.2, 0.5), area=(20.0, 20.0))
    walls = world.obstacles[-4:]
    inner = world.obstacles[:-4]
    if len(inner) < count:
        raise RuntimeError(f'cluttered_world: only {len(inner)} obstacles generated')
    return replace(world, obstacles=inner[:count] + walls, stop_on_collision=False)


def physics_steps_per_second(world=None, ticks=400, with_ranges=False):
    """Return the physics steps (or control ticks with ranges) per wall second."""
    world = world or cluttered_world()
    sim = Simulation(world)
    started = time.perf_counter()
    for _ in range(ticks):
        if with_ranges:
            sim.ranges()
        sim.step(2.0, 4.0)
    elapsed = time.perf_counter() - started
    return (ticks if with_ranges else ticks * sim.substeps) / elapsed


def graph_real_time_factor(world='paper_static', runs_dir=None):
    """Run ``world`` through the graph with the launcher; return its figures (dict)."""
    runs_dir = Path(runs_dir or tempfile.mkdtemp(prefix='sim_bench_'))
    started = time.monotonic()
    result = subprocess.run([sys.executable, '-m', 'fuzzy_apf_nav.cli', 'run', world,
                             '--runs-dir', str(runs_dir)], capture_output=True, text=True)
    wall_total = time.monotonic() - started
    run_dir = sorted(runs_dir.glob(f'{Path(world).stem}-*'))[-1]
    summary = json.loads((run_dir / 'summary.json').read_text())
    stamps = {}
    for line in (run_dir / 'logs' / 'simulator.log').read_text().splitlines():
        match = LOG_LINE.search(line)
        if match:
            key = 'first' if match['text'] == 'first tick published' else \
                'outcome' if match['text'].startswith('outcome') else None
            if key and key not in stamps:
                stamps[key] = float(match['stamp'])
    running = stamps.get('outcome', float('nan')) - stamps.get('first', float('nan'))
    sim_time = summary.get('sim_time_s') or float('nan')
    return {'graph_world': world, 'graph_outcome': summary.get('outcome'),
            'graph_ticks': summary.get('ticks'), 'graph_sim_time_s': sim_time,
            'graph_running_wall_s': round(running, 3), 'graph_total_wall_s': round(wall_total, 3),
            'graph_rtf': round(sim_time / running, 3), 'graph_ticks_per_s':
            round(summary.get('ticks', 0) / running, 1), 'launcher_exit': result.returncode}


def benchmark(graph=True):
    """Return and print the simulator's speed figures (``graph=False`` skips the ROS run)."""
    world = cluttered_world()
    figures = {
        'obstacles': len(world.obstacles),
        'physics_steps_per_s': round(physics_steps_per_second(world)),
        'ticks_with_ranges_per_s': round(physics_steps_per_second(world, with_ranges=True)),
    }
    if graph:
        figures.update(graph_real_time_factor())
    for key, value in figures.items():
        print(f'{key:>26}: {value}')
    return figures


if __name__ == '__main__':
    benchmark(graph='--no-graph' not in sys.argv)
