"""
The direct study: an unassisted study parameter file run on the core, one ``Cell``, no ROS.

The GA numbers come from the file's ``/**`` and ``ga_driver:`` sections (as the
``ga_driver`` node reads them); ``--seed`` replaces the file's seed and the run is stored
as ``<run_id>_s<seed>`` in ``--store``. An interrupted run resumes from the store.

    .venv/bin/python -m masl_ros.studies direct params/valve_body_reduced.yaml --seed 1 \
        --store s.db
"""

import argparse
import time

import yaml

from masl_ros.runs.runner import run
from masl_ros.search.gene_space import GAConfig
from masl_ros.sim.cell import Cell
from masl_ros.store import TrialStore


def study_parameters(path: str) -> dict:
    """Return the ga_driver's parameters of a study file (shared ``/**`` keys first)."""
    with open(path) as f:
        sections = yaml.safe_load(f)
    params = dict(sections.get('/**', {}).get('ros__parameters', {}))
    params.update(sections.get('ga_driver', {}).get('ros__parameters', {}))
    return params


def ga_config(params: dict, seed: int) -> GAConfig:
    """Build the GAConfig of a study's parameters with ``seed``; refuse an assisted study."""
    if params.get('assist', 'none') != 'none':
        raise ValueError(f'assist is {params["assist"]!r}; the direct study runs '
                         f'unassisted studies only (assist: none)')
    return GAConfig.from_parameters({**params, 'seed': seed})


def main(argv=None, prog=None) -> int:
    """Run one study seed to the end and print one line per generation."""
    parser = argparse.ArgumentParser(prog=prog, description=__doc__.split('\n\n')[0])
    parser.add_argument('params', help='study parameter file (params/*.yaml)')
    parser.add_argument('--seed', type=int, required=True, help='run seed')
    parser.add_argument('--store', required=True, help='SQLite trial store')
    args = parser.parse_args(argv)
    params = study_parameters(args.params)
    config = ga_config(params, args.seed)
    run_id = '{}_s{}'.format(params['run_id'], args.seed)
    cell = Cell(params.get('task', 'valve_body'))
    started = time.monotonic()

    def report(summary):
        best = summary.best_clan
        print(f'{run_id} generation {summary.generation}: best clan {best.clan} '
              f'{best.best_mean_time_s:.3f} s, {time.monotonic() - started:.0f} s wall',
              flush=True)

    try:
        with TrialStore(args.store, synchronous='NORMAL') as store:
            outcome = run(store, run_id, config,
                          lambda attempt: cell.run_attempt(attempt.genes, attempt.seed),
                          task=params.get('task', 'valve_body'), on_generation=report)
    finally:
        cell.close()
    print(f'{run_id}: {outcome.evaluated} attempts evaluated, {outcome.replayed} replayed, '
          f'{time.monotonic() - started:.0f} s wall')
    return 0
