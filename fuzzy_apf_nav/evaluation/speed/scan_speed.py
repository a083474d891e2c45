"""Cost of the simulated laser scan: in-process simulator ticks per second with and without it.

``benchmark()`` returns (and prints) control ticks per wall second of ``Simulation`` on a
250-obstacle cluttered world (``simulator_speed.cluttered_world``: generated, seed 0, in a
walled 20 m x 20 m square, 254 obstacles with the walls), the robot driving a circle at
constant wheel voltages (2 V, 4 V) inside the clear zone round the start. Each tick is what
the simulator node computes: one ``step``, the three range cones, and the scan when there is
one (the node's default 3.5 m range):

- ``ticks_per_s_no_scan``: no scan (today's default);
- ``ticks_per_s_scan_360`` / ``ticks_per_s_scan_720``: a full-circle scan of 360 / 720 rays
  every tick; ``scan_720_relative`` is the 720-ray speed over the no-scan speed (issue 28's
  target: at least 0.5, a 720-ray scan per tick must not halve the speed).

Each figure is the best of ``repeats`` timed runs of ``ticks`` ticks (the least disturbed by
the machine), the three cases taking turns. Figures, not pass/fail.
"""

import sys
import time

from fuzzy_apf_nav.evaluation.speed.simulator_speed import cluttered_world
from fuzzy_apf_nav.robot.sensors import ScanParams
from sim_world.simulation import Simulation


def ticks_per_second(world, scan=None, ticks=300):
    """Return the control ticks per wall second of one timed run of ``world`` with ``scan``."""
    sim = Simulation(world, scan=scan)
    started = time.perf_counter()
    for _ in range(ticks):
        sim.ranges()
        if scan is not None:
            sim.scan()
        sim.step(2.0, 4.0)
    return ticks / (time.perf_counter() - started)


def benchmark(ticks=300, repeats=5):
    """Return and print the ticks per second without a scan and with 360 and 720 rays.

    The three runs take turns ``repeats`` times (so a disturbance of the machine spreads over
    all three); each figure is the best of its runs.
    """
    world = cluttered_world(count=250)
    cases = {'ticks_per_s_no_scan': None,
             'ticks_per_s_scan_360': ScanParams(enabled=True, rays=360),
             'ticks_per_s_scan_720': ScanParams(enabled=True, rays=720)}
    best = dict.fromkeys(cases, 0.0)
    for _ in range(repeats):
        for key, scan in cases.items():
            best[key] = max(best[key], ticks_per_second(world, scan, ticks))
    figures = {'obstacles': len(world.obstacles), **{k: round(v) for k, v in best.items()}}
    figures['scan_720_relative'] = round(best['ticks_per_s_scan_720']
                                         / best['ticks_per_s_no_scan'], 3)
    for key, value in figures.items():
        print(f'{key:>26}: {value}')
    return figures


if __name__ == '__main__':
    benchmark(ticks=int(sys.argv[1]) if len(sys.argv) > 1 else 300)
