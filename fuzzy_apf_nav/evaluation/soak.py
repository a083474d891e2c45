"""Soak test: many consecutive lockstep runs of one world through the ROS graph (``make soak``).

Each run is the launcher itself (``fuzzy_apf_nav.harness.launcher.main``) called in this process,
so a leak in the launcher (an rclpy context, a file, a thread) shows as growth of this process's
resident memory. After every run it checks

- **leaked processes**: every process id of the run's ``pids.json`` is gone, and this process
  has no child left;
- **memory**: this process's RSS after the run, once the memory freed by this soak's own bag
  check is handed back as the launcher hands back its own after a run
  (``launcher.release_freed_memory``), and the peak RSS of the run's nodes together
  (sampled every 0.5 s while it runs), so that a later run needing more than the first shows;
- **bag validity**: the bag reads back with both readers (rosbags and mcap), holds one
  ``/odom`` per tick the simulator published, and the summary's outcome is ``reached``.

It prints the three figures and exits 1 when a process leaked, a bag was invalid, a run did
not reach the goal or the launcher's memory was not flat: its RSS after the last run more than
:data:`FLAT_MB` above the one after run :data:`SETTLED_RUN` (the runs before it load what a
first run loads: modules, the plotting back end, the bag readers; :func:`memory_verdict`).

    python -m fuzzy_apf_nav.evaluation.soak [--runs 50] [--world paper_dynamic] [--keep DIR]
"""

import argparse
import json
import os
from pathlib import Path
import shutil
import tempfile
import threading
import time


#: The run after which the launcher's RSS must stay flat, and by how much at most (MB).
SETTLED_RUN, FLAT_MB = 5, 5.0


def memory_verdict(rss, settled=SETTLED_RUN, limit_mb=FLAT_MB):
    """Judge the launcher's RSS after each run (``rss``, MB, run 1 first): flat or not.

    Returns ``{'from_run', 'to_run', 'from_mb', 'to_mb', 'growth_mb', 'flat'}``: the RSS
    after run ``settled`` (run 1 when there are no more runs than ``settled``) and after the
    last run, the difference, and whether it is at most ``limit_mb``. A fall counts as flat.
    """
    if not rss:
        raise ValueError('memory_verdict: expected the RSS of at least one run, got none')
    first = settled if len(rss) > settled else 1
    growth = rss[-1] - rss[first - 1]
    return {'from_run': first, 'to_run': len(rss), 'from_mb': round(rss[first - 1], 1),
            'to_mb': round(rss[-1], 1), 'growth_mb': round(growth, 1),
            'flat': growth <= limit_mb}


def memory_text(verdict, limit_mb=FLAT_MB):
    """Return the report's line of a :func:`memory_verdict`."""
    return (f"launcher RSS {verdict['from_mb']} MB after run {verdict['from_run']}, "
            f"{verdict['to_mb']} MB after run {verdict['to_run']}: "
            f"{verdict['growth_mb']:+.1f} MB, "
            + (f'flat (within {limit_mb:g} MB)' if verdict['flat']
               else f'NOT flat (more than {limit_mb:g} MB)'))


def _proc_mb(pid, name, field):
    """Return the kB figure ``field`` of ``/proc/<pid>/<name>`` in MB (None when it is gone)."""
    try:
        for line in Path(f'/proc/{pid}/{name}').read_text().splitlines():
            if line.startswith(field):
                return int(line.split()[1]) / 1024.0
    except (OSError, ValueError):
        return None
    return None


def rss_mb(pid):
    """Return the resident memory of process ``pid`` in MB (None when it is gone)."""
    return _proc_mb(pid, 'status', 'VmRSS:')


def pss_mb(pid):
    """Return the proportional set size of process ``pid`` in MB (None when it is gone).

    PSS counts each page a process shares (the libraries every node maps: Python, numpy,
    Fast DDS) divided by the number of processes sharing it, so the PSS of several processes
    adds up to the memory they take together, where their RSS counts a shared page in each.
    """
    return _proc_mb(pid, 'smaps_rollup', 'Pss:')


def alive(pid):
    """Tell whether process ``pid`` exists and is not a zombie."""
    try:
        state = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()[0]
    except OSError:
        return False
    return state != 'Z'


