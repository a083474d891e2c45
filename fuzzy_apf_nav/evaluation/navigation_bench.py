"""``fuzzy-apf-nav bench``: run suites of worlds against controllers, tabulate, publish.

    fuzzy-apf-nav bench [--suite NAME[,NAME] | --worlds GLOB [--family NAME]] [--seeds S]
                        [--controllers a,b] [--robot NAME[,NAME]]
                        [--jobs N | --scheduler tcp://HOST:PORT] [--backend inprocess|ros]
                        [--params FILE]... [--set NODE.NAME=VALUE]...
                        [--time-limit SECONDS] [--json FILE] [--docs FILE]

Worlds come from suites (``fuzzy_apf_nav.evaluation.suites``: paper, traps, clutter, dynamic,
discs, all; comma-separated for several, ``--suite all,discs``), a glob of world YAML files
(each its own family, or all one with ``--family NAME``), or a generated family with
``--seeds`` (``--suite clutter --seeds 0-9``).
Controllers (``pipeline.presets.COMPARED``): ``apf``, ``modified_apf``, ``fuzzy_apf``
(``harness.closed_loop.run_world``) and the reference baseline ``dwa``
(``harness.closed_loop.run_dwa_world``). Backend ``inprocess`` (default) runs the closed loop,
one task per (world, controller); ``ros`` runs each world through the launcher
(``fuzzy-apf-nav run``, a full ROS graph per run, each reserving its own domain), ``dwa``
excepted (it has no node). The tasks run on a ``dask.distributed`` cluster
(``evaluation.cluster``): an embedded one of ``--jobs`` worker processes (all cores by default;
``--jobs 1`` runs them in this process, the reference), or the running cluster of
``--scheduler tcp://HOST:PORT``. The records are the same whichever way and however many
workers; a task that still fails after its retries (or the deaths of its workers) is a record
of outcome ``failed`` with its ``failure``, never a missing one.
``--set NODE.NAME=VALUE`` sets a node parameter over its params file for every run: passed to
each launcher run with ``ros``, mapped onto the loop's dataclasses in-process
(``fuzzy_apf_nav.harness.parameter_overrides``; e.g. ``--set planner.escape_source=map``, the
comparison with a perfect map of docs/navigation.md); ``dwa`` takes of it only the robot, its
sensing and ``sensor_input``.
``--params FILE`` (repeatable) puts a ROS params file's parameters (e.g. ``tune-nav``'s
``best.yaml``) under ``--set``, for every run, as ``--set`` would (the same refusals).
``--robot NAME[,NAME]`` runs every world once per robot profile (``config/robots/``,
``harness.robot_profiles``: its parameters under ``--set``, its PID gains), the generated worlds
made for its disc and the limits for its speed (``suites.WorldSpec.robot``); the table then has a
robot column. ``--time-limit SECONDS`` gives every world that time limit and no stall rule, in
place of its own (the suites' generated worlds get four times the straight line at full speed and a
stall rule, ``fuzzy_apf_nav.evaluation.suites``).

Each world also gets one reference task: the length of its shortest collision-free path for the
robot's disc (``evaluation.world_paths``, static obstacles at t = 0). A run's ``path_ratio``
is its path length over that length minus the goal tolerance (the run stops at the tolerance
circle), for reached runs only.

Output: a progress bar on stderr, the aggregate table on stdout, ``--json`` with one record per
run and the aggregates, ``--docs`` the benchmark page with its figures (``bench_report``).
"""

import argparse
from dataclasses import replace
from functools import lru_cache
import json
import math
import os
from pathlib import Path
import platform
import subprocess
import sys
import tempfile
import time

from fuzzy_apf_nav.evaluation import suites
from fuzzy_apf_nav.evaluation.cluster import add_cluster_options, cluster_text
from fuzzy_apf_nav.evaluation.bench_table import aggregate, format_table
from fuzzy_apf_nav.basics.checks import require_positive
from fuzzy_apf_nav.harness.graph import parameter_text
from fuzzy_apf_nav.harness.launcher import add_params_option, given_parameters, node_parameter
from fuzzy_apf_nav.harness.parameter_overrides import loop_settings
from fuzzy_apf_nav.harness.robot_profiles import (DEFAULT_PROFILE, loop_triples, profile_names,
                                                  profile_robot, profile_wheel_gains,
                                                  with_profile)
