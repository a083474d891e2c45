"""Bench runs on a real dask.distributed cluster: the records of ``--jobs 1``, whatever happens.

Each test keeps its worlds tiny (clutter worlds cut at a few simulated seconds) so that a
cluster of two worker processes starts and runs them in seconds.
"""

import argparse
import json
import os
import signal

import pytest

from fuzzy_apf_nav.evaluation import cluster, navigation_bench as bench
from fuzzy_apf_nav.evaluation.suites import WorldSpec

WORLDS = ['--suite', 'clutter', '--seeds', '0-2', '--time-limit', '4']


def comparable(records):
    """Return the records without their wall times (the one key that depends on the machine)."""
    return [{key: value for key, value in record.items() if key != 'wall_time_s'}
            for record in records]


def bench_records(tmp_path, name, *options):
    """Run ``bench`` on the tiny worlds; return its JSON document."""
    out = tmp_path / f'{name}.json'
    assert bench.main(WORLDS + ['--controllers', 'fuzzy_apf,dwa', '--json', str(out)]
                      + list(options)) == 0
    return json.loads(out.read_text())


@pytest.fixture(scope='module')
def reference(tmp_path_factory):
    """The records of ``--jobs 1``: every task run in the test's process, in order."""
    return bench_records(tmp_path_factory.mktemp('reference'), 'jobs1', '--jobs', '1')


def test_two_worker_processes_give_the_records_of_one(reference, tmp_path, capsys):
    """``--jobs 2``: an embedded LocalCluster of two processes; the same records, key for key."""
    result = bench_records(tmp_path, 'jobs2', '--jobs', '2')
    assert len(reference['records']) == 6
    assert comparable(result['records']) == comparable(reference['records'])
    assert result['aggregates'] == reference['aggregates']
    assert '(2 jobs, inprocess)' in capsys.readouterr().out


def test_a_killed_worker_loses_no_run_on_an_external_scheduler(reference):
    """A LocalCluster started apart is reached by ``--scheduler``'s way (its address); one of
    its two workers is killed (SIGKILL) as soon as the first result is in, while both are
    busy: every record still comes back, equal to ``--jobs 1``'s."""
    from distributed import Client, LocalCluster
    specs = bench.select_specs('clutter', seeds='0-2', time_limit=4.0)
    tasks = bench.make_tasks(specs, ['fuzzy_apf', 'dwa'])
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address='127.0.0.1:0', silence_logs=50) as local, \
            Client(local, set_as_default=False) as watcher:
        address = cluster.scheduler_address(local.scheduler_address)
        killed = []

        class KillOnFirst:
            def update(self):
                if not killed:
                    processing = watcher.processing()
                    busy = [w for w, keys in processing.items() if keys] or list(processing)
                    pid = watcher.run(os.getpid, workers=busy[:1])[busy[0]]
                    os.kill(pid, signal.SIGKILL)
                    killed.append(pid)

        results = list(bench.run_tasks(tasks, backend='inprocess', progress=KillOnFirst(),
                                       scheduler=address))
    records, _, _ = bench.collect(results)
    assert killed and len(results) == len(tasks)
    assert comparable(records) == comparable(reference['records'])


def test_a_task_that_keeps_failing_is_a_failed_record_not_a_missing_one():
    """A world file that does not exist raises in the task, again on its retry: its run is a
    record of outcome ``failed`` naming the reason, beside the runs that went well."""
    specs = [WorldSpec('broken', 'file', 'no_such_world_file.yaml')] + \
        bench.select_specs('clutter', seeds='0', time_limit=2.0)
    records, _, references = bench.collect(bench.run_tasks(bench.make_tasks(specs, ['apf'])))
    failed, ran = records
    assert failed['outcome'] == 'failed' and failed['world'] == 'no_such_world_file'
    assert 'no_such_world_file' in failed['failure'] and failed['path_ratio'] is None
    assert ran['outcome'] == 'timeout' and ran['world'] == 'clutter_0'
    assert 'failure' in references['no_such_world_file']
    assert bench.aggregate(records)[0]['success_rate'] == 0.0


@pytest.mark.parametrize('text, expected', [('tcp://10.0.0.2:8786', 'tcp://10.0.0.2:8786'),
                                            ('localhost:8786', 'tcp://localhost:8786'),
                                            ('tls://node-1:9000', 'tls://node-1:9000')])
def test_scheduler_addresses(text, expected):
    assert cluster.scheduler_address(text) == expected


@pytest.mark.parametrize('option, text', [('--scheduler', 'somewhere'),
                                          ('--scheduler', 'tcp://host:port'),
                                          ('--scheduler', 'tcp://host:70000'),
                                          ('--jobs', '0'), ('--jobs', 'many')])
def test_bad_cluster_options_are_refused_naming_the_option(option, text, capsys):
    with pytest.raises(SystemExit):
        bench.parse_args(['--suite', 'paper', option, text])
    assert option in capsys.readouterr().err
    with pytest.raises(argparse.ArgumentTypeError, match=option):
        (cluster.scheduler_address if option == '--scheduler' else cluster.job_count)(text)