def children(pid):
    """Return the ids of the living child processes of ``pid``."""
    found = []
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / 'stat').read_text().rsplit(')', 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid and fields[0] != 'Z':
            found.append(int(entry.name))
    return found


class PeakMemory(threading.Thread):
    """Sample the summed RSS of the processes in ``pids.json`` of a run folder; keep the peak.

    ``peak``: the highest summed RSS (MB) of the nodes (every process but the launcher);
    ``peak_pss``: the highest summed PSS (MB, :func:`pss_mb`) of the same samples.
    """

    def __init__(self, run_dir):
        """Watch ``run_dir``."""
        super().__init__(daemon=True)
        self.run_dir = Path(run_dir)
        self.peak = 0.0
        self.peak_pss = 0.0
        self.done = threading.Event()

    def run(self):
        """Sample every 0.5 s until :meth:`stop`."""
        while not self.done.wait(0.5):
            try:
                pids = json.loads((self.run_dir / 'pids.json').read_text())
            except (OSError, ValueError):
                continue
            nodes = [pid for name, pid in pids.items() if name != 'launcher']
            self.peak = max(self.peak, sum(rss_mb(pid) or 0.0 for pid in nodes))
            self.peak_pss = max(self.peak_pss, sum(pss_mb(pid) or 0.0 for pid in nodes))

    def stop(self):
        """End the sampling."""
        self.done.set()
        self.join()


def bag_problem(run_dir):
    """Return why a run's bag or summary is not valid ('' when it is)."""
    from fuzzy_apf_nav.ros.bag import read_bag_mcap, read_bag_rosbags
    try:
        summary = json.loads((run_dir / 'summary.json').read_text())
        by_rosbags = read_bag_rosbags(run_dir / 'bag')
        by_mcap = read_bag_mcap(run_dir / 'bag')
    except Exception as error:  # any reader failure makes the bag invalid
        return f'unreadable: {error}'
    if summary['outcome'] != 'reached':
        return f"outcome {summary['outcome']}: {summary.get('failure')}"
    odom = len(by_rosbags.get('/odom', []))
    # ``ticks`` counts publications; a tick published again may be in the bag once or twice
    distinct = summary['ticks'] - (summary.get('ticks_republished') or 0)
    if odom != len(by_mcap.get('/odom', [])) or not distinct <= odom <= summary['ticks']:
        return f"/odom {odom} (rosbags), {len(by_mcap.get('/odom', []))} (mcap), " \
               f"ticks {summary['ticks']}"
    return ''


def soak(runs, world, folder):
    """Run ``world`` ``runs`` times in ``folder``; return the figures as a dict."""
    from fuzzy_apf_nav.harness.launcher import main as launch, release_freed_memory
    leaked, invalid, rss, node_peaks, node_pss = [], [], [], [], []
    for index in range(runs):
        run_dir = Path(folder) / f'run-{index:03d}'
        sampler = PeakMemory(run_dir)
        sampler.start()
        code = launch([world, '--run-dir', str(run_dir), '--wall-timeout', '600'])
        sampler.stop()
        pids = json.loads((run_dir / 'pids.json').read_text()) if (
            run_dir / 'pids.json').is_file() else {}
        left = sorted({pid for name, pid in pids.items() if name != 'launcher' and alive(pid)}
                      | set(children(os.getpid())))
        leaked += left
        problem = bag_problem(run_dir) or ('' if code == 0 else f'exit code {code}')
        if problem:
            invalid.append(f'{run_dir.name}: {problem}')
        release_freed_memory()      # what reading the bag here freed is not the launcher's
        rss.append(rss_mb(os.getpid()))
        node_peaks.append(sampler.peak)
        node_pss.append(sampler.peak_pss)
        print(f'run {index + 1}/{runs}: exit {code}, {problem or "bag valid"}, '
              f'leaked {len(left)}, launcher RSS {rss[-1]:.1f} MB, '
              f'nodes peak RSS {sampler.peak:.1f} MB (PSS {sampler.peak_pss:.1f} MB)',
              flush=True)
    return {
        'runs': runs,
        'leaked_processes': len(leaked),
        'launcher_rss_first_mb': round(rss[0], 1),
        'launcher_rss_last_mb': round(rss[-1], 1),
        'launcher_rss_mb': [round(value, 1) for value in rss],
        'memory': memory_verdict(rss),
        'nodes_peak_rss_first_mb': round(node_peaks[0], 1),
        'nodes_peak_rss_last_mb': round(node_peaks[-1], 1),
        'nodes_peak_pss_last_mb': round(node_pss[-1], 1),
        'valid_bags': runs - len(invalid),
        'invalid': invalid,
    }


def parse_args(argv=None):
    """Command line of the soak test."""
    parser = argparse.ArgumentParser(prog='python -m fuzzy_apf_nav.evaluation.soak',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('--runs', type=int, default=50, help='consecutive runs (default 50)')
    parser.add_argument('--world', default='paper_dynamic', help='world (default paper_dynamic)')
    parser.add_argument('--keep', metavar='DIR', help='keep the run folders in DIR')
    args = parser.parse_args(argv)
    if args.runs < 1:
        parser.error(f'--runs: expected at least 1 run, got {args.runs}')
    return args


def main(argv=None):
    """Run the soak; print the figures; exit 1 on a leak, a bad bag or run, or memory growth.

    Memory growth: not flat by :func:`memory_verdict`.
    """
    args = parse_args(argv)
    folder = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix='soak-'))
    folder.mkdir(parents=True, exist_ok=True)
    started = time.monotonic()
    try:
        figures = soak(args.runs, args.world, folder)
    finally:
        if not args.keep:
            shutil.rmtree(folder, ignore_errors=True)
    print(f"soak: {figures['runs']} runs of {args.world} in {time.monotonic() - started:.0f} s")
    print(f"leaked processes: {figures['leaked_processes']}")
    print(f"memory: launcher RSS {figures['launcher_rss_first_mb']} -> "
          f"{figures['launcher_rss_last_mb']} MB after the first and the last run; nodes' peak "
          f"RSS {figures['nodes_peak_rss_first_mb']} -> {figures['nodes_peak_rss_last_mb']} MB")
    print('memory: ' + memory_text(figures['memory']))
    print(f"valid bags: {figures['valid_bags']}/{figures['runs']}")
    for line in figures['invalid']:
        print(f'  invalid: {line}')
    return 0 if (not figures['leaked_processes'] and not figures['invalid']
                 and figures['memory']['flat']) else 1


if __name__ == '__main__':
    raise SystemExit(main())
