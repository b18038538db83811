"""The GA's selection options (paper, pooled, lcb): what each compares, and what it buys."""

import numpy as np
import pytest

from helpers.synthetic_objectives import cliff, T_MAX_S, true_expected_time_s
from masl_ros.runs.runner import run
from masl_ros.search.gene_space import ConfigError, GAConfig
from masl_ros.search.optimizers import new_optimizer
from masl_ros.search.optimizers.clan_ga import ClanGA, natural_score_sd
from masl_ros.store import TrialStore
from masl_ros.trial import AttemptResult, Outcome


def config(**overrides):
    values = {'lo': [0.0], 'hi': [1.0], 'mutable': [True], 'sigma0': [0.15],
              'grandparent': [0.2], 'n_clans': 4, 'n_children': 10, 'n_repeats': 3,
              'n_generations': 10, 't_max_s': T_MAX_S, 'seed': 0}
    values.update(overrides)
    return GAConfig(**values)


def run_to_end(ga, evaluate):
    while not ga.done:
        for attempt in ga.pending_attempts():
            ga.tell(attempt.key, evaluate(attempt))
    return ga


def fixed_times(times_by_member):
    def evaluate(attempt):
        times_s = times_by_member[attempt.trial.member]
        return AttemptResult(Outcome.SUCCESS, times_s[attempt.repeat])
    return evaluate


def small(**overrides):
    values = {'n_clans': 1, 'n_children': 2, 'n_repeats': 2, 'n_generations': 3}
    values.update(overrides)
    return config(**values)


def test_pooled_parent_is_judged_on_every_attempt_it_had():
    # The grandparent (member 0) is always best: it stays and accumulates R per generation.
    ga = run_to_end(ClanGA(small(selection='pooled'), 'run'),
                    fixed_times({0: [1.0, 1.2], 1: [2.0, 2.0], 2: [3.0, 3.0]}))
    assert [h.clans[0].best_attempts for h in ga.history] == [2, 4, 6]
    assert ga.history[-1].clans[0].best_mean_time_s == pytest.approx(1.1)


def test_paper_selection_judges_the_parent_on_this_generation_only():
    ga = run_to_end(ClanGA(small(), 'run'),
                    fixed_times({0: [1.0, 1.2], 1: [2.0, 2.0], 2: [3.0, 3.0]}))
    assert [h.clans[0].best_attempts for h in ga.history] == [2, 2, 2]


def test_a_child_that_takes_over_starts_its_pool_afresh():
    ga = run_to_end(ClanGA(small(selection='pooled', n_generations=1), 'run'),
                    fixed_times({0: [3.0, 3.0], 1: [1.0, 1.0], 2: [2.0, 2.0]}))
    assert ga.history[0].clans[0].child_took_over
    assert ga.history[0].clans[0].best_attempts == 2


def test_lcb_lets_a_child_take_over_only_when_clearly_better():
    # In generation 1 the parent has 4 pooled attempts, the child 2 that are 0.1 s faster
    # on average: within noise. The paper and pooled means take it; the bound (z = 2) not.
    times = {0: [2.0, 2.4], 1: [1.9, 2.3], 2: [9.0, 9.0]}

    def evaluate(attempt):
        member = attempt.trial.member if attempt.trial.generation > 0 else \
            {0: 0, 1: 2, 2: 2}[attempt.trial.member]
        return AttemptResult(Outcome.SUCCESS, times[member][attempt.repeat])

    took_over = {}
    for selection in ('paper', 'pooled', 'lcb'):
        ga = run_to_end(ClanGA(small(selection=selection, lcb_z=2.0, n_generations=2), 'run'),
                        evaluate)
        took_over[selection] = ga.history[1].clans[0].child_took_over
    assert took_over == {'paper': True, 'pooled': True, 'lcb': False}


def test_natural_score_sd_is_the_root_mean_within_member_variance():
    scores = np.array([[[0.5, 0.7], [0.1, 0.1]]])
    assert natural_score_sd(scores) == pytest.approx(np.sqrt((0.02 + 0.0) / 2))


def test_on_a_cliff_the_lower_bound_with_common_offsets_delivers_a_truly_faster_answer():
    # The winner's curse: the paper's protocol picks genes past the cliff that were lucky
    # in 3 attempts. Mean true expected time over 12 seeds (grandparent 2.6 s, optimum 2.0 s).
    def true_time_of_answer(**options):
        return np.mean([true_expected_time_s(run_to_end(
            ClanGA(config(seed=seed, **options), 'run'), cliff).best_genes[0])
            for seed in range(12)])

    paper = true_time_of_answer()
    robust = true_time_of_answer(selection='lcb', lcb_z=2.0, common_offsets=True)
    assert robust < paper - 1.0


@pytest.mark.parametrize('options, words', [({'selection': 'best'}, 'selection must be one of'),
                                            ({'lcb_z': -1.0}, 'lcb_z must be')])
def test_selection_options_are_checked(options, words):
    with pytest.raises(ConfigError, match=words):
        config(**options)


def test_a_paper_run_stores_the_config_it_stored_before_the_options():
    assert 'selection' not in config().to_dict() and 'lcb_z' not in config().to_dict()
    stored = config(selection='lcb', lcb_z=2.0).to_dict()
    assert stored['selection'] == 'lcb' and stored['lcb_z'] == 2.0
    assert GAConfig.from_dict(stored).selection == 'lcb'


def racing(**overrides):
    return new_optimizer(config(selection='racing', lcb_z=1.0, **overrides), 'run')


def test_racing_spends_the_clans_budget_adaptively_and_stops_members_clearly_behind():
    ga = racing(n_generations=1)
    told = {}
    while not ga.done:
        for attempt in ga.pending_attempts():
            ga.tell(attempt.key, cliff(attempt))
            key = (attempt.trial.clan, attempt.trial.member)
            told[key] = told.get(key, 0) + 1
    for clan in range(4):
        counts = [told[(clan, m)] for m in range(11)]
        assert sum(counts) <= 11 * 3
        assert min(counts) == 2      # ceil(R / 2): out after the first round
        assert max(counts) > 2       # contenders raced on
    assert max(told.values()) > 3    # the saved attempts went to contenders


def test_racing_gives_the_same_run_whatever_the_order_of_results():
    def run_in(order_seed):
        ga, rng = racing(n_generations=3), np.random.default_rng(order_seed)
        while not ga.done:
            pending = ga.pending_attempts()
            for i in rng.permutation(len(pending)):
                ga.tell(pending[i].key, cliff(pending[i]))
        return [h.to_dict() for h in ga.history]

    assert run_in(1) == run_in(2)


def test_racing_resumes_from_stored_attempts_to_the_identical_run(tmp_path):
    with TrialStore(tmp_path / 'trials.db', synchronous='NORMAL') as store:
        whole = run(store, 'whole', config(selection='racing', n_generations=3),
                    cliff).ga
        told = []

        def crash_after_50(attempt):
            if len(told) == 50:
                raise KeyboardInterrupt
            told.append(attempt.key)
            return cliff(attempt)

        with pytest.raises(KeyboardInterrupt):
            run(store, 'cut', config(selection='racing', n_generations=3), crash_after_50)
        resumed = run(store, 'cut', config(selection='racing', n_generations=3), cliff)
    assert resumed.replayed == 50
    assert [h.to_dict() for h in resumed.ga.history] == [h.to_dict() for h in whole.history]
