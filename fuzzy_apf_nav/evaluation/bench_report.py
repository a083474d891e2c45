"""The benchmark page: paper tables beside ours, aggregate tables, Fig. 10/11-like path plots.

``write_docs(result, path)`` turns the JSON document of a ``fuzzy-apf-nav bench`` run (see
``bench.benchmark_result``) into ``path`` (Markdown) and its PNG figures in ``figures/`` beside
it. ``python -m fuzzy_apf_nav.evaluation.bench_report OUT.json [MORE.json ...]
docs/benchmarks.md`` redraws the page from saved documents without running anything; several
are merged (:func:`merged`), e.g. the paper robot's suites and a ``--robot`` bench of the
profiles, the page then holding a section per robot profile.
"""

import argparse
import math
from pathlib import Path
import sys

from fuzzy_apf_nav.evaluation import suites
from fuzzy_apf_nav.evaluation.bench_table import aggregate, robot_of, table_rows
from fuzzy_apf_nav.harness.robot_profiles import DEFAULT_PROFILE
from fuzzy_apf_nav.pipeline.presets import COMPARED
from sim_world.world import DEFAULT_STALL_RADIUS, load_world

#: The paper's Tables 4 and 5: (time to goal s, path length m) per method.
PAPER_TABLE_4 = {'APF (modified)': (3.429, 20.5), 'Fuzzy-APF': (2.5, 15.0)}
PAPER_TABLE_5 = {'Fuzzy-APF': (2.48, 15.0)}
COLOURS = {'apf': 'tab:orange', 'modified_apf': 'tab:purple', 'fuzzy_apf': 'tab:blue',
           'dwa': 'tab:green'}

EXPLANATIONS = """\
Why our numbers differ from the paper's:

- **Speed.** The paper's 20.5 m in 3.429 s and 15 m in 2.5 s are 6.0 m/s; our robot is
  limited to `max_speed` 1 m/s (12 V motors, architecture table) and slows near obstacles and the
  goal, so each of our times is at least the path length in seconds. The paper gives no robot
  speed, mass or motor model; the ratio between methods is the comparable quantity, not the time.
- **Path length below the straight line.** (0, 0) -> (6, 14) is 15.23 m in a straight line and
  (0, 0) -> (8, 14) is 16.12 m; the paper's 15 m for both is shorter than either (even less the
  0.3 m goal tolerance), so it cannot be a path length of these start and goal points as we
  measure it (the centre's travelled distance). The paper's figures are drawn on a grid of
  unknown scale; our worlds place obstacles after Fig. 10 and 11 by eye, not by coordinates.
- **Obstacles.** The paper does not give the obstacles' positions and sizes; ours are
  reconstructions (`docs/worlds.md`), so detours differ from the paper's.
- **Shortest path.** We compare each run with the shortest collision-free path of the robot's
  disc (grid A* plus string pulling, `additions/shortest_path.py`, on the static obstacles at t =
  0),
  minus the goal tolerance; the paper has no such reference.
- **APF in the dynamic world.** The paper says the traditional APF failed there and gives no
  numbers; our baselines' outcomes are shown as they come.
- **Sensing.** Our controllers know only three 60-degree range cones (3 m), the goal and their
  odometry, as the paper's fuzzy controller's inputs; the paper's APF seems to know the obstacles'
  positions (its figures show the field over the whole map).
"""


def _records(result, world):
    """Return ``{controller: record}`` of ``world`` in ``result``."""
    return {r['controller']: r for r in result['records'] if r['world'] == world}


def _number(value, digits=2):
    """Return ``value`` formatted, '-' for None."""
    return '-' if value is None else f'{value:.{digits}f}'


def paper_table(result, world, paper):
    """Return the Markdown table of ``world``: the paper's columns, then each of our runs."""
    runs = _records(result, world)
    ours = [c for c in COMPARED if c in runs]
    header = ['', *[f'paper: {name}' for name in paper], *[f'ours: {c}' for c in ours]]
    outcome = ['outcome', *['reached'] * len(paper), *[runs[c]['outcome'] for c in ours]]
    times = ['time to goal (s)', *[_number(t, 3) for t, _ in paper.values()],
             *[_number(runs[c]['time_to_goal_s']) for c in ours]]
    paths = ['path length (m)', *[_number(p, 1) for _, p in paper.values()],
             *[_number(runs[c]['path_length_m']) for c in ours]]
    speed = ['mean speed (m/s)', *[_number(p / t) for t, p in paper.values()],
             *[_number(runs[c]['path_length_m'] / runs[c]['time_to_goal_s'])
               if runs[c]['time_to_goal_s'] else '-' for c in ours]]
    ratio = ['path / shortest', *['-'] * len(paper),
             *[_number(runs[c]['path_ratio'], 3) for c in ours]]
    clearance = ['min clearance (m)', *['-'] * len(paper),
                 *[_number(runs[c]['min_clearance_m']) for c in ours]]
    return markdown([header, outcome, times, paths, speed, ratio, clearance])


