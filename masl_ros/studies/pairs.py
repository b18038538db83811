"""
The pairs study (paper Fig. 13-14, Table IV) on the simulated valve body: pure core, no ROS.

One spiral stage at a fixed 5 N; for each pair of the spiral's speed, radius and turns (the
third locked at the grandparent's value): (a) uniform random samples over the pair's search
bounds, each run ``--repeats`` times on one in-process ``Cell``; (b) a network trained on
the per-sequence mean Eq. (3) score; (c) its quality F, H, Phi, Q (Eqs. 4-11), computed
before any GA run; (d) ``--runs`` unassisted GA runs with only the pair mutable, and the
best clan's expected time from the grandparent to the last generation. Finally the
grandparent and every run's winner are re-evaluated on common unseen start offsets.

Everything is written under ``--out`` (per-pair samples CSV, per-run GA JSON, summary.json,
table.csv) and the figure to ``--png``. Finished pieces found in ``--out`` are reused, so
an interrupted study resumes; ``--report`` only rebuilds the summary and the figure.
"""

import argparse
import json
import os
import time

import numpy as np

from masl_ros.sim.cell import Cell
from masl_ros.studies.files import dump_json, load_json
from masl_ros.studies.pairs_model import (evaluate_samples, expected_time_s, ga_config, PAIRS,
                                          run_ga, SAMPLE_COLUMNS, settings, spawned_seeds,
                                          write_csv)
from masl_ros.studies.pairs_report import report
from masl_ros.tasks.presets import valve_body_reference_genes


def _check_settings(out: str, current: dict) -> None:
    """Refuse to mix results of other settings into ``out``."""
    path = os.path.join(out, 'settings.json')
    if os.path.exists(path):
        stored = load_json(path)
        current = json.loads(json.dumps(current))   # as stored: tuples are lists
        if stored != current:
            changed = sorted(k for k in current if stored.get(k) != current[k])
            raise SystemExit(f'{out} holds results of other settings (differ in {changed}); '
                             f'use another --out or remove it')
    dump_json(path, current)


def _log(message: str, started: float) -> None:
    print(f'[{time.monotonic() - started:7.0f} s] {message}', flush=True)


def simulate(args) -> None:
    """Run every missing piece of the study, saving each as soon as it is done."""
    started = time.monotonic()
    cell = Cell('valve_body')
    run_seeds = [int(s) for s in spawned_seeds(args.seed, (2,), args.runs)]
    for pair in PAIRS:
        path = os.path.join(args.out, f'samples_{pair}.csv')
        if not os.path.exists(path):
            rows = evaluate_samples(cell, pair, args.samples, args.repeats, args.seed)
            write_csv(path, rows, SAMPLE_COLUMNS)
            _log(f'{pair}: {len(rows)} sample attempts', started)
    for pair in PAIRS:
        for k, run_seed in enumerate(run_seeds):
            path = os.path.join(args.out, f'ga_{pair}_run{k}.json')
            if os.path.exists(path):
                continue
            record = run_ga(cell, pair, ga_config(pair, args, run_seed))
            dump_json(path, record)
            _log(f'{pair} run {k}: grandparent {record["grandparent_time_s"]:.3f} s -> best '
                 f'clan {np.round(record["best_clan_time_s"], 3).tolist()}', started)
    path = os.path.join(args.out, 'check.json')
    if not os.path.exists(path):
        seeds = spawned_seeds(args.seed, (3,), args.check_seeds)
        check = {'seeds': [int(s) for s in seeds],
                 'grandparent': expected_time_s(cell, valve_body_reference_genes(), seeds),
                 'winners': {pair: [expected_time_s(cell, load_json(os.path.join(
                     args.out, f'ga_{pair}_run{k}.json'))['best_genes'], seeds)
                     for k in range(args.runs)] for pair in PAIRS}}
        dump_json(path, check)
        _log('re-evaluated the grandparent and the winners on common unseen seeds', started)
    cell.close()


def main(argv=None, prog=None) -> int:
    """Parse the arguments, run what is missing and print the headline numbers."""
    parser = argparse.ArgumentParser(prog=prog, description=__doc__.strip().splitlines()[0])
    parser.add_argument('--samples', type=int, default=200, help='random samples per pair')
    parser.add_argument('--repeats', type=int, default=3,
                        help='attempts per sample and per GA member (R)')
    parser.add_argument('--runs', type=int, default=5, help='GA runs per pair')
    parser.add_argument('--generations', type=int, default=8)
    parser.add_argument('--clans', type=int, default=4)
    parser.add_argument('--children', type=int, default=10)
    parser.add_argument('--seed', type=int, default=13, help='root of every seed')
    parser.add_argument('--check-seeds', type=int, default=30,
                        help='unseen start offsets to re-evaluate grandparent and winners on')
    parser.add_argument('--out', default='docs/study_pairs')
    parser.add_argument('--png', default='docs/study_pairs.png')
    parser.add_argument('--report', action='store_true', help='only summarise existing runs')
    args = parser.parse_args(argv)
    for name in ('samples', 'repeats', 'runs', 'generations', 'clans', 'children'):
        if getattr(args, name) < 1:
            parser.error(f'--{name} must be >= 1, got {getattr(args, name)}')
    if args.repeats < 2:
        parser.error('--repeats must be >= 2: the natural variance needs repeated attempts')
    os.makedirs(args.out, exist_ok=True)
    _check_settings(args.out, settings(args))
    if not args.report:
        simulate(args)
    summary = report(args)
    print(json.dumps({p: {'Q': s['quality_score_units']['quality'],
                          'before_s': s['grandparent_time_s']['mean'],
                          'after_s': s['final_best_clan_time_s']['mean'],
                          'check_winners_s': s['winners_check_time_s']['mean']}
                      for p, s in summary['pairs'].items()}, indent=1))
    return 0
