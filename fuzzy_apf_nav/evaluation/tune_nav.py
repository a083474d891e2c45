"""``fuzzy-apf-nav tune-nav``: tune the planner and the fuzzy controller with Optuna.

    fuzzy-apf-nav tune-nav [--suite NAME [--seeds S] | --worlds GLOB] [--time-limit SECONDS]
                           [--validation FAMILY] [--validation-seeds S]
                           [--trials N] [--timeout SECONDS] [--seed S]
                           [--storage URL] [--study-name NAME] [--out DIR]
                           [--jobs N | --scheduler tcp://HOST:PORT]

Each trial draws a point of the search space (``evaluation.tune_space``: the APF's, the
escape's and the fuzzy controller's parameters around their schemas' defaults) with Optuna's
TPE sampler and runs ``fuzzy_apf`` with it on every world of the training suite (``--suite``,
default clutter, ``--seeds``, default 0-29; or the files of ``--worlds``), in-process, on the
dask cluster of ``evaluation.cluster`` (``--jobs`` workers of an embedded one, or
``--scheduler``'s). The
objective, minimised, is ``evaluation.tune_objective.score``: success rate first, then the mean
path ratio, then the mean time ratio. The first trial of a new study is the defaults. Up to
:data:`IN_FLIGHT` trials run at once, so the workers stay busy across a trial's last runs.

The study lives in a database: Optuna's SQLite storage ``DIR/study.db`` by default, any
database URL with ``--storage`` (``postgresql://...``), so that several machines can work on
one study (``docs/tuning.md``). ``--trials`` is the study's budget of finished trials (complete,
or refused by the settings' own checks), counted in the database over every run of the command:
rerunning the same command resumes the study and runs only what is left. ``--timeout`` stops
asking for new trials after that many seconds of this run. Ctrl-C (SIGINT) or SIGTERM stops at
once: the finished trials are in the database, the running ones are marked failed (not
complete, not counted) and the exit code is 130. A study remembers its training worlds and its
search space; resuming it with other ones is refused.

Then, once the budget or the time is spent, the best trial's parameters (rounded to 6 digits)
and the defaults run on the validation worlds, which the study never saw (``--validation``,
default ``clutter_val``, of ``suites.VALIDATION``; ``--validation-seeds``, default all of
that family), and ``DIR`` gets

- ``best_params.yaml``: a ROS 2 params file (``planner: ros__parameters: ...``,
  ``fuzzy_controller: ros__parameters: ...``) of the tuned keys only, for ``--params FILE``
  (``run``, ``bench``, ``session``) or a node's ``--params-file``;
- ``report.json`` and ``report.md``: the study (trials, wall time), best and defaults on the
  training and the validation worlds, the parameters and their importance;
- ``history.png`` and ``importance.png`` (``evaluation.tune_pictures``).
"""

import argparse
from contextlib import contextmanager
from pathlib import Path
import signal
import sys
import time

from fuzzy_apf_nav.evaluation import suites
from fuzzy_apf_nav.evaluation.cluster import add_cluster_options, cluster_text, fanout
from fuzzy_apf_nav.evaluation.navigation_bench import (parse_seeds, Progress, reference_entry,
                                                       select_specs, suite_names,
                                                       time_limit_seconds)
from fuzzy_apf_nav.evaluation.tune_objective import point_task, PointRuns, score
from fuzzy_apf_nav.evaluation.tune_pictures import complete_trials
from fuzzy_apf_nav.evaluation.tune_space import (defaults, describe, rounded, search_space,
                                                 suggest, overrides, write_params)
from fuzzy_apf_nav.harness.parameter_overrides import loop_settings

#: Trials evaluated at once.
IN_FLIGHT = 2
#: The defaults of ``--study-name``, ``--out``, ``--seeds`` and ``--trials``.
STUDY_NAME, OUT, TRAINING_SEEDS, TRIALS = 'tune-nav', 'runs/tune_nav', '0-29', 100
#: Exit code of a run stopped by Ctrl-C.
INTERRUPTED = 130


