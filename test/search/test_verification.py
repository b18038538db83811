"""Verification before any answer: fresh common offsets, the paired test, the answer rule."""

import numpy as np
import pytest

from helpers.synthetic_objectives import cliff, true_expected_time_s
from masl_ros.runs.runner import Driver, run
from masl_ros.search.gene_space import GAConfig
from masl_ros.search.scoring import Scoring
from masl_ros.search.verification import (candidate_set, GRANDPARENT, judge, MODEL_BEST,
                                          PREVIOUS_ANSWER, verification_seed, VERIFY,
                                          VerifySettings)
from masl_ros.store import RunConfigMismatch, TrialStore
from masl_ros.studies.held_out import held_out_seeds
from masl_ros.trial import attempt_seed, AttemptResult, Outcome

CLIFF = GAConfig(lo=[0.0], hi=[1.0], mutable=[True], sigma0=[0.15], grandparent=[0.2],
                 n_clans=4, n_children=10, n_repeats=3, n_generations=6, seed=0)
SETTINGS = VerifySettings(repeats=20)


class Crash(Exception):
    """The simulated kill."""


class Counting:
    """The cliff, counting evaluations and crashing after ``crash_after`` of them."""

    def __init__(self, crash_after=None):
        self.crash_after = crash_after
        self.keys = []

    def __call__(self, attempt):
        if self.crash_after is not None and len(self.keys) == self.crash_after:
            raise Crash
        self.keys.append(attempt.key)
        return cliff(attempt)


@pytest.fixture
def store(tmp_path):
    with TrialStore(tmp_path / 'trials.db', synchronous='NORMAL') as s:
        yield s


def cliff_config(seed):
    return GAConfig.from_dict({**CLIFF.to_dict(), 'seed': seed})


def test_verification_offsets_are_common_fresh_and_disjoint_from_search_and_held_out():
    seeds = {verification_seed(0, 5, r) for r in range(20)}
    assert len(seeds) == 20
    search = {attempt_seed(0, g, c, m, r) for g in range(6) for c in range(4)
              for m in range(11) for r in range(3)}
    assert not seeds & search
    assert not seeds & set(held_out_seeds(100, root=0).tolist())
    assert verification_seed(0, 5, 0) != verification_seed(0, 4, 0)


@pytest.mark.parametrize('every, points', [(0, (9,)), (3, (2, 5, 8, 9)), (5, (4, 9)),
                                           (10, (9,))])
def test_verification_points_are_every_n_generations_and_always_the_last(every, points):
    assert VerifySettings(every=every).points(10) == points


def test_a_verification_set_leads_with_the_grandparent_and_holds_each_sequence_once():
    labels, genes = candidate_set([0.2], [[0.2], [0.4], [0.4]], [(MODEL_BEST, [0.5])])
    assert labels == (f'{GRANDPARENT} = clan 0 parent', 'clan 1 parent = clan 2 parent',
                      MODEL_BEST)
    np.testing.assert_array_equal(np.array(genes).ravel(), [0.2, 0.4, 0.5])


def _judge(scores):
    scores = np.asarray(scores, dtype=float)
    n = len(scores)
    return judge(0, [GRANDPARENT] + [f'clan {i}' for i in range(n - 1)],
                 [np.array([float(i)]) for i in range(n)], scores, 10.0 * (1.0 - scores),
                 np.ones_like(scores, dtype=bool), np.zeros(n), alpha=0.05)


def test_a_candidate_clearly_better_than_the_grandparent_is_the_answer():
    rng = np.random.default_rng(0)
    base = 0.8 + 0.02 * rng.normal(size=20)
    verdict = _judge([base, base + 0.05, base + 0.01 * rng.normal(size=20)])
    assert verdict.answer == verdict.best == 1 and verdict.recommended
    assert verdict.candidates[1].p_value < 0.05 / 2
    assert 'recommended' in verdict.reason


def test_a_best_mean_within_noise_is_not_recommended_and_the_grandparent_stays():
    rng = np.random.default_rng(1)
    scores = 0.8 + 0.1 * rng.normal(size=(4, 20))
    scores[2] = scores[0] + 0.01 + 0.1 * rng.normal(size=20)
    verdict = _judge(scores)
    assert verdict.best != 0 and verdict.answer == 0 and not verdict.recommended
    assert 'the grandparent stays' in verdict.reason and 'p = ' in verdict.reason
    np.testing.assert_array_equal(verdict.answer_genes, [0.0])


def test_the_grandparent_stays_when_nothing_has_a_higher_verified_mean():
    scores = np.full((3, 20), 0.5)
    scores[0] += 0.1
    verdict = _judge(scores)
    assert verdict.answer == verdict.best == 0
    assert 'no candidate beats the grandparent' in verdict.reason


def test_verification_attempts_are_stored_with_their_role_and_counted_in_the_budget(store):
    outcome = run(store, 'r', CLIFF, Counting(), verify=SETTINGS)
    driver = outcome.driver
    rows = store.attempts('r')
    verify_rows = [a for a in rows if a.attempt.trial.role == VERIFY]
    n_candidates = len(driver.verdict.candidates)
    assert len(verify_rows) == n_candidates * 20
    assert len(rows) == CLIFF.n_attempts + len(verify_rows) <= driver.n_attempts
    # Every candidate saw the same 20 offsets.
    seeds = {c: sorted(a.attempt.seed for a in verify_rows if a.attempt.trial.member == c)
             for c in range(n_candidates)}
    assert all(s == seeds[0] for s in seeds.values())


