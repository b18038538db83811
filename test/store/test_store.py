"""The SQLite trial store: durable, idempotent, refuses a resumed run with another config."""

import json
import os
import signal
import sqlite3
import subprocess
import sys
import textwrap

import numpy as np
import pandas as pd
import pytest

from helpers.paths import REPO
from masl_ros.search.gene_space import GAConfig
from masl_ros.search.optimizers.clan_ga import ClanGA
from masl_ros.store import (census, committed_rows, file_problems, run_record,
                            RunConfigMismatch, TrialStore)
from masl_ros.trial import Attempt, AttemptResult, CHILD, Outcome, PARENT, Trial

CONFIG = GAConfig(lo=[0.0, -1.0], hi=[1.0, 1.0], mutable=[True, True], sigma0=[0.1, 0.2],
                  grandparent=[0.5, 0.0], n_clans=2, n_children=2, n_repeats=2,
                  n_generations=2)


@pytest.fixture
def store(tmp_path):
    with TrialStore(tmp_path / 'trials.db') as s:
        s.open_run('run', CONFIG.to_dict(), task='valve_body')
        yield s


def attempts(run_id='run', config=CONFIG):
    return ClanGA(config, run_id).attempts()


RESULT = AttemptResult(Outcome.SUCCESS, time_s=1.25, mean_force_n=4.5, peak_force_n=9.0,
                       stages_completed=1, detail='inserted')


def test_the_database_is_in_wal_mode(store):
    with sqlite3.connect(store.path) as db:
        assert db.execute('PRAGMA journal_mode').fetchone()[0] == 'wal'


def test_a_duplicate_attempt_is_recognised_and_kept_once(store):
    attempt = attempts()[0]
    assert store.record(attempt, RESULT, 0.875, 'cell_a') is True
    assert store.record(attempt, RESULT, 0.875, 'cell_b') is False
    assert store.count('run') == 1
    assert store.attempts('run')[0].cell_id == 'cell_a'


def test_an_attempt_round_trips_exactly(store):
    attempt = attempts()[3]
    store.record(attempt, RESULT, 0.875, 'cell_a', sent_at=100.0, received_at=101.5)
    stored = store.attempts('run')[0]
    assert stored.key == attempt.key and stored.attempt.seed == attempt.seed
    np.testing.assert_array_equal(stored.attempt.genes, attempt.genes)
    assert stored.result == RESULT and stored.score == 0.875
    assert (stored.sent_at, stored.received_at) == (100.0, 101.5)
    assert stored.attempt.trial.role == attempt.trial.role


def test_committed_attempts_survive_reopening(tmp_path):
    path = tmp_path / 'trials.db'
    with TrialStore(path) as first:
        first.open_run('run', CONFIG.to_dict())
        for attempt in attempts()[:5]:
            first.record(attempt, RESULT, 0.5)
    with TrialStore(path) as second:
        assert second.open_run('run', CONFIG.to_dict()) is False
        assert second.count('run') == 5


def test_a_resume_with_another_config_is_refused_naming_the_differences(store):
    changed = dict(CONFIG.to_dict(), n_clans=3, lambda_f=0.9)
    with pytest.raises(RunConfigMismatch) as error:
        store.open_run('run', changed, task='valve_body')
    text = str(error.value)
    assert "run 'run' exists" in text
    assert 'config.n_clans: stored 2, given 3' in text
    assert 'config.lambda_f: stored 0.85, given 0.9' in text


def test_a_resume_with_another_task_is_refused(store):
    with pytest.raises(RunConfigMismatch, match="task: stored 'valve_body', given 'puzzle'"):
        store.open_run('run', CONFIG.to_dict(), task='puzzle')


def test_a_plan_round_trips_and_saving_it_twice_is_harmless(store):
    ga = ClanGA(CONFIG, 'run')
    store.save_plan('run', ga.plan)
    store.save_plan('run', ga.plan)
    plan = store.load_plan('run')
    assert sorted(plan) == sorted(t.trial_id for t in ga.plan)
    for trial in ga.plan:
        np.testing.assert_array_equal(plan[trial.trial_id].genes, trial.genes)
        assert plan[trial.trial_id].origin == trial.origin


