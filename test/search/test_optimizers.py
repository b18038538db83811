"""Random search, TPE and CMA-ES behind the clan GA's interface: contract, seeds, resume."""

import numpy as np
import pytest

from helpers.synthetic_objectives import bowl, bowl_true_time_s, cliff, true_expected_time_s
from masl_ros.runs.runner import run, run_config
from masl_ros.search.assist import MODEL, ModelRanked, QualityGated
from masl_ros.search.gene_space import ConfigError, GAConfig, OPTIMIZERS
from masl_ros.search.optimizers import assist_applies, CMAESearch, RandomSearch, TPESearch
from masl_ros.search.optimizers import new_optimizer
from masl_ros.search.optimizers.clan_ga import ClanGA
from masl_ros.search.verification import VerifySettings
from masl_ros.store import TrialStore

OTHERS = ('random', 'tpe', 'cmaes')
GRANDPARENT = [0.2, 0.8, 0.5]


def bowl_config(optimizer, **overrides):
    # Gene 2 is mutable with sigma0 0 (never searched), gene 3 immutable.
    values = {'lo': [0.0, 0.0, 0.0, 0.0], 'hi': [1.0, 1.0, 1.0, 1.0],
              'mutable': [True, True, True, False], 'sigma0': [0.15, 0.15, 0.0, 0.15],
              'grandparent': GRANDPARENT + [0.4], 'n_clans': 2, 'n_children': 6,
              'n_repeats': 2, 'n_generations': 8, 'seed': 0, 'optimizer': optimizer}
    values.update(overrides)
    return GAConfig(**values)


def run_to_end(ga, evaluate=bowl, order_seed=None):
    rng = np.random.default_rng(order_seed)
    while not ga.done:
        pending = ga.pending_attempts()
        order = rng.permutation(len(pending)) if order_seed is not None else range(len(pending))
        for i in order:
            ga.tell(pending[i].key, evaluate(pending[i]))
    return ga


def history(ga):
    return [h.to_dict() for h in ga.history]


@pytest.mark.parametrize('optimizer', OTHERS)
def test_an_optimizer_plans_batches_of_the_gas_size_from_the_grandparent_in_bounds(optimizer):
    config = bowl_config(optimizer)
    ga = new_optimizer(config, 'run')
    assert type(ga).__name__ == {'random': 'RandomSearch', 'tpe': 'TPESearch',
                                 'cmaes': 'CMAESearch'}[optimizer]
    np.testing.assert_array_equal(ga.plan[0].genes, config.grandparent)
    told = 0
    while not ga.done:
        plan = ga.plan
        assert len(plan) == config.n_clans * (config.n_children + 1)
        assert [t.trial_id for t in plan][:2] == [f'g{ga.generation}-c0-m0',
                                                  f'g{ga.generation}-c0-m1']
        genes = np.array([t.genes for t in plan])
        assert np.all((genes >= config.lo) & (genes <= config.hi))
        np.testing.assert_array_equal(genes[:, 2:], np.tile([0.5, 0.4], (len(plan), 1)))
        for attempt in ga.pending_attempts():
            summary = ga.tell(attempt.key, bowl(attempt))
            told += 1
        assert summary is not None and len(summary.clans) == config.n_clans
    assert told == config.n_attempts
    assert len(ga.history) == config.n_generations
    assert ga.pending_attempts() == [] and ga.plan == ()


@pytest.mark.parametrize('optimizer', OTHERS)
def test_each_optimizer_improves_on_the_grandparents_true_time_on_a_noisy_bowl(optimizer):
    grandparent_s = bowl_true_time_s(GRANDPARENT)   # 5 s; the optimum is 1 s
    for seed in range(3):
        ga = run_to_end(new_optimizer(bowl_config(optimizer, seed=seed), 'run'))
        assert bowl_true_time_s(ga.best_genes) < grandparent_s - 2.0, (seed, ga.best_genes)


@pytest.mark.parametrize('optimizer', OTHERS)
def test_a_run_is_reproducible_from_its_seed_whatever_the_order_of_results(optimizer):
    first = history(run_to_end(new_optimizer(bowl_config(optimizer), 'run'), order_seed=1))
    again = history(run_to_end(new_optimizer(bowl_config(optimizer), 'run'), order_seed=2))
    other = history(run_to_end(new_optimizer(bowl_config(optimizer, seed=1), 'run')))
    assert first == again
    assert first != other


class Crash(Exception):
    """The simulated kill."""


def crashing(evaluate, after):
    told = []

    def call(attempt):
        if len(told) == after:
            raise Crash
        told.append(attempt.key)
        return evaluate(attempt)
    return call


