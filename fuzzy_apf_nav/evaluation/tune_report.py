"""The report of a ``tune-nav`` study: ``report.json``, ``report.md``, pictures, a summary.

:func:`study_figures` reads what the database holds (every machine's trials): the trial counts
by state, the wall time from the first trial's start to the last one's end, the best trial and
the defaults' trial. :func:`write_outputs` adds the validation of ``tune_nav`` and writes the
files into the output folder.
"""

import json
from pathlib import Path

from optuna.trial import TrialState

from fuzzy_apf_nav.evaluation.tune_pictures import importances, plot_history, plot_importance
from fuzzy_apf_nav.evaluation.tune_space import defaults, search_space

#: The score parts shown in the tables, with their titles (``tune_objective.score``).
PARTS = (('objective', 'objective J'), ('success_rate', 'success'),
         ('mean_path_ratio', 'path ratio'), ('mean_time_ratio', 'time ratio'),
         ('runs', 'runs'), ('failed', 'lost runs'))


def defaults_trial(study):
    """Return the study's complete trial of the defaults (None when it has none)."""
    for trial in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)):
        if trial.user_attrs.get('defaults'):
            return trial
    return None


def trial_summary(trial):
    """Return a complete trial's number, objective and score parts (None for None)."""
    if trial is None:
        return None
    return {'number': trial.number, **{key: trial.user_attrs.get(key, trial.value)
                                       for key, _ in PARTS}}


def study_figures(study):
    """Return the study's counts by state, its wall time and its best and defaults' trials."""
    trials = study.get_trials(deepcopy=False)
    counts = {state.name.lower(): sum(t.state == state for t in trials) for state in TrialState}
    starts = [t.datetime_start for t in trials if t.datetime_start]
    ends = [t.datetime_complete for t in trials if t.datetime_complete]
    wall = (max(ends) - min(starts)).total_seconds() if starts and ends else 0.0
    busy = sum((t.datetime_complete - t.datetime_start).total_seconds() for t in trials
               if t.state == TrialState.COMPLETE and t.datetime_start)
    return {'trials': counts, 'study_wall_time_s': round(wall, 1),
            'trial_time_s': round(busy, 1), 'best': trial_summary(study.best_trial),
            'defaults': trial_summary(defaults_trial(study))}


def _cell(value):
    """Return a table cell: a rate in percent, a float in 4 digits, else its text."""
    if isinstance(value, float):
        return f'{value:.4g}'
    return '-' if value is None else str(value)


def score_rows(rows):
    """Return Markdown table lines of ``rows`` [(label, score dict)] over :data:`PARTS`."""
    lines = ['| | ' + ' | '.join(title for _, title in PARTS) + ' |',
             '|---' * (len(PARTS) + 1) + '|']
    for label, found in rows:
        cells = [f'{100 * found[key]:.1f} %' if key == 'success_rate' else _cell(found[key])
                 for key, _ in PARTS]
        lines.append(f'| {label} | ' + ' | '.join(cells) + ' |')
    return lines


def report_markdown(report):
    """Return the text of ``report.md``."""
    figures, validation = report['study'], report['validation']
    counts = ', '.join(f'{n} {state}' for state, n in figures['trials'].items() if n)
    lines = [f"# tune-nav study `{report['study_name']}`", '', f"`{report['command']}`", '',
             f"Storage `{report['storage']}`; {counts}; study wall time "
             f"{figures['study_wall_time_s']:.0f} s (this run {report['wall_time_s']:.0f} s on "
             f"{report['cluster']}).", '',
             f"## Training worlds ({report['training']})", '']
    lines += score_rows([(f"{label} (trial {figures[label]['number']})", figures[label])
                         for label in ('defaults', 'best') if figures[label]])
    lines += ['', f"## Validation worlds ({report['validation_worlds']}, never tuned on)", '']
    lines += score_rows([(label, validation[label]) for label in ('defaults', 'best')])
    lines += ['', '## Parameters', '', '| parameter | default | best | importance |',
              '|---|---|---|---|']
    for key, value in report['best_params'].items():
        lines.append(f"| `{key}` | {report['defaults'][key]:.6g} | {value:.6g} | "
                     f"{_cell(report['importance'].get(key))} |")
    lines += ['', '![history](history.png)', '', '![importance](importance.png)']
    return '\n'.join(lines) + '\n'


def write_outputs(args, study, checked, wall, where, argv):
    """Write report.json, report.md, history.png and importance.png into ``args.out``.

    ``checked``: ``{'defaults'|'best': (records, score)}`` on the validation worlds; ``wall``
    this run's seconds; ``where`` ``(storage URL, cluster text)``. Prints the summary on
    stdout.
    """
    out = Path(args.out)
    figures = study_figures(study)
    found = importances(study)
    report = {'command': 'fuzzy-apf-nav tune-nav ' + ' '.join(argv),
              'study_name': study.study_name, 'storage': where[0], 'cluster': where[1],
              'wall_time_s': round(wall, 1), 'study': figures,
              'training': f"{len(args.training)} worlds: " + (
                  args.worlds or f"{','.join(args.suite)} seeds {args.seeds or 'all'}"),
              'validation_worlds': f"{len(args.validating)} worlds: {args.validation} seeds "
                                   f"{args.validation_seeds or 'all'}",
              'validation': {label: found_score for label, (_, found_score) in checked.items()},
              'validation_records': {label: records for label, (records, _) in checked.items()},
              'defaults': defaults(search_space()),
              'best_params': {key: float(f'{value:.6g}')
                              for key, value in study.best_trial.params.items()},
              'importance': found}
    (out / 'report.json').write_text(json.dumps(report, indent=1, default=str) + '\n')
    (out / 'report.md').write_text(report_markdown(report))
    defaults_value = figures['defaults']['objective'] if figures['defaults'] else None
    plot_history(study, out / 'history.png', defaults_value)
    plot_importance(study, out / 'importance.png', found)
    print('\n'.join(report_markdown(report).splitlines()[4:-4]))
    print(f'wrote {out / "best_params.yaml"}, report.md, history.png, importance.png')