def markdown(rows):
    """Return rows of cells (header first) as a Markdown table."""
    lines = ['| ' + ' | '.join(rows[0]) + ' |', '|' + '---|' * len(rows[0])]
    lines += ['| ' + ' | '.join(row) + ' |' for row in rows[1:]]
    return '\n'.join(lines)


def _trace(result, world, controller):
    """Return the kept trajectory ``[[t, x, y], ...]`` of a run, or an empty list."""
    return result.get('traces', {}).get(f'{world}/{controller}', [])


def plot_paths(result, world_obj, path, title, t=0.0, only=None, until=None, ax=None):
    """Draw every controller's path over ``world_obj`` (at time ``t``) and the shortest path.

    ``only`` limits the controllers; ``until`` cuts each path at that time. Saves to ``path``
    unless an ``ax`` is given (then draws on it).
    """
    from fuzzy_apf_nav.reporting.plots import draw_world, pyplot
    plt = pyplot()
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(6, 7))
    draw_world(ax, world_obj, t)
    shortest = result.get('shortest_paths', {}).get(world_obj.name)
    if shortest and not until:
        xs, ys = zip(*shortest)
        ax.plot(xs, ys, '--', color='0.3', linewidth=1, label='shortest path')
    for controller in only or COMPARED:
        trace = _trace(result, world_obj.name, controller)
        if until is not None:
            trace = [p for p in trace if p[0] is None or p[0] <= until]
        if trace:
            ax.plot([p[1] for p in trace], [p[2] for p in trace], '-', linewidth=1.5,
                    color=COLOURS.get(controller), label=controller)
    ax.set_aspect('equal')
    ax.set_title(title, fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(loc='best', fontsize=7)
    ax.autoscale_view()
    if own:
        fig.tight_layout()
        fig.savefig(path, dpi=100)
        plt.close(fig)


def plot_snapshots(result, world_obj, path, controller='fuzzy_apf', frames=3):
    """Save Fig. 11-like frames: the moving obstacles and ``controller``'s path at times."""
    from fuzzy_apf_nav.reporting.plots import pyplot
    plt = pyplot()
    trace = _trace(result, world_obj.name, controller)
    end = trace[-1][0] if trace and trace[-1][0] is not None else 0.0
    fig, axes = plt.subplots(1, frames, figsize=(4 * frames, 5.5))
    for k, ax in enumerate(axes):
        t = end * (k + 1) / frames
        plot_paths(result, world_obj, None, f'{controller} at t = {t:.1f} s', t=t,
                   only=[controller], until=t, ax=ax)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def plot_traps(result, worlds, path):
    """Save one panel per trap world with every controller's path."""
    from fuzzy_apf_nav.reporting.plots import pyplot
    plt = pyplot()
    fig, axes = plt.subplots(1, len(worlds), figsize=(5 * len(worlds), 5))
    for ax, world_obj in zip(axes if len(worlds) > 1 else [axes], worlds):
        plot_paths(result, world_obj, None, world_obj.name, ax=ax)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def targets(result):
    """Return the issue's fuzzy_apf targets as Markdown bullets with met / not met.

    The paper robot's runs only (a record's ``robot``, ``paper`` when it has none).
    """
    groups = {(a['controller'], a['family']): a for a in result['aggregates']
              if robot_of(a) == DEFAULT_PROFILE}
    checks = []
    for family in ('paper', 'traps'):
        a = groups.get(('fuzzy_apf', family))
        if a:
            checks.append((f'{family}: 100% success', a['success_rate'] >= 1.0,
                           f"{100 * a['success_rate']:.0f}%"))
    for family in ('clutter', 'dynamic'):
        a = groups.get(('fuzzy_apf', family))
        if a:
            checks.append((f'{family}: >= 95% success', a['success_rate'] >= 0.95,
                           f"{100 * a['success_rate']:.0f}%"))
            checks.append((f'{family}: zero collisions', a['collision_rate'] == 0.0,
                           f"{100 * a['collision_rate']:.0f}% of runs collided"))
    a = groups.get(('fuzzy_apf', 'clutter'))
    if a and a['mean_path_ratio'] is not None:
        checks.append(('clutter: path ratio < 1.15', a['mean_path_ratio'] < 1.15,
                       f"{a['mean_path_ratio']:.3f}"))
    return '\n'.join(f"- {name}: **{'met' if ok else 'not met'}** ({got})"
                     for name, ok, got in checks)


#: Issue 28's targets per robot profile (fuzzy_apf, in-process), per generated family:
#: (least success, most collided runs or None, highest mean path ratio of the reached runs).
#: The paper robot's are the benchmark before issue 28 (docs/benchmarks.md of 2026-12-17);
#: both robots with a 360 degree scan (turtlebot3, paper_lidar) have the issue's 360 row.
PROFILE_TARGETS = {
    'paper': {'clutter': (0.84, None, 1.463), 'discs': (0.64, None, 1.314),
              'dynamic': (0.78, 0.16, 1.494)},
    'turtlebot3': {'clutter': (0.98, 0.0, 1.15), 'discs': (0.95, None, 1.15),
                   'dynamic': (0.95, 0.01, 1.15)},
    'paper_lidar': {'clutter': (0.98, 0.0, 1.15), 'discs': (0.95, None, 1.15),
                    'dynamic': (0.95, 0.01, 1.15)},
    'jackal': {'clutter': (0.97, 0.0, 1.20), 'discs': (0.90, None, 1.20),
               'dynamic': (0.90, 0.02, 1.20)},
}


def profile_target_rows(aggregates, robot):
    """Return the Markdown rows of ``robot``'s targets, met or not.

    One row per family and seed set: its tuning seeds and its validation seeds
    (``suites.VALIDATION``), measured against the family's target.
    """
    groups = {a['family']: a for a in aggregates
              if robot_of(a) == robot and a['controller'] == 'fuzzy_apf'}
    rows = [['family', 'seeds', 'success', 'collided', 'path ratio', 'target', 'met']]
    for family, (success, collided, ratio) in PROFILE_TARGETS.get(robot, {}).items():
        for seeds, name in (('tuning', family), ('validation', f'{family}_val')):
            a = groups.get(name)
            if a is None:
                continue
            met = (a['success_rate'] >= success
                   and (collided is None or a['collision_rate'] <= collided)
                   and (a['mean_path_ratio'] or math.inf) <= ratio)
            wanted = f'>= {100 * success:.0f}%' + (
                '' if collided is None else ', none collided' if collided == 0.0
                else f', <= {100 * collided:.0f}% collided') + f', ratio <= {ratio:.4g}'
            rows.append([family, seeds, f"{100 * a['success_rate']:.0f}%",
                         f"{100 * a['collision_rate']:.0f}%", _number(a['mean_path_ratio'], 3),
                         wanted, 'met' if met else '**not met**'])
    return rows


def plot_profiles(aggregates, robots, path):
    """Save bars of fuzzy_apf's success and collisions per robot and family (tuning, validation).

    One panel per generated family; per robot two bars (tuning seeds, validation seeds): the
    reached share, the collided share stacked on it in red, the rest (timeouts) left empty.
    """
    from fuzzy_apf_nav.reporting.plots import pyplot
    plt = pyplot()
    groups = {(robot_of(a), a['family']): a for a in aggregates
              if a['controller'] == 'fuzzy_apf'}
    families = [f for f in suites.GENERATED if any((r, f) in groups for r in robots)]
    fig, axes = plt.subplots(1, len(families), figsize=(4.5 * len(families), 3.6), squeeze=False)
    for ax, family in zip(axes[0], families):
        for k, robot in enumerate(robots):
            for offset, name, shade in ((-0.2, family, 'tab:blue'),
                                        (0.2, f'{family}_val', 'tab:cyan')):
                a = groups.get((robot, name))
                if a is None:
                    continue
                ax.bar(k + offset, 100 * a['success_rate'], 0.38, color=shade,
                       label='reached' + (' (validation)' if offset > 0 else ''))
                ax.bar(k + offset, 100 * a['collision_rate'], 0.38, color='tab:red',
                       bottom=100 * a['success_rate'], label='collided')
        ax.set_xticks(range(len(robots)), robots, rotation=20)
        ax.set_ylim(0, 100)
        ax.set_title(family)
        ax.set_ylabel('% of runs')
        ax.grid(axis='y', alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    unique = dict(zip(labels, handles))
    fig.legend(unique.values(), unique.keys(), loc='lower center', ncol=3, frameon=False)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    fig.savefig(path, dpi=90)
    plt.close(fig)


def profile_sections(result, figures=None):
    """Return the page's section per robot profile: its aggregates and its targets.

    None when the runs are the paper robot's alone; the targets are issue 28's, on the
    tuning and the validation seeds.
    """
    robots = list(dict.fromkeys(robot_of(a) for a in result['aggregates']))
    if robots == [DEFAULT_PROFILE]:
        return []
    parts = []
    if figures is not None:
        plot_profiles(result['aggregates'], robots, figures / 'bench_profiles.png')
        parts += ['## Robot profiles', '', 'fuzzy_apf per robot profile (docs/robots.md) and '
                  'family, on the tuning seeds and on the validation seeds (`--suite '
                  'validation`, never tuned on); red, stacked on the reached runs: the runs that '
                  'collided; the rest up to 100 % timed out.', '',
                  '![success and collisions per robot profile](figures/bench_profiles.png)',
                  '']
    for robot in robots:
        own = [a for a in result['aggregates'] if robot_of(a) == robot]
        parts += [f'## Robot profile `{robot}`', '',
                  f'`config/robots/{robot}.yaml` (docs/robots.md); worlds made for its disc '
                  'and its speed.', '', markdown(table_rows(own)), '']
        rows = profile_target_rows(result['aggregates'], robot)
        if len(rows) > 1:
            parts += [f'Targets of `{robot}` (issue 28, fuzzy_apf):', '', markdown(rows), '']
    return parts


def limits_text(time_limit):
    """Return the page's sentence on when a run ends: the suites' limits or ``--time-limit``."""
    if time_limit is not None:
        return (f'Every world ends in a timeout after {time_limit:g} s (`--time-limit`, in '
                'place of its own limit), with no stall rule.')
    return ('Generated worlds end in a timeout after '
            f'{suites.TIME_LIMIT_BASE:g} s + {suites.TIME_LIMIT_FACTOR:g} x their straight '
            f'start-goal distance at {suites.MAX_SPEED:g} m/s, or earlier, *stalled*, once the '
            f'robot has stayed within {DEFAULT_STALL_RADIUS:g} m of one point for '
            f'{suites.STALL_TIME:g} s (world key `stall_time`; the column "of it stalled").')


def page_header(result):
    """Return the page's opening lines: how it was made, the suites and the controllers."""
    parts = ['# Navigation benchmarks', '',
             'Generated by `fuzzy-apf-nav bench` '
             '(`fuzzy_apf_nav/evaluation/navigation_bench.py`, page by '
             '`fuzzy_apf_nav/evaluation/bench_report.py`); do not edit by hand. '
             'Regenerate with:', '',
             '```bash', *(f'.venv/bin/{command}' for command in result['command'].split('\n')),
             '```', '',
             f"- machine: {result['machine']}", f"- date: {result['date']}",
             f"- backend: {result['backend']}, {result['jobs']} jobs, "
             f"{len(result['records'])} runs in {result['wall_time_s']:.0f} s wall", '',
             'Suites (`fuzzy_apf_nav/evaluation/suites.py`): `paper` (paper_static, '
             'paper_dynamic), `traps` '
             '(trap_collinear, trap_gnron, trap_u), `clutter` (100 generated worlds, seeds '
             '0-99, 6 x 6 m, density 0.15, obstacle radius 0.15-0.4 m), `dynamic` (50 '
             'generated worlds, seeds 1000-1049, density 0.08, plus 3 discs crossing the '
             f'start-goal line at 0.2-0.5 m/s). {limits_text(result.get("time_limit"))} '
             'Controllers: `apf` '
             '(eq. 4-5), `modified_apf` (eq. 9-12), `fuzzy_apf` (the paper\'s method), `dwa` '
             '(a dynamic-window reference baseline on the same three cones, `pipeline/dwa.py`).']
    if any(r['family'] == 'discs' for r in result['records']):
        first, count = suites.GENERATED['discs']
        options = suites.DISCS_OPTIONS
        parts += ['', f'Also `discs` (not part of `all`): {count} generated fields of posts, '
                  f'seeds {first}-{first + count - 1}, {options["area"][0]:g} x '
                  f'{options["area"][1]:g} m, discs of radius {options["size_range"][0]:g}-'
                  f'{options["size_range"][1]:g} m at density {options["density"]:g}: narrow '
                  'fields of small round obstacles, many gaps narrower than the robot.']
    if any(r['family'] in suites.VALIDATION for r in result['records']):
        seeds = ', '.join(f'`{family}` (seeds {first}-{first + count - 1})'
                          for family, (_, first, count) in suites.VALIDATION.items())
        parts += ['', f'And `validation` (not part of `all`): {seeds}, fresh seeds of the '
                  'generated families that nothing was tuned on.']
    return parts + ['']


def world_sections(result, worlds, figures):
    """Return the page's lines of the paper's tables and the traps, drawing their figures."""
    parts = []
    if 'paper_static' in worlds:
        static = load_world('paper_static')
        plot_paths(result, static, figures / 'bench_fig10_static.png',
                   'paper_static (Fig. 10): paths of each controller')
        parts += ['## Table 4: static environment (paper_static)', '',
                  paper_table(result, 'paper_static', PAPER_TABLE_4), '',
                  '![paths in the static world](figures/bench_fig10_static.png)', '']
    if 'paper_dynamic' in worlds:
        dynamic = load_world('paper_dynamic')
        plot_paths(result, dynamic, figures / 'bench_fig11_dynamic.png',
                   'paper_dynamic (Fig. 11): paths of each controller, obstacles at t = 0')
        plot_snapshots(result, dynamic, figures / 'bench_fig11_frames.png')
        parts += ['## Table 5: dynamic environment (paper_dynamic)', '',
                  paper_table(result, 'paper_dynamic', PAPER_TABLE_5), '',
                  '![paths in the dynamic world](figures/bench_fig11_dynamic.png)', '',
                  '![fuzzy_apf in the dynamic world over time](figures/bench_fig11_frames.png)',
                  '']
    if {'paper_static', 'paper_dynamic'} & worlds:
        parts += [EXPLANATIONS, '']
    traps = [load_world(w) for w in suites.TRAP_WORLDS if w in worlds]
    if traps:
        plot_traps(result, traps, figures / 'bench_traps.png')
        parts += ['## Local-minimum traps', '', '![paths in the trap worlds]'
                  '(figures/bench_traps.png)', '']
    return parts


def write_docs(result, path):
    """Write the benchmark page ``path`` and its figures (``figures/`` beside it)."""
    path = Path(path)
    figures = path.parent / 'figures'
    figures.mkdir(parents=True, exist_ok=True)
    worlds = {r['world'] for r in result['records']}
    parts = page_header(result) + world_sections(result, worlds, figures)
    parts += profile_sections(result, figures)
    parts += ['## Aggregates per controller and world family', '',
              'Rates over all runs of the group; time, path and ratio over its reached runs; '
              'ratio = path length / (shortest collision-free path - goal tolerance); min clr = '
              'the smallest minimum clearance of its runs (negative: contact).', '',
              markdown(table_rows(result['aggregates'])), '',
              '## Targets (issue 7, fuzzy_apf)', '', targets(result) or '- (no fuzzy_apf runs)',
              '']
    path.write_text('\n'.join(parts))
    return path


def merged(results):
    """Return one bench document of several: their records, traces and paths together.

    The aggregates are computed again over all the records; the commands are listed one per
    line (the page shows each), the wall time is the sum, the machine and date the last one's.
    A record of the same (robot, world, controller) in a later document replaces the earlier.
    """
    if len(results) == 1:
        return results[0]
    records, document = {}, dict(results[-1])
    for result in results:
        for record in result['records']:
            records[(robot_of(record), record['world'],
                     record['controller'])] = record
    document['records'] = list(records.values())
    document['aggregates'] = aggregate(document['records'])
    document['command'] = '\n'.join(r['command'] for r in results)
    document['wall_time_s'] = sum(r['wall_time_s'] for r in results)
    for key in ('traces', 'shortest_paths'):
        document[key] = {k: v for r in results for k, v in r.get(key, {}).items()}
    return document


def main(argv=None):
    """Redraw the benchmark page from saved ``--json`` documents (several: merged)."""
    import json
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('json', nargs='+', help='documents of fuzzy-apf-nav bench --json')
    parser.add_argument('docs', help='the Markdown page to write (figures/ beside it)')
    args = parser.parse_args(argv)
    results = [json.loads(Path(path).read_text()) for path in args.json]
    write_docs(merged(results), args.docs)
    return 0


if __name__ == '__main__':
    sys.exit(main())
