"""
Held-out validation: gene sequences re-run on a fixed bank of start offsets the GA never saw.

The bank's seeds come from ``seeds.HELD_OUT`` (``masl_ros.seeds``);
the GA draws its clans from spawn keys ``(0, ...)`` and its attempt seeds from ``(1, ...)``
(``masl_ros.search.optimizers.clan_ga``), so no held-out seed is a GA seed by construction.
"""

from dataclasses import dataclass
import math

import numpy as np

from masl_ros import seeds
from masl_ros.checks import check_count
from masl_ros.search.assist import Unassisted
from masl_ros.search.gene_space import GAConfig
from masl_ros.search.optimizers import new_optimizer
from masl_ros.search.verification import is_verification_id
from masl_ros.trial import Outcome

_UINT32_END = 2 ** 32


def held_out_seeds(n_seeds: int, root: int = 0) -> np.ndarray:
    """Return ``n_seeds`` start-uncertainty seeds (uint32) of the held-out bank ``root``."""
    check_count('n_seeds', n_seeds, 2, why='a standard error needs two')
    check_count('root', root, 0)
    return np.array([seeds.seed32(root, seeds.HELD_OUT, i) for i in range(n_seeds)],
                    dtype=np.uint32)


@dataclass(frozen=True, eq=False)
class Validation:
    """
    One gene sequence on the held-out bank; a failed attempt counts as ``t_max_s``.

    ``times_s`` holds each seed's time (failure: ``t_max_s``), in the bank's order;
    ``outcome_counts`` maps outcome names to counts (only outcomes that occurred);
    ``mean_force_n`` averages every attempt's mean force; ``mean_score`` is Eq. (3).
    """

    genes: np.ndarray
    n_seeds: int
    times_s: np.ndarray
    expected_time_s: float
    time_se_s: float
    success_rate: float
    outcome_counts: dict
    mean_force_n: float
    mean_score: float
    results: tuple

    def to_dict(self) -> dict:
        """Return plain JSON-able values (per-seed times, not the full results)."""
        return {'genes': self.genes.tolist(), 'n_seeds': self.n_seeds,
                'times_s': self.times_s.tolist(),
                'expected_time_s': self.expected_time_s, 'time_se_s': self.time_se_s,
                'success_rate': self.success_rate, 'outcome_counts': dict(self.outcome_counts),
                'mean_force_n': self.mean_force_n, 'mean_score': self.mean_score}


def summarize(genes, results, scoring) -> Validation:
    """Summarise one sequence's results (``AttemptResult``s, one per seed) under ``scoring``."""
    results = tuple(results)
    if len(results) < 2:
        raise ValueError(f'need at least 2 results for a standard error, got {len(results)}')
    times_s = np.array([scoring.counted_time_s(r) for r in results])
    scores = scoring.scores([r.outcome for r in results], [r.time_s for r in results],
                            [r.mean_force_n for r in results])
    counts = {}
    for result in results:
        name = Outcome(result.outcome).name
        counts[name] = counts.get(name, 0) + 1
    return Validation(
        genes=np.array(genes, dtype=float), n_seeds=len(results), times_s=times_s,
        expected_time_s=float(times_s.mean()),
        time_se_s=float(times_s.std(ddof=1) / math.sqrt(len(results))),
        success_rate=float(np.mean([r.succeeded for r in results])),
        outcome_counts=dict(sorted(counts.items(), key=lambda kv: Outcome[kv[0]])),
        mean_force_n=float(np.mean([r.mean_force_n for r in results])),
        mean_score=float(scores.mean()), results=results)


def validate(cell, sequences, seeds, scoring) -> list:
    """
    Run every gene sequence on every seed on ``cell`` (``run_attempt(genes, seed)``).

    Returns one :class:`Validation` per sequence, in order; all see the same seeds.
    """
    seeds = np.asarray(seeds)
    if seeds.ndim != 1 or seeds.size < 2 or not np.issubdtype(seeds.dtype, np.integer) \
            or seeds.min() < 0 or seeds.max() >= _UINT32_END:
        raise ValueError(f'seeds must be a 1-D sequence of at least 2 integers in '
                         f'[0, 2**32), got {seeds!r}')
    sequences = [np.asarray(s, dtype=float) for s in sequences]
    if not sequences:
        raise ValueError('sequences is empty; give at least one gene vector')
    return [summarize(genes, [cell.run_attempt(genes, int(seed)) for seed in seeds], scoring)
            for genes in sequences]


def paired_difference(validation: Validation, reference: Validation) -> tuple:
    """
    Return ``(mean_s, se_s)`` of ``validation``'s time minus ``reference``'s, seed by seed.

    Both must come from the same seeds (``validate`` gives every sequence the same bank);
    pairing removes the offsets' shared part of the noise from the comparison.
    """
    if validation.n_seeds != reference.n_seeds:
        raise ValueError(f'paired difference needs the same seeds; got {validation.n_seeds} '
                         f'and {reference.n_seeds} results')
    difference_s = validation.times_s - reference.times_s
    return (float(difference_s.mean()),
            float(difference_s.std(ddof=1) / math.sqrt(len(difference_s))))


@dataclass(frozen=True)
class RunSequences:
    """
    The grandparent and each clan's current parent of a stored run, with the GA's view.

    ``best_clan`` is the clan the GA itself ranks best after its last completed
    generation (``GenerationSummary.best_clan``; None before any).
    """

    config: GAConfig
    generations_done: int
    best_clan: object
    labels: tuple
    genes: tuple
    ga_time_s: tuple


def run_sequences(store, run_id: str) -> RunSequences:
    """
    Rebuild ``run_id`` from ``store`` (read only) and return what to validate.

    The GA is replayed from the stored plan and attempts, so an assisted run needs no
    model. ``ga_time_s`` is the GA's own estimate of each sequence: the grandparent's
    mean over generation 0's parent attempts, each clan's winner's mean in the last
    completed generation (NaN when no generation is complete).
    """
    stored = store.run_config(run_id)
    if stored is None:
        raise ValueError(f'run {run_id!r} is not in {store.path}')
    config = GAConfig.from_dict(stored['ga'])
    ga = new_optimizer(config, run_id, Unassisted(), planned=store.load_plan(run_id))
    ga.replay(a for a in store.attempts(run_id) if not is_verification_id(a.key.trial_id))
    history = ga.history
    grandparent_time_s = (float(np.mean([c.parent_mean_time_s for c in history[0].clans]))
                          if history else math.nan)
    clan_times_s = ([c.best_mean_time_s for c in history[-1].clans] if history
                    else [math.nan] * config.n_clans)
    return RunSequences(
        config=config, generations_done=len(history),
        best_clan=history[-1].best_clan.clan if history else None,
        labels=('grandparent',) + tuple(f'clan {c} parent' for c in range(config.n_clans)),
        genes=(config.grandparent.copy(),) + tuple(ga.parents),
        ga_time_s=(grandparent_time_s,) + tuple(float(t) for t in clan_times_s))
