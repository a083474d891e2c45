"""tune-nav: the search space, the objective, the params file, and a real study in SQLite.

The study test runs the verb as a user does, in its own process on an embedded dask cluster of
two workers, stops it with a real SIGINT once a trial is in the database, and runs the same
command again: the study resumes, keeps every finished trial and ends at its budget.
"""

import json
import math
import os
from pathlib import Path
import signal
import sqlite3
import subprocess
import sys
import time

import matplotlib.image
import optuna
from optuna.trial import TrialState
import pytest
import yaml

from fuzzy_apf_nav.evaluation import tune_nav, tune_space
from fuzzy_apf_nav.evaluation.tune_objective import RATIO_CAP, score
from fuzzy_apf_nav.harness.node_parameters import node_parameters
from fuzzy_apf_nav.harness.parameter_overrides import loop_settings, parse_value
from ros_helpers import sigint_default
from test_bench import _empty_world

PNG = b'\x89PNG\r\n\x1a\n'
#: The budget of the small study.
TRIALS = 6


def test_the_search_space_is_the_schemas_defaults_within_their_ranges():
    """Every dimension is centred (log scale) on its schema's default and inside its range;
    a parameter that is not a positive float, or does not exist, is refused naming it."""
    for d in tune_space.search_space():
        schema = node_parameters(d.node)[d.name][2]
        assert d.default == schema.default
        assert math.isclose(math.sqrt(d.low * d.high), d.default) or \
            d.low == schema.low or d.high == schema.high
        assert schema.reason(d.low) == '' and schema.reason(d.high) == ''
    for node, name in (('planner', 'variant'), ('planner', 'sectors'), ('planner', 'nope')):
        with pytest.raises(ValueError, match=f'{node}.{name}'):
            tune_space.dimension(node, name)


def _run(outcome, ratio=None, time=None, shortest=5.0):
    return {'outcome': outcome, 'path_ratio': ratio, 'shortest_path_m': shortest,
            'time_to_goal_s': time}


def test_the_objective_puts_success_first_then_the_path_then_the_time():
    worse_paths = [_run('reached', 2.9, 30.0), _run('reached', 2.9, 30.0), _run('timeout')]
    better_paths = [_run('reached', 1.0, 5.0), _run('collided'), _run('timeout')]
    assert score(worse_paths)['objective'] < score(better_paths)['objective']
    short_slow = [_run('reached', 1.1, 20.0), _run('timeout')]
    long_fast = [_run('reached', 1.3, 6.0), _run('timeout')]
    assert score(short_slow)['objective'] < score(long_fast)['objective']
    same_path = [_run('reached', 1.1, 6.0), _run('timeout')]
    assert score(same_path)['objective'] < score(short_slow)['objective']
    # a run lost in a loop counts as its cap; a run the cluster lost counts as not reached
    capped = score([_run('reached', 40.0, 5.0), _run('failed')])
    assert capped['mean_path_ratio'] == RATIO_CAP and capped['failed'] == 1
    assert 0.5 < capped['objective'] < 1.0


def test_the_params_file_holds_the_tuned_keys_and_loads_back_through_the_schemas(tmp_path):
    point = {d.key: d.high for d in tune_space.search_space()}
    path = tmp_path / 'best.yaml'
    tune_space.write_params(path, point, 'a comment\non two lines')
    text = path.read_text()
    assert text.startswith('# a comment\n# on two lines\n')
    document = yaml.safe_load(text)
    assert set(document) == {'planner', 'fuzzy_controller'}
    triples = [(node, name, value) for node, section in document.items()
               for name, value in section['ros__parameters'].items()]
    assert {f'{n}.{k}' for n, k, _ in triples} == set(point)
    for node, name, value in triples:
        assert parse_value(f'{node}.{name}', value, node_parameters(node)[name][2]) == value
    settings = loop_settings(triples)
    assert settings['apf_params'].zeta == point['planner.zeta']
    assert settings['planner_config'].escape.lookahead == point['planner.escape_lookahead']
    assert settings['fuzzy_params'].possible_zero == point['fuzzy_controller.possible_zero']
    assert settings['avoidance_options']['time_gap'] == point['fuzzy_controller.time_gap']


def _complete(database):
    """Return the number of complete trials in the study's SQLite file (0 before it exists)."""
    try:
        with sqlite3.connect(database, timeout=5) as connection:
            return connection.execute(
                "SELECT count(*) FROM trials WHERE state = 'COMPLETE'").fetchone()[0]
    except sqlite3.OperationalError:
        return 0


def _command(tmp_path, trials):
    return [sys.executable, '-m', 'fuzzy_apf_nav.cli', 'tune-nav',
            '--worlds', str(tmp_path / 'worlds' / '*.yaml'), '--time-limit', '4',
            '--validation-seeds', '2000', '--trials', str(trials), '--jobs', '2',
            '--out', str(tmp_path / 'study')]


def _interrupt_after_first_trial(command, database):
    """Start ``command`` with SIGINT at its default, send SIGINT after a complete trial."""
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, preexec_fn=sigint_default)
    deadline = time.monotonic() + 120.0
    while _complete(database) < 1 and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=60)
    return process.returncode, out, err


def _trials(url):
    study = optuna.load_study(study_name=tune_nav.STUDY_NAME, storage=url)
    return study, {t.number: t for t in study.get_trials()}


def test_an_interrupt_dropped_where_it_was_raised_is_raised_at_the_next_held_block():
    """A real SIGINT raised inside code that drops it (as a gc callback does) is not lost."""
    before = signal.signal(signal.SIGINT, signal.default_int_handler)  # a worker may ignore it
    try:
        with tune_nav.HeldInterrupt() as interrupt:
            try:
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(1.0)
            except KeyboardInterrupt:
                pass                  # dropped: Python ignores what a gc callback raises
            with pytest.raises(KeyboardInterrupt):
                with interrupt.held():
                    pass
            with interrupt.held():    # raised once
                pass
    finally:
        signal.signal(signal.SIGINT, before)


