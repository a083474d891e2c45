"""``fuzzy-apf-nav tune-pid``: tune the two PID loops with PSO and report (paper section VI).

    fuzzy-apf-nav tune-pid [--seed S] [--out FILE] [--report DIR] [--swarm N] [--iterations N]

Runs the particle swarm of ``method.pso`` (Table 1 defaults: swarm 100, 200 iterations) on the
eq. 14 fitness of ``tuning.pid_objective`` (the simulator's robot, the documented reference
profiles), then writes

- ``--out`` (default ``config/pid_gains.yaml``): a ROS 2 params file for the pid_controller
  node (``pid_controller: ros__parameters: velocity_kp: ...``), loadable with
  ``--params-file``, after ``config/pid_controller.yaml`` (a later file overrides an earlier one);
- ``--report`` (default ``runs/tune_pid-<stamp>``): ``report.json`` (gains and fitness of the
  defaults, of Table 2 and of the tuned gains, settings, wall time, best fitness per iteration),
  ``report.md``, ``convergence.png`` and ``step_responses.png``.

The gains written are rounded to 6 significant digits; the fitness reported for them is that of
the rounded values (what the node will run).
"""

import argparse
import json
from pathlib import Path
import sys
import time

import numpy as np
import yaml

from fuzzy_apf_nav.tuning.pid_objective import (DEFAULT_GAINS, GAIN_BOUNDS, GAIN_NAMES,
                                                TABLE2_GAINS, TuningProblem)
from fuzzy_apf_nav.method.pso import minimise, PSOSettings
from fuzzy_apf_nav.basics.resources import SOURCE_ROOT

NODE_NAME = 'pid_controller'


def default_gains_path():
    """Return ``config/pid_gains.yaml`` of the source tree, else of the working folder."""
    config = SOURCE_ROOT / 'config'
    return (config if config.is_dir() else Path('config')) / 'pid_gains.yaml'


class ProgressBar:
    """A one-line progress bar with the best fitness so far, redrawn in place on a stream."""

    def __init__(self, total, stream=None, width=30):
        """Show progress out of ``total`` steps on ``stream`` (default stderr)."""
        self.total = int(total)
        self.stream = sys.stderr if stream is None else stream
        self.width = int(width)
        self.start = time.perf_counter()

    def update(self, done, best):
        """Redraw for ``done`` steps completed and the best fitness ``best``."""
        filled = int(self.width * done / self.total)
        elapsed = time.perf_counter() - self.start
        self.stream.write(f'\r[{"#" * filled}{"." * (self.width - filled)}] {done}/{self.total}'
                          f' best {best:<11.6g} {elapsed:6.1f} s')
        self.stream.flush()

    def close(self):
        """End the line."""
        self.stream.write('\n')
        self.stream.flush()


def rounded(gains, digits=6):
    """Return ``gains`` rounded to ``digits`` significant digits (floats)."""
    return tuple(float(f'{float(g):.{digits}g}') for g in gains)


def gains_dict(gains):
    """Return ``{parameter name: value}`` for a 6-vector of gains."""
    return dict(zip(GAIN_NAMES, map(float, gains)))


