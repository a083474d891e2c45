"""The pictures of a ``tune-nav`` study: its optimisation history and parameter importance.

- :func:`plot_history`: the objective of every complete trial in trial order, the best so far
  as a step line and the defaults' trial (when the study holds one) as a dashed level;
- :func:`plot_importance`: how much each tuned parameter matters to be among the best
  :data:`TOP_QUANTILE` of the complete trials, by Optuna's PED-ANOVA evaluator
  (``optuna.importance.PedAnovaImportanceEvaluator``: how far the spread of a parameter's
  values in the best trials departs from its spread in all; normalised to sum to 1; fANOVA
  would need scikit-learn), as horizontal bars; with fewer than
  :data:`MIN_IMPORTANCE_TRIALS` complete trials the picture says so.

Both are drawn with matplotlib's Agg backend (no display) into PNG files.
"""

from optuna.trial import TrialState

#: Fewest complete trials an importance is computed from.
MIN_IMPORTANCE_TRIALS = 4
#: The best fraction of the trials PED-ANOVA compares with all of them.
TOP_QUANTILE = 0.2


def complete_trials(study):
    """Return the study's complete trials, by number."""
    return sorted(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)),
                  key=lambda t: t.number)


def plot_history(study, path, defaults_value=None):
    """Save the optimisation history of ``study`` to ``path`` (PNG); return ``path``."""
    from fuzzy_apf_nav.reporting.plots import pyplot
    plt = pyplot()
    trials = complete_trials(study)
    numbers = [t.number for t in trials]
    values = [t.value for t in trials]
    best = [min(values[:k + 1]) for k in range(len(values))]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(numbers, values, 'o', color='tab:blue', markersize=3, alpha=0.6, label='trial')
    ax.step(numbers, best, where='post', color='tab:red', label='best so far')
    if defaults_value is not None:
        ax.axhline(defaults_value, color='0.4', linestyle='--',
                   label=f'defaults {defaults_value:.4f}')
    ax.set_xlabel('trial')
    ax.set_ylabel('objective J (lower is better)')
    ax.set_title(f'{study.study_name}: {len(trials)} complete trials')
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def importances(study):
    """Return ``{parameter: importance}`` (PED-ANOVA, sums to 1), or {} with too few trials."""
    import optuna
    if len(complete_trials(study)) < MIN_IMPORTANCE_TRIALS:
        return {}
    evaluator = optuna.importance.PedAnovaImportanceEvaluator(target_quantile=TOP_QUANTILE)
    return optuna.importance.get_param_importances(study, evaluator=evaluator)


def plot_importance(study, path, found=None):
    """Save the parameter importance of ``study`` to ``path`` (PNG); return ``path``.

    ``found``: the :func:`importances` already computed (None: computed here).
    """
    from fuzzy_apf_nav.reporting.plots import pyplot
    plt = pyplot()
    found = importances(study) if found is None else found
    fig, ax = plt.subplots(figsize=(7, 0.8 + 0.3 * max(len(found), 4)))
    if found:
        names = list(found)[::-1]
        ax.barh(names, [found[name] for name in names], color='tab:green')
        ax.set_xlabel(f'importance to be in the best {TOP_QUANTILE:.0%} of the trials '
                      '(PED-ANOVA)')
        ax.tick_params(axis='y', labelsize=8)
    else:
        ax.text(0.5, 0.5, f'fewer than {MIN_IMPORTANCE_TRIALS} complete trials',
                ha='center', va='center', transform=ax.transAxes)
        ax.set_axis_off()
    ax.set_title(f'{study.study_name}: parameter importance')
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
