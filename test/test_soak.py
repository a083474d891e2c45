"""The soak's judgement of the launcher's memory (``evaluation/soak.py``), without the runs.

``make soak`` runs the launcher 50 times in one process (minutes); here only its verdict on a
series of RSS figures is checked: flat within 5 MB from run 5 to the last run.
"""

import pytest

from fuzzy_apf_nav.evaluation.soak import memory_text, memory_verdict, parse_args


def test_growth_before_run_5_is_not_counted_and_within_5_mb_is_flat():
    """Run 1 to 5 load modules; from run 5 on, +4.9 MB is flat, +5.1 MB is not."""
    settled = [180.0, 190.0, 195.0, 196.0, 200.0]
    verdict = memory_verdict(settled + [201.0] * 44 + [204.9])
    assert verdict == {'from_run': 5, 'to_run': 50, 'from_mb': 200.0, 'to_mb': 204.9,
                       'growth_mb': 4.9, 'flat': True}
    grown = memory_verdict(settled + [201.0] * 44 + [205.1])
    assert not grown['flat'] and grown['growth_mb'] == 5.1
    assert memory_text(verdict) == ('launcher RSS 200.0 MB after run 5, 204.9 MB after run '
                                    '50: +4.9 MB, flat (within 5 MB)')
    assert 'NOT flat (more than 5 MB)' in memory_text(grown)


def test_a_fall_is_flat_and_a_short_soak_is_judged_from_run_1():
    """RSS that falls is flat; with five runs or fewer the growth counts from run 1."""
    assert memory_verdict([200.0] * 5 + [190.0])['flat']
    short = memory_verdict([180.0, 186.0, 190.0])
    assert (short['from_run'], short['to_run'], short['growth_mb'], short['flat']) == (
        1, 3, 10.0, False)
    assert memory_verdict([180.0])['flat']
    with pytest.raises(ValueError, match='at least one run'):
        memory_verdict([])


def test_no_runs_is_refused_with_the_option_named(capsys):
    """``--runs 0`` is refused (exit 2) with one message naming the option."""
    with pytest.raises(SystemExit) as exit_info:
        parse_args(['--runs', '0'])
    assert exit_info.value.code == 2
    assert '--runs: expected at least 1 run, got 0' in capsys.readouterr().err


def test_the_peak_memory_sums_the_nodes_rss_and_their_pss_which_counts_shared_pages_once(
        tmp_path):
    """Two real processes that map the same libraries (Python, numpy): their summed PSS is
    below their summed RSS, and the launcher's own entry in pids.json is not counted."""
    import json
    import subprocess
    import sys
    import time
    from fuzzy_apf_nav.evaluation.soak import PeakMemory, pss_mb, rss_mb
    hold = 'import numpy, sys, time; print(flush=True); time.sleep(30)'
    children = [subprocess.Popen([sys.executable, '-c', hold], stdout=subprocess.PIPE)
                for _ in range(2)]
    try:
        for child in children:
            child.stdout.readline()         # numpy is imported
        pids = {'launcher': 1, 'a': children[0].pid, 'b': children[1].pid}
        (tmp_path / 'pids.json').write_text(json.dumps(pids))
        sampler = PeakMemory(tmp_path)
        sampler.start()
        time.sleep(1.2)
        sampler.stop()
        rss = [rss_mb(child.pid) for child in children]
        pss = [pss_mb(child.pid) for child in children]
    finally:
        for child in children:
            child.kill()
            child.wait()
    assert all(value > 10.0 for value in rss)
    assert all(0.0 < p < r for p, r in zip(pss, rss))
    assert sum(rss) - 20.0 < sampler.peak < sum(rss) + 20.0       # not the launcher's pid 1
    assert 0.0 < sampler.peak_pss < sampler.peak
    assert pss_mb(children[0].pid) is None                         # gone