def write_gains(path, gains, comment):
    """Write ``gains`` as a params file for the pid_controller node, with a comment header."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    body = yaml.safe_dump({NODE_NAME: {'ros__parameters': gains_dict(gains)}},
                          sort_keys=False)
    header = ''.join(f'# {line}\n' for line in comment.splitlines())
    path.write_text(header + body)


def load_gains(path):
    """Return the 6 gains of a pid_controller params file (missing ones: the defaults)."""
    data = yaml.safe_load(Path(path).read_text()) or {}
    params = data.get(NODE_NAME, {}).get('ros__parameters', {})
    return tuple(float(params.get(name, default))
                 for name, default in zip(GAIN_NAMES, DEFAULT_GAINS))


def tune(seed=1, settings=PSOSettings(), problem=None, progress=True):
    """Run the PSO; return ``(result, rounded gains, wall seconds)``."""
    problem = problem or TuningProblem()
    bar = ProgressBar(settings.iterations) if progress else None
    callback = (lambda k, best: bar.update(k + 1, best)) if bar else None
    start = time.perf_counter()
    result = minimise(problem.fitness, problem.lower, problem.upper, settings, seed, callback)
    wall = time.perf_counter() - start
    if bar:
        bar.close()
    return result, rounded(result.position), wall


def evaluate_presets(problem, tuned):
    """Return ``{preset: (gains, fitness, heading RMS rad)}`` for defaults, Table 2, tuned."""
    presets = {'defaults': DEFAULT_GAINS, 'table2': TABLE2_GAINS, 'tuned': tuned}
    responses = problem.simulate(np.array(list(presets.values())))
    fitness = responses.fitness()
    heading_rms = np.sqrt(np.mean(responses.heading_error ** 2, axis=(1, 2)))
    return {name: (tuple(gains), float(fitness[i]), float(heading_rms[i]))
            for i, (name, gains) in enumerate(presets.items())}, responses


def plot_convergence(history, presets, path):
    """Save the best fitness per iteration (log scale) beside the presets' fitness."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.semilogy(np.arange(1, len(history) + 1), history, color='tab:blue',
                label='PSO best so far')
    for name, color in (('defaults', 'tab:orange'), ('table2', 'tab:red')):
        ax.axhline(presets[name][1], color=color, linestyle='--',
                   label=f'{name}: {presets[name][1]:.4g}')
    ax.set_xlabel('iteration')
    ax.set_ylabel('fitness, eq. 14')
    ax.set_title('PSO convergence')
    ax.grid(True, which='both', alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_step_responses(problem, responses, path):
    """Save speed and yaw rate against their references, per profile, for every preset."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    names = problem.profiles.names
    fig, axes = plt.subplots(len(names), 2, figsize=(10, 2.0 * len(names)), sharex=True,
                             squeeze=False)
    styles = (('defaults', 'tab:orange', 1.2), ('table2', '0.6', 0.8), ('tuned', 'tab:blue', 1.5))
    t = responses.time
    for row, name in enumerate(names):
        for col, (measured, reference, unit) in enumerate(
                ((responses.v, responses.v_ref, 'v [m/s]'),
                 (responses.omega, responses.omega_ref, 'omega [rad/s]'))):
            ax = axes[row][col]
            ax.plot(t, reference[0, row], 'k--', linewidth=1.0, label='reference')
            for index, (label, color, width) in enumerate(styles):
                ax.plot(t, measured[index, row], color=color, linewidth=width, label=label)
            ax.set_ylabel(unit, fontsize=8)
            ax.set_title(name, fontsize=9)
            ax.grid(True, alpha=0.3)
    axes[0][0].legend(fontsize=7, loc='lower right')
    for ax in axes[-1]:
        ax.set_xlabel('t [s]')
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def write_report(folder, report, presets):
    """Write ``report.json`` and ``report.md`` into ``folder``."""
    folder = Path(folder)
    (folder / 'report.json').write_text(json.dumps(report, indent=2))
    lines = ['# PID tuning by PSO (eq. 14 on the simulator robot)', '',
             f"seed {report['seed']}, swarm {report['settings']['swarm_size']}, "
             f"{report['settings']['iterations']} iterations, "
             f"PSO wall time {report['wall_time_s']:.1f} s", '',
             '| preset | ' + ' | '.join(GAIN_NAMES) + ' | fitness | heading RMS [rad] |',
             '|---' * (len(GAIN_NAMES) + 3) + '|']
    for name, (gains, fitness, heading) in presets.items():
        lines.append(f'| {name} | ' + ' | '.join(f'{g:.6g}' for g in gains)
                     + f' | {fitness:.6g} | {heading:.4g} |')
    lines += ['', 'Profiles: ' + ', '.join(report['profiles']), '',
              '![convergence](convergence.png)', '', '![step responses](step_responses.png)']
    (folder / 'report.md').write_text('\n'.join(lines) + '\n')


def parse_args(argv):
    """Parse the verb's options."""
    parser = argparse.ArgumentParser(prog='fuzzy-apf-nav tune-pid', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    table1 = PSOSettings()
    parser.add_argument('--seed', type=int, default=1, help='PSO seed (default 1)')
    parser.add_argument('--out', type=Path, default=None,
                        help='params file to write (default config/pid_gains.yaml)')
    parser.add_argument('--report', type=Path, default=None,
                        help='report folder (default runs/tune_pid-<stamp>)')
    parser.add_argument('--swarm', type=int, default=table1.swarm_size,
                        help=f'swarm size (Table 1: {table1.swarm_size})')
    parser.add_argument('--iterations', type=int, default=table1.iterations,
                        help=f'PSO iterations (Table 1: {table1.iterations})')
    parser.add_argument('--quiet', action='store_true', help='no progress bar')
    args = parser.parse_args(argv)
    if args.swarm < 1 or args.iterations < 1:
        parser.error('--swarm and --iterations must be >= 1')
    return args


def main(argv=None):
    """Tune, write the gains file and the report; return 0."""
    args = parse_args(sys.argv[1:] if argv is None else argv)
    settings = PSOSettings(swarm_size=args.swarm, iterations=args.iterations)
    problem = TuningProblem()
    result, tuned, wall = tune(args.seed, settings, problem, progress=not args.quiet)
    presets, responses = evaluate_presets(problem, tuned)
    out = args.out or default_gains_path()
    command = (f'fuzzy-apf-nav tune-pid --seed {args.seed} --swarm {args.swarm} '
               f'--iterations {args.iterations}')
    write_gains(out, tuned, f'PID gains tuned by PSO (eq. 14, docs/pid_tuning.md): {command}\n'
                f"fitness: tuned {presets['tuned'][1]:.6g}, defaults "
                f"{presets['defaults'][1]:.6g}, Table 2 {presets['table2'][1]:.6g}\n"
                'Load after config/pid_controller.yaml: --params-file <this file>')
    if args.report is None:
        from fuzzy_apf_nav.harness.launcher import make_run_dir
        folder = make_run_dir('runs', 'tune_pid')
    else:
        folder = args.report
        folder.mkdir(parents=True, exist_ok=True)
    report = {
        'command': command, 'seed': args.seed, 'settings': vars(settings).copy(),
        'bounds': dict(zip(GAIN_NAMES, GAIN_BOUNDS)), 'profiles': list(problem.profiles.names),
        'wall_time_s': wall, 'evaluations': result.evaluations, 'gains_file': str(out),
        'presets': {name: {'gains': gains_dict(g), 'fitness': f, 'heading_rms_rad': h}
                    for name, (g, f, h) in presets.items()},
        'best_fitness_per_iteration': result.history.tolist(),
    }
    write_report(folder, report, presets)
    plot_convergence(result.history, presets, folder / 'convergence.png')
    plot_step_responses(problem, responses, folder / 'step_responses.png')
    for name, (gains, fitness, _) in presets.items():
        print(f'{name:>9}: fitness {fitness:.6g}  gains ' + ' '.join(f'{g:.6g}' for g in gains))
    print(f'PSO wall time {wall:.1f} s ({result.evaluations} evaluations)')
    print(f'gains written to {out}; report in {folder}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