class NeverRuns:
    """PointRuns that takes points and never finishes one."""

    def submit(self, number, values):
        """Take the point."""

    def next_finished(self):
        """Fail the test: nothing should wait here."""
        raise AssertionError('waited for a run')


def test_a_signal_pending_while_a_trial_is_asked_leaves_no_trial_running(monkeypatch):
    """The interrupt comes due at the end of the ask: that trial is told failed, not left."""
    space = tune_space.search_space()
    study = optuna.create_study()
    study.enqueue_trial(tune_nav.defaults(space))          # a point the settings take
    interrupt = tune_nav.HeldInterrupt()
    ask = tune_nav.ask_point

    def ask_then_signal(*args):
        asked = ask(*args)
        interrupt.pending = True             # came while the ask held it
        return asked

    monkeypatch.setattr(tune_nav, 'ask_point', ask_then_signal)
    with pytest.raises(KeyboardInterrupt):
        tune_nav.run_trials(study, space, NeverRuns(), 3, None, interrupt)
    [trial] = study.get_trials(deepcopy=False)
    assert trial.state == TrialState.FAIL and trial.user_attrs['interrupted']


def test_a_study_is_interrupted_resumed_and_keeps_every_finished_trial(tmp_path):
    (tmp_path / 'worlds').mkdir()
    _empty_world(tmp_path / 'worlds', 'short_a', 1.2)
    _empty_world(tmp_path / 'worlds', 'short_b', 1.5)
    database = tmp_path / 'study' / 'study.db'
    url = f'sqlite:///{database}'
    command = _command(tmp_path, trials=TRIALS)
    code, _, err = _interrupt_after_first_trial(command, database)
    assert code == tune_nav.INTERRUPTED, err
    assert 'interrupted' in err and 'run the same command to resume' in err
    _, before = _trials(url)
    kept = {n: (t.value, t.params) for n, t in before.items() if t.state == TrialState.COMPLETE}
    assert 1 <= len(kept) < TRIALS and before[0].user_attrs['defaults']
    assert not [t for t in before.values() if t.state == TrialState.RUNNING]
    assert all(t.user_attrs.get('interrupted') for t in before.values()
               if t.state == TrialState.FAIL)
    assert not (tmp_path / 'study' / 'best_params.yaml').exists()

    again = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert again.returncode == 0, again.stderr
    study, after = _trials(url)
    assert {n: (after[n].value, after[n].params) for n in kept} == kept
    assert sum(t.state in (TrialState.COMPLETE, TrialState.PRUNED) for t in after.values()) \
        == TRIALS
    # trial 0 (the defaults) may be one that Ctrl-C failed: both first trials were in flight
    assert study.best_value == min(t.value for t in after.values()
                                   if t.state == TrialState.COMPLETE)
    out = tmp_path / 'study'
    for picture in ('history.png', 'importance.png'):
        assert (out / picture).read_bytes()[:8] == PNG
        assert matplotlib.image.imread(out / picture).shape[0] > 100
    best = yaml.safe_load((out / 'best_params.yaml').read_text())
    assert {f'{n}.{k}' for n, s in best.items() for k in s['ros__parameters']} == \
        {d.key for d in tune_space.search_space()}
    report = json.loads((out / 'report.json').read_text())
    assert report['study']['trials']['complete'] + report['study']['trials']['pruned'] == TRIALS
    assert set(report['validation']) == {'defaults', 'best'}
    assert 'Validation worlds' in again.stdout

    # the same study for other worlds is refused, naming the choice
    _empty_world(tmp_path / 'worlds', 'short_c', 2.4)
    refused = tune_nav.main(command[4:])
    assert refused == 2
    assert len(_trials(url)[1]) == len(after)
    assert os.path.exists(database)


def test_bad_options_are_refused_naming_them(capsys):
    for argv, expected in ((['--trials', '0'], '--trials'),
                           (['--seeds', 'zero'], '--seeds'),
                           (['--validation', 'nope'], '--validation'),
                           (['--suite', 'clutter', '--seeds', '0-1', '--validation-seeds',
                             '2000', '--jobs', '0'], '--jobs'),
                           (['--seeds', '2000', '--validation-seeds', '2000'], 'also trained'),
                           (['--scheduler', 'nowhere'], '--scheduler')):
        with pytest.raises(SystemExit):
            tune_nav.parse_args(argv)
        assert expected in capsys.readouterr().err
    args = tune_nav.parse_args(['--validation-seeds', '2000-2001'])
    assert [s.name for s in args.training][:2] == ['clutter_0', 'clutter_1']
    assert len(args.training) == 30 and [s.name for s in args.validating] == \
        ['clutter_2000', 'clutter_2001']
    assert Path(tune_nav.storage_url(args)).name == 'study.db'


def test_a_run_that_times_out_before_its_first_trial_says_so(tmp_path, capsys):
    """``--timeout`` spent before a trial: exit 1 with the reason, no params file."""
    (tmp_path / 'worlds').mkdir()
    _empty_world(tmp_path / 'worlds', 'short_a', 1.2)
    argv = _command(tmp_path, trials=3)[4:]
    argv[argv.index('--jobs') + 1] = '1'
    assert tune_nav.main(argv + ['--timeout', '0.001']) == 1
    assert 'no complete trial yet' in capsys.readouterr().err
    assert not (tmp_path / 'study' / 'best_params.yaml').exists()
