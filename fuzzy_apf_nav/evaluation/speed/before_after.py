"""The last table of ``make bench``: issue 29's speed figures before it, now, and the targets.

"Before" is what the same benchmarks measured on the code the issue started from (commit
4a95769, 2026-12-21 20:45-20:53 UTC, this project's 2-core machine at load 1.4-3, the quietest
figures of that hour; the node memory is the issue's own ``make soak`` figure). "Now" is read from
the figures of the current ``make bench`` run (``all_figures.main`` passes them), so one run
prints both. A target holds on a quiet 2-core machine; on a loaded one the wall-clock rows read
low, which the load printed beside the in-process figures tells.

Contract: :func:`rows` returns ``[(label, before, now, target, met)]`` for the figures present
(``now`` None and ``met`` None when that benchmark did not run); :func:`report` prints them.
"""

import math

SIMULATOR = 'simulator: bare physics and the full graph in lockstep'
LOOP = 'in-process closed loop'
CALLBACKS = 'node callbacks: control-step cost'

#: label -> (before, path of the figure in make bench's results, target, 'max' or 'min')
FIGURES = {
    'graph start-up, paper_static (s)': (
        8.5, (SIMULATOR, 'graph paper_static', 'graph_startup_s'), 2.0, 'max'),
    'graph exit after the outcome, paper_static (s)': (
        2.7, (SIMULATOR, 'graph paper_static', 'graph_exit_s'), 2.0, 'max'),
    'graph lockstep RTF, paper_static (x)': (
        6.94, (SIMULATOR, 'graph paper_static', 'graph_rtf'), 10.0, 'min'),
    'graph lockstep RTF, posts_250 (x)': (
        2.97, (SIMULATOR, 'graph posts_250', 'graph_rtf'), 5.0, 'min'),
    'graph exit after the outcome, posts_250 (s)': (
        11.2, (SIMULATOR, 'graph posts_250', 'graph_exit_s'), 2.0, 'max'),
    'five nodes, peak summed RSS (MB)': (
        680.0, (SIMULATOR, 'graph paper_static', 'graph_nodes_peak_rss_mb'), 400.0, 'max'),
    'in-process RTF, paper_static (x)': (
        44.0, (LOOP, 'paper_static', 'sim_seconds_per_wall_second'), 100.0, 'min'),
    'in-process RTF, posts_250 (x)': (
        29.0, (LOOP, 'posts_250', 'sim_seconds_per_wall_second'), 30.0, 'min'),
    'planner step median, paper_static (us)': (
        608.0, (CALLBACKS, 'paper_static', 'planner', 'median_us'), 300.0, 'max'),
    'planner step p99, paper_static (us)': (
        10074.0, (CALLBACKS, 'paper_static', 'planner', 'p99_us'), 1000.0, 'max'),
}


def _lookup(figures, path):
    """Return the value at ``path`` in the nested ``figures``, or None when it is missing."""
    value = figures
    for key in path:
        if not isinstance(value, dict) or key not in value:
            return None
        value = value[key]
    return value if isinstance(value, (int, float)) and math.isfinite(value) else None


def rows(figures):
    """Return ``[(label, before, now, target, met)]`` for ``figures`` (``make bench``'s)."""
    table = []
    for label, (before, path, target, sense) in FIGURES.items():
        now = _lookup(figures, path)
        met = None if now is None else (now <= target if sense == 'max' else now >= target)
        table.append((label, before, now, target, met))
    return table


def report(figures):
    """Print the before / now / target table of ``figures``; return its rows."""
    table = rows(figures)
    print(f"  {'figure':<48} {'before':>9} {'now':>9} {'target':>9}  met")
    for label, before, now, target, met in table:
        shown = '-' if now is None else f'{now:9.2f}'
        verdict = {None: 'not run', True: 'yes', False: 'no'}[met]
        sense = '<=' if FIGURES[label][3] == 'max' else '>='
        print(f'  {label:<48} {before:9.2f} {shown:>9} {sense}{target:7.1f}  {verdict}')
    return table
