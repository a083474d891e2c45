"""``fuzzy-apf-nav report``: a run's summary and figures rebuilt from its bag alone.

One live run of paper_static (the launcher, every node its own process) is made once for the
module; the report is then made from the bag and compared with the run's own summary.json. The
simulator measures path and clearance at every physics step and the bag holds one pose per
control tick, so those two agree to the sampling (tolerances below); outcome, collisions and
times agree exactly.
"""

import json
import math
import shutil

import pytest

from fuzzy_apf_nav.ros.bag import message_counts, read_bag_mcap, read_bag_rosbags
from fuzzy_apf_nav.reporting.run_report import (locate_bag, main, make_report, obstacle_points,
                                                ReportError)
from sim_world.run_metrics import min_clearance, path_length, time_to_goal
from sim_world.world import Circle, load_world, Polygon

FIGURES = ('trajectory.png', 'speeds.png', 'ranges.png', 'potential_field.png')


@pytest.fixture(scope='module')
def live_run(paper_static_run):
    """The paper_static run through the graph (conftest); return (run folder, its summary)."""
    result, run_dir = paper_static_run
    assert result.returncode == 0, result.stdout + result.stderr
    return run_dir, json.loads((run_dir / 'summary.json').read_text())


@pytest.fixture(scope='module')
def report(live_run):
    """Make the report of the live run into its default folder; return it and the folder."""
    run_dir, _ = live_run
    assert main([str(run_dir)]) == 0
    out = run_dir / 'report'
    return json.loads((out / 'summary.json').read_text()), out


@pytest.mark.ros
def test_report_metrics_equal_the_live_summary(live_run, report):
    """Outcome, collisions, times exact; path and clearance to the tick sampling."""
    _, live = live_run
    summary, _ = report
    assert summary['outcome'] == live['outcome'] == 'reached'
    assert summary['stalled'] is live['stalled'] is False
    assert summary['world'] == live['world'] and summary['controller'] == live['controller']
    assert summary['collisions'] == live['collisions'] == 0
    assert summary['time_to_goal_s'] == pytest.approx(live['time_to_goal_s'], abs=1e-6)
    assert summary['sim_time_s'] == pytest.approx(live['sim_time_s'], abs=1e-6)
    assert summary['path_length_m'] == pytest.approx(live['path_length_m'], rel=1e-3)
    assert summary['path_length_m'] <= live['path_length_m']  # a chord never exceeds its arc
    assert summary['min_clearance_m'] == pytest.approx(live['min_clearance_m'], abs=0.01)
    assert summary['min_clearance_m'] >= live['min_clearance_m'] - 1e-9  # fewer samples
    for key in ('outcome', 'stalled', 'time_to_goal_s', 'path_length_m', 'min_clearance_m',
                'collisions', 'sim_time_s'):
        assert summary['status'][key] == live[key], key  # the last /sim/status, verbatim
    assert summary['message_counts'] == live['message_counts']


@pytest.mark.ros
def test_report_figures_and_the_same_trajectory(live_run, report):
    """Every figure is written; trajectory.png of the run and of the report are identical."""
    run_dir, _ = live_run
    summary, out = report
    assert summary['figures'] == list(FIGURES)
    for name in FIGURES:
        assert (out / name).stat().st_size > 10_000, name
    assert (out / 'trajectory.png').read_bytes() == (run_dir / 'trajectory.png').read_bytes()


@pytest.mark.ros
def test_the_run_bag_reads_the_same_with_both_readers(live_run):
    """rosbags and mcap decode the same number of messages per topic as metadata.yaml says."""
    run_dir, live = live_run
    counts = message_counts(run_dir / 'bag')
    for reader in (read_bag_rosbags, read_bag_mcap):
        decoded = reader(run_dir / 'bag')
        assert {topic: len(entries) for topic, entries in decoded.items()} == counts
    assert counts['/odom'] == live['ticks']


@pytest.mark.ros
def test_a_bare_bag_names_its_world_and_bad_worlds_are_refused(live_run, tmp_path, capsys):
    """Without summary.json the world comes from /sim/status; a wrong --world exits 2."""
    run_dir, live = live_run
    bag = tmp_path / 'copied_bag'
    shutil.copytree(run_dir / 'bag', bag)
    summary = make_report(bag, tmp_path / 'out')
    assert summary['world'] == 'paper_static' and summary['controller'] is None
    assert summary['path_length_m'] == pytest.approx(live['path_length_m'], rel=1e-3)
    assert main([str(bag), '--out', str(tmp_path / 'x'), '--world', 'no_such_world']) == 2
    assert 'no_such_world' in capsys.readouterr().err
    assert main([str(tmp_path)]) == 2


