"""Child-selection strategies: unassisted, model-ranked, quality-gated, and their fallbacks."""

import numpy as np
import pytest

from masl_ros.search.assist import ModelRanked, QualityGated, Unassisted
from masl_ros.search.gene_space import GAConfig, GeneSpace
from masl_ros.search.optimizers.clan_ga import ClanGA
from masl_ros.trial import AttemptResult, Outcome

SPACE = GeneSpace(lo=[-1.0, -1.0, 0.0], hi=[1.0, 1.0, 1.0], mutable=[True, True, False])
PARENT = np.array([0.0, 0.0, 0.5])
SIGMA = np.array([0.4, 0.4, 0.0])
GOAL = np.array([0.5, -0.5, 0.5])


def closeness(candidates):
    """Score candidates like a perfect model of a bowl around GOAL (higher is better)."""
    return -np.sum((candidates - GOAL) ** 2, axis=1)


STRATEGIES = {
    'unassisted': lambda: Unassisted(),
    'model_ranked': lambda: ModelRanked(closeness, candidate_pool=50),
    'quality_gated': lambda: QualityGated(closeness, lambda: 0.6, candidate_pool=50),
}


def choose(strategy, generation=5, seed=0, n_children=10):
    return strategy.choose(generation, PARENT, SIGMA, n_children, SPACE,
                           np.random.default_rng(seed))


@pytest.mark.parametrize('name', STRATEGIES)
def test_every_strategy_gives_k_children_in_bounds_with_an_origin_each(name):
    choice = choose(STRATEGIES[name]())
    assert choice.children.shape == (10, 3) and len(choice.origins) == 10
    assert SPACE.contains(choice.children.min(axis=0)) and SPACE.contains(
        choice.children.max(axis=0))
    np.testing.assert_array_equal(choice.children[:, 2], 0.5)


@pytest.mark.parametrize('name', STRATEGIES)
def test_every_strategy_is_reproducible_from_its_generator(name):
    first, again = choose(STRATEGIES[name]()), choose(STRATEGIES[name]())
    np.testing.assert_array_equal(first.children, again.children)


def test_model_ranked_keeps_the_top_k_of_its_candidate_pool():
    choice = choose(ModelRanked(closeness, candidate_pool=50))
    pool = SPACE.mutate(PARENT, SIGMA, 50, np.random.default_rng(0))
    best = pool[np.argsort(-closeness(pool))[:10]]
    np.testing.assert_array_equal(choice.children, best)
    assert choice.origins == ('model',) * 10
    assert choice.note == 'top 10 of 50 candidates ranked by the model'


def test_warmup_generations_are_unassisted_and_do_not_ask_the_model():
    def must_not_be_called(candidates):
        raise AssertionError('model asked during warm-up')
    strategy = ModelRanked(must_not_be_called, warmup_generations=3)
    for generation in range(3):
        choice = choose(strategy, generation=generation)
        assert choice.origins == ('random',) * 10 and choice.note == ''


def unreachable(candidates):
    raise TimeoutError('predict service did not answer')


@pytest.mark.parametrize('predict, why', [
    (unreachable, 'model unavailable (TimeoutError: predict service did not answer)'),
    (lambda c: None, 'model returned no prediction'),
    (lambda c: np.zeros(3), 'wrong shape'),
    (lambda c: np.full(len(c), np.nan), 'non-finite'),
])
@pytest.mark.parametrize('make', [
    lambda p: ModelRanked(p, candidate_pool=50),
    lambda p: QualityGated(p, lambda: 1.0, candidate_pool=50),
])
def test_a_failing_model_falls_back_to_random_children_and_says_why(make, predict, why):
    choice = choose(make(predict))
    assert choice.origins == ('random',) * 10
    assert why in choice.note and 'unassisted' in choice.note


@pytest.mark.parametrize('quality, n_model', [(0.0, 0), (0.25, 3), (0.5, 5), (0.94, 9),
                                              (1.0, 10), (1.7, 10), (-0.2, 0)])
def test_quality_gated_share_grows_linearly_with_q(quality, n_model):
    strategy = QualityGated(closeness, lambda: quality, candidate_pool=50)
    assert strategy.model_slots(quality, 10) == n_model
    choice = choose(strategy)
    assert choice.origins == ('model',) * n_model + ('random',) * (10 - n_model)


def test_quality_gated_keeps_min_random_slots_for_exploration():
    strategy = QualityGated(closeness, lambda: 1.0, candidate_pool=50, min_random=2)
    assert strategy.model_slots(1.0, 10) == 8


def test_quality_gated_model_slots_are_the_pools_best():
    choice = choose(QualityGated(closeness, lambda: 0.5, candidate_pool=50))
    pool = SPACE.mutate(PARENT, SIGMA, 50, np.random.default_rng(0))
    np.testing.assert_array_equal(choice.children[:5], pool[np.argsort(-closeness(pool))[:5]])


@pytest.mark.parametrize('quality', [lambda: None, unreachable])
def test_unknown_quality_gives_all_random_children(quality):
    choice = choose(QualityGated(closeness, quality, candidate_pool=50))
    assert choice.origins == ('random',) * 10 and 'quality' in choice.note


def test_a_pool_smaller_than_k_is_refused():
    with pytest.raises(ValueError, match='candidate_pool'):
        choose(ModelRanked(closeness, candidate_pool=5))


@pytest.mark.parametrize('kwargs', [{'candidate_pool': 0}, {'warmup_generations': -1}])
def test_bad_strategy_parameters_are_refused(kwargs):
    with pytest.raises(ValueError, match=next(iter(kwargs))):
        ModelRanked(closeness, **kwargs)


def test_the_ga_uses_the_model_after_warmup_and_reports_fallbacks():
    calls = []

    def flaky(candidates):
        calls.append(len(candidates))
        if len(calls) == 1:
            raise ConnectionError('model node down')
        return closeness(candidates)
    config = GAConfig(lo=SPACE.lo, hi=SPACE.hi, mutable=SPACE.mutable, sigma0=SIGMA,
                      grandparent=PARENT, n_clans=2, n_children=3, n_repeats=1,
                      n_generations=3)
    ga = ClanGA(config, 'run', ModelRanked(flaky, candidate_pool=20, warmup_generations=2))
    for _ in range(2):
        for attempt in ga.pending_attempts():
            ga.tell(attempt.key, AttemptResult(Outcome.SUCCESS, 1.0))
    origins = {c: {t.origin for t in ga.plan if t.clan == c and t.role == 'child'}
               for c in range(2)}
    assert origins == {0: {'random'}, 1: {'model'}} and calls == [20, 20]
    assert 'model node down' in next(t.note for t in ga.plan if t.clan == 0 and t.member > 0)
