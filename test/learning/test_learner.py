"""The model node's memory: attempts logged once, refit policies, answers before and after fits."""

import threading

import numpy as np
import pytest

from masl_ros.learning import learner as learner_module
from masl_ros.learning.learner import EVERY_GENERATION, EVERY_N_SEQUENCES, Learner, NotTrained
from masl_ros.learning.network import PerformanceModel
from masl_ros.search.scoring import Scoring
from masl_ros.trial import AttemptKey, AttemptResult, Outcome

LO = np.array([1.0, 0.0, 0.5, 2.0])
HI = np.array([1.0, 10.0, 1.5, 6.0])  # element 0 is constant
MUTABLE = [False, True, True, True]
SCORING = Scoring(beta=1.0, t_max_s=10.0, f_max_n=50.0)


def small_model(lo, hi):
    return PerformanceModel(lo, hi, hidden_layer_sizes=(8,), max_epochs=300, random_state=0)


def make_learner(**kwargs):
    return Learner(LO, HI, MUTABLE, SCORING, small_model, **kwargs)


def key(n, repeat=0, run_id='run'):
    return AttemptKey(run_id, f'g0-c0-m{n}', repeat)


def genes(n):
    """Return a distinct in-bounds gene sequence for each ``n``."""
    return np.array([1.0, n % 11, 0.5 + (n % 7) / 7, 2.0 + (n % 5)])


def success(time_s):
    return AttemptResult(Outcome.SUCCESS, time_s=time_s, mean_force_n=5.0)


def log_sequences(learner, n, repeats=1, generation=-1, start=0, run_id='run'):
    for i in range(start, start + n):
        for r in range(repeats):
            learner.add(key(i, r, run_id), genes(i), success(1.0 + 0.3 * i + 0.1 * r),
                        generation)


def test_an_attempt_seen_twice_is_logged_once():
    learner = make_learner()
    assert learner.add(key(1), genes(1), success(2.0)) is True
    assert learner.add(key(1), genes(1), success(2.0)) is False
    assert (learner.n_attempts, learner.n_sequences) == (1, 1)


def test_an_attempt_a_full_cell_handed_back_unrun_is_not_learnt_and_its_real_result_is():
    learner = make_learner()
    busy = AttemptResult(Outcome.BUSY, detail='cell a queue full (1 attempts waiting)')
    assert learner.add(key(1), genes(1), busy) is False
    assert learner.add(key(1), genes(1), success(2.0)) is True
    assert (learner.n_attempts, learner.n_sequences) == (1, 1)


def test_repeats_of_one_sequence_count_as_attempts_not_sequences():
    learner = make_learner()
    log_sequences(learner, 2, repeats=3)
    assert (learner.n_attempts, learner.n_sequences) == (6, 2)
    np.testing.assert_array_equal(learner.training_set().count, [3, 3])


def test_the_training_set_holds_the_mean_eq3_score_of_each_sequence():
    learner = make_learner()
    learner.add(key(1, 0), genes(1), success(2.0))
    learner.add(key(1, 1), genes(1), success(4.0))
    learner.add(key(2, 0), genes(2), AttemptResult(Outcome.TIMEOUT, time_s=10.0))
    data = learner.training_set()
    np.testing.assert_allclose(data.mean, [(0.8 + 0.6) / 2, 0.0])  # 1 - t / t_max; failure 0


@pytest.mark.parametrize('bad, message', [
    (np.ones(3), '4 genes per sequence'),
    (np.array([1.0, 11.0, 1.0, 3.0]), 'element 1 is 11.0, allowed [0.0, 10.0]'),
    (np.array([1.0, np.nan, 1.0, 3.0]), 'must be finite'),
    (np.array([[1.0, 5.0, 1.0, 3.0]] * 2), 'one gene sequence'),
])
def test_unusable_genes_raise_naming_the_problem_and_log_nothing(bad, message):
    learner = make_learner()
    with pytest.raises(ValueError, match=message.replace('[', r'\[').replace(']', r'\]')):
        learner.add(key(1), bad, success(2.0))
    assert (learner.n_attempts, learner.n_sequences) == (0, 0)
    assert learner.add(key(1), genes(1), success(2.0)) is True  # the key was not used up


