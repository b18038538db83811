"""The synchronous run loop and its resume semantics after a crash at any point."""

import dataclasses
import sqlite3

import numpy as np
import pytest

from masl_ros.runs.dispatch import ResultStatus
from masl_ros.runs.runner import Driver, run
from masl_ros.search.assist import ModelRanked
from masl_ros.search.gene_space import GAConfig
from masl_ros.search.plots import best_clan_time_s, plot_learning_curves, save_learning_curve
from masl_ros.store import RunConfigMismatch, TrialStore
from masl_ros.trial import AttemptResult, Outcome

TARGET = np.array([0.4, -0.3])
CONFIG = GAConfig(lo=[-1.0, -1.0], hi=[1.0, 1.0], mutable=[True, True], sigma0=[0.3, 0.3],
                  grandparent=[-0.4, 0.4], n_clans=2, n_children=3, n_repeats=2,
                  n_generations=5, seed=3)


class Crash(Exception):
    """The simulated kill."""


class Bowl:
    """A noisy bowl task that records what it evaluated and can crash after N attempts."""

    def __init__(self, crash_after=None):
        self.crash_after = crash_after
        self.evaluated = []

    def __call__(self, attempt):
        if self.crash_after is not None and len(self.evaluated) == self.crash_after:
            raise Crash
        self.evaluated.append(attempt.key)
        noise = np.random.default_rng(attempt.seed).normal(0.0, 0.05)
        time_s = 1.0 + 4.0 * float(np.sum((attempt.genes - TARGET) ** 2)) + noise
        outcome = Outcome.SUCCESS if time_s < 3.0 else Outcome.TIMEOUT
        return AttemptResult(outcome, time_s=time_s, mean_force_n=5.0)


def closeness(candidates):
    return -np.sum((candidates - TARGET) ** 2, axis=1)


@pytest.fixture
def store(tmp_path):
    with TrialStore(tmp_path / 'trials.db', synchronous='NORMAL') as s:
        yield s


def test_an_uninterrupted_run_stores_every_attempt_once_and_improves(store):
    summaries = []
    outcome = run(store, 'run', CONFIG, Bowl(), on_generation=summaries.append)
    assert outcome.evaluated == store.count('run') == CONFIG.n_attempts == 80
    assert len({a.key for a in store.attempts('run')}) == 80
    assert [s.generation for s in summaries] == list(range(5))
    assert summaries[-1].best_clan.best_mean_score > summaries[0].clans[0].parent_mean_score


@pytest.mark.parametrize('crash_after', [0, 1, 15, 16, 17, 79])
def test_a_resumed_run_loses_nothing_reruns_nothing_and_ends_like_an_uninterrupted_one(
        tmp_path, crash_after):
    with TrialStore(tmp_path / 'reference.db', synchronous='NORMAL') as reference_store:
        reference = run(reference_store, 'run', CONFIG, Bowl()).ga
    with TrialStore(tmp_path / 'crashed.db', synchronous='NORMAL') as store:
        first = Bowl(crash_after)
        with pytest.raises(Crash):
            run(store, 'run', CONFIG, first)
        assert store.count('run') == crash_after
        second = Bowl()
        resumed = run(store, 'run', CONFIG, second)
        assert not set(first.evaluated) & set(second.evaluated)
        assert resumed.replayed == crash_after
        assert resumed.evaluated == CONFIG.n_attempts - crash_after
        assert store.count('run') == CONFIG.n_attempts
    np.testing.assert_array_equal(resumed.ga.parents, reference.parents)
    np.testing.assert_array_equal(resumed.ga.sigmas, reference.sigmas)
    assert [s.to_dict() for s in resumed.ga.history] == [s.to_dict() for s in reference.history]


def test_resuming_a_finished_run_evaluates_nothing(store):
    first = run(store, 'run', CONFIG, Bowl())
    again = run(store, 'run', CONFIG, Bowl(crash_after=0))
    assert again.evaluated == 0 and again.replayed == CONFIG.n_attempts
    np.testing.assert_array_equal(again.ga.best_genes, first.ga.best_genes)


def test_a_resume_with_another_config_is_refused(store):
    with pytest.raises(Crash):
        run(store, 'run', CONFIG, Bowl(crash_after=5))
    other = GAConfig.from_dict(dict(CONFIG.to_dict(), n_children=4))
    with pytest.raises(RunConfigMismatch, match='config.ga.n_children: stored 3, given 4'):
        run(store, 'run', other, Bowl())


def test_a_resume_with_another_strategy_is_refused(store):
    with pytest.raises(Crash):
        run(store, 'run', CONFIG, Bowl(crash_after=5))
    with pytest.raises(RunConfigMismatch, match='config.assist.strategy'):
        run(store, 'run', CONFIG, Bowl(), strategy=ModelRanked(closeness, 20))


