"""Figures of a run: the trajectory over the world."""

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle as CirclePatch, Polygon as PolygonPatch  # noqa: E402

from sim_world.world import Circle, obstacle_at  # noqa: E402


def draw_world(ax, world, t=0.0):
    """Obstacles (at time ``t``), start and goal of ``world`` on ``ax``."""
    for obstacle in world.obstacles:
        shape = obstacle_at(obstacle, t)
        style = dict(facecolor='0.6', edgecolor='0.2',
                     alpha=0.5 if obstacle.motion is not None else 0.9)
        if isinstance(shape, Circle):
            ax.add_patch(CirclePatch(tuple(shape.center), shape.radius, **style))
        else:
            ax.add_patch(PolygonPatch(list(map(tuple, shape.points)), closed=True, **style))
    ax.plot(world.start.x, world.start.y, 'o', color='tab:green', label='start')
    ax.add_patch(CirclePatch((world.goal.x, world.goal.y), world.goal.tolerance,
                             facecolor='none', edgecolor='tab:red'))
    ax.plot(world.goal.x, world.goal.y, '*', color='tab:red', markersize=12, label='goal')


def plot_trajectory(world, xs, ys, path, title=None):
    """Save the robot's path ``xs``, ``ys`` over ``world`` to ``path`` (PNG)."""
    fig, ax = plt.subplots(figsize=(6, 7))
    draw_world(ax, world)
    ax.plot(xs, ys, '-', color='tab:blue', linewidth=1.5, label='path')
    ax.set_aspect('equal')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.set_title(title or world.name)
    ax.grid(True, alpha=0.3)
    ax.legend(loc='best', fontsize=8)
    ax.autoscale_view()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