@pytest.mark.parametrize('settings, message', [
    ({'refit_policy': 'hourly'}, 'refit_policy'),
    ({'refit_every': 0}, 'refit_every must be an integer >= 1'),
    ({'min_sequences': 0}, 'min_sequences must be an integer >= 1'),
])
def test_bad_refit_settings_are_named(settings, message):
    with pytest.raises(ValueError, match=message):
        make_learner(**settings)


def test_no_fit_is_due_before_min_sequences_distinct_sequences():
    learner = make_learner(min_sequences=3)
    log_sequences(learner, 2, repeats=4)
    assert not learner.due()
    log_sequences(learner, 1, start=2)
    assert learner.due()


def test_every_n_sequences_is_due_again_after_refit_every_new_sequences():
    learner = make_learner(refit_policy=EVERY_N_SEQUENCES, refit_every=3, min_sequences=2)
    log_sequences(learner, 2)
    learner.refit()
    log_sequences(learner, 2, start=2)
    log_sequences(learner, 2, repeats=3, start=2)  # repeats are not new sequences
    assert not learner.due()
    log_sequences(learner, 1, start=4)
    assert learner.due()
    learner.refit()
    assert not learner.due()


def test_every_generation_is_due_when_a_later_generation_is_logged():
    learner = make_learner(refit_policy=EVERY_GENERATION, min_sequences=2)
    log_sequences(learner, 5, generation=0)
    learner.refit()
    log_sequences(learner, 20, generation=0, start=5)  # more of the same generation
    assert not learner.due()
    log_sequences(learner, 1, generation=1, start=25)
    assert learner.due()
    learner.refit()
    log_sequences(learner, 1, generation=0, start=26)  # a late result of an older generation
    assert not learner.due()


def test_every_generation_is_due_again_when_a_second_run_starts_from_generation_0():
    # One model node serves run after run: each run numbers its generations from 0.
    learner = make_learner(refit_policy=EVERY_GENERATION, min_sequences=2)
    for generation in range(3):
        log_sequences(learner, 5, generation=generation, start=5 * generation, run_id='first')
    learner.refit()
    log_sequences(learner, 5, generation=0, start=15, run_id='second')
    assert learner.due()
    learner.refit()
    assert learner.fit.data.n_sequences == 20
    log_sequences(learner, 5, generation=1, start=20, run_id='second')
    assert learner.due()


def test_an_attempt_run_by_hand_never_makes_a_generation_fit_due():
    learner = make_learner(refit_policy=EVERY_GENERATION, min_sequences=2)
    log_sequences(learner, 5, generation=0)
    learner.refit()
    log_sequences(learner, 5, start=5, run_id='manual')   # generation -1: not the GA's
    assert not learner.due()


def test_fits_stopped_by_the_epoch_cap_are_counted():
    capped = Learner(LO, HI, MUTABLE, SCORING, lambda lo, hi: PerformanceModel(
        lo, hi, hidden_layer_sizes=(8,), max_epochs=1, random_state=0), min_sequences=2)
    log_sequences(capped, 5)
    capped.refit()
    capped.refit()
    assert capped.n_unconverged_fits == 2


def test_untrained_predict_and_quality_say_how_much_is_logged():
    learner = make_learner(min_sequences=5)
    log_sequences(learner, 2, repeats=3)
    for ask in (lambda: learner.predict(genes(1)), learner.quality):
        with pytest.raises(NotTrained, match='6 attempts on 2 sequences logged, 5 sequences'):
            ask()


def test_refit_with_nothing_logged_is_refused():
    with pytest.raises(NotTrained, match='no attempts logged'):
        make_learner().refit()


def test_after_a_refit_predict_returns_one_score_per_candidate():
    learner = make_learner(min_sequences=5)
    log_sequences(learner, 8, repeats=2)
    fit = learner.refit()
    assert (fit.data.n_sequences, fit.data.n_attempts) == (8, 16)
    scores = learner.predict(np.array([genes(i) for i in range(30)]))
    assert scores.shape == (30,)
    assert np.all(np.isfinite(scores))


def test_attempts_logged_after_a_refit_do_not_change_its_answers():
    learner = make_learner(min_sequences=5)
    log_sequences(learner, 6, repeats=2)
    learner.refit()
    before = learner.predict(genes(3))
    log_sequences(learner, 5, repeats=2, start=6)
    np.testing.assert_array_equal(learner.predict(genes(3)), before)
    assert learner.fit.data.n_sequences == 6


