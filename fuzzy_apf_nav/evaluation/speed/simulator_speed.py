"""Speed of the simulator: bare physics steps per second, and the real-time factor of the graph.

``benchmark()`` returns (and prints) both figures:

- ``physics_steps_per_s``: ``Simulation.step`` on a 200-obstacle cluttered world (generated,
  seed 0, in a walled 20 m x 20 m square) with constant wheel voltages (2 V, 4 V: a 0.45 m
  circle at 0.3 m/s inside the clear zone round the start, so no contact); no sensor reads.
  ``ticks_with_ranges_per_s`` adds the three range reads per
  control tick, as the simulator node does.
- ``graph_rtf``: one lockstep run of each of :data:`GRAPH_WORLDS` through the whole graph with
  the launcher (every node its own process): simulated seconds over the wall seconds between
  the simulator's "first tick published" and "outcome" log lines, so start-up and shutdown are
  left out; those two are ``graph_startup_s`` and ``graph_exit_s``, and ``graph_hops`` says
  where a tick's time goes (``graph_hops``).

``python -m fuzzy_apf_nav.evaluation.speed.simulator_speed --graph-only [WORLD ...]`` measures
the graph alone (``--no-hops``: without the listener of the per-hop breakdown). ``make bench``
takes the figures from a run without that listener and the breakdown from a second run with it
(:func:`probed_graph_figures`).
"""

from dataclasses import replace
import json
import math
import os
from pathlib import Path
import re
import resource
import subprocess
import sys
import tempfile
import time

from fuzzy_apf_nav.evaluation.speed import graph_hops
from fuzzy_apf_nav.harness.ros_domains import release_domain_id, reserve_domain_id
from sim_world.generator import generate_world
from sim_world.simulation import Simulation

#: The worlds whose graph real-time factor is measured (issue 29: 10x and 5x on a quiet machine).
GRAPH_WORLDS = ('paper_static', 'posts_250')
LOG_LINE = re.compile(r'\[(?P<stamp>\d+\.\d+)\] \[(?P<node>\w+)\]: (?P<text>.*)')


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


def log_stamps(run_dir):
    """Return the wall stamps (s) of a run's milestones in its node logs.

    ``first`` and ``outcome``: the simulator's ``first tick published`` and ``outcome`` lines;
    ``bag``: the recorder's ``finalized`` line.
    """
    stamps = {}
    logs = Path(run_dir) / 'logs'
    for node, key, starts in (('simulator', 'first', 'first tick published'),
                              ('simulator', 'outcome', 'outcome'),
                              ('recorder', 'bag', 'bag ')):
        for line in (logs / f'{node}.log').read_text().splitlines():
            match = LOG_LINE.search(line)
            if match and match['node'] == node and match['text'].startswith(starts) \
                    and (key != 'bag' or 'finalized' in match['text']):
                stamps[key] = float(match['stamp'])
                break
    return stamps


def _run_cli(world, run_dir, domain):
    """Run ``fuzzy-apf-nav run world`` on ``domain``; return its result and times.

    ``(result, wall start (epoch s), wall duration (s), wall end (epoch s), CPU seconds of the
    children)``: the CPU is user and system time of the launcher and its nodes.
    """
    started, wall_started = time.monotonic(), time.time()
    cpu_before = resource.getrusage(resource.RUSAGE_CHILDREN)
    result = subprocess.run([sys.executable, '-m', 'fuzzy_apf_nav.cli', 'run', world,
                             '--run-dir', str(run_dir), '--domain-id', str(domain)],
                            capture_output=True, text=True,
                            env=dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE=os.environ.get(
                                'ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')))
    wall_total, wall_ended = time.monotonic() - started, time.time()
    cpu_after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (cpu_after.ru_utime + cpu_after.ru_stime
           - cpu_before.ru_utime - cpu_before.ru_stime)
    return result, wall_started, wall_total, wall_ended, cpu


