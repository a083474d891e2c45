"""The umbrella command ``fuzzy-apf-nav``: ``run`` a world through the ROS graph."""

import argparse
import sys


def main(argv=None):
    """Dispatch a verb."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(prog='fuzzy-apf-nav', description=__doc__)
    parser.add_argument('verb', choices=['run'], help='run: one world through the ROS graph')
    if not argv or argv[0] in ('-h', '--help'):
        parser.print_help()
        return 0 if argv else 2
    verb, rest = argv[0], argv[1:]
    if verb == 'run':
        from fuzzy_apf_nav.launcher import main as run_main
        return run_main(rest)
    parser.parse_args([verb])
    return 2


if __name__ == '__main__':
    raise SystemExit(main())
