"""
The validate study: stored GA runs on held-out start offsets, grandparent vs each clan's parent.

Reads each run's config from the trial store, replays it (read only) to find each clan's
current parent, runs the grandparent and those parents on the same ``--seeds`` held-out
seeds (``masl_ros.studies.held_out.held_out_seeds``) on one in-process ``Cell``, and prints a
markdown table per run; for several runs also one row per run across them. ``--json``
also writes the numbers (per-seed times included).

    .venv/bin/python -m masl_ros.studies validate /tmp/study.db valve_body_reduced --seeds 40
"""

import argparse
import json

import numpy as np

from masl_ros.genes import LAYOUT, Primitive, STAGE_LENGTH
from masl_ros.sim.cell import Cell
from masl_ros.store import TrialStore
from masl_ros.studies.held_out import held_out_seeds, paired_difference, run_sequences, validate

HEADER = ('| genes | GA estimate (s) | held-out expected time (s) | minus grandparent (s) '
          '| success | outcomes | mean force (N) | mean score | evolved genes |\n'
          '|-------|---------------:|---------------------------:|----------------------:'
          '|--------:|:---------|---------------:|-----------:|:--------------|')


def gene_text(genes, mutable) -> str:
    """Return the mutable elements of ``genes`` as ``name value`` pairs."""
    parts = []
    for index in [i for i, m in enumerate(mutable) if m]:
        stage, element = divmod(index, STAGE_LENGTH)
        names = {e.index: e.name for e in LAYOUT[Primitive(int(genes[stage * STAGE_LENGTH]))]}
        prefix = f's{stage}.' if len(genes) > STAGE_LENGTH else ''
        parts.append(f'{prefix}{names.get(element, element)} {genes[index]:.4g}')
    return ', '.join(parts)


def table(sequences, validations) -> str:
    """
    Return the markdown table of a run's sequences and their validations.

    The GA's own best clan is marked; "minus grandparent" is the paired difference of
    held-out times (same seeds), +- its standard error.
    """
    rows = [HEADER]
    for index, (label, ga_time_s, v) in enumerate(zip(sequences.labels, sequences.ga_time_s,
                                                      validations)):
        outcomes = ', '.join(f'{name} {n}' for name, n in v.outcome_counts.items())
        if index == 0:
            versus = '-'
        else:
            versus = '{:+.2f} +- {:.2f}'.format(*paired_difference(v, validations[0]))
        if sequences.best_clan is not None and index == sequences.best_clan + 1:
            label = f'**{label}** (GA best)'
        rows.append(f'| {label} | {ga_time_s:.2f} | {v.expected_time_s:.2f} +- '
                    f'{v.time_se_s:.2f} | {versus} | {v.success_rate:.0%} | {outcomes} | '
                    f'{v.mean_force_n:.1f} | {v.mean_score:.3f} | '
                    f'{gene_text(v.genes, sequences.config.mutable)} |')
    return '\n'.join(rows)


def summary_row(run_id, sequences, validations) -> str:
    """Return one row of the across-runs table: grandparent vs the run's final parents."""
    grandparent, parents = validations[0], validations[1:]
    differences = [paired_difference(v, grandparent) for v in parents]
    better = sum(mean_s + 2.0 * se_s < 0.0 for mean_s, se_s in differences)
    worse = sum(mean_s - 2.0 * se_s > 0.0 for mean_s, se_s in differences)
    best = parents[sequences.best_clan]
    times_s = [v.expected_time_s for v in parents]
    arm = 'common offsets' if sequences.config.common_offsets else 'independent (paper)'
    return (f'| {run_id} | {arm} | {grandparent.expected_time_s:.2f} +- '
            f'{grandparent.time_se_s:.2f} ({grandparent.success_rate:.0%}) | '
            f'{best.expected_time_s:.2f} +- {best.time_se_s:.2f} ({best.success_rate:.0%}) | '
            f'{np.mean(times_s):.2f} ({min(times_s):.2f}-{max(times_s):.2f}) | '
            f'{np.mean([v.success_rate for v in parents]):.0%} | {better} / {worse} |')


SUMMARY_HEADER = ('| run | start offsets | grandparent (success) | GA best clan parent '
                  '(success) | clan parents: mean (range) | their mean success '
                  '| parents better / worse than grandparent (paired, 2 SE) |\n'
                  '|-----|---------------|----------------------:|----------------------'
                  '------:|---------------------------:|------------------:'
                  '|:----------------------------------------------------:|')


def main(argv=None, prog=None) -> int:
    """Validate the runs, print a table per run and, for several, one across them."""
    parser = argparse.ArgumentParser(prog=prog, description=__doc__.split('\n\n')[0])
    parser.add_argument('store', help='SQLite trial store')
    parser.add_argument('run_ids', nargs='+', metavar='run_id', help='run(s) to validate')
    parser.add_argument('--seeds', type=int, default=40, help='held-out seeds (default 40)')
    parser.add_argument('--root', type=int, default=0, help='held-out bank (default 0)')
    parser.add_argument('--task', help='cell task (default: the task the runs were stored with)')
    parser.add_argument('--json', help='also write the numbers to this file')
    args = parser.parse_args(argv)
    with TrialStore(args.store) as store:
        try:
            runs = [(run_id, run_sequences(store, run_id)) for run_id in args.run_ids]
        except ValueError as error:
            parser.error(str(error))
        tasks = {args.task or store.run_task(run_id) or 'valve_body' for run_id in args.run_ids}
    if len(tasks) > 1:
        parser.error(f'the runs were stored for different tasks {sorted(tasks)}; validate '
                     f'one task at a time')
    seeds = held_out_seeds(args.seeds, args.root)
    cell = Cell(tasks.pop())
    try:
        validated = [validate(cell, sequences.genes, seeds, sequences.config.scoring)
                     for _, sequences in runs]
    finally:
        cell.close()
    print(f'{args.seeds} held-out seeds (root {args.root}); a failure counts as t_max; '
          f'+- is the standard error; times in simulated s')
    for (run_id, sequences), validations in zip(runs, validated):
        print(f'\nrun {run_id!r}: {sequences.generations_done}/'
              f'{sequences.config.n_generations} generations, common_offsets '
              f'{sequences.config.common_offsets}, t_max {sequences.config.t_max_s:g} s\n')
        print(table(sequences, validations))
    if len(runs) > 1:
        print('\n' + SUMMARY_HEADER)
        for (run_id, sequences), validations in zip(runs, validated):
            print(summary_row(run_id, sequences, validations))
    if args.json:
        with open(args.json, 'w') as out:
            json.dump({'seeds': seeds.tolist(), 'runs': [
                {'run_id': run_id, 'generations_done': sequences.generations_done,
                 'best_clan': sequences.best_clan, 'config': sequences.config.to_dict(),
                 'sequences': [dict(v.to_dict(), label=label, ga_time_s=t) for label, t, v
                               in zip(sequences.labels, sequences.ga_time_s, validations)]}
                for (run_id, sequences), validations in zip(runs, validated)]}, out, indent=1)
    return 0