from fuzzy_apf_nav.pipeline.presets import COMPARED
from fuzzy_apf_nav.reporting.run_summary import SUMMARY_KEYS

BACKENDS = ('inprocess', 'ros')
#: Families whose runs keep their trajectories (for the paper-like figures).
TRACED_FAMILIES = ('paper', 'traps')
#: Keep every n-th pose of a traced run.
TRACE_STRIDE = 2
RECORD_KEYS = SUMMARY_KEYS + ('family', 'seed', 'backend', 'shortest_path_m', 'path_ratio')


class Progress:
    """A one-line progress bar on a stream: count, bar, elapsed and remaining time."""

    def __init__(self, total, label='bench', stream=None, width=30):
        """Start at 0 of ``total``."""
        self.total, self.label, self.width = max(int(total), 1), label, width
        self.stream = stream or sys.stderr
        self.done = 0
        self.started = time.monotonic()

    def render(self):
        """Return the bar's text for the current count."""
        fraction = min(self.done / self.total, 1.0)
        filled = int(round(fraction * self.width))
        elapsed = time.monotonic() - self.started
        remaining = elapsed / self.done * (self.total - self.done) if self.done else math.nan
        eta = f'{remaining:5.0f} s left' if math.isfinite(remaining) else '    ? s left'
        return (f'{self.label} [{"#" * filled}{"." * (self.width - filled)}] '
                f'{self.done}/{self.total} {elapsed:5.0f} s, {eta}')

    def update(self, count=1):
        """Advance by ``count`` and redraw."""
        self.done += count
        self.stream.write('\r' + self.render())
        if self.done >= self.total:
            self.stream.write('\n')
        self.stream.flush()


def parse_seeds(text):
    """Return the seeds of ``text``: comma-separated seeds (>= 0) and ``a-b`` ranges."""
    seeds = []
    for part in filter(None, (p.strip() for p in text.split(','))):
        low, _, high = part.partition('-')
        seeds += list(range(int(low), int(high or low) + 1))
    return seeds


def listed_names(text, known, what):
    """Return the comma-separated names of ``text``, each one of ``known``, in order.

    ``argparse.ArgumentTypeError`` naming the unknown ones as ``what`` (``suite``, ``robot``)
    and the choices, or when there is none.
    """
    names = [name.strip() for name in str(text).split(',') if name.strip()]
    unknown = [name for name in names if name not in known]
    if not names or unknown:
        raise argparse.ArgumentTypeError(
            f'unknown {what} {", ".join(unknown) or repr(text)}; expected one or more of '
            f'{", ".join(known)}, comma-separated')
    return names


def suite_names(text):
    """Return the suite names of ``--suite``: comma-separated, each one of ``suites.SUITES``."""
    return listed_names(text, suites.SUITES, 'suite')


def select_specs(suite=None, worlds=None, seeds=None, family=None, time_limit=None,
                 robots=None):
    """Return the world specs of the command line's choice.

    ``suite`` is a suite name or a list of them (their worlds in order, each world once);
    ``family`` groups the files of ``worlds`` (default: each file its own family);
    ``time_limit`` (s) replaces every world's time limit and stall rule (None: their own);
    ``robots`` (robot profile names, None: the paper's robot) gives every world once per
    robot, made for it (``suites.WorldSpec.robot``).
    """
    if worlds:
        specs = suites.glob_specs(worlds, family)
    else:
        names = [suite] if isinstance(suite, str) else list(suite or ['paper'])
        if seeds:
            if len(names) != 1:
                raise ValueError(f'seeds apply to one suite, got {", ".join(names)}')
            specs = suites.seeded_specs(names[0], parse_seeds(seeds))
        else:
            specs = list(dict.fromkeys(spec for name in names for spec in suites.suite(name)))
    if robots:
        specs = [replace(spec, robot=robot) for robot in robots for spec in specs]
    if time_limit is None:
        return specs
    return [replace(spec, time_limit=time_limit) for spec in specs]


def robot_names(text):
    """Return the robot profiles of ``--robot``: comma-separated, each an installed one, once."""
    return list(dict.fromkeys(listed_names(text, profile_names(), 'robot')))