def test_dataset_selects_by_run_and_by_task(store):
    other = GAConfig.from_dict(dict(CONFIG.to_dict(), seed=1))
    store.open_run('other', other.to_dict(), task='puzzle')
    for attempt in attempts()[:4]:
        store.record(attempt, RESULT, 0.875)
    failed = AttemptResult(Outcome.TIMEOUT, time_s=10.0)
    for attempt in attempts('other', other)[:3]:
        store.record(attempt, failed, 0.0)
    data = store.dataset(task='valve_body')
    assert data.genes.shape == (4, 2) and list(data.run_id) == ['run'] * 4
    np.testing.assert_array_equal(data.score, 0.875)
    assert list(store.dataset(run_id='other').outcome) == [Outcome.TIMEOUT] * 3
    assert len(store.dataset().score) == 7


def test_dataset_of_an_empty_selection_is_empty(store):
    assert store.dataset(task='nothing').genes.shape == (0, 0)


def test_dataset_refuses_mixed_gene_lengths(store):
    longer = GAConfig.from_dict(dict(CONFIG.to_dict(), lo=[0.0] * 3, hi=[1.0] * 3,
                                     mutable=[True] * 3, sigma0=[0.1] * 3,
                                     grandparent=[0.5] * 3))
    store.open_run('long', longer.to_dict())
    store.record(attempts()[0], RESULT, 0.5)
    store.record(attempts('long', longer)[0], RESULT, 0.5)
    with pytest.raises(ValueError, match=r'lengths \[2, 3\]'):
        store.dataset()


def test_pandas_reads_the_attempts_table(store):
    for attempt in attempts()[:3]:
        store.record(attempt, RESULT, 0.875, 'cell_a')
    with sqlite3.connect(store.path) as db:
        frame = pd.read_sql('SELECT * FROM attempts', db)
    assert len(frame) == 3
    assert {'run_id', 'trial_id', 'repeat', 'genes_json', 'outcome_name', 'time_s',
            'score', 'cell_id', 'generation', 'clan', 'role'} <= set(frame.columns)
    assert list(frame.outcome_name) == ['SUCCESS'] * 3


WRITER = textwrap.dedent("""
    import sys
    from masl_ros.search.optimizers.clan_ga import ClanGA
    from masl_ros.search.gene_space import GAConfig
    from masl_ros.store import TrialStore
    from masl_ros.trial import AttemptResult, Outcome
    config = GAConfig(lo=[0.0], hi=[1.0], mutable=[True], sigma0=[0.1], grandparent=[0.5],
                      n_clans=4, n_children=10, n_repeats=5, n_generations=1)
    store = TrialStore(sys.argv[1])
    store.open_run('run', config.to_dict())
    for attempt in ClanGA(config, 'run').attempts():
        store.record(attempt, AttemptResult(Outcome.SUCCESS, 1.0), 0.9)
        print(attempt.trial_id, attempt.repeat, flush=True)
    input()
""")