def test_an_assisted_run_resumes_the_children_it_had_stored_even_if_the_model_changed(store):
    assisted = ModelRanked(closeness, candidate_pool=20, warmup_generations=1)
    with pytest.raises(Crash):
        run(store, 'run', CONFIG, Bowl(crash_after=20), strategy=assisted)  # inside gen 1
    stored = store.load_plan('run')
    assert {t.origin for t in stored.values() if t.generation == 1 and t.member} == {'model'}
    contrary = ModelRanked(lambda c: -closeness(c), candidate_pool=20, warmup_generations=1)
    second = Bowl()
    run(store, 'run', CONFIG, second, strategy=contrary)
    generation_1 = {a.key.trial_id: a.attempt.genes for a in store.attempts('run')
                    if a.attempt.trial.generation == 1}
    for trial_id, genes in generation_1.items():
        np.testing.assert_array_equal(genes, stored[trial_id].genes)


def test_a_runs_history_gives_a_learning_curve_png(store, tmp_path):
    history = run(store, 'run', CONFIG, Bowl()).ga.history
    times_s = best_clan_time_s(history)
    assert times_s.shape == (5,)
    assert times_s[0] == history[0].best_clan.best_mean_time_s
    path = plot_learning_curves({'unassisted': times_s, 'seeds': [times_s, times_s + 0.1]},
                                tmp_path / 'curve.png', reference_time_s=2.0)
    single = save_learning_curve(history, tmp_path / 'run.png', title='bowl')
    for png_path in (path, single):
        with open(png_path, 'rb') as png:
            assert png.read(8) == b'\x89PNG\r\n\x1a\n'


def drive(driver, evaluate, stop_after=None, timeout_s=5.0):
    """Simulate two cells: a answers in 1 s, b in 1.7 s and loses every 5th send."""
    now_s, in_flight, n_sends, n_results = 0.0, [], 0, 0
    statuses, resends = [], []
    while not driver.done:
        for send in driver.poll(now_s):
            n_sends += 1
            resends += [send] if send.n_sends > 1 else []
            if not (send.cell_id == 'b' and n_sends % 5 == 0):
                delay_s = 1.0 if send.cell_id == 'a' else 1.7
                in_flight.append((now_s + delay_s, send))
        now_s += 0.5
        for due in [f for f in in_flight if f[0] <= now_s]:
            in_flight.remove(due)
            send = due[1]
            result = evaluate(send.attempt)
            for _ in range(1 + (n_results % 4 == 0)):  # every 4th result arrives twice
                statuses.append(driver.on_result(send.attempt.key, send.cell_id, result).status)
            n_results += 1
            if stop_after is not None and n_results == stop_after:
                return statuses, resends
    return statuses, resends


def test_an_event_driven_run_with_two_cells_ends_like_the_synchronous_one(tmp_path, store):
    reference = run(store, 'reference', CONFIG, Bowl()).ga
    with TrialStore(tmp_path / 'driven.db', synchronous='NORMAL') as driven:
        driver = Driver(driven, 'run', CONFIG, cell_ids=['a', 'b'], timeout_s=5.0)
        statuses, resends = drive(driver, Bowl())
        assert driven.count('run') == CONFIG.n_attempts
        assert {a.cell_id for a in driven.attempts('run')} == {'a', 'b'}
    assert statuses.count(ResultStatus.DUPLICATE) > 0 and resends
    assert sum(s.counts for s in statuses) == CONFIG.n_attempts
    np.testing.assert_array_equal(driver.ga.parents, reference.parents)
    assert [s.to_dict() for s in driver.ga.history] == [s.to_dict() for s in reference.history]


def test_a_restarted_driver_resumes_where_the_killed_one_stopped(tmp_path, store):
    reference = run(store, 'reference', CONFIG, Bowl()).ga
    with TrialStore(tmp_path / 'driven.db', synchronous='NORMAL') as driven:
        drive(Driver(driven, 'run', CONFIG, cell_ids=['a', 'b']), Bowl(), stop_after=37)
        restarted = Driver(driven, 'run', CONFIG, cell_ids=['a', 'b'])
        assert restarted.replayed == driven.count('run') == 37
        drive(restarted, Bowl())
        assert driven.count('run') == CONFIG.n_attempts
    np.testing.assert_array_equal(restarted.ga.parents, reference.parents)