def time_limit_seconds(text):
    """Return ``--time-limit`` as a positive finite number of seconds, or refuse it."""
    try:
        value = float(text)
        require_positive('--time-limit', value)
    except ValueError as error:
        raise argparse.ArgumentTypeError(
            f'--time-limit: expected a positive number of simulated seconds, got {text!r}'
        ) from error
    return value


def make_tasks(specs, controllers):
    """Return the task list: one reference per world, then one run per (world, controller)."""
    tasks = [('reference', spec, None) for spec in specs]
    tasks += [('run', spec, controller) for spec in specs for controller in controllers]
    return tasks


@lru_cache(maxsize=8)
def _world(spec):
    """Return the built world of ``spec`` (cached per worker process)."""
    return spec.build()


def finite_or_none(value):
    """Return ``value`` as a float, or None when it is None, infinite or NaN (JSON-safe)."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def reference_task(spec, overrides=()):
    """Return the shortest collision-free path of ``spec``'s world (length and polyline).

    For the robot's disc: its robot profile's (``spec.robot``), or the
    ``simulator.robot.radius`` of ``overrides`` (the other overrides, which ``--backend ros``
    may hold for any node, are not read here; a radius the simulator will refuse leaves the
    profile's).
    """
    from fuzzy_apf_nav.evaluation.world_paths import path_length, shortest_path
    world = _world(spec)
    if not world.bounds:          # the grid needs bounds: no reference, no ratio
        return {'length': math.inf, 'path': None}
    radius = [o for o in overrides if tuple(o[:2]) == ('simulator', 'robot.radius')]
    try:
        robot = profile_robot(with_profile(spec.robot, radius))
    except ValueError:
        robot = spec.robot_params()
    path = shortest_path(suites.static_part(world), robot_radius=robot.radius)
    return {'length': math.inf if path is None else path_length(path), 'path': path}


@lru_cache(maxsize=1)
def wheel_gains():
    """Return the PID gains the graph's pid_controller runs with (config/pid_gains.yaml)."""
    from fuzzy_apf_nav.basics.resources import config_file
    from fuzzy_apf_nav.tuning.tune_pid import load_gains
    return load_gains(config_file('pid_gains'))


def inprocess_run(world, controller, overrides=()):
    """Run ``world`` with ``controller`` in-process; return (metrics, poses [(t, x, y), ...]).

    Every controller drives through the PID gains the graph loads (``wheel_gains``), so the
    in-process and ``ros`` backends measure the same robot, with a robot profile's gains over
    them. ``overrides`` are the robot profile's and ``--set``'s triples (node, name, value,
    ``robot_profiles.with_profile``); ``dwa`` takes of them only the robot and its sensing
    (``robot``, ``sensors``, ``scan``, ``control_period``, ``sensor_input`` of
    ``loop_settings``), not the planner's and fuzzy controller's settings.
    """
    gains = profile_wheel_gains(overrides, wheel_gains())
    settings = loop_settings(loop_triples(overrides))
    if controller == 'dwa':
        from fuzzy_apf_nav.harness.closed_loop import run_dwa_world
        sensing = {key: settings[key] for key in ('robot', 'sensors', 'scan', 'control_period',
                                                  'sensor_input') if key in settings}
        record = run_dwa_world(world, wheel_gains=gains, **sensing)
    else:
        from fuzzy_apf_nav.harness.closed_loop import run_world
        record = run_world(world, controller=controller, wheel_gains=gains, **settings)
    return record.metrics, [(p[0], p[1], p[2]) for p in record.poses]


def ros_run(spec, world, controller, overrides=()):
    """Run ``world`` through the launcher (a full ROS graph); return (summary, poses)."""
    import yaml
    from fuzzy_apf_nav.reporting.run_summary import odometry_path
    with tempfile.TemporaryDirectory(prefix='bench-') as scratch:
        # a file as it is, unless --time-limit changed the world: then the world as built
        source = spec.source if spec.kind == 'file' and spec.time_limit is None else None
        if source is None:
            source = str(Path(scratch) / f'{world.name}.yaml')
            Path(source).write_text(yaml.safe_dump(suites.world_document(world)))
        runs_dir = Path(scratch) / 'runs'
        command = [sys.executable, '-m', 'fuzzy_apf_nav.cli', 'run', source,
                   '--controller', controller, '--runs-dir', str(runs_dir),
                   '--robot', spec.robot or DEFAULT_PROFILE]
        for node, name, value in overrides:
            command += ['--set', f'{node}.{name}={parameter_text(value)}']
        subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                       check=False)
        found = sorted(runs_dir.glob('*/summary.json'))
        if not found:
            return {'outcome': 'failed', 'failure': 'the launcher wrote no summary.json'}, []
        summary = json.loads(found[0].read_text())
        try:
            xs, ys = odometry_path(found[0].parent / 'bag')
        except Exception:   # noqa: B902 - a missing or broken bag only costs the figure
            xs, ys = [], []
        return summary, [(None, x, y) for x, y in zip(xs, ys)]


