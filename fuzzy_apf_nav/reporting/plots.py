"""Figures of a run: trajectory, speeds, ranges and the potential field (PNG, Agg backend).

Drawn on ``matplotlib.figure.Figure`` objects of their own, without ``pyplot``: no global
figure state to close, and the launcher's plot after each run does not wait for pyplot's
import (docs/experiments.md). ``matplotlib.use('Agg')`` is still set here, for modules that
draw with ``pyplot`` after importing this one.
"""

import math

import matplotlib

matplotlib.use('Agg')
import numpy as np  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Circle as CirclePatch, Polygon as PolygonPatch  # noqa: E402

from sim_world.world import Circle, obstacle_at, Segment, segment_outline  # noqa: E402


def pyplot():
    """Return ``matplotlib.pyplot`` on the Agg backend this module set, imported on this call.

    For the figures drawn with its state (the bench's and the tuning study's).
    """
    import matplotlib.pyplot as plt
    return plt


def obstacle_patch(shape):
    """Return the matplotlib patch of one obstacle ``shape`` (circle, segment or polygon)."""
    if isinstance(shape, Circle):
        return CirclePatch(tuple(shape.center), shape.radius)
    if isinstance(shape, Segment):
        return PolygonPatch(segment_outline(shape), closed=True)
    return PolygonPatch(list(map(tuple, shape.points)), closed=True)


def draw_world(ax, world, t=0.0):
    """Obstacles (at time ``t``), start and goal of ``world`` on ``ax``.

    The obstacles are two collections, static (opaque) and moving (translucent): one artist
    each, however many obstacles (a world of 250 posts drew in 0.8 s as single patches).
    """
    for moving, alpha in ((False, 0.9), (True, 0.5)):
        patches = [obstacle_patch(obstacle_at(obstacle, t)) for obstacle in world.obstacles
                   if (obstacle.motion is not None) == moving]
        if patches:
            ax.add_collection(PatchCollection(patches, facecolor='0.6', edgecolor='0.2',
                                              alpha=alpha), autolim=True)
    ax.plot(world.start.x, world.start.y, 'o', color='tab:green', label='start')
    ax.add_patch(CirclePatch((world.goal.x, world.goal.y), world.goal.tolerance,
                             facecolor='none', edgecolor='tab:red'))
    ax.plot(world.goal.x, world.goal.y, '*', color='tab:red', markersize=12, label='goal')


def plot_trajectory(world, xs, ys, path, title=None):
    """Save the robot's path ``xs``, ``ys`` over ``world`` to ``path`` (PNG)."""
    fig = Figure(figsize=(6, 7))
    ax = fig.subplots()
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


def _shade_spans(ax, times, active, label):
    """Shade on ``ax`` the time spans where ``active`` (parallel to ``times``) is true."""
    start = None
    labelled = False
    for index, (t, on) in enumerate(zip(times, active)):
        if on and start is None:
            start = t
        end_here = start is not None and (not on or index == len(times) - 1)
        if end_here:
            ax.axvspan(start, t, color='tab:red', alpha=0.15, linewidth=0,
                       label=None if labelled else label)
            labelled = True
            start = None


