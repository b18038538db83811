"""
Benchmark the GA core alone: ask/tell, trial-store commits and 1000-candidate assisted draws.

Run: ``.venv/bin/python benchmarks/bench_ga.py``. Reports attempts per second of the
bookkeeping with a free evaluate, i.e. the ceiling the core puts on any graph.
"""

import os
import tempfile
import time

import numpy as np

from masl_ros.runs.runner import run
from masl_ros.search.assist import ModelRanked
from masl_ros.search.gene_space import GAConfig
from masl_ros.search.optimizers.clan_ga import ClanGA
from masl_ros.store import TrialStore
from masl_ros.trial import AttemptResult, Outcome

N_GENES = 60
CONFIG = GAConfig(lo=[-1.0] * N_GENES, hi=[1.0] * N_GENES, mutable=[True] * N_GENES,
                  sigma0=[0.2] * N_GENES, grandparent=[0.5] * N_GENES)  # 4400 attempts
RESULT = AttemptResult(Outcome.SUCCESS, time_s=2.0, mean_force_n=5.0)


def free(attempt):
    """Evaluate instantly."""
    return RESULT


def rate(label, seconds, n_attempts):
    print(f'{label:<48} {n_attempts / seconds:>10.0f} attempts/s  ({seconds:.2f} s)')


def bench_ask_tell(strategy=None, label='ask/tell, no store'):
    start = time.perf_counter()
    ga = ClanGA(CONFIG, 'bench', strategy)
    while not ga.done:
        for attempt in ga.pending_attempts():
            ga.tell(attempt.key, RESULT)
    rate(label, time.perf_counter() - start, CONFIG.n_attempts)


def bench_store(synchronous):
    with tempfile.TemporaryDirectory() as directory:
        with TrialStore(os.path.join(directory, 'bench.db'), synchronous) as store:
            start = time.perf_counter()
            run(store, 'bench', CONFIG, free)
            rate(f'runner + store (synchronous={synchronous})', time.perf_counter() - start,
                 CONFIG.n_attempts)


def main():
    print(f'{CONFIG.n_clans} clans x {CONFIG.n_children + 1} x {CONFIG.n_repeats} x '
          f'{CONFIG.n_generations} generations, {N_GENES} genes, instant evaluate')
    bench_ask_tell()
    bench_ask_tell(ModelRanked(lambda c: -np.abs(c).sum(axis=1), candidate_pool=1000,
                               warmup_generations=0),
                   'ask/tell, model-ranked (1000 candidates/clan)')
    bench_store('NORMAL')
    bench_store('FULL')


if __name__ == '__main__':
    main()
