"""
The studies' one command line: ``python -m masl_ros.studies <study> [arguments...]``.

ROS users run the same as ``ros2 run masl_ros study <study> [arguments...]``. Each study's
own arguments follow its name (``<study> --help`` lists them); a study's module is imported
only when it is run, so the pure studies never load ROS.
"""

import argparse
import importlib
import os
import sys

# Each study: its module and one line on what it does.
STUDIES = {
    'answers': ('masl_ros.studies.answers',
                'the answer a run delivers, held out, per arm; budgets and optimizers '
                'compared'),
    'assist': ('masl_ros.studies.assist',
               'unassisted vs model-ranked vs quality-gated GA, over ROS'),
    'direct': ('masl_ros.studies.direct',
               'one unassisted study parameter file run on the core, no ROS'),
    'pairs': ('masl_ros.studies.pairs',
              'the valve body pairs: networks, quality and GA runs (paper Fig. 13-14, Table IV)'),
    'validate': ('masl_ros.studies.validate',
                 'stored GA runs on held-out start offsets, grandparent vs clan parents'),
}


def _prog(argv0: str) -> str:
    """Name the command as it was started: the console script, or ``python -m``."""
    name = os.path.basename(argv0)
    return 'python -m masl_ros.studies' if name == '__main__.py' else name


def main(argv=None) -> int:
    """Run the study named first with the arguments after it; return its exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    prog = _prog(sys.argv[0])
    listing = '\n'.join(f'  {name:<10}{line}' for name, (_, line) in STUDIES.items())
    parser = argparse.ArgumentParser(
        prog=prog, description='Run one study of masl_ros: <study> [arguments...].',
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=f'studies:\n{listing}\n\n{prog} <study> --help lists the arguments of a study.')
    parser.add_argument('study', choices=STUDIES, metavar='study',
                        help=f'one of: {", ".join(STUDIES)}')
    if argv and not argv[0].startswith('-') and argv[0] not in STUDIES:
        parser.error(f'unknown study {argv[0]!r}; allowed: {", ".join(STUDIES)}')
    if argv and argv[0].startswith('-') and argv[0] not in ('-h', '--help'):
        parser.error(f'{argv[0]} comes before the study: name the study first, then its '
                     f'options ({prog} <study> --help lists them)')
    study = parser.parse_args(argv[:1]).study
    module = importlib.import_module(STUDIES[study][0])
    return module.main(argv[1:], prog=f'{prog} {study}')


if __name__ == '__main__':
    sys.exit(main())
