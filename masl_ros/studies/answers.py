"""
The answers study: the answer a run delivers, measured on held-out offsets, per arm.

``run`` runs (or resumes) each study, arm and seed in process (``answers_runs``); ``report``
measures the answer at each verification point and the GA's own best on the held-out bank
(failure = t_max) with the paired difference to the grandparent (``answers_report``);
``compare`` tabulates every arm at every budget of a task; ``drift`` sets a
report beside an earlier one of the same runs (``--before``, e.g. another physics).

    .venv/bin/python -m masl_ros.studies answers run --study valve_body --arms paper robust \
        --seeds 1 2 3 4 5 --work /tmp/answers --jobs 2
    .venv/bin/python -m masl_ros.studies answers report --study valve_body --work /tmp/answers \
        --out docs/study_answers
"""

import argparse
import multiprocessing
import os

from masl_ros.studies.answers_report import (compare, COMPARE_ARMS, COMPARISONS, drift,
                                             generation_table, print_drift, report)
from masl_ros.studies.answers_runs import ARMS, run_one, STUDIES
from masl_ros.studies.files import load_json


def main(argv=None, prog=None) -> int:
    """Run or report the study."""
    parser = argparse.ArgumentParser(prog=prog, description=__doc__.split('\n\n')[0])
    parser.add_argument('command', choices=('run', 'report', 'compare', 'drift'))
    parser.add_argument('--study', nargs='+', choices=sorted(STUDIES),
                        help='run: one or more, their jobs queued in this order; report: one')
    parser.add_argument('--task', choices=sorted(COMPARISONS),
                        help="compare: the task whose budgets' studies are compared")
    parser.add_argument('--arms', nargs='+', choices=sorted(ARMS),
                        help='default: paper robust (compare: the six optimizer arms; drift: '
                        'every arm in both reports)')
    parser.add_argument('--seeds', nargs='+', type=int, default=[1, 2, 3, 4, 5])
    parser.add_argument('--work', help="folder of the runs' stores and JSON (not for drift)")
    parser.add_argument('--jobs', type=int, default=2)
    parser.add_argument('--held-out', type=int, default=100)
    parser.add_argument('--out', default='docs/study_answers')
    parser.add_argument('--before', help="drift: the earlier report's folder (--out: the later)")
    args = parser.parse_args(argv)
    if args.command != 'drift':
        if args.work is None:
            parser.error(f'{args.command} needs --work')
        os.makedirs(args.work, exist_ok=True)
    if args.arms is None and args.command != 'drift':   # drift: every arm in both reports
        args.arms = list(COMPARE_ARMS) if args.command == 'compare' else ['paper', 'robust']
    if args.command == 'compare':
        if args.task is None:
            parser.error('compare needs --task')
        os.makedirs(args.out, exist_ok=True)
        compare(args.work, args.task, args.out, args.held_out, args.arms, args.jobs)
        return 0
    if not args.study:
        parser.error(f'{args.command} needs --study')
    if args.command == 'drift':
        if len(args.study) != 1 or args.before is None:
            parser.error('drift takes one --study and --before')
        before, after = (load_json(os.path.join(folder, f'{args.study[0]}_summary.json'))
                         for folder in (args.before, args.out))
        try:
            print_drift(drift(before, after, args.arms), before, after)
        except ValueError as error:
            parser.error(str(error))
        return 0
    if args.command == 'run':
        jobs = [(study, arm, seed, args.work) for study in args.study
                for seed in args.seeds for arm in args.arms]
        with multiprocessing.get_context('spawn').Pool(args.jobs, maxtasksperchild=1) as pool:
            for path in pool.imap_unordered(run_one, jobs):
                print(f'done {path}', flush=True)
    else:
        if len(args.study) != 1:
            parser.error('report takes one --study')
        report(args.work, args.study[0], args.out, args.held_out, args.arms, args.jobs)
        if STUDIES[args.study[0]].get('quality_per_generation'):
            generation_table(args.work, args.study[0], args.out, args.arms)
    return 0