def test_on_the_cliff_no_answer_is_worse_than_the_grandparent_though_the_ga_best_often_is(
        store):
    # The GA's own best (the winner's curse) is past the cliff in most seeds; verification
    # keeps the grandparent (2.6 s) unless a candidate is better with confidence.
    grandparent_s = true_expected_time_s(0.2)
    answers, ga_bests = [], []
    for seed in range(8):
        outcome = run(store, f'r{seed}', cliff_config(seed), Counting(), verify=SETTINGS)
        answers.append(true_expected_time_s(outcome.driver.answer[0]))
        ga_bests.append(true_expected_time_s(outcome.ga.best_genes[0]))
    assert max(answers) <= grandparent_s + 0.2
    assert sum(t > grandparent_s + 0.2 for t in ga_bests) >= 4


@pytest.mark.parametrize('crash_after', [CLIFF.n_attempts - 1, CLIFF.n_attempts + 7])
def test_a_run_killed_before_or_during_verification_resumes_to_the_identical_verdict(
        store, crash_after):
    reference = run(store, 'whole', CLIFF, Counting(), verify=SETTINGS).driver.verdict
    with pytest.raises(Crash):
        run(store, 'cut', CLIFF, Counting(crash_after), verify=SETTINGS)
    second = Counting()
    resumed = run(store, 'cut', CLIFF, second, verify=SETTINGS)
    assert len(second.keys) == len(store.attempts('whole')) - crash_after
    assert resumed.driver.verdict.to_dict() == reference.to_dict()
    assert store.verdicts('cut') == store.verdicts('whole')
    assert store.verdicts('cut')[-1] == reference.to_dict()


def test_a_resume_with_other_verification_settings_is_refused(store):
    run(store, 'r', CLIFF, Counting(), verify=SETTINGS)
    with pytest.raises(RunConfigMismatch, match='verify.repeats'):
        Driver(store, 'r', CLIFF, verify=VerifySettings(repeats=10))


def test_the_model_adds_its_best_predicted_sequence_and_can_rank_the_candidates(store):
    def prefer_half(genes):   # a model that knows the optimum (0.5)
        return -np.abs(np.asarray(genes)[:, 0] - 0.5)

    outcome = run(store, 'r', CLIFF, Counting(), verify=SETTINGS, predict_scores=prefer_half,
                  rank_by_model=True)
    verdict = outcome.driver.verdict
    labels = [c.label for c in verdict.candidates]
    assert any(MODEL_BEST in label for label in labels)
    best_predicted = max(range(len(labels)),
                         key=lambda i: -abs(verdict.candidates[i].genes[0] - 0.5))
    assert verdict.best == best_predicted and 'model prediction' in verdict.reason


def test_an_unreachable_model_leaves_verification_to_the_verified_means(store):
    def broken(genes):
        raise TimeoutError('no model')

    outcome = run(store, 'r', CLIFF, Counting(), verify=SETTINGS, predict_scores=broken,
                  rank_by_model=True)
    verdict = outcome.driver.verdict
    assert not any(MODEL_BEST in c.label for c in verdict.candidates)
    assert 'verified mean' in verdict.reason


@pytest.mark.parametrize('values, words', [({'repeats': 1}, 'repeats'),
                                           ({'every': -1}, 'every'),
                                           ({'alpha': 1.5}, 'alpha')])
def test_verification_settings_are_checked(values, words):
    with pytest.raises(ValueError, match=words):
        VerifySettings(**values)


def test_a_failed_verification_attempt_counts_as_t_max():
    scoring = Scoring(1.0, 10.0, 50.0)
    from masl_ros.search.verification import Verification
    v = Verification('r', 0, 0, VerifySettings(repeats=2), scoring, labels=[GRANDPARENT],
                     genes=[np.array([0.2])])
    a, b = v.pending_attempts()
    v.tell(a.key, AttemptResult(Outcome.SUCCESS, 2.0))
    verdict = v.tell(b.key, AttemptResult(Outcome.FORCE_LIMIT, 0.1))
    assert verdict.candidates[0].expected_time_s == pytest.approx(6.0)


KEEP = VerifySettings(repeats=20, every=2, keep_answer=True)


def test_with_keep_answer_each_point_verifies_the_last_recommended_answer_again(store):
    verdicts = run(store, 'r', CLIFF, Counting(), verify=KEEP).driver.verifications
    ordered = [verdicts[g].verdict for g in sorted(verdicts)]
    followed = [(b, a) for b, a in zip(ordered, ordered[1:]) if b.recommended]
    assert followed   # the cliff has points that recommend a candidate
    for before, after in followed:
        kept = [c for c in after.candidates if np.array_equal(c.genes, before.answer_genes)]
        assert len(kept) == 1 and PREVIOUS_ANSWER in kept[0].label


@pytest.mark.parametrize('crash_after', [CLIFF.n_attempts // 2, CLIFF.n_attempts + 30])
def test_a_keep_answer_run_resumes_to_the_identical_verdicts(store, crash_after):
    run(store, 'whole', CLIFF, Counting(), verify=KEEP)
    with pytest.raises(Crash):
        run(store, 'cut', CLIFF, Counting(crash_after), verify=KEEP)
    run(store, 'cut', CLIFF, Counting(), verify=KEEP)
    assert store.verdicts('cut') == store.verdicts('whole')


def test_keep_answer_is_stored_only_when_set():
    assert 'keep_answer' not in VerifySettings().to_dict()
    assert KEEP.to_dict()['keep_answer'] is True
