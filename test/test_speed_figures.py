"""``make bench``'s in-process figures (evaluation/speed): what they measure, not how fast.

Speed targets are read in ``make bench``, never asserted here; these tests hold that the
figures come from the runs they name.
"""

from fuzzy_apf_nav.evaluation.navigation_bench import wheel_gains
from fuzzy_apf_nav.evaluation.speed.all_figures import closed_loop_benchmark
from fuzzy_apf_nav.evaluation.speed.callback_speed import world_figures
from fuzzy_apf_nav.harness.closed_loop import run_world
from sim_world.world import load_world


def test_closed_loop_figures_are_of_the_whole_run(capsys):
    """The run the graph drives: the PID gains of config/pid_gains.yaml (not the defaults)."""
    figures = closed_loop_benchmark(worlds=('trap_gnron',), repeats=2)['trap_gnron']
    record = run_world(load_world('trap_gnron'), wheel_gains=wheel_gains())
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


def test_the_planner_ticks_are_split_by_whether_the_escape_searched_a_path(monkeypatch):
    """Every planner tick is in one of the two lists, and the search ticks are exactly the
    ticks on which ``Escape._search`` ran (counted here on its own; trap_u escapes early)."""
    from fuzzy_apf_nav.additions.escape import Escape
    calls = []
    search = Escape._search

    def counted(self, *args, **kwargs):
        calls.append(1)
        return search(self, *args, **kwargs)

    monkeypatch.setattr(Escape, '_search', counted)
    figures = world_figures('trap_u', max_ticks=120)
    split = figures['planner, search ticks']['samples'], figures['planner, other ticks']['samples']
    assert split[0] >= 1 and sum(split) == figures['planner']['samples'] == 119
    assert split[0] == len(calls)        # no search on the first (untimed) tick


def test_the_before_after_table_reads_this_run_s_figures_and_judges_each_target(capsys):
    """A figure of the run is read at its place and judged against its target in its sense
    (at most for times, at least for rates); a benchmark that did not run is 'not run'."""
    from fuzzy_apf_nav.evaluation.speed.before_after import CALLBACKS, LOOP, report, rows
    figures = {LOOP: {'paper_static': {'sim_seconds_per_wall_second': 120.0},
                      'posts_250': {'sim_seconds_per_wall_second': 12.0}},
               CALLBACKS: {'paper_static': {'planner': {'median_us': 250.0,
                                                        'p99_us': float('nan')}}}}
    table = {label: (now, met) for label, _, now, _, met in rows(figures)}
    assert table['in-process RTF, paper_static (x)'] == (120.0, True)
    assert table['in-process RTF, posts_250 (x)'] == (12.0, False)
    assert table['planner step median, paper_static (us)'] == (250.0, True)
    assert table['planner step p99, paper_static (us)'] == (None, None)
    assert table['graph start-up, paper_static (s)'] == (None, None)
    report(figures)
    out = capsys.readouterr().out
    assert 'not run' in out and 'before' in out and '120.00' in out