def test_quality_defaults_to_a_surface_through_the_best_mean_sequence(monkeypatch):
    learner = make_learner(min_sequences=2)
    log_sequences(learner, 6, repeats=2)  # time grows with i: sequence 0 scores best
    learner.refit()
    references = []
    real = learner_module.assess_quality

    def spy(predict, data, lo, hi, mutable, reference, **kwargs):
        references.append(np.asarray(reference))
        return real(predict, data, lo, hi, mutable, reference, **kwargs)

    monkeypatch.setattr(learner_module, 'assess_quality', spy)
    default = learner.quality()
    empty = learner.quality(reference=[])
    explicit = learner.quality(reference=genes(4))
    np.testing.assert_array_equal(references[0], genes(0))
    np.testing.assert_array_equal(references[1], genes(0))
    np.testing.assert_array_equal(references[2], genes(4))
    assert default.quality == empty.quality
    assert default.n_sequences == explicit.n_sequences == 6


def test_a_request_naming_min_attempts_waits_for_them_and_fits_on_them():
    learner = make_learner(min_sequences=3)
    log_sequences(learner, 3, repeats=2)
    learner.refit()
    late = threading.Timer(0.2, log_sequences, (learner, 2), {'repeats': 2, 'start': 3})
    late.start()
    scores = learner.predict([genes(9)], run_id='run', min_attempts=10, timeout_s=10.0)
    late.join()
    assert scores.shape == (1,)
    assert learner.run_fit('run').run_attempts == {'run': 10}


def test_a_request_whose_attempts_never_arrive_is_refused_with_the_counts():
    learner = make_learner(min_sequences=3)
    log_sequences(learner, 3, repeats=2)
    with pytest.raises(NotTrained, match="has 6 of the 8 attempts of run 'run'"):
        learner.predict([genes(9)], run_id='run', min_attempts=8, timeout_s=0.05)


def test_the_same_attempts_in_another_arrival_order_give_the_same_model():
    attempts = [(key(i, r), genes(i), success(1.0 + 0.3 * i + 0.1 * r))
                for i in range(6) for r in range(2)]
    predictions = []
    for order in (attempts, attempts[::-1]):
        learner = make_learner(min_sequences=3)
        for attempt in order:
            learner.add(*attempt)
        predictions.append(learner.predict([genes(9), genes(10)], run_id='run',
                                           min_attempts=12))
    np.testing.assert_array_equal(predictions[0], predictions[1])


def test_predictions_far_outside_the_data_stay_inside_the_score_range():
    learner = make_learner(min_sequences=3)
    for i in range(6):   # the score falls from 0.98 to 0.03 as element 1 goes 0 -> 5
        learner.add(key(i), genes(i), success(0.2 + 1.9 * i))
    learner.refit()
    corners = np.array([[1.0, a, b, c] for a in (0.0, 10.0) for b in (0.5, 1.5)
                        for c in (2.0, 6.0)])
    raw = learner.fit.model.predict(corners)
    assert np.any((raw < 0.0) | (raw > 1.0))   # the network itself extrapolates past them
    scores = learner.predict(corners)
    assert np.all((scores >= 0.0) & (scores <= 1.0))
    np.testing.assert_allclose(scores, np.clip(raw, 0.0, 1.0))


def test_a_run_pinned_request_is_answered_from_that_runs_attempts_only():
    alone = make_learner(min_sequences=3)
    crowded = make_learner(min_sequences=3)
    for learner in (alone, crowded):
        log_sequences(learner, 6, repeats=2, run_id='assisted')
    log_sequences(crowded, 5, start=6, run_id='other run')
    log_sequences(crowded, 5, start=11, run_id='')   # RunAttempt calls made by hand
    crowded.refit()   # a background fit on everything: not the one a pinned request uses
    candidates = [genes(20), genes(21), genes(22)]
    np.testing.assert_array_equal(
        crowded.predict(candidates, run_id='assisted', min_attempts=12),
        alone.predict(candidates, run_id='assisted', min_attempts=12))
    assert crowded.quality(run_id='assisted', min_attempts=12).quality == alone.quality(
        run_id='assisted', min_attempts=12).quality
