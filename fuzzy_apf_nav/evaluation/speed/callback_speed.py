"""Control-step cost of each node's per-tick callback, for ``make bench``.

Each node's callback is a thin wrapper around one step of the pipeline (planner:
``PlannerStep``, fuzzy_controller: ``CollisionAvoidanceStep``, pid_controller:
``WheelControlStep``), so the steps are timed in-process on the inputs of a real closed-loop run
of ``paper_static`` and of ``posts_250`` (250 small posts) with ``fuzzy_apf``, called as the
nodes call them (the simulator makes the inputs; only the steps are timed). The dynamic-window
baseline's step (``pipeline.dwa.DWA``) is timed on the same inputs for comparison. Message
(de)serialisation and executor overhead are not included.

The planner's ticks are also split by whether its escape ran a path search (``Escape.searches``
grew): ``planner, search ticks`` and ``planner, other ticks``. A search is a Dijkstra over the
whole grid, milliseconds, on about one tick in a hundred, so it alone sets the p99.
"""

import time

import numpy as np


def _stats(samples_ns):
    """Return median and p99 of nanosecond samples, in microseconds."""
    values = np.asarray(samples_ns, dtype=float) / 1e3
    return {'median_us': float(np.median(values)), 'p99_us': float(np.percentile(values, 99)),
            'samples': int(len(values))}


def benchmark(worlds=('paper_static', 'posts_250'), max_ticks=600):
    """Time each step over a run of each of ``worlds``; print and return median and p99 (us)."""
    from fuzzy_apf_nav.evaluation.speed.all_figures import load_note
    figures = {}
    for world in worlds:
        figures[world] = world_figures(world, max_ticks)
        figures[world]['load'] = load_note()
    return figures


def world_figures(world, max_ticks):
    """Time the steps over the first ``max_ticks`` ticks of ``world``; return their figures.

    The steps are called as the nodes call them and as ``harness.closed_loop.run_world``
    does (the avoidance with the tick's time and pose, the PID with the gains of
    config/pid_gains.yaml), so the run is the one the graph drives; the escape's modules are
    imported first, as the planner node imports them at start.
    """
    from fuzzy_apf_nav.additions.escape import load_planning_modules
    from fuzzy_apf_nav.evaluation.navigation_bench import wheel_gains
    from fuzzy_apf_nav.harness.closed_loop import tick_time, wire_yaw
    from fuzzy_apf_nav.method.apf import APFParams
    from fuzzy_apf_nav.pipeline.avoidance_step import CollisionAvoidanceStep
    from fuzzy_apf_nav.pipeline.dwa import DWA
    from fuzzy_apf_nav.pipeline.planner_step import PlannerConfig, PlannerStep
    from fuzzy_apf_nav.pipeline.presets import CONTROLLERS
    from fuzzy_apf_nav.pipeline.wheel_step import WheelControlStep
    from fuzzy_apf_nav.robot.geometry import RobotGeometry
    from sim_world.obstacle_truth import TrueObstacles
    from sim_world.simulation import Simulation
    from sim_world.world import load_world
    load_planning_modules()             # as the planner node does at start, untimed
    loaded = load_world(world)
    variant, mode, _ = CONTROLLERS['fuzzy_apf']
    geometry = RobotGeometry()
    sim = Simulation(loaded)
    planner = PlannerStep(APFParams(variant=variant), geometry, PlannerConfig(),
                          truth=TrueObstacles(loaded))
    avoidance = CollisionAvoidanceStep(None, geometry, mode=mode)
    gains = wheel_gains()
    wheels = WheelControlStep(sim.control_period, gains[:3], gains[3:], geometry=geometry)
    dwa = DWA(geometry=geometry, control_period=sim.control_period)
    goal = (loaded.goal.x, loaded.goal.y, loaded.goal.tolerance)
    timings = {'planner': [], 'fuzzy_controller': [], 'pid_controller': [], 'dwa (reference)': []}
    searched = []       # per tick: whether the planner's escape ran a path search
    clock = time.perf_counter_ns
    ticks = 0
    while sim.outcome == 'running' and ticks < max_ticks:
        x, y, yaw, _, _ = sim.odometry()
        pose = (x, y, wire_yaw(yaw))
        ranges = sim.ranges()
        t = tick_time(sim)
        searches = planner.escape.searches
        start = clock()
        desired = planner(pose, ranges, goal, t)
        timings['planner'].append(clock() - start)
        searched.append(planner.escape.searches > searches)
        start = clock()
        cmd = avoidance(desired, pose[2], ranges, t, pose=pose)
        timings['fuzzy_controller'].append(clock() - start)
        start = clock()
        voltages = wheels(cmd, sim.wheel_speeds())
        timings['pid_controller'].append(clock() - start)
        start = clock()
        dwa(pose, ranges, goal, t)
        timings['dwa (reference)'].append(clock() - start)
        sim.step(*voltages)
        ticks += 1
    return _summary(world, ticks, timings, searched)


def _summary(world, ticks, timings, searched):
    """Print and return a world's figures: each step's, and the planner's split by ``searched``.

    The first tick of each step is left out (it builds caches).
    """
    figures = {'world': world, 'ticks': ticks}
    print(f'  {world} ({ticks} ticks):')
    timings = {name: samples[1:] for name, samples in timings.items()}
    for kind, wanted in (('search', True), ('other', False)):
        timings[f'planner, {kind} ticks'] = [
            sample for sample, search in zip(timings['planner'], searched[1:]) if search == wanted]
    for name, samples in timings.items():
        if not samples:
            continue
        figures[name] = _stats(samples)
        print(f"    {name:<22} median {figures[name]['median_us']:8.1f} us, "
              f"p99 {figures[name]['p99_us']:8.1f} us ({figures[name]['samples']} ticks)")
    return figures


if __name__ == '__main__':
    benchmark()