@pytest.mark.parametrize('optimizer', OTHERS)
def test_a_crashed_run_resumes_to_the_identical_history_and_answer(optimizer, tmp_path):
    config = bowl_config(optimizer, n_generations=4)
    verify = VerifySettings(repeats=4)
    n_ga = config.n_attempts
    per_generation = n_ga // config.n_generations
    with TrialStore(tmp_path / 'trials.db', synchronous='NORMAL') as store:
        whole = run(store, 'whole', config, bowl, verify=verify).driver
        # inside generation 0, at a generation boundary, inside a later one, in verification
        for after in (5, per_generation, 2 * per_generation + 7, n_ga + 3):
            run_id = f'cut{after}'
            with pytest.raises(Crash):
                run(store, run_id, config, crashing(bowl, after), verify=verify)
            resumed = run(store, run_id, config, bowl, verify=verify)
            assert resumed.replayed == after
            assert history(resumed.ga) == history(whole.ga), after
            assert resumed.driver.verdict.to_dict() == whole.verdict.to_dict()
            np.testing.assert_array_equal(resumed.driver.answer, whole.answer)
            assert len(store.attempts(run_id)) == len(store.attempts('whole'))


def test_the_verification_set_holds_each_cma_clans_mean(tmp_path):
    config = bowl_config('cmaes', n_generations=3)
    with TrialStore(tmp_path / 'trials.db', synchronous='NORMAL') as store:
        outcome = run(store, 'r', config, bowl, verify=VerifySettings(repeats=4))
    ga, verdict = outcome.ga, outcome.driver.verdict
    verified = [tuple(c.genes) for c in verdict.candidates]
    for clan in range(config.n_clans):
        np.testing.assert_array_equal(ga.history[-1].clans[clan].best_genes,
                                      ga.mean_genes(clan))
        assert tuple(ga.mean_genes(clan)) in verified


def test_best_so_far_keeps_the_grandparent_until_a_candidate_has_a_higher_mean():
    ga = run_to_end(new_optimizer(bowl_config('random', n_generations=1), 'run'),
                    lambda a: bowl(a) if a.trial.trial_id == 'g0-c0-m0' else cliff(a))
    # The cliff at x = genes[0] is 2-3 s or 10 s, the grandparent's bowl time about 5 s.
    for clan in ga.history[0].clans:
        np.testing.assert_array_equal(ga.parents[clan.clan], clan.best_genes)
        assert clan.parent_mean_score == ga.history[0].clans[0].parent_mean_score


def test_cma_ranks_the_models_top_children_from_its_own_samples_and_resumes_alike(tmp_path):
    def prefer_optimum(genes):   # a model that knows the bowl
        return -np.sum((np.asarray(genes)[:, :2] - [0.7, 0.3]) ** 2, axis=1)

    strategy = ModelRanked(prefer_optimum, candidate_pool=50, warmup_generations=1)
    config = bowl_config('cmaes', n_generations=3)
    with TrialStore(tmp_path / 'trials.db', synchronous='NORMAL') as store:
        whole = run(store, 'whole', config, bowl, strategy)
        with pytest.raises(Crash):
            run(store, 'cut', config, crashing(bowl, 40), strategy)
        resumed = run(store, 'cut', config, bowl, strategy)
        plan = store.load_plan('whole')
    origins = {g: {t.origin for t in plan.values() if t.generation == g and t.member > 0}
               for g in range(3)}
    assert origins == {0: {'random'}, 1: {MODEL}, 2: {MODEL}}
    assert history(resumed.ga) == history(whole.ga)
    unassisted = run_to_end(new_optimizer(config, 'whole'))
    assert bowl_true_time_s(whole.ga.best_genes) <= bowl_true_time_s(unassisted.best_genes)


def test_a_quality_gated_cma_run_resumes_alike(tmp_path):
    def prefer_optimum(genes):
        return -np.sum((np.asarray(genes)[:, :2] - [0.7, 0.3]) ** 2, axis=1)

    strategy = QualityGated(prefer_optimum, lambda: 0.5, candidate_pool=30,
                            warmup_generations=1)
    config = bowl_config('cmaes', n_generations=3)
    with TrialStore(tmp_path / 'trials.db', synchronous='NORMAL') as store:
        whole = run(store, 'whole', config, bowl, strategy)
        for after in (30, 40):
            with pytest.raises(Crash):
                run(store, f'cut{after}', config, crashing(bowl, after), strategy)
            resumed = run(store, f'cut{after}', config, bowl, strategy)
            assert history(resumed.ga) == history(whole.ga)
        origins = [t.origin for t in sorted(store.load_plan('whole').values(),
                                            key=lambda t: t.trial_id) if t.generation == 2]
    assert origins.count(MODEL) == 2 * 3 and origins.count('random') == 2 * 3


