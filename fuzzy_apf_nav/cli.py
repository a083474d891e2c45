"""The umbrella command ``fuzzy-apf-nav``: one verb per task, each its own module's ``main``.

Verbs: ``run WORLD`` (one world through the whole ROS graph), ``session WORLD`` (the graph
waiting for goal after goal, with a live view), ``world check|show`` (validate or
draw a world file), ``tune-pid`` (PSO tuning of the PID gains), ``report RUN`` (a run's summary
and plots rebuilt from its bag), ``bench`` (navigation benchmarks) and ``tune-nav`` (Optuna
tuning of the planner and the fuzzy controller).
"""

import importlib
import sys

#: verb -> (``module`` with a ``main(argv)``, or ``module:function``; one-line help)
VERBS = {
    'run': ('fuzzy_apf_nav.harness.launcher', 'run one world through the whole ROS graph'),
    'session': ('fuzzy_apf_nav.harness.launcher:session_main',
                'an interactive session: goal after goal from RViz, Foxglove or ros2 topic pub'),
    'world': ('fuzzy_apf_nav.harness.world_cli', 'check or show a world file'),
    'tune-pid': ('fuzzy_apf_nav.tuning.tune_pid',
                 'tune the PID gains with PSO (paper section VI)'),
    'report': ('fuzzy_apf_nav.reporting.run_report',
               "rebuild a run's summary and plots from its bag"),
    'bench': ('fuzzy_apf_nav.evaluation.navigation_bench',
              'navigation benchmarks: worlds x controllers, tables'),
    'tune-nav': ('fuzzy_apf_nav.evaluation.tune_nav',
                 'tune the planner and fuzzy controller with Optuna, runs on a dask cluster'),
}


def usage():
    """Return the help text listing the verbs."""
    lines = ['usage: fuzzy-apf-nav VERB [options]', '', 'verbs:']
    lines += [f'  {verb:<10} {text}' for verb, (_, text) in VERBS.items()]
    lines += ['', "'fuzzy-apf-nav VERB --help' tells more."]
    return '\n'.join(lines)


def main(argv=None):
    """Dispatch to the verb's module; return its exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ('-h', '--help'):
        print(usage())
        return 0 if argv else 2
    verb, rest = argv[0], argv[1:]
    if verb not in VERBS:
        print(f"fuzzy-apf-nav: unknown verb '{verb}'\n\n{usage()}", file=sys.stderr)
        return 2
    module_name, _, function = VERBS[verb][0].partition(':')
    code = getattr(importlib.import_module(module_name), function or 'main')(rest)
    return 0 if code is None else code


if __name__ == '__main__':
    raise SystemExit(main())