class HeldInterrupt:
    """SIGINT and SIGTERM as ``KeyboardInterrupt`` at once, except inside :meth:`held`.

    Inside :meth:`held` the signal waits for the block's end. While trials run, a study's
    database is read and written inside :meth:`held` only, so neither Ctrl-C nor a ``kill``
    cuts a trial's record in half or leaves a read of it holding SQLite's lock (the clean-up's
    write then waited on it for ever).
    A signal stays pending until a :meth:`held` block's end raises it, also after it was
    raised at once: Python drops an exception raised where it cannot propagate (a ``gc``
    callback of Dask's, a ``__del__``), and the next block's end raises it again. A signal the
    process was started to ignore stays ignored (a background job's SIGINT).
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self):
        """Hold nothing yet; :meth:`__enter__` installs the handlers."""
        self.holding, self.pending, self.previous = 0, False, {}

    def _handle(self, signum, frame):
        self.pending = True
        if not self.holding:
            raise KeyboardInterrupt

    def __enter__(self):
        """Install the handlers (not over an ignored signal); return self."""
        for number in self.SIGNALS:
            if signal.getsignal(number) is not signal.SIG_IGN:
                self.previous[number] = signal.signal(number, self._handle)
        return self

    def __exit__(self, *exc):
        """Put the previous handlers back."""
        for number, handler in self.previous.items():
            signal.signal(number, handler)
        self.previous = {}

    @contextmanager
    def held(self, deliver=True):
        """Defer SIGINT to the end of the block; ``deliver`` False: not even there.

        ``deliver`` False is for the clean-up on the way out of an interrupt already raised:
        raising it a second time there would cut the shutdown that follows.
        """
        self.holding += 1
        try:
            yield
        finally:
            self.holding -= 1
            if deliver and not self.holding and self.pending:
                self.pending = False
                raise KeyboardInterrupt


def finished_count(study):
    """Return the study's finished trials: complete or refused (pruned), all machines'."""
    from optuna.trial import TrialState
    return len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.PRUNED)))


def refusal(values):
    """Return why the loop refuses the point ``values`` ('' when it takes it)."""
    try:
        loop_settings(overrides(values))
    except ValueError as error:
        return str(error)
    return ''


def tell_complete(study, trial, records):
    """Record a trial's score parts as its attributes and tell the study its objective."""
    result = score(records)
    for key, value in result.items():
        trial.set_user_attr(key, value)
    study.tell(trial, result['objective'])
    return result


def ask_point(study, space):
    """Return ``(trial, values)`` of a new trial, or ``(None, None)`` when it was refused.

    A point the settings refuse together (e.g. ``possible_full`` above ``possible_zero``)
    is told as pruned with its reason, without a run.
    """
    from optuna.trial import TrialState
    trial = study.ask()
    values = suggest(trial, space)
    reason = refusal(values)
    if not reason:
        return trial, values
    trial.set_user_attr('refused', reason)
    study.tell(trial, state=TrialState.PRUNED)
    return None, None


def run_trials(study, space, runs, budget, deadline, interrupt, progress=None):
    """Run trials until the study has ``budget`` finished ones or ``deadline`` passed.

    ``runs`` a :class:`tune_objective.PointRuns` of the training worlds; ``deadline`` a
    ``time.monotonic`` instant (None: none). On any exit (Ctrl-C included) a trial still
    running is told failed, marked ``interrupted``.
    """
    from optuna.trial import TrialState
    flying = {}

    def room():
        """Whether to ask another trial now (the count read with the signal held)."""
        with interrupt.held():
            return (len(flying) < IN_FLIGHT and finished_count(study) + len(flying) < budget
                    and (deadline is None or time.monotonic() < deadline))

    try:
        while True:
            while room():
                with interrupt.held():      # a trial asked is in flying before a signal
                    trial, values = ask_point(study, space)
                    if trial is not None:
                        flying[trial.number] = trial
                if trial is None:
                    progress and progress.update()
                    continue
                runs.submit(trial.number, values)
            if not flying:
                return
            number, records = runs.next_finished()
            with interrupt.held():
                tell_complete(study, flying.pop(number), records)
            progress and progress.update()
    finally:
        with interrupt.held(deliver=False):
            for trial in flying.values():
                trial.set_user_attr('interrupted', True)
                study.tell(trial, state=TrialState.FAIL)


