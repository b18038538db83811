"""The clan GA: Eqs. (1)-(3) in the loop, selection, ask/tell and determinism."""

import numpy as np
import pytest

from masl_ros.search.gene_space import GAConfig
from masl_ros.search.optimizers.clan_ga import ClanGA
from masl_ros.trial import (attempt_seed, AttemptKey, AttemptResult, Outcome, parse_trial_id,
                            trial_id_of)

TARGET = np.array([0.3, -0.2, 0.0])


def config(**overrides):
    values = {'lo': [-1.0, -1.0, 0.0], 'hi': [1.0, 1.0, 0.0], 'mutable': [True, True, False],
              'sigma0': [0.3, 0.3, 0.0], 'grandparent': [-0.5, 0.5, 0.0], 'n_clans': 3,
              'n_children': 4, 'n_repeats': 2, 'n_generations': 5, 'lambda_s': 1.0,
              'lambda_f': 0.8, 'beta': 1.0, 't_max_s': 10.0, 'f_max_n': 50.0, 'seed': 11}
    values.update(overrides)
    return GAConfig(**values)


def bowl(attempt):
    """Evaluate a noisy bowl around TARGET: time grows with distance; noise fixed by the seed."""
    noise = np.random.default_rng(attempt.seed).normal(0.0, 0.05)
    time_s = 1.0 + 4.0 * float(np.sum((attempt.genes - TARGET) ** 2)) + noise
    return AttemptResult(Outcome.SUCCESS, time_s=time_s)


def run_to_end(ga, evaluate=bowl, order=None):
    while not ga.done:
        attempts = ga.pending_attempts()
        if order is not None:
            attempts = [attempts[i] for i in order.permutation(len(attempts))]
        for attempt in attempts:
            ga.tell(attempt.key, evaluate(attempt))
    return ga


def fixed_times(times_by_member):
    """Evaluate every clan's member m with repeat times ``times_by_member[m]``."""
    def evaluate(attempt):
        times_s = times_by_member[attempt.trial.member]
        return AttemptResult(Outcome.SUCCESS, times_s[attempt.repeat])
    return evaluate


def test_attempt_count_of_a_run_is_clans_x_members_x_repeats_x_generations():
    ga = ClanGA(config(), 'run')
    told = 0
    while not ga.done:
        for attempt in ga.pending_attempts():
            ga.tell(attempt.key, bowl(attempt))
            told += 1
    assert told == 3 * (4 + 1) * 2 * 5 == ga.config.n_attempts
    assert len(ga.history) == 5


def test_each_generation_reevaluates_the_parent_as_member_zero():
    ga = ClanGA(config(), 'run')
    for attempt in ga.pending_attempts():
        ga.tell(attempt.key, bowl(attempt))
    parents = [t for t in ga.plan if t.member == 0]
    assert [t.role for t in parents] == ['parent'] * 3
    for trial in parents:
        np.testing.assert_array_equal(trial.genes, ga.parents[trial.clan])


def test_children_are_in_bounds_and_differ_only_on_mutable_elements():
    ga = ClanGA(config(sigma0=[2.0, 2.0, 0.0]), 'run')
    children = np.array([t.genes for t in ga.plan if t.role == 'child'])
    assert np.all(children >= -1.0) and np.all(children <= 1.0)
    np.testing.assert_array_equal(children[:, 2], 0.0)


def test_selection_picks_the_best_mean_not_the_best_single_attempt():
    # member 2 has the single best attempt, member 3 the best mean (times in s).
    times = {0: [5.0, 5.0], 1: [6.0, 6.0], 2: [1.0, 9.0], 3: [3.0, 3.5], 4: [8.0, 8.0]}
    ga = ClanGA(config(), 'run')
    plan = ga.plan
    for attempt in ga.pending_attempts():
        ga.tell(attempt.key, fixed_times(times)(attempt))
    summary = ga.history[-1]
    for clan in summary.clans:
        assert clan.best_member == 3 and clan.child_took_over
        assert clan.best_mean_score == pytest.approx(1.0 - 3.25 / 10.0)
        np.testing.assert_array_equal(ga.parents[clan.clan],
                                      [t.genes for t in plan if t.clan == clan.clan][3])