@pytest.mark.parametrize('broken', [
    AttemptResult(Outcome.SUCCESS, time_s=float('nan')),
    AttemptResult(Outcome.TIMEOUT, time_s=float('nan')),   # SQLite would refuse it (NOT NULL)
    AttemptResult(Outcome.FORCE_LIMIT, time_s=1.0, peak_force_n=float('inf')),
    AttemptResult(Outcome.SEARCH_EXHAUSTED, time_s=1.0, mean_force_n=-2.0),
], ids=['success-nan-time', 'timeout-nan-time', 'inf-peak-force', 'negative-force'])
def test_a_malformed_result_is_refused_before_anything_is_touched(store, broken):
    driver = Driver(store, 'run', CONFIG, cell_ids=['a'])
    [send] = driver.poll(0.0)
    with pytest.raises(ValueError, match='must be a finite number >= 0 for any outcome'):
        driver.on_result(send.attempt.key, 'a', broken)
    assert store.count('run') == 0 and driver.dispatcher.cells == {'a': True}
    handled = driver.on_result(send.attempt.key, 'a', Bowl()(send.attempt))
    assert handled.status is ResultStatus.NEW and store.count('run') == 1


def test_an_unknown_result_is_neither_stored_nor_told(store):
    driver = Driver(store, 'run', CONFIG, cell_ids=['a'])
    handled = driver.on_result(('run', 'g3-c0-m0', 0), 'a', AttemptResult(Outcome.SUCCESS, 1.0))
    assert handled.status is ResultStatus.UNKNOWN and store.count('run') == 0


def test_a_common_offsets_run_resumes_like_an_uninterrupted_one_but_not_as_the_paper_protocol(
        tmp_path, store):
    common = dataclasses.replace(CONFIG, common_offsets=True)
    with TrialStore(tmp_path / 'reference.db', synchronous='NORMAL') as reference_store:
        reference = run(reference_store, 'run', common, Bowl()).ga
    with pytest.raises(Crash):
        run(store, 'run', common, Bowl(crash_after=23))
    with pytest.raises(RunConfigMismatch, match='common_offsets'):
        run(store, 'run', CONFIG, Bowl())
    resumed = run(store, 'run', common, Bowl())
    assert resumed.replayed == 23
    np.testing.assert_array_equal(resumed.ga.parents, reference.parents)


def test_a_result_the_busy_store_cannot_take_is_held_until_committed_and_counted_once(
        tmp_path, store):
    reference = run(store, 'reference', CONFIG, Bowl()).ga
    with TrialStore(tmp_path / 'busy.db', synchronous='NORMAL', timeout_s=0.05,
                    busy_timeout_s=0.2, on_busy=lambda message: None) as busy:
        driver = Driver(busy, 'run', CONFIG, cell_ids=['a'])
        per_generation = len(driver.ga.pending_attempts())
        [send] = driver.poll(0.0)
        other = sqlite3.connect(busy.path, isolation_level=None)
        other.execute('BEGIN EXCLUSIVE')   # another process keeps the store locked
        try:
            handled = driver.on_result(send.attempt.key, 'a', Bowl()(send.attempt))
            assert handled.status is ResultStatus.NEW
            assert handled.held == 1 and 'busy' in handled.store_error
            assert driver.commit_pending().held == 1
            assert len(driver.ga.pending_attempts()) == per_generation   # not told yet
        finally:
            other.execute('COMMIT')
            other.close()
        assert busy.count('run') == 0
        assert driver.commit_pending().held == 0
        assert busy.count('run') == 1
        assert len(driver.ga.pending_attempts()) == per_generation - 1
        drive(driver, Bowl())
        assert busy.count('run') == CONFIG.n_attempts
    np.testing.assert_array_equal(driver.ga.parents, reference.parents)


def test_a_result_whose_echo_differs_from_what_was_sent_is_refused_and_never_stored(store):
    driver = Driver(store, 'run', CONFIG, task='bowl', cell_ids=['a'])
    [send] = driver.poll(0.0)
    attempt, result = send.attempt, Bowl()(send.attempt)
    altered = attempt.genes.copy()
    altered[0] += 1e-9
    for field, echo in [('genes', {'genes': altered}), ('genes', {'genes': attempt.genes[:1]}),
                        ('seed', {'seed': attempt.seed + 1}), ('task', {'task': 'other'}),
                        ('task', {'genes': attempt.genes, 'seed': attempt.seed, 'task': ''})]:
        handled = driver.on_result(attempt.key, 'a', result, **echo)
        assert handled.status is ResultStatus.REFUSED, echo
        assert handled.refused.startswith(field), handled.refused
    assert store.count('run') == 0 and driver.dispatcher.cells == {'a': True}
    assert driver.on_result(attempt.key, 'intruder', result, genes=attempt.genes,
                            seed=attempt.seed, task='bowl').status is ResultStatus.REFUSED
    handled = driver.on_result(attempt.key, 'a', result, genes=list(attempt.genes),
                               seed=attempt.seed, task='bowl')
    assert handled.status is ResultStatus.NEW and store.count('run') == 1
    assert driver.dispatcher.counts[ResultStatus.REFUSED] == 6