def storage_url(args):
    """Return the study's database URL: ``--storage``, else SQLite ``DIR/study.db``."""
    if args.storage:
        return args.storage
    return f'sqlite:///{(Path(args.out) / "study.db").resolve()}'


def open_study(args, identity, space):
    """Return the Optuna study of the command line (created, or loaded to resume).

    ``identity`` (training worlds, time limit, space, objective) is kept as the study's
    attributes; a study made for another ``identity`` is refused (ValueError). A new study
    gets the defaults as its first trial.
    """
    import optuna
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    url = storage_url(args)
    engine = {'connect_args': {'timeout': 60}} if url.startswith('sqlite') else None
    storage = optuna.storages.RDBStorage(url, engine_kwargs=engine)
    study = optuna.create_study(storage=storage, study_name=args.study_name,
                                direction='minimize', load_if_exists=True)
    # seeded by --seed and the trials so far: a resumed run does not redraw the first points
    study.sampler = optuna.samplers.TPESampler(seed=args.seed + len(study.trials))
    known = study.user_attrs.get('identity')
    if known is None:
        study.set_user_attr('identity', identity)
        study.enqueue_trial(defaults(space), user_attrs={'defaults': True})
    elif known != identity:
        raise ValueError(f'study {args.study_name!r} in {url} was made for other training '
                         'worlds or another search space; choose another --study-name')
    return study


def validation_specs(family, seeds_text, time_limit):
    """Return the validation worlds: ``family`` of ``suites.VALIDATION``, ``seeds_text`` of it."""
    kind, first, count = suites.VALIDATION[family]
    seeds = parse_seeds(seeds_text) if seeds_text else range(first, first + count)
    return [suites.WorldSpec(family, kind, seed=seed, time_limit=time_limit) for seed in seeds]


def references_of(spread, specs):
    """Return the shortest paths of ``specs``' worlds by name (run over ``spread``)."""
    spread.submit('reference', [(('reference', spec, None), ()) for spec in specs])
    found = {}
    for done in spread.completed():
        spec = specs[done.index]
        result = done.value[3] if not done.reason else \
            {'length': float('inf'), 'path': None, 'failure': done.reason}
        found[spec.name] = reference_entry(spec, result)
    return found


def validate(spread, specs, references, points):
    """Return ``{label: (records, score)}`` of each point of ``points`` on ``specs``."""
    runs = PointRuns(spread, specs, references)
    for label, values in points.items():
        runs.submit(label, values)
    found = {}
    for _ in points:
        label, records = runs.next_finished()
        found[label] = (records, score(records))
    return found