def test_sigma_shrinks_by_lambda_f_exactly_when_the_parent_stays():
    ga = ClanGA(config(), 'run')
    sigma0 = ga.sigmas
    # A tie with the parent keeps the parent.
    stays = fixed_times({m: [2.0, 2.0] for m in range(5)})
    for attempt in ga.pending_attempts():
        ga.tell(attempt.key, stays(attempt))
    assert not any(c.child_took_over for c in ga.history[-1].clans)
    np.testing.assert_allclose(ga.sigmas, 0.8 * sigma0)
    np.testing.assert_array_equal(ga.parents, np.tile(config().grandparent, (3, 1)))
    better_child = fixed_times({0: [2.0, 2.0], 1: [2.0, 1.9], 2: [3, 3], 3: [3, 3], 4: [3, 3]})
    for attempt in ga.pending_attempts():
        ga.tell(attempt.key, better_child(attempt))
    assert all(c.child_took_over for c in ga.history[-1].clans)
    np.testing.assert_allclose(ga.sigmas, 0.8 * sigma0)  # lambda_s = 1


def test_lambda_s_applies_on_child_succession():
    ga = ClanGA(config(lambda_s=0.5), 'run')
    for attempt in ga.pending_attempts():
        ga.tell(attempt.key, fixed_times({0: [5, 5], 1: [1, 1], 2: [5, 5], 3: [5, 5],
                                          4: [5, 5]})(attempt))
    np.testing.assert_allclose(ga.sigmas, 0.5 * np.tile([0.3, 0.3, 0.0], (3, 1)))


def test_failed_attempts_score_zero_and_count_as_t_max_in_mean_time():
    ga = ClanGA(config(), 'run')
    for attempt in ga.pending_attempts():
        ga.tell(attempt.key, AttemptResult(Outcome.FORCE_LIMIT, time_s=0.4))
    clan = ga.history[-1].clans[0]
    assert clan.parent_mean_score == 0.0
    assert clan.parent_mean_time_s == 10.0 and clan.best_success_rate == 0.0


def test_arrival_order_does_not_change_anything():
    in_order = run_to_end(ClanGA(config(), 'run'))
    shuffled = run_to_end(ClanGA(config(), 'run'), order=np.random.default_rng(5))
    np.testing.assert_array_equal(in_order.parents, shuffled.parents)
    np.testing.assert_array_equal(in_order.sigmas, shuffled.sigmas)
    assert [s.to_dict() for s in in_order.history] == [s.to_dict() for s in shuffled.history]


def test_same_seed_and_results_give_the_same_genes_and_another_seed_does_not():
    first = run_to_end(ClanGA(config(), 'run'))
    again = run_to_end(ClanGA(config(), 'run'))
    other = run_to_end(ClanGA(config(seed=12), 'run'))
    np.testing.assert_array_equal(first.parents, again.parents)
    assert not np.array_equal(first.parents, other.parents)


def test_the_ga_improves_on_a_bowl():
    ga = run_to_end(ClanGA(config(n_generations=12), 'run'))
    first, last = ga.history[0].best_clan, ga.history[-1].best_clan
    assert last.best_mean_time_s < first.parent_mean_time_s - 0.5


def test_a_generations_draws_are_fixed_before_any_result_arrives():
    ga = ClanGA(config(), 'run')
    before = [a.genes.copy() for a in ga.attempts()]
    half = ga.pending_attempts()[:7]
    for attempt in half:
        ga.tell(attempt.key, bowl(attempt))
    after = [a.genes for a in ga.attempts()]
    np.testing.assert_array_equal(before, after)
    assert len(ga.pending_attempts()) == len(before) - 7


def test_attempt_identity_and_seed_are_deterministic_and_distinct():
    attempts = ClanGA(config(), 'run').attempts()
    again = ClanGA(config(), 'run').attempts()
    assert [a.key for a in attempts] == [a.key for a in again]
    assert [a.seed for a in attempts] == [a.seed for a in again]
    assert len({a.seed for a in attempts}) == len(attempts)
    assert attempts[3].seed == attempt_seed(11, *parse_trial_id(attempts[3].trial_id),
                                            attempts[3].repeat)


