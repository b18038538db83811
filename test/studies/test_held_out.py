"""Held-out validation: a fixed bank of unseen start offsets, and a stored run's final parents."""

import numpy as np
import pytest

from masl_ros.runs.runner import run
from masl_ros.search.gene_space import GAConfig
from masl_ros.search.optimizers.clan_ga import ClanGA
from masl_ros.search.scoring import Scoring
from masl_ros.sim.cell import Cell
from masl_ros.store import TrialStore
from masl_ros.studies.held_out import (held_out_seeds, paired_difference, run_sequences, summarize,
                                       validate)
from masl_ros.tasks.presets import valve_body_ga_parameters, valve_body_reference_genes
from masl_ros.trial import AttemptResult, Outcome

SCORING = Scoring(beta=1.0, t_max_s=10.0, f_max_n=50.0)
RADIUS = 6


def small_config(**overrides):
    values = dict(valve_body_ga_parameters(), n_clans=2, n_children=3, n_repeats=2,
                  n_generations=3, seed=5)
    values.update(overrides)
    return GAConfig(**values)


def fake_cell_result(attempt):
    """Succeed faster the smaller the radius gene, with seed noise; no physics."""
    noise = np.random.default_rng(attempt.seed).uniform(0.0, 1.0)
    return AttemptResult(Outcome.SUCCESS, time_s=100.0 * attempt.genes[RADIUS] + noise)


@pytest.fixture(scope='module')
def cell():
    cell = Cell()
    yield cell
    cell.close()


def test_the_same_seeds_give_the_same_numbers(cell):
    seeds = held_out_seeds(3)
    np.testing.assert_array_equal(seeds, held_out_seeds(3))
    genes = valve_body_reference_genes()
    first, again = (validate(cell, [genes], seeds, SCORING)[0] for _ in range(2))
    assert first.to_dict() == again.to_dict()
    assert first.n_seeds == 3 and sum(first.outcome_counts.values()) == 3


@pytest.mark.parametrize('common_offsets', [False, True])
def test_held_out_seeds_are_never_seeds_of_the_ga(common_offsets):
    held_out = set(held_out_seeds(500).tolist())
    for run_seed in (0, 1, 2):
        ga = ClanGA(small_config(seed=run_seed, common_offsets=common_offsets), 'run')
        ga_seeds = set()
        while not ga.done:
            for attempt in ga.pending_attempts():
                ga_seeds.add(attempt.seed)
                ga.tell(attempt.key, fake_cell_result(attempt))
        assert ga_seeds and held_out.isdisjoint(ga_seeds)
    assert len(held_out) == 500
    assert not set(held_out_seeds(50, root=1).tolist()) & set(held_out_seeds(50).tolist())


def test_a_spiral_smaller_than_the_offset_never_succeeds_and_costs_t_max():
    genes = valve_body_reference_genes()
    genes[RADIUS] = 0.0005  # the offset is at least 2.8 mm from the hole
    cell = Cell(nominal_offset_xy_m=(0.005, 0.005))
    try:
        (result,) = validate(cell, [genes], held_out_seeds(2), SCORING)
    finally:
        cell.close()
    assert result.success_rate == 0.0
    assert result.expected_time_s == SCORING.t_max_s and result.time_se_s == 0.0
    assert result.mean_score == 0.0
    assert set(result.outcome_counts) <= {'SEARCH_EXHAUSTED', 'FORCE_LIMIT', 'TIMEOUT'}


def test_failures_count_as_t_max_and_the_error_is_the_standard_error_of_the_mean():
    results = [AttemptResult(Outcome.SUCCESS, 1.0, 4.0), AttemptResult(Outcome.SUCCESS, 3.0, 6.0),
               AttemptResult(Outcome.FORCE_LIMIT, 0.5, 20.0)]
    v = summarize(np.zeros(3), results, SCORING)
    np.testing.assert_array_equal(v.times_s, [1.0, 3.0, 10.0])
    assert v.expected_time_s == pytest.approx((1.0 + 3.0 + 10.0) / 3)
    assert v.time_se_s == pytest.approx(np.std([1.0, 3.0, 10.0], ddof=1) / np.sqrt(3))
    assert v.success_rate == pytest.approx(2 / 3)
    assert v.outcome_counts == {'SUCCESS': 2, 'FORCE_LIMIT': 1}
    assert v.mean_force_n == pytest.approx(10.0)
    assert v.mean_score == pytest.approx((0.9 + 0.7 + 0.0) / 3)


def test_the_paired_difference_is_taken_seed_by_seed():
    def times(*times_s):
        return summarize(np.zeros(3), [AttemptResult(Outcome.SUCCESS, t) for t in times_s],
                         SCORING)
    reference = times(1.0, 5.0, 2.0)
    mean_s, se_s = paired_difference(times(1.5, 5.5, 2.5), reference)
    assert mean_s == pytest.approx(0.5) and se_s == pytest.approx(0.0)  # a constant shift
    with pytest.raises(ValueError, match='same seeds'):
        paired_difference(times(1.0, 2.0), reference)


@pytest.mark.parametrize('seeds, message', [
    ([7], 'at least 2'), ([1.5, 2.5], 'integers'), ([-1, 3], r'\[0, 2\*\*32\)')])
def test_bad_seeds_are_refused(seeds, message):
    with pytest.raises(ValueError, match=message):
        validate(None, [np.zeros(3)], seeds, SCORING)


def test_a_bank_needs_two_seeds():
    with pytest.raises(ValueError, match='n_seeds must be an integer >= 2'):
        held_out_seeds(1)


def test_a_stored_run_gives_the_grandparent_and_each_clans_final_parent(tmp_path):
    config = small_config(common_offsets=True)
    with TrialStore(tmp_path / 'trials.db') as store:
        outcome = run(store, 'small', config, fake_cell_result)
        sequences = run_sequences(store, 'small')
        with pytest.raises(ValueError, match="run 'other' is not in"):
            run_sequences(store, 'other')
    assert sequences.config.to_dict() == config.to_dict()
    assert sequences.generations_done == 3
    assert sequences.best_clan == outcome.ga.history[-1].best_clan.clan
    assert sequences.labels == ('grandparent', 'clan 0 parent', 'clan 1 parent')
    np.testing.assert_array_equal(sequences.genes[0], config.grandparent)
    np.testing.assert_array_equal(np.array(sequences.genes[1:]), outcome.ga.parents)
    assert sequences.ga_time_s[1:] == tuple(c.best_mean_time_s
                                            for c in outcome.ga.history[-1].clans)
