"""The trial store touches only its own files, and waits out another process's lock."""

import hashlib
import os
import sqlite3
import subprocess
import sys
import textwrap
import time

import pytest

from masl_ros.store import APPLICATION_ID, SCHEMA_VERSION, StoreError, TrialStore
from masl_ros.store.schema import SCHEMA
from masl_ros.trial import Attempt, AttemptResult, Outcome, Trial

RESULT = AttemptResult(Outcome.SUCCESS, time_s=1.25, mean_force_n=4.5)


def digest(path):
    with open(path, 'rb') as stream:
        return hashlib.sha256(stream.read()).hexdigest()


def sqlite_file(path, script):
    db = sqlite3.connect(path)
    db.executescript(script)
    db.close()
    return str(path)


def attempt(member=0):
    return Attempt('run', Trial(f'g0-c0-m{member}', 0, 0, member, [0.5, 0.0]), 0, 7)


def test_a_new_store_carries_the_project_application_id_and_schema_version(tmp_path):
    with TrialStore(tmp_path / 'trials.db') as store:
        path = store.path
    with sqlite3.connect(path) as db:
        assert db.execute('PRAGMA application_id').fetchone()[0] == APPLICATION_ID
        assert db.execute('PRAGMA user_version').fetchone()[0] == SCHEMA_VERSION


FOREIGN = {
    'someone else tables': ('CREATE TABLE invoices (id INTEGER PRIMARY KEY, total REAL);'
                            'INSERT INTO invoices VALUES (1, 9.5);', 'tables: invoices'),
    'a runs table of another shape': (
        'CREATE TABLE runs (id INTEGER PRIMARY KEY, started TEXT);'
        "INSERT INTO runs VALUES (1, 'today');", 'runs has columns (id, started)'),
    'another application id': ('PRAGMA application_id = 1234;'
                               'CREATE TABLE runs (x);', 'application_id 1234'),
    'our tables and a stranger': (SCHEMA + 'CREATE TABLE invoices (id INTEGER);',
                                  'tables: attempts, invoices'),
}


@pytest.mark.parametrize('case', sorted(FOREIGN))
def test_a_foreign_sqlite_file_is_refused_by_name_and_left_byte_for_byte_unchanged(
        tmp_path, case):
    script, found = FOREIGN[case]
    path = sqlite_file(tmp_path / 'theirs.db', script)
    before = digest(path)
    with pytest.raises(StoreError) as error:
        TrialStore(path)
    message = str(error.value)
    assert path in message and 'not a masl trial store' in message, message
    assert found in message, message
    assert digest(path) == before
    assert sorted(os.listdir(tmp_path)) == ['theirs.db']  # no WAL or journal left beside it


@pytest.mark.parametrize('content, found', [
    (b'name,score\nplug,0.5\n' * 50, 'not an SQLite database'),
    (b'SQLite format 3\x00' + b'\xff' * 4080, 'not a readable SQLite database'),
])
def test_a_garbage_or_corrupt_file_is_refused_by_name_and_left_unchanged(
        tmp_path, content, found):
    path = tmp_path / 'trials.db'
    path.write_bytes(content)
    with pytest.raises(StoreError) as error:
        TrialStore(path)
    assert str(path) in str(error.value) and found in str(error.value), str(error.value)
    assert path.read_bytes() == content


def test_a_store_of_an_earlier_version_without_the_application_id_still_opens(tmp_path):
    path = str(tmp_path / 'old.db')
    old = sqlite3.connect(path)
    old.executescript(SCHEMA.split('CREATE TABLE IF NOT EXISTS verdicts')[0])  # no verdicts
    old.execute('PRAGMA user_version = 1')
    old.execute("INSERT INTO runs VALUES ('run', 'valve_body', '{}', 0.0)")
    old.commit()
    old.close()
    with TrialStore(path) as store:
        assert store.run_task('run') == 'valve_body'
        assert store.record(attempt(), RESULT, 0.5)
        store.save_verdict('run', 0, {'answer': 1})
    with sqlite3.connect(path) as db:
        assert db.execute('PRAGMA application_id').fetchone()[0] == APPLICATION_ID


def test_an_empty_file_becomes_a_new_store(tmp_path):
    path = tmp_path / 'trials.db'
    path.touch()
    with TrialStore(path) as store:
        assert store.open_run('run', {'k': 1})


def test_a_masl_store_of_another_schema_version_is_refused_unchanged(tmp_path):
    path = tmp_path / 'future.db'
    with TrialStore(path):
        pass
    with sqlite3.connect(path) as db:
        db.execute('PRAGMA user_version = 7')
    before = digest(path)
    with pytest.raises(StoreError, match='schema version 7'):
        TrialStore(path)
    assert digest(path) == before


def test_an_empty_path_is_refused_rather_than_a_temporary_database():
    with pytest.raises(StoreError, match='empty'):
        TrialStore('')


@pytest.mark.parametrize('problem', ['missing folder', 'a folder', 'read-only folder'])
def test_a_path_that_cannot_hold_a_store_is_refused_naming_the_path_and_the_problem(
        tmp_path, problem):
    if problem == 'missing folder':
        path, found = tmp_path / 'nowhere' / 'trials.db', 'does not exist'
    elif problem == 'a folder':
        path, found = tmp_path, 'is a folder'
    else:
        if os.geteuid() == 0:
            pytest.skip('root writes into read-only folders')
        folder = tmp_path / 'locked'
        folder.mkdir()
        folder.chmod(0o555)
        path, found = folder / 'trials.db', 'not writable'
    try:
        with pytest.raises(StoreError) as error:
            TrialStore(path)
    finally:
        if problem == 'read-only folder':
            folder.chmod(0o755)
    assert str(path) in str(error.value) and found in str(error.value), str(error.value)


HOLDER = textwrap.dedent("""
    import sqlite3, sys, time
    db = sqlite3.connect(sys.argv[1], isolation_level=None)
    db.execute('BEGIN EXCLUSIVE')
    print('locked', flush=True)
    time.sleep(float(sys.argv[2]))
    db.execute('COMMIT')
""")


def test_a_store_locked_by_another_process_longer_than_sqlite_waits_still_commits(tmp_path):
    retries = []
    with TrialStore(tmp_path / 'trials.db', on_busy=retries.append) as store:
        store.open_run('run', {'k': 1})
        holder = subprocess.Popen([sys.executable, '-c', HOLDER, store.path, '6.0'],
                                  stdout=subprocess.PIPE, text=True)
        try:
            assert holder.stdout.readline().strip() == 'locked'
            started = time.monotonic()
            assert store.record(attempt(), RESULT, 0.5) is True
            waited = time.monotonic() - started
        finally:
            holder.wait(timeout=30)
        assert store.count('run') == 1
    assert waited > 5.0 and retries, (waited, retries)
    assert 'locked' in retries[0] and store.path in retries[0]


def test_a_store_locked_past_the_retry_bound_raises_a_store_error_naming_it(tmp_path):
    with TrialStore(tmp_path / 'trials.db', timeout_s=0.1, busy_timeout_s=0.5,
                    on_busy=lambda message: None) as store:
        store.open_run('run', {'k': 1})
        other = sqlite3.connect(store.path, isolation_level=None)
        other.execute('BEGIN EXCLUSIVE')
        try:
            with pytest.raises(StoreError, match='busy'):
                store.record(attempt(), RESULT, 0.5)
        finally:
            other.execute('COMMIT')
            other.close()
        assert store.record(attempt(), RESULT, 0.5) is True  # kept nothing half-written