def run_task(task, backend='inprocess', overrides=()):
    """Run one task; return ``(task kind, spec, controller, result dict)``.

    ``overrides``: the ``--set`` triples (node, name, value) of every run.
    """
    kind, spec, controller = task
    if kind == 'reference':
        return kind, spec, controller, reference_task(spec, overrides)
    world = _world(spec)
    started = time.perf_counter()
    if backend == 'ros':
        metrics, poses = ros_run(spec, world, controller, overrides)
    else:
        metrics, poses = inprocess_run(world, controller, with_profile(spec.robot, overrides))
    record = {key: metrics.get(key) for key in SUMMARY_KEYS}
    record.update(world=spec.name, controller=controller, family=spec.family, seed=spec.seed,
                  backend=backend, robot=spec.robot or DEFAULT_PROFILE)
    if record.get('wall_time_s') is None:
        record['wall_time_s'] = round(time.perf_counter() - started, 3)
    record['min_clearance_m'] = finite_or_none(record['min_clearance_m'])
    trace = poses[::TRACE_STRIDE] + poses[-1:] if spec.family in TRACED_FAMILIES else None
    return kind, spec, controller, {'record': record, 'trace': trace}


def failed_result(task, reason, backend='inprocess'):
    """Return the result of a task that failed on the cluster: ``outcome: failed``, ``reason``.

    A run's record names its world, controller, family, seed, backend and robot like any
    other, its metrics None and ``failure`` the reason; a reference gets no length (its runs
    then have no path ratio). So a lost run is counted, never silently missing.
    """
    kind, spec, controller = task
    if kind == 'reference':
        return kind, spec, controller, {'length': math.inf, 'path': None, 'failure': reason}
    record = dict.fromkeys(SUMMARY_KEYS)
    record.update(world=spec.name, controller=controller, family=spec.family, seed=spec.seed,
                  backend=backend, robot=spec.robot or DEFAULT_PROFILE, outcome='failed',
                  failure=reason)
    return kind, spec, controller, {'record': record, 'trace': None}


def run_tasks(tasks, jobs=1, backend='inprocess', progress=None, overrides=(), scheduler=None,
              client=None):
    """Run ``tasks`` on the cluster of ``evaluation.cluster.fanout``; yield their results.

    ``jobs`` workers of an embedded LocalCluster (in this process when 1), or the running
    cluster of ``scheduler`` (``tcp://HOST:PORT``) or of an open ``client``; results come as
    the tasks complete, each task's once, a failed one as :func:`failed_result`.
    """
    from fuzzy_apf_nav.evaluation.cluster import fanout
    tasks = list(tasks)
    with fanout(run_task, jobs, scheduler, client, backend=backend,
                overrides=tuple(overrides)) as spread:
        spread.submit('bench', tasks)
        for done in spread.completed():
            if progress:
                progress.update()
            yield done.value if not done.reason else \
                failed_result(tasks[done.index], done.reason, backend)


def path_ratio(record, shortest, tolerance):
    """Return the run's path length over ``shortest - tolerance`` (reached runs), else None."""
    reference = shortest - tolerance
    if record['outcome'] != 'reached' or not math.isfinite(reference) or reference <= 0.0:
        return None
    return record['path_length_m'] / reference