def test_attempts_committed_before_a_kill_9_are_all_there(tmp_path):
    path = tmp_path / 'trials.db'
    env = dict(os.environ, PYTHONPATH=REPO)
    writer = subprocess.Popen([sys.executable, '-c', WRITER, str(path)], env=env,
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        reported = [writer.stdout.readline() for _ in range(30)]
    finally:
        writer.send_signal(signal.SIGKILL)
        writer.wait()
    assert all(reported)
    with TrialStore(path) as store:
        assert store.count('run') >= 30
        assert len({a.key for a in store.attempts('run')}) == store.count('run')


def test_a_dataset_row_reads_back_as_the_attempt_result_it_stored(tmp_path):
    with TrialStore(tmp_path / 'trials.db') as store:
        store.open_run('r', {'k': 1}, task='valve_body')
        trial = Trial('g0-c0-m0', 0, 0, 0, [1.0, 2.0])
        result = AttemptResult(Outcome.FORCE_LIMIT, 1.5, 7.25, 30.0, 1, 'force')
        store.record(Attempt('r', trial, 0, 5), result, 0.0)
        row = store.dataset(task='valve_body').result(0)
    assert (row.outcome, row.time_s, row.mean_force_n) == (Outcome.FORCE_LIMIT, 1.5, 7.25)


def test_the_task_of_a_run_is_kept_with_it(tmp_path):
    with TrialStore(tmp_path / 'trials.db') as store:
        store.open_run('r', {'k': 1}, task='pentagon_puzzle')
        assert (store.run_task('r'), store.run_task('other')) == ('pentagon_puzzle', None)


def test_origins_count_the_planned_trials_of_a_role_by_generation_and_origin(store):
    plan = [Trial(f'g{g}-c0-m{m}', g, 0, m, [0.5, 0.0], origin)
            for g, m, origin in ((0, 0, PARENT), (0, 1, 'random'), (0, 2, 'random'),
                                 (1, 0, PARENT), (1, 1, 'model'), (1, 2, 'random'))]
    store.save_plan('run', plan)
    assert store.origins('run', CHILD) == {0: {'random': 2}, 1: {'model': 1, 'random': 1}}
    assert store.origins('run', PARENT) == {0: {PARENT: 1}, 1: {PARENT: 1}}
    assert store.origins('other run', CHILD) == {}


def test_the_attempt_table_holds_the_named_columns_in_plan_order(store):
    for attempt in reversed(attempts()[:6]):   # committed last to first
        store.record(attempt, RESULT, 0.875, 'cell_a')
    rows = store.attempt_table('run', ('trial_id', 'repeat', 'outcome_name', 'cell_id'))
    expected = sorted((a.trial.generation, a.trial.clan, a.trial.member, a.repeat,
                       a.trial_id) for a in attempts()[:6])
    assert rows == [(trial_id, repeat, 'SUCCESS', 'cell_a')
                    for *_, repeat, trial_id in expected]


@pytest.mark.parametrize('columns', [('trial_id', 'no_such_column'), ()])
def test_the_attempt_table_refuses_a_column_the_attempts_table_lacks(store, columns):
    with pytest.raises(ValueError, match=r'give one or more columns of the attempts table.*'
                                         r"allowed: \['run_id', 'trial_id'"):
        store.attempt_table('run', columns)


def test_the_read_only_checks_find_nothing_before_the_store_exists_and_create_nothing(tmp_path):
    path = str(tmp_path / 'trials.db')
    assert committed_rows(path, 'run') == {} and census(path) == {}
    assert run_record(path, 'run') == ([], [])
    assert not os.path.exists(path)   # not created by looking


def test_the_read_only_checks_read_what_another_connection_committed(tmp_path):
    path = str(tmp_path / 'trials.db')
    ga = ClanGA(CONFIG, 'run')
    with TrialStore(path) as store:
        store.open_run('run', CONFIG.to_dict())
        store.save_plan('run', ga.plan)
        for attempt in attempts()[:3]:
            store.record(attempt, RESULT, 0.875, 'cell_a', received_at=float(attempt.repeat))
        rows = committed_rows(path, 'run')
        assert sorted(rows) == sorted(('run', a.trial_id, a.repeat) for a in attempts()[:3])
        assert census(path) == {('run', 'cell_a'): 3}
        assert file_problems(path, 'run') == []
        plan, stored = run_record(path, 'run')
    assert plan == sorted((t.trial_id, json.dumps([float(g) for g in t.genes]), t.origin)
                          for t in ga.plan)
    assert [row[:2] for row in stored] == sorted((a.trial_id, a.repeat)
                                                 for a in attempts()[:3])
    assert all(row[4:] == (0, 1.25, 4.5, 9.0, 0.875) for row in stored)


def test_a_run_record_does_not_depend_on_the_cell_or_the_time(tmp_path):
    records = []
    for cell_id, received_at in (('cell_a', 1.0), ('cell_b', 2.0)):
        path = str(tmp_path / f'{cell_id}.db')
        with TrialStore(path) as store:
            store.open_run('run', CONFIG.to_dict())
            store.record(attempts()[0], RESULT, 0.875, cell_id, received_at=received_at)
        records.append(run_record(path, 'run'))
    assert records[0] == records[1]


def test_the_file_problems_name_a_damaged_file(tmp_path):
    path = tmp_path / 'trials.db'
    with TrialStore(path) as store:
        store.open_run('run', CONFIG.to_dict())
        for attempt in attempts():
            store.record(attempt, RESULT, 0.875)
    with sqlite3.connect(path) as db:
        page_size = db.execute('PRAGMA page_size').fetchone()[0]
        (index_page,), = db.execute('SELECT rootpage FROM sqlite_master WHERE name = ?',
                                    ('attempts_by_generation',)).fetchall()
    data = bytearray(path.read_bytes())
    start = (index_page - 1) * page_size
    data[start + 8:start + 100] = b'\xff' * 92   # the index page's cells overwritten
    path.write_bytes(bytes(data))
    (problem,) = file_problems(str(path), 'run')   # what the check found, or
    assert problem.startswith('integrity_check: ')            # that it could not read it