def graph_real_time_factor(world='paper_static', runs_dir=None, hops=True):
    """Run ``world`` through the graph with the launcher; return its figures (dict).

    ``graph_startup_s``: from starting ``fuzzy-apf-nav run`` to the first tick published;
    ``graph_exit_s``: from the outcome to the launcher's exit (bag, summary and plot done), of
    which ``graph_exit_bag_closed_s`` until the recorder closed the bag and
    ``graph_exit_summary_s`` until ``summary.json`` was written (after the plot);
    ``graph_rtf``: simulated over wall seconds between the two; ``graph_cpu_s``: the CPU
    seconds (user and system) of the launcher and every node, start to end: a count of work
    that a loaded machine changes less than the wall times; ``graph_nodes_peak_rss_mb``: the
    peak of the nodes' summed RSS (``soak.PeakMemory``, sampled every 0.5 s), and
    ``graph_nodes_peak_pss_mb`` of their summed PSS (shared library pages counted once over the
    five, which their RSS counts in each). With ``hops`` a
    :class:`graph_hops.HopProbe` listens on the run's domain and ``graph_hops`` is the
    per-hop breakdown (:func:`graph_hops.hop_breakdown`).
    """
    from fuzzy_apf_nav.evaluation.soak import PeakMemory
    run_dir = Path(runs_dir or tempfile.mkdtemp(prefix='sim_bench_')) / Path(world).stem
    domain = reserve_domain_id()
    probe = graph_hops.HopProbe(domain) if hops else None
    memory = PeakMemory(run_dir)
    try:
        if probe:
            probe.start()
        memory.start()
        result, wall_started, wall_total, wall_ended, cpu = _run_cli(world, run_dir, domain)
        samples = probe.stop() if probe else None
    finally:
        memory.stop()
        release_domain_id(domain)
    summary = json.loads((run_dir / 'summary.json').read_text())
    stamps = log_stamps(run_dir)
    first, outcome = stamps.get('first', math.nan), stamps.get('outcome', math.nan)
    summary_written = (run_dir / 'summary.json').stat().st_mtime
    running = outcome - first
    sim_time = summary.get('sim_time_s') or math.nan
    figures = {'graph_world': world, 'graph_outcome': summary.get('outcome'),
               'graph_ticks': summary.get('ticks'), 'graph_sim_time_s': sim_time,
               'graph_startup_s': round(first - wall_started, 3),
               'graph_running_wall_s': round(running, 3),
               'graph_exit_s': round(wall_ended - outcome, 3),
               'graph_exit_bag_closed_s': round(stamps.get('bag', math.nan) - outcome, 3),
               'graph_exit_summary_s': round(summary_written - outcome, 3),
               'graph_total_wall_s': round(wall_total, 3),
               'graph_cpu_s': round(cpu, 3),
               'graph_nodes_peak_rss_mb': round(memory.peak, 1),
               'graph_nodes_peak_pss_mb': round(memory.peak_pss, 1),
               'graph_rtf': round(sim_time / running, 3), 'graph_ticks_per_s':
               round((summary.get('ticks') or 0) / running, 1),
               'launcher_exit': result.returncode}
    if samples is not None:
        figures['graph_hops'] = graph_hops.hop_breakdown(samples)
    return figures


def print_graph_figures(figures):
    """Print a :func:`graph_real_time_factor` result: figures, then the per-hop table."""
    for key, value in figures.items():
        if key != 'graph_hops':
            print(f'{key:>26}: {value}')
    if 'graph_hops' in figures:
        print('\n'.join(graph_hops.format_breakdown(figures['graph_hops'])))


def benchmark(graph=True):
    """Return and print the simulator's speed figures (``graph=False`` skips the ROS run)."""
    world = cluttered_world()
    figures = {
        'obstacles': len(world.obstacles),
        'physics_steps_per_s': round(physics_steps_per_second(world)),
        'ticks_with_ranges_per_s': round(physics_steps_per_second(world, with_ranges=True)),
    }
    for key, value in figures.items():
        print(f'{key:>26}: {value}')
    if graph:
        for name in GRAPH_WORLDS:
            graph = probed_graph_figures(name)
            print_graph_figures(graph)
            figures[f'graph {name}'] = graph
    return figures


def probed_graph_figures(world):
    """Return ``world``'s graph figures from a run without the probe, hops from one with it.

    The probe is one more reader of six topics, spun by rclpy's Python executor beside the
    graph: on two cores it slows the run it measures (paper_static: about 12x without it,
    8.5x with it). So the figures are those of a run as a user makes it, and
    ``graph_hops`` (with ``graph_rtf_with_probe``) that of a second run, probed.
    """
    figures = graph_real_time_factor(world, hops=False)
    probed = graph_real_time_factor(world, hops=True)
    figures['graph_rtf_with_probe'] = probed['graph_rtf']
    figures['graph_hops'] = probed.get('graph_hops', {})
    return figures


def main(argv):
    """Command line: ``--no-graph``, or ``--graph-only [--no-hops] [WORLD ...]``."""
    if '--graph-only' not in argv:
        benchmark(graph='--no-graph' not in argv)
        return
    for name in [arg for arg in argv if not arg.startswith('--')] or GRAPH_WORLDS:
        print_graph_figures(graph_real_time_factor(name, hops='--no-hops' not in argv))


if __name__ == '__main__':
    main(sys.argv[1:])