def test_trial_ids_round_trip_and_bad_ones_are_refused():
    assert parse_trial_id(trial_id_of(12, 3, 7)) == (12, 3, 7)
    with pytest.raises(ValueError, match='not of the form'):
        parse_trial_id('12-3-7')


@pytest.mark.parametrize('key, message', [
    (AttemptKey('other', 'g0-c0-m0', 0), "belongs to run 'other'"),
    (AttemptKey('run', 'g1-c0-m0', 0), 'generation 0 is open'),
    (AttemptKey('run', 'g0-c9-m0', 0), 'outside 3 clans'),
    (AttemptKey('run', 'g0-c0-m0', 2), 'outside 3 clans'),
])
def test_unknown_attempts_are_refused(key, message):
    ga = ClanGA(config(), 'run')
    with pytest.raises(ValueError, match=message):
        ga.tell(key, AttemptResult(Outcome.SUCCESS, 1.0))


def test_an_attempt_is_told_once():
    ga = ClanGA(config(), 'run')
    key = ga.attempts()[0].key
    ga.tell(key, AttemptResult(Outcome.SUCCESS, 1.0))
    with pytest.raises(ValueError, match='already told'):
        ga.tell(key, AttemptResult(Outcome.SUCCESS, 1.0))


class Refusing:
    """A strategy that must not be asked (the plan is stored)."""

    def choose(self, *args):
        raise AssertionError('asked for children of a stored generation')


def test_a_stored_plan_is_used_instead_of_drawing_again():
    original = ClanGA(config(), 'run')
    planned = {t.trial_id: t for t in original.plan}
    resumed = ClanGA(config(), 'run', strategy=Refusing(), planned=planned)
    np.testing.assert_array_equal([t.genes for t in resumed.plan],
                                  [t.genes for t in original.plan])


def test_a_stored_plan_from_another_config_is_refused():
    planned = {t.trial_id: t for t in ClanGA(config(grandparent=[0.1, 0.1, 0.0]), 'run').plan}
    with pytest.raises(ValueError, match='does not belong to this config'):
        ClanGA(config(), 'run', planned=planned)


def seeds_by_member(ga):
    """Return ``{(clan, member): [seed of repeat 0, 1, ...]}`` of the open generation."""
    seeds = {}
    for attempt in ga.attempts():
        seeds.setdefault((attempt.trial.clan, attempt.trial.member), []).append(attempt.seed)
    return seeds


def test_with_common_offsets_every_member_of_a_clan_generation_sees_the_same_seeds():
    ga = ClanGA(config(common_offsets=True), 'run')
    first = seeds_by_member(ga)
    for clan in range(3):
        assert all(first[clan, m] == first[clan, 0] for m in range(5))
    assert first[0, 0] != first[1, 0] != first[2, 0]
    assert len(set(first[0, 0])) == 2  # the R repeats still differ from each other
    for attempt in ga.pending_attempts():
        ga.tell(attempt.key, bowl(attempt))
    second = seeds_by_member(ga)
    assert all(set(second[c, 0]).isdisjoint(first[c, 0]) for c in range(3))


def test_without_common_offsets_every_member_draws_its_own_seeds():
    seeds = seeds_by_member(ClanGA(config(), 'run'))
    for clan in range(3):
        assert len({s for m in range(5) for s in seeds[clan, m]}) == 5 * 2


def test_common_offsets_do_not_change_the_attempt_count():
    ga = ClanGA(config(common_offsets=True), 'run')
    told = 0
    while not ga.done:
        for attempt in ga.pending_attempts():
            ga.tell(attempt.key, bowl(attempt))
            told += 1
    assert told == 3 * (4 + 1) * 2 * 5 == config().n_attempts


def test_common_offsets_are_stored_when_on_and_the_paper_protocol_is_stored_as_before():
    assert 'common_offsets' not in config().to_dict()  # runs stored before the option resume
    assert config(common_offsets=True).to_dict()['common_offsets'] is True
    assert GAConfig.from_dict(config(common_offsets=True).to_dict()).common_offsets is True
    with pytest.raises(ValueError, match='common_offsets must be true or false'):
        config(common_offsets=1)
