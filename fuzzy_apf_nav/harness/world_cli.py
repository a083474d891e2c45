"""``fuzzy-apf-nav world``: check a world file or draw it.

    fuzzy-apf-nav world check FILE              print "ok" (exit 0) or the fault (exit 2)
    fuzzy-apf-nav world show FILE [--out PNG]   draw it (default FILE's name + .png here)
    fuzzy-apf-nav world generate SEED [--out YAML] [--density D]   write a random world

FILE is a YAML path or an installed world's name. A malformed file gives the loader's message
(file, key, expectation) on stderr and exit status 2, never a traceback.
"""

import argparse
from pathlib import Path
import sys

import yaml

from sim_world.generator import SHAPES
from sim_world.world import load_world, WorldError


def parse_args(argv):
    """Return the parsed command line of ``fuzzy-apf-nav world``."""
    parser = argparse.ArgumentParser(prog='fuzzy-apf-nav world',
                                     description='check, draw or generate a world file')
    verbs = parser.add_subparsers(dest='verb', required=True)
    check = verbs.add_parser('check', help='validate a world file')
    check.add_argument('file', help='a world YAML file or an installed world name')
    show = verbs.add_parser('show', help='draw a world file to a PNG')
    show.add_argument('file', help='a world YAML file or an installed world name')
    show.add_argument('--out', help='PNG to write (default <world name>.png)')
    show.add_argument('--time', type=float, default=0.0,
                      help='draw moving obstacles where they are at this time (s)')
    generate = verbs.add_parser('generate', help='write a seeded random cluttered world')
    generate.add_argument('seed', type=int)
    generate.add_argument('--density', type=float, default=0.15)
    generate.add_argument('--size', type=float, nargs=2, default=(0.2, 0.6),
                          metavar=('MIN', 'MAX'))
    generate.add_argument('--area', type=float, nargs=2, default=(10.0, 10.0),
                          metavar=('WIDTH', 'HEIGHT'))
    generate.add_argument('--shapes', choices=SHAPES, default='mixed',
                          help='circles and polygons (mixed) or discs only')
    generate.add_argument('--out', help='YAML to write (default generated_<seed>.yaml)')
    return parser.parse_args(argv)


def show(world, out, t=0.0):
    """Draw ``world`` (obstacles at time ``t``, start, goal, bounds) into the PNG ``out``."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    from fuzzy_apf_nav.reporting.plots import draw_world

    fig, ax = plt.subplots(figsize=(6, 6))
    draw_world(ax, world, t)
    if world.bounds:
        b = world.bounds
        ax.plot([b['x_min'], b['x_max'], b['x_max'], b['x_min'], b['x_min']],
                [b['y_min'], b['y_min'], b['y_max'], b['y_max'], b['y_min']],
                '-' if b.get('walls') else ':', color='0.3', linewidth=1.0)
    ax.set_aspect('equal')
    ax.autoscale_view()
    ax.set_title(f'{world.name} (t = {t:g} s)')
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(argv=None):
    """Run the verb; return the exit code (2 for a malformed world or bad arguments)."""
    try:
        args = parse_args(sys.argv[1:] if argv is None else argv)
    except SystemExit as stop:
        return stop.code
    if args.verb == 'generate':
        from sim_world.generator import generate_world, world_to_dict
        try:
            world = generate_world(args.seed, density=args.density, size_range=args.size,
                                   area=args.area, shapes=args.shapes)
        except ValueError as error:
            print(f'error: {error}', file=sys.stderr)
            return 2
        out = Path(args.out or f'{world.name}.yaml')
        out.write_text(yaml.safe_dump(world_to_dict(world), sort_keys=False))
        print(f'{out}: {len(world.obstacles)} obstacles')
        return 0
    try:
        world = load_world(args.file)
    except WorldError as error:
        print(f'error: {error}', file=sys.stderr)
        return 2
    if args.verb == 'check':
        print('ok')
        return 0
    out = Path(args.out or f'{world.name}.png')
    show(world, out, args.time)
    print(out)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
