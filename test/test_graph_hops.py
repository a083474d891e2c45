"""The per-hop breakdown of a lockstep tick (``evaluation/speed/graph_hops.py``), made-up stamps.

No ROS here: the samples are what :class:`HopProbe` keeps, ``(tick stamp, source wall stamp)``
per link, built for three ticks with known gaps, a tick published again and a status sent by
the simulator's timer before the tick's odometry.
"""

import pytest

from fuzzy_apf_nav.evaluation.speed.graph_hops import format_breakdown, hop_breakdown, tick_links

MS = 1_000_000
TICK = 50 * MS


def chain(ticks, again=()):
    """Return samples of ``ticks`` ticks: each takes 10 ms, the hops 1, 2, 0.5, 3, 2, 1.5 ms.

    Tick ``k`` (stamp ``k * TICK``) starts at wall ``k * 10 ms``; ``again`` lists ticks the
    simulator published a second time 5 ms later (the second send must not count).
    """
    links = ('clock', 'odom', 'desired_velocity', 'cmd_vel', 'wheel_command', 'status')
    samples = {name: [] for name in links}
    for k in range(ticks):
        stamp, wall = k * TICK, k * 10 * MS
        samples['status'].append((stamp, wall - 4 * MS))        # the 0.5 s timer's, earlier
        samples['clock'].append((stamp, wall))
        samples['odom'].append((stamp, wall + 2 * MS))
        samples['status'].append((stamp, wall + 2 * MS + MS // 2))
        samples['desired_velocity'].append((stamp, wall + 5 * MS))
        samples['cmd_vel'].append((None, wall + 7 * MS))
        samples['wheel_command'].append((stamp, wall + 8 * MS + MS // 2))
        if k in again:
            samples['odom'].append((stamp, wall + 7 * MS))
    return samples


def test_each_hop_is_the_gap_between_its_links():
    """Simulator step 1.5 ms, clock to odom 2, planner 3, fuzzy 2, pid 1.5, whole tick 10."""
    figures = hop_breakdown(chain(4, again=(1,)))
    assert figures['ticks'] == 3                 # the last tick has no next odometry
    expected = {'simulator: step': 1.5, 'simulator: clock to odom': 2.0,
                'simulator: odom to status': 0.5, 'planner': 3.0, 'fuzzy_controller': 2.0,
                'pid_controller': 1.5, 'whole tick': 10.0}
    for hop, ms in expected.items():
        assert figures[hop] == {'mean_ms': pytest.approx(ms), 'p50_ms': pytest.approx(ms),
                                'p99_ms': pytest.approx(ms)}, hop
    lines = format_breakdown(figures)
    assert len(lines) == 1 + len(expected) and 'over 3 ticks' in lines[0]


def test_a_tick_whose_chain_is_incomplete_is_left_out():
    """A lost wheel command leaves its tick out; the others are still paired by their stamp."""
    samples = chain(4)
    del samples['wheel_command'][1]
    ticks = tick_links(samples)
    assert len(ticks) == 2
    assert [tick['next odom'] - tick['odom'] for tick in ticks] == [10 * MS, 10 * MS]