def test_quality_gated_cma_gives_the_model_its_share_and_falls_back_without_a_model():
    def broken(genes):
        raise TimeoutError('no model')

    gated = QualityGated(lambda g: -np.asarray(g)[:, 0], lambda: 0.5, candidate_pool=20,
                         warmup_generations=0)
    ga = CMAESearch(bowl_config('cmaes'), 'run', gated)
    assert [t.origin for t in ga.plan[:7]] == ['mean'] + [MODEL] * 3 + ['random'] * 3
    fallback = CMAESearch(bowl_config('cmaes'), 'run', ModelRanked(broken, 20, 0))
    assert {t.origin for t in fallback.plan[1:7]} == {'random'}
    assert 'model unavailable' in fallback.plan[1].note
    # The draws do not depend on the model: the unassisted children are the same.
    plain = CMAESearch(bowl_config('cmaes'), 'run')
    np.testing.assert_array_equal([t.genes for t in fallback.plan],
                                  [t.genes for t in plain.plan])


@pytest.mark.parametrize('optimizer, applies', [('clan_ga', True), ('random', False),
                                                ('tpe', False), ('cmaes', True)])
def test_model_assistance_applies_to_batch_optimizers_only(optimizer, applies):
    assert assist_applies(optimizer) == applies
    strategy = ModelRanked(lambda g: np.zeros(len(g)), 20, 0)
    if applies:
        new_optimizer(bowl_config(optimizer), 'run', strategy)
    else:
        with pytest.raises(ValueError, match='does not apply'):
            new_optimizer(bowl_config(optimizer), 'run', strategy)


def test_the_clan_ga_stays_the_default_and_stores_the_config_it_stored_before():
    config = bowl_config('clan_ga')
    assert type(new_optimizer(config, 'run')) is ClanGA
    assert 'optimizer' not in config.to_dict()
    assert 'optimizer' not in run_config(config, ModelRanked(None))['ga']
    assert GAConfig.from_dict(config.to_dict()).optimizer == 'clan_ga'
    stored = bowl_config('tpe').to_dict()
    assert stored['optimizer'] == 'tpe' and GAConfig.from_dict(stored).optimizer == 'tpe'
    assert OPTIMIZERS == ('clan_ga', 'random', 'tpe', 'cmaes')


@pytest.mark.parametrize('overrides, words', [
    ({'optimizer': 'bayes'}, 'optimizer must be one of'),
    ({'optimizer': 'tpe', 'selection': 'lcb'}, 'clan-GA option'),
    ({'optimizer': 'cmaes', 'n_children': 1}, 'n_children >= 2'),
    ({'optimizer': 'random', 'mutable': [False, False, True, False]}, 'there are none')])
def test_optimizer_options_are_checked(overrides, words):
    with pytest.raises(ConfigError, match=words):
        bowl_config(**{'optimizer': 'clan_ga', **overrides})


def test_a_resume_with_another_optimizer_is_refused(tmp_path):
    from masl_ros.store import RunConfigMismatch
    with TrialStore(tmp_path / 'trials.db', synchronous='NORMAL') as store:
        run(store, 'r', bowl_config('clan_ga', n_generations=1), bowl)
        with pytest.raises(RunConfigMismatch, match='optimizer'):
            run(store, 'r', bowl_config('cmaes', n_generations=1), bowl)


def test_on_the_cliff_verification_keeps_every_optimizers_answer_near_or_below_the_grandparent(
        tmp_path):
    config = {'lo': [0.0], 'hi': [1.0], 'mutable': [True], 'sigma0': [0.15],
              'grandparent': [0.2], 'n_clans': 2, 'n_children': 6, 'n_repeats': 3,
              'n_generations': 4}
    with TrialStore(tmp_path / 'trials.db', synchronous='NORMAL') as store:
        for optimizer in OTHERS:
            for seed in range(2):
                outcome = run(store, f'{optimizer}{seed}',
                              GAConfig(**config, seed=seed, optimizer=optimizer), cliff,
                              verify=VerifySettings(repeats=20))
                assert true_expected_time_s(outcome.driver.answer[0]) <= \
                    true_expected_time_s(0.2) + 0.2


def test_the_classes_are_exported():
    assert {RandomSearch.name, TPESearch.name, CMAESearch.name} == set(OTHERS)
