"""
Validate a stored GA run on held-out start offsets: grandparent vs each clan's final parent.

Reads the run's config from the trial store, replays it (read only) to find each clan's
current parent, runs the grandparent and those parents on the same ``--seeds`` held-out
seeds (``masl_ros.validation.held_out_seeds``) on one in-process ``Cell``, and prints a
markdown table. ``--json`` also writes the numbers.

    .venv/bin/python tools/validate_run.py /tmp/study.db valve_body_reduced --seeds 40
"""

import argparse
import json
import sys

from masl_ros.genes import LAYOUT, Primitive, STAGE_LENGTH
from masl_ros.sim.cell import Cell
from masl_ros.store import TrialStore
from masl_ros.validation import held_out_seeds, run_sequences, validate

HEADER = ('| genes | GA estimate (s) | held-out expected time (s) | success | outcomes '
          '| mean force (N) | mean score | evolved genes |\n'
          '|-------|---------------:|---------------------------:|--------:|:---------'
          '|---------------:|-----------:|:--------------|')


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
    """Return the markdown table of a run's sequences and their validations."""
    rows = [HEADER]
    for label, ga_time_s, v in zip(sequences.labels, sequences.ga_time_s, validations):
        outcomes = ', '.join(f'{name} {n}' for name, n in v.outcome_counts.items())
        rows.append(f'| {label} | {ga_time_s:.2f} | {v.expected_time_s:.2f} +- '
                    f'{v.time_se_s:.2f} | {v.success_rate:.0%} | {outcomes} | '
                    f'{v.mean_force_n:.1f} | {v.mean_score:.3f} | '
                    f'{gene_text(v.genes, sequences.config.mutable)} |')
    return '\n'.join(rows)


def main(argv=None) -> int:
    """Validate one run and print its table; returns the exit code."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('store', help='SQLite trial store')
    parser.add_argument('run_id', help='run to validate')
    parser.add_argument('--seeds', type=int, default=40, help='held-out seeds (default 40)')
    parser.add_argument('--root', type=int, default=0, help='held-out bank (default 0)')
    parser.add_argument('--task', default='valve_body', help='cell task (default valve_body)')
    parser.add_argument('--json', help='also write the numbers to this file')
    args = parser.parse_args(argv)
    with TrialStore(args.store) as store:
        try:
            sequences = run_sequences(store, args.run_id)
        except ValueError as error:
            parser.error(str(error))
    seeds = held_out_seeds(args.seeds, args.root)
    cell = Cell(args.task)
    try:
        validations = validate(cell, sequences.genes, seeds, sequences.config.scoring)
    finally:
        cell.close()
    print(f'run {args.run_id!r}: {sequences.generations_done}/'
          f'{sequences.config.n_generations} generations, common_offsets '
          f'{sequences.config.common_offsets}, {args.seeds} held-out seeds (root {args.root}); '
          f'failure counts as t_max = {sequences.config.t_max_s:g} s; +- is the standard error')
    print()
    print(table(sequences, validations))
    if args.json:
        with open(args.json, 'w') as out:
            json.dump({'run_id': args.run_id, 'generations_done': sequences.generations_done,
                       'config': sequences.config.to_dict(), 'seeds': seeds.tolist(),
                       'sequences': [dict(v.to_dict(), label=label, ga_time_s=t)
                                     for label, t, v in zip(sequences.labels,
                                                            sequences.ga_time_s,
                                                            validations)]},
                      out, indent=1)
    return 0


if __name__ == '__main__':
    sys.exit(main())
