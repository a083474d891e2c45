"""``make bench``'s in-process figures (evaluation/speed): what they measure, not how fast.

Speed targets are read in ``make bench``, never asserted here; these tests hold that the
figures come from the runs they name.
"""

from fuzzy_apf_nav.evaluation.speed.all_figures import closed_loop_benchmark
from fuzzy_apf_nav.evaluation.speed.callback_speed import world_figures
from fuzzy_apf_nav.harness.closed_loop import run_world
from sim_world.world import load_world


def test_closed_loop_figures_are_of_the_whole_run(capsys):
    figures = closed_loop_benchmark(worlds=('trap_gnron',), repeats=2)['trap_gnron']
    record = run_world(load_world('trap_gnron'))
    assert figures['outcome'] == record.metrics['outcome'] == 'reached'
    assert figures['ticks'] == len(record.commands)
    assert figures['sim_time_s'] == record.metrics['sim_time_s']
    assert figures['wall_time_s'] <= figures['median_wall_time_s']
    assert figures['sim_seconds_per_wall_second'] == (
        figures['sim_time_s'] / figures['wall_time_s'])
    assert 'trap_gnron' in capsys.readouterr().out and figures['load'].startswith('load')


def test_step_timings_follow_the_run_the_nodes_drive():
    """The steps called as the nodes call them: the run's first 40 ticks, every step timed."""
    figures = world_figures('trap_gnron', max_ticks=40)
    assert figures['ticks'] == 40
    for step in ('planner', 'fuzzy_controller', 'pid_controller', 'dwa (reference)'):
        assert figures[step]['samples'] == 39
        assert 0.0 < figures[step]['median_us'] <= figures[step]['p99_us']