def reference_entry(spec, result):
    """Return a reference task's result with its world's goal tolerance (0 when it failed)."""
    tolerance = 0.0 if 'failure' in result else _world(spec).goal.tolerance
    return dict(result, tolerance=tolerance)


def add_path_ratios(records, references):
    """Give each record ``shortest_path_m`` and ``path_ratio`` from ``references[world]``."""
    for record in records:
        reference = references.get(record['world'], {'length': math.inf, 'tolerance': 0.0})
        record['shortest_path_m'] = finite_or_none(reference['length'])
        record['path_ratio'] = path_ratio(record, reference['length'], reference['tolerance'])
    return records


def collect(results):
    """Return ``(records, traces, references)`` from the task results, records completed.

    ``traces[(world, controller)]`` are the kept trajectories, ``references[world]`` the
    shortest-path results (:func:`reference_entry`); each record gets ``shortest_path_m`` and
    ``path_ratio`` (:func:`add_path_ratios`).
    """
    runs, references, traces = [], {}, {}
    for kind, spec, controller, result in results:
        if kind == 'reference':
            references[spec.name] = reference_entry(spec, result)
        else:
            runs.append(result['record'])
            if result['trace'] is not None:
                traces[(spec.name, controller)] = result['trace']
    add_path_ratios(runs, references)
    order = {c: k for k, c in enumerate(COMPARED)}
    robots = {name: k for k, name in enumerate(dict.fromkeys(r['robot'] for r in runs))}
    runs.sort(key=lambda r: (robots[r['robot']], r['family'], r['world'],
                             order.get(r['controller'], 99)))
    return runs, traces, references


def machine():
    """Return a one-line description of this computer: platform, CPU count, Python."""
    return (f'{platform.platform()}, {os.cpu_count()} CPUs, '
            f'{platform.processor() or platform.machine()}, Python {sys.version.split()[0]}')


def benchmark_result(records, aggregates, argv, wall_time, jobs, backend, traces=None,
                     references=None, time_limit=None):
    """Return the JSON document of a bench run.

    ``time_limit``: the ``--time-limit`` of the run (None: the worlds' own limits).
    ``traces`` (``"world/controller"`` -> ``[[t, x, y], ...]``) and ``shortest_paths``
    (world -> polyline) are kept for the traced families only: the figures of the docs page
    are drawn from the document alone.
    """
    traced = {world for world, _ in (traces or {})}
    return {'command': 'fuzzy-apf-nav bench ' + ' '.join(argv), 'machine': machine(),
            'date': time.strftime('%Y-%m-%d %H:%M %Z'), 'backend': backend, 'jobs': jobs,
            'time_limit': time_limit,
            'wall_time_s': round(wall_time, 1), 'records': records, 'aggregates': aggregates,
            'traces': {f'{w}/{c}': [list(p) for p in trace]
                       for (w, c), trace in (traces or {}).items()},
            'shortest_paths': {w: [list(p) for p in (r['path'] or [])]
                               for w, r in (references or {}).items() if w in traced}}


def check_controllers(parser, args):
    """Parse ``args.controllers`` into a list; check ``--set`` and ``--robot`` against them.

    Refused (``parser.error``): an unknown controller, and in-process a ``--set`` the loop
    cannot take under one of the robots. ``dwa`` is left out of the ros backend, and what
    ``--set`` holds that it ignores is said on stderr.
    """
    args.controllers = [c.strip() for c in args.controllers.split(',') if c.strip()]
    unknown = sorted(set(args.controllers) - set(COMPARED))
    if unknown:
        parser.error(f'unknown controllers {unknown}; expected some of {COMPARED}')
    if args.backend == 'ros' and 'dwa' in args.controllers:
        print('bench: dwa has no ROS node; left out of the ros backend', file=sys.stderr)
        args.controllers.remove('dwa')
    if args.backend == 'inprocess':
        try:
            for robot in args.robot:
                loop_settings(loop_triples(with_profile(robot, args.overrides)))
        except ValueError as error:
            parser.error(str(error))
    unused = [f'{n}.{k}' for n, k, _ in args.overrides if n != 'simulator' and k != 'sensor_input']
    if unused and 'dwa' in args.controllers:
        print('bench: dwa takes of --set only simulator.* (the robot, its sensors, the scan, the '
              f'tick) and sensor_input; it ignores {", ".join(unused)}', file=sys.stderr)