def parse_args(argv):
    """Return the parsed command line; refuse bad options naming them."""
    parser = argparse.ArgumentParser(prog='fuzzy-apf-nav tune-nav',
                                     description=__doc__.split('\n\n')[0])
    choice = parser.add_mutually_exclusive_group()
    choice.add_argument('--suite', type=suite_names, metavar='NAME',
                        help='training suite (default clutter)')
    choice.add_argument('--worlds', metavar='GLOB', help='train on the world files of GLOB')
    parser.add_argument('--seeds', help='with a generated suite: its seeds (default '
                        f'{TRAINING_SEEDS})')
    parser.add_argument('--time-limit', type=time_limit_seconds, metavar='SECONDS',
                        help='every world (training and validation) ends after SECONDS')
    parser.add_argument('--validation', choices=tuple(suites.VALIDATION), default='clutter_val',
                        help='validation family, never tuned on (default clutter_val)')
    parser.add_argument('--validation-seeds', metavar='S',
                        help='its seeds (default: all of the family)')
    parser.add_argument('--trials', type=int, default=TRIALS,
                        help=f'the study\'s budget of finished trials (default {TRIALS})')
    parser.add_argument('--timeout', type=time_limit_seconds, metavar='SECONDS',
                        help='ask for no new trial after SECONDS of this run')
    parser.add_argument('--seed', type=int, default=0, help='the TPE sampler\'s seed')
    parser.add_argument('--storage', metavar='URL',
                        help='database URL of the study (default sqlite:///DIR/study.db)')
    parser.add_argument('--study-name', default=STUDY_NAME)
    parser.add_argument('--out', default=OUT, metavar='DIR',
                        help=f'output folder (default {OUT})')
    add_cluster_options(parser)
    args = parser.parse_args(argv)
    if args.trials < 1:
        parser.error(f'--trials: expected a whole number >= 1, got {args.trials}')
    if args.worlds is None:
        args.suite = args.suite or ['clutter']
        if args.seeds is None and len(args.suite) == 1 and args.suite[0] in suites.GENERATED:
            args.seeds = TRAINING_SEEDS
    try:
        args.training = select_specs(args.suite, args.worlds, args.seeds, None, args.time_limit)
        args.validating = validation_specs(args.validation, args.validation_seeds,
                                           args.time_limit)
    except ValueError as error:
        parser.error(f'--suite/--worlds/--seeds/--validation-seeds: {error}')
    shared = {s.name for s in args.training} & {s.name for s in args.validating}
    if shared:
        parser.error(f'--validation-seeds: worlds also trained on: {", ".join(sorted(shared))}')
    return args


def main(argv=None):
    """Tune, validate, write the params file, the report and the pictures; return 0 (130)."""
    from fuzzy_apf_nav.evaluation.tune_report import write_outputs
    argv = list(sys.argv[1:] if argv is None else argv)
    args = parse_args(argv)
    space = search_space()
    identity = {'training': [s.name for s in args.training], 'time_limit': args.time_limit,
                'space': describe(space), 'objective': score.__module__}
    Path(args.out).mkdir(parents=True, exist_ok=True)
    try:
        study = open_study(args, identity, space)
    except ValueError as error:
        print(f'tune-nav: {error}', file=sys.stderr)
        return 2
    started = time.monotonic()
    with HeldInterrupt() as interrupt:
        try:
            with fanout(point_task, args.jobs, args.scheduler) as spread:
                references = references_of(spread, args.training + args.validating)
                budget = args.trials - finished_count(study)
                progress = Progress(max(budget, 0), label=f'tune-nav {len(args.training)} '
                                    'worlds') if budget > 0 else None
                deadline = None if args.timeout is None else started + args.timeout
                run_trials(study, space, PointRuns(spread, args.training, references),
                           args.trials, deadline, interrupt, progress)
                if not complete_trials(study):
                    print('tune-nav: no complete trial yet (--timeout too short?)',
                          file=sys.stderr)
                    return 1
                best = rounded(study.best_trial.params)
                checked = validate(spread, args.validating, references,
                                   {'defaults': defaults(space), 'best': best})
        except KeyboardInterrupt:
            print(f'\ntune-nav: interrupted; {finished_count(study)} finished trials are kept '
                  f'in {storage_url(args)}; run the same command to resume', file=sys.stderr)
            return INTERRUPTED
    wall = time.monotonic() - started
    write_params(Path(args.out) / 'best_params.yaml', best,
                 f'fuzzy_apf parameters tuned by fuzzy-apf-nav tune-nav, study '
                 f'{args.study_name!r} (trial {study.best_trial.number})\n'
                 'Load after the nodes\' own files: --params FILE, or --params-file FILE')
    write_outputs(args, study, checked, wall,
                  (storage_url(args), cluster_text(args.jobs, args.scheduler)), argv)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