def test_metric_helpers_on_known_geometry():
    """Path length, clearance and time to goal on hand-checked numbers."""
    world = load_world('paper_static')
    assert path_length([0, 3, 3], [0, 4, 0]) == pytest.approx(9.0)
    assert path_length([1.0], [1.0]) == 0.0
    first = world.obstacles[0]  # disc at (2, 5), radius 0.8
    x = first.center[0] - first.radius - 0.2 - 0.5  # robot rim 0.5 m left of the disc
    assert min_clearance(world, [0.0], [x], [first.center[1]], 0.2) == pytest.approx(0.5)
    goal = world.goal
    times = [1.0, 2.0, 3.0]
    assert time_to_goal(world, times, [0.0, goal.x + 0.25, goal.x],
                        [0.0, goal.y, goal.y]) == 2.0
    assert time_to_goal(world, times, [0.0] * 3, [0.0] * 3) is None


def test_obstacle_points_lie_on_the_boundaries():
    """Sampled points are on the circle or the polygon's edges, about 0.1 m apart."""
    circle = Circle(center=(1.0, 2.0), radius=0.5)
    square = Polygon(points=((0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)))
    ring = obstacle_points([circle])
    assert len(ring) == math.ceil(2 * math.pi * 0.5 / 0.1)
    assert all(math.hypot(x - 1.0, y - 2.0) == pytest.approx(0.5) for x, y in ring)
    edge = obstacle_points([square])
    assert len(edge) == 40
    assert all(min(x, y, 1 - x, 1 - y) == pytest.approx(0.0, abs=1e-12) for x, y in edge)


def test_locate_bag_refuses_other_folders(tmp_path):
    """A folder without a bag is refused with the reason."""
    with pytest.raises(ReportError, match='neither a rosbag2 folder'):
        locate_bag(tmp_path)


def test_obstacle_points_of_walls():
    """A thick wall is sampled on its capsule outline, a thin one along its centre line."""
    from sim_world.world import Segment

    thin = obstacle_points([Segment(start=(0.0, 0.0), end=(1.0, 0.0))])
    assert len(thin) == 11 and all(y == 0.0 for _, y in thin)
    thick = obstacle_points([Segment(start=(0.0, 0.0), end=(1.0, 0.0), thickness=0.4)])
    assert all(-0.2 - 1e-9 <= y <= 0.2 + 1e-9 for _, y in thick)
    assert max(y for _, y in thick) == pytest.approx(0.2)


@pytest.mark.parametrize('world_name, static, moving',
                         [('posts_250', 250, 0), ('paper_dynamic', None, None)])
def test_the_world_is_drawn_as_one_collection_per_kind(world_name, static, moving):
    """Static obstacles in one opaque collection, moving ones in one translucent: every
    obstacle once, and the axes' limits cover them."""
    from matplotlib.figure import Figure
    from fuzzy_apf_nav.reporting.plots import draw_world

    world = load_world(world_name)
    if static is None:
        moving = sum(obstacle.motion is not None for obstacle in world.obstacles)
        static = len(world.obstacles) - moving
    ax = Figure().subplots()
    draw_world(ax, world)
    drawn = {collection.get_alpha(): len(collection.get_paths())
             for collection in ax.collections}
    assert drawn == {alpha: count for alpha, count in ((0.9, static), (0.5, moving)) if count}
    ax.autoscale_view()
    x0, x1 = ax.get_xlim()
    assert x0 <= min(o.x for o in [world.start, world.goal]) and x1 >= world.goal.x


def test_the_run_figures_are_drawn_without_pyplot(tmp_path):
    """The launcher's plot imports no pyplot (its import is the slow part of the exit) and
    writes the trajectory PNG with the Agg backend."""
    import subprocess
    import sys
    code = ("import sys; from sim_world.world import load_world; "
            "from fuzzy_apf_nav.reporting.run_summary import write_trajectory; "
            "w = load_world('paper_static'); "
            f"write_trajectory(w, [0.0, 1.0], [0.0, 2.0], 'reached', {str(tmp_path / 't.png')!r});"
            " "
            "print('matplotlib.pyplot' in sys.modules)")
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == 'False'
    assert (tmp_path / 't.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