def parse_args(argv):
    """Return the parsed command line."""
    parser = argparse.ArgumentParser(prog='fuzzy-apf-nav bench',
                                     description=__doc__.split('\n\n')[0])
    choice = parser.add_mutually_exclusive_group()
    choice.add_argument('--suite', type=suite_names, metavar='NAME[,NAME]',
                        help=f'suites, of {",".join(suites.SUITES)} (default paper)')
    choice.add_argument('--worlds', metavar='GLOB', help='world YAML files matching GLOB')
    parser.add_argument('--family', metavar='NAME',
                        help='with --worlds: aggregate all its files as one family NAME '
                             '(default: each file its own)')
    parser.add_argument('--seeds', help=f'with --suite {"|".join(suites.GENERATED)}: seeds, '
                        'e.g. 0-9,20')
    parser.add_argument('--controllers', default=','.join(COMPARED),
                        help=f'comma-separated, of {",".join(COMPARED)} (default all)')
    parser.add_argument('--robot', type=robot_names, default=[DEFAULT_PROFILE],
                        metavar='NAME[,NAME]', help='robot profiles, of '
                        f'{",".join(profile_names())}: each world once per robot, made for it '
                        '(default paper)')
    add_cluster_options(parser)
    parser.add_argument('--backend', choices=BACKENDS, default='inprocess')
    parser.add_argument('--set', dest='overrides', action='append', default=[],
                        type=node_parameter, metavar='NODE.NAME=VALUE',
                        help='a node parameter for every run (repeatable), e.g. '
                             'planner.escape_source=map')
    add_params_option(parser)
    parser.add_argument('--time-limit', type=time_limit_seconds, metavar='SECONDS',
                        help='every world ends in a timeout after SECONDS (simulated), with no '
                             'stall rule, instead of its own limit')
    parser.add_argument('--json', metavar='FILE', help='write records and aggregates here')
    parser.add_argument('--docs', metavar='FILE',
                        help='write the benchmark page here (figures beside it, figures/)')
    args = parser.parse_args(argv)
    args.overrides = given_parameters(args)     # --params files' triples, then --set's
    check_controllers(parser, args)
    if args.seeds and (args.suite is None or len(args.suite) != 1
                       or args.suite[0] not in suites.GENERATED):
        parser.error(f'--seeds needs --suite {" or ".join(suites.GENERATED)}')
    if args.family is not None and (args.worlds is None or not args.family.strip()):
        parser.error('--family needs --worlds and a non-empty name')
    for option in ('json', 'docs'):     # before the runs: a bad path must not lose them
        path = getattr(args, option)
        if path:
            try:
                Path(path).parent.mkdir(parents=True, exist_ok=True)
            except OSError as error:
                parser.error(f'--{option} {path}: cannot make its folder ({error.strerror})')
            if Path(path).is_dir():
                parser.error(f'--{option} {path}: is a folder, expected a file name')
    return args


def main(argv=None):
    """Run the benchmark of the command line; print the table; write JSON and docs."""
    argv = list(sys.argv[1:] if argv is None else argv)
    args = parse_args(argv)
    specs = select_specs(args.suite, args.worlds, args.seeds, args.family, args.time_limit,
                         args.robot)
    tasks = make_tasks(specs, args.controllers)
    started = time.monotonic()
    progress = Progress(len(tasks), label=f'bench {len(specs)} worlds')
    records, traces, references = collect(run_tasks(tasks, args.jobs, args.backend, progress,
                                                    args.overrides, args.scheduler))
    aggregates = aggregate(records)
    wall = time.monotonic() - started
    print(format_table(aggregates))
    print(f'{len(records)} runs of {len(specs)} worlds in {wall:.0f} s wall '
          f'({cluster_text(args.jobs, args.scheduler)}, {args.backend})')
    result = benchmark_result(records, aggregates, argv, wall, args.jobs, args.backend,
                              traces, references, args.time_limit)
    if args.json:
        Path(args.json).write_text(json.dumps(result) + '\n')
    if args.docs:
        from fuzzy_apf_nav.evaluation.bench_report import write_docs
        write_docs(result, args.docs)
        print(f'wrote {args.docs}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