def plot_speeds(times, speeds, yaw_rates, path, commanded=None, title=None):
    """Save speed and yaw rate over time to ``path``; ``commanded`` = (times, v, omega)."""
    fig = Figure(figsize=(8, 5))
    ax_v, ax_w = fig.subplots(2, 1, sharex=True)
    ax_v.plot(times, speeds, color='tab:blue', label='measured (odom)')
    ax_w.plot(times, yaw_rates, color='tab:blue', label='measured (odom)')
    if commanded is not None and len(commanded[0]):
        ax_v.plot(commanded[0], commanded[1], color='tab:orange', linewidth=0.8,
                  label='commanded (cmd_vel)')
        ax_w.plot(commanded[0], commanded[2], color='tab:orange', linewidth=0.8,
                  label='commanded (cmd_vel)')
    ax_v.set_ylabel('speed [m/s]')
    ax_w.set_ylabel('yaw rate [rad/s]')
    ax_w.set_xlabel('simulated time [s]')
    for ax in (ax_v, ax_w):
        ax.grid(True, alpha=0.3)
        ax.legend(loc='best', fontsize=8)
    ax_v.set_title(title or 'speed and yaw rate')
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def plot_ranges(times, ranges, max_range, possible_distance, path, title=None):
    """Save the range readings over time to ``path``, override periods shaded.

    ``ranges`` maps a sensor name to its readings (REP 117; ``+inf`` is drawn at
    ``max_range``, NaN and ``-inf`` as gaps). A period is shaded where any reading is below
    ``possible_distance``: a collision is "possible" for the fuzzy controller, whose
    avoidance rules then override the APF heading.
    """
    fig = Figure(figsize=(8, 4))
    ax = fig.subplots()
    for name, values in ranges.items():
        shown = [max_range if v == math.inf else (math.nan if not math.isfinite(v) else v)
                 for v in values]
        ax.plot(times, shown, linewidth=1.0, label=name)
    # NaN compares false (no information); -inf (closer than min_range) counts as close
    active = [any(values[i] < possible_distance for values in ranges.values())
              for i in range(len(times))]
    _shade_spans(ax, times, active, f'collision possible (< {possible_distance:g} m)')
    ax.axhline(possible_distance, color='tab:red', linestyle='--', linewidth=0.8)
    ax.set_ylim(0.0, max_range * 1.05)
    ax.set_xlabel('simulated time [s]')
    ax.set_ylabel('range from the rim [m]')
    ax.set_title(title or 'range sensors')
    ax.grid(True, alpha=0.3)
    ax.legend(loc='best', fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def plot_potential_field(world, grid_x, grid_y, potential, force_x, force_y, path,
                         obstacle_points=None, trajectory=None, title=None):
    """Save equipotentials and force directions over ``world`` to ``path``.

    ``potential`` and ``force_x``/``force_y`` are arrays of shape ``(len(grid_y),
    len(grid_x))``. The potential is drawn as ``log10(1 + U)`` (it grows without bound at the
    obstacles); the arrows are the force's direction, all the same length.
    """
    potential = np.asarray(potential, dtype=float)
    shown = np.log10(1.0 + np.clip(potential, 0.0, 1e12))
    fig = Figure(figsize=(6, 7))
    ax = fig.subplots()
    levels = np.linspace(np.nanmin(shown), np.nanpercentile(shown, 98), 25)
    contour = ax.contour(grid_x, grid_y, shown, levels=levels, cmap='viridis',
                         linewidths=0.8)
    fig.colorbar(contour, ax=ax, label='log10(1 + U)')
    norm = np.hypot(force_x, force_y)
    with np.errstate(invalid='ignore', divide='ignore'):
        ux = np.where(norm > 0, force_x / norm, 0.0)
        uy = np.where(norm > 0, force_y / norm, 0.0)
    ax.quiver(grid_x, grid_y, ux, uy, angles='xy', color='0.3', width=0.003,
              scale=1.0 / (0.6 * (grid_x[1] - grid_x[0])), scale_units='xy')
    draw_world(ax, world)
    if obstacle_points is not None and len(obstacle_points):
        points = np.asarray(obstacle_points)
        ax.plot(points[:, 0], points[:, 1], '.', color='k', markersize=1.5,
                label='obstacle points')
    if trajectory is not None:
        ax.plot(trajectory[0], trajectory[1], '-', color='tab:blue', linewidth=1.2,
                label='path')
    ax.set_aspect('equal')
    ax.set_xlim(grid_x[0], grid_x[-1])
    ax.set_ylim(grid_y[0], grid_y[-1])
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.set_title(title or f'{world.name}: potential field')
    ax.legend(loc='upper left', fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
