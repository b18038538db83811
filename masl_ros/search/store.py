"""
The durable trial store: every attempt of every run in one SQLite file (WAL mode).

An attempt is committed before it counts towards a GA decision; inserts are idempotent
on (run_id, trial_id, repeat). The schema is documented in ``docs/store.md``.
"""

from contextlib import closing
from dataclasses import dataclass
import json
import logging
import os
import pathlib
import sqlite3
import threading
import time
from typing import Callable, Optional

import numpy as np

from masl_ros.search.lease import Holder, is_dead
from masl_ros.trial import Attempt, AttemptKey, AttemptResult, Outcome, Trial

SCHEMA_VERSION = 1
# PRAGMA application_id of every masl trial store: 'MASL' in ASCII. A file with another
# id, or with id 0 and tables that are not ours, belongs to someone else.
APPLICATION_ID = 0x4D41534C
_SQLITE_HEADER = b'SQLite format 3\x00'
_SQLITE_BUSY, _SQLITE_LOCKED = 5, 6
_SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
    run_id      TEXT PRIMARY KEY,
    task        TEXT NOT NULL,
    config_json TEXT NOT NULL,
    created_at  REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS trials (
    run_id      TEXT NOT NULL REFERENCES runs (run_id),
    trial_id    TEXT NOT NULL,
    generation  INTEGER NOT NULL,
    clan        INTEGER NOT NULL,
    member      INTEGER NOT NULL,
    role        TEXT NOT NULL,
    origin      TEXT NOT NULL,
    note        TEXT NOT NULL,
    genes_json  TEXT NOT NULL,
    PRIMARY KEY (run_id, trial_id)
);
CREATE TABLE IF NOT EXISTS attempts (
    run_id           TEXT NOT NULL REFERENCES runs (run_id),
    trial_id         TEXT NOT NULL,
    repeat           INTEGER NOT NULL,
    generation       INTEGER NOT NULL,
    clan             INTEGER NOT NULL,
    member           INTEGER NOT NULL,
    role             TEXT NOT NULL,
    origin           TEXT NOT NULL,
    genes_json       TEXT NOT NULL,
    seed             INTEGER NOT NULL,
    cell_id          TEXT NOT NULL,
    outcome          INTEGER NOT NULL,
    outcome_name     TEXT NOT NULL,
    time_s           REAL NOT NULL,
    mean_force_n     REAL NOT NULL,
    peak_force_n     REAL NOT NULL,
    stages_completed INTEGER NOT NULL,
    detail           TEXT NOT NULL,
    score            REAL NOT NULL,
    sent_at          REAL,
    received_at      REAL NOT NULL,
    PRIMARY KEY (run_id, trial_id, repeat)
);
CREATE INDEX IF NOT EXISTS attempts_by_generation ON attempts (run_id, generation);
CREATE TABLE IF NOT EXISTS verdicts (
    run_id       TEXT NOT NULL REFERENCES runs (run_id),
    generation   INTEGER NOT NULL,
    verdict_json TEXT NOT NULL,
    PRIMARY KEY (run_id, generation)
);
CREATE TABLE IF NOT EXISTS leases (
    run_id     TEXT PRIMARY KEY,
    host       TEXT NOT NULL,
    pid        INTEGER NOT NULL,
    pid_start  TEXT NOT NULL,
    started_at REAL NOT NULL,
    taken_at   REAL NOT NULL,
    beat_at    REAL NOT NULL
);
"""
_ATTEMPT_COLUMNS = ('run_id, trial_id, repeat, generation, clan, member, role, origin, '
                    'genes_json, seed, cell_id, outcome, outcome_name, time_s, mean_force_n, '
                    'peak_force_n, stages_completed, detail, score, sent_at, received_at')

_LEASE_HOLDER = 'host, pid, pid_start, started_at'


class LeaseHeld(Exception):
    """Another live driver holds the run's lease; the message names it and its last beat."""

    def __init__(self, message: str, holder, beat_age_s: float):
        super().__init__(message)
        self.holder = holder
        self.beat_age_s = beat_age_s


class RunConfigMismatch(ValueError):
    """A run id exists in the store with a different configuration."""


class StoreError(Exception):
    """
    The store's path cannot be used: nothing there was changed.

    Raised for an empty path, a missing or read-only folder, a folder, a file that is
    not SQLite or is corrupt, a foreign SQLite file, another schema version, and a store
    that stayed locked by another process past the retry bound.
    """


def _columns(db, table):
    return tuple((name, kind.upper(), notnull, pk) for name, kind, notnull, pk in db.execute(
        'SELECT name, type, "notnull", pk FROM pragma_table_info(?)', (table,)))


def _tables(db) -> dict:
    names = [r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE type = 'table' "
                                      "AND name NOT LIKE 'sqlite_%' ORDER BY name")]
    return {name: _columns(db, name) for name in names}


def _our_tables() -> dict:
    db = sqlite3.connect(':memory:')
    try:
        db.executescript(_SCHEMA)
        return _tables(db)
    finally:
        db.close()


_TABLES = _our_tables()


def _foreign(path, tables) -> Optional[str]:
    """Say how ``tables`` (name -> columns) differ from a masl store's, or None."""
    strangers = sorted(set(tables) - set(_TABLES))
    if strangers or not tables:
        return (f'{path} is not a masl trial store: it holds tables: '
                f'{", ".join(sorted(tables)) or "none"}')
    for name, columns in sorted(tables.items()):
        if columns != _TABLES[name]:
            return (f'{path} is not a masl trial store: its table {name} has columns '
                    f'({", ".join(c[0] for c in columns)}), a masl store\'s {name} has '
                    f'({", ".join(c[0] for c in _TABLES[name])})')
    return None


def check_store_file(path: str) -> None:
    """
    Refuse, by raising StoreError, a path a trial store must not be opened at; read only.

    A missing file in a writable folder, an empty file, and a SQLite file that is a masl
    store of this schema version (stamped with APPLICATION_ID, or unstamped from earlier
    versions but holding only our tables) are accepted; anything else is refused naming
    the path and what was found there.
    """
    if not path:
        raise StoreError('the store path is empty: SQLite would use a temporary database '
                         'deleted on close, and a killed run could not be resumed')
    if path == ':memory:':
        return
    folder = os.path.dirname(os.path.abspath(path))
    if os.path.isdir(path):
        raise StoreError(f'{path} is a folder, not a trial store file')
    if not os.path.isdir(folder):
        raise StoreError(f'{path}: its folder {folder} does not exist')
    if not os.access(folder, os.W_OK | os.X_OK):
        raise StoreError(f'{path}: its folder {folder} is not writable (SQLite writes its '
                         f'journal beside the store)')
    if not os.path.exists(path):
        return
    if not os.access(path, os.R_OK | os.W_OK):
        raise StoreError(f'{path} is not readable and writable by this user')
    with open(path, 'rb') as stream:
        head = stream.read(len(_SQLITE_HEADER))
    if not head:
        return  # an empty file is a new SQLite database
    if head != _SQLITE_HEADER:
        raise StoreError(f'{path} is not an SQLite database (it starts with {head!r}); '
                         f'left untouched')
    uri = pathlib.Path(path).absolute().as_uri() + '?mode=ro'
    try:
        db = sqlite3.connect(uri, uri=True)
        try:
            application_id = db.execute('PRAGMA application_id').fetchone()[0]
            version = db.execute('PRAGMA user_version').fetchone()[0]
            tables = _tables(db)
        finally:
            db.close()
    except sqlite3.DatabaseError as error:
        raise StoreError(f'{path} is not a readable SQLite database ({error}); '
                         f'left untouched') from error
    if application_id not in (0, APPLICATION_ID):
        raise StoreError(f'{path} is not a masl trial store: it has application_id '
                         f'{application_id} (a masl store has {APPLICATION_ID}); left untouched')
    if application_id == 0 and not tables and version == 0:
        return  # an SQLite file with nothing in it yet
    problem = _foreign(path, tables)
    if problem:
        raise StoreError(problem + '; left untouched')
    if version not in ((0, SCHEMA_VERSION) if application_id == 0 else (SCHEMA_VERSION,)):
        raise StoreError(f'{path} has store schema version {version}; this code reads '
                         f'version {SCHEMA_VERSION}; left untouched')


def _is_busy(error: sqlite3.OperationalError) -> bool:
    code = getattr(error, 'sqlite_errorcode', None)
    if code is not None:
        return code & 0xff in (_SQLITE_BUSY, _SQLITE_LOCKED)
    return 'locked' in str(error) or 'busy' in str(error)


@dataclass(frozen=True, eq=False)
class StoredAttempt:
    """One committed attempt: what was sent, what came back, and its Eq. (3) score."""

    attempt: Attempt
    result: AttemptResult
    score: float
    cell_id: str
    sent_at: float
    received_at: float

    @property
    def key(self) -> AttemptKey:
        """Return ``(run_id, trial_id, repeat)``."""
        return self.attempt.key


@dataclass(frozen=True, eq=False)
class TrialData:
    """Attempts as arrays for the model, one row per attempt."""

    run_id: np.ndarray
    trial_id: np.ndarray
    repeat: np.ndarray
    genes: np.ndarray
    outcome: np.ndarray
    time_s: np.ndarray
    mean_force_n: np.ndarray
    score: np.ndarray

    def result(self, i: int) -> AttemptResult:
        """Return attempt ``i`` as an AttemptResult (the fields a score reads)."""
        return AttemptResult(Outcome(int(self.outcome[i])), float(self.time_s[i]),
                             float(self.mean_force_n[i]))


def _canonical(config) -> str:
    return json.dumps(config, sort_keys=True, allow_nan=False)


def _differences(stored, given, prefix=''):
    if isinstance(stored, dict) and isinstance(given, dict):
        return [d for k in sorted(set(stored) | set(given))
                for d in _differences(stored.get(k), given.get(k), f'{prefix}{k}.')]
    if stored != given:
        return [f'{prefix.rstrip(".")}: stored {stored!r}, given {given!r}']
    return []


def _genes_json(genes) -> str:
    return json.dumps([float(x) for x in genes])


class TrialStore:
    """
    SQLite trial store; safe to share between threads of one process.

    ``synchronous='FULL'`` also survives power loss; ``'NORMAL'`` (faster) survives a
    killed process, which is all a resume needs.

    The file is checked (``check_store_file``) before anything is written: a foreign,
    corrupt or non-SQLite file raises StoreError and is left as it was. A write that
    finds the store locked by another process (SQLite waits ``timeout_s`` itself) is
    retried with backoff for up to ``busy_timeout_s``, each retry reported through
    ``on_busy(message)`` (default: the ``masl_ros.search.store`` logger); past that bound it
    raises StoreError and nothing of that write is kept in the file.
    """

    def __init__(self, path, synchronous: str = 'FULL', timeout_s: float = 5.0,
                 busy_timeout_s: float = 60.0,
                 on_busy: Optional[Callable[[str], None]] = None):
        if synchronous not in ('FULL', 'NORMAL'):
            raise ValueError(f"synchronous must be 'FULL' or 'NORMAL', got {synchronous!r}")
        self.path = os.fspath(path)
        self.busy_timeout_s = busy_timeout_s
        self._on_busy = on_busy or logging.getLogger(__name__).warning
        check_store_file(self.path)
        self._lock = threading.Lock()
        self._db = sqlite3.connect(self.path, timeout=timeout_s, check_same_thread=False)
        try:
            self._write(lambda: self._db.execute('PRAGMA journal_mode=WAL'), transaction=False)
            self._db.execute(f'PRAGMA synchronous={synchronous}')
            self._db.execute('PRAGMA foreign_keys=ON')
            self._write(lambda: self._db.executescript(
                _SCHEMA + f'PRAGMA user_version={SCHEMA_VERSION};'
                f'PRAGMA application_id={APPLICATION_ID};'), transaction=False)
        except BaseException:
            self._db.close()
            raise

    def _write(self, work: Callable[[], object], transaction: bool = True):
        """
        Run ``work()`` (in one transaction), retrying while another process holds the lock.

        Backoff doubles from 50 ms to 2 s between tries; after ``busy_timeout_s`` raises
        StoreError. A failed try is rolled back whole, so a retry never doubles a row.
        """
        deadline = time.monotonic() + self.busy_timeout_s
        delay = 0.05
        while True:
            try:
                if not transaction:
                    return work()
                with self._db:
                    return work()
            except sqlite3.OperationalError as error:
                if not _is_busy(error):
                    raise
                if time.monotonic() + delay > deadline:
                    raise StoreError(f'{self.path} stayed busy (locked by another '
                                     f'connection) for over {self.busy_timeout_s:g} s: '
                                     f'{error}') from error
                self._on_busy(f'{self.path} is locked by another connection ({error}); '
                              f'retrying the write in {delay:.2f} s')
                time.sleep(delay)
                delay = min(2 * delay, 2.0)

    def close(self):
        """Close the database."""
        with self._lock:
            self._db.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc_info):
        self.close()

    def open_run(self, run_id: str, config: dict, task: str = '') -> bool:
        """
        Register a run, or check a resumed one; True when the run is new.

        Raises RunConfigMismatch naming every difference when ``run_id`` exists with a
        different config or task.
        """
        canonical = _canonical(config)

        def register():
            row = self._db.execute('SELECT task, config_json FROM runs WHERE run_id = ?',
                                   (run_id,)).fetchone()
            if row is None:
                self._db.execute('INSERT INTO runs VALUES (?, ?, ?, ?)',
                                 (run_id, task, canonical, time.time()))
            return row

        with self._lock:
            row = self._write(register)
        if row is None:
            return True
        stored = {'task': row[0], 'config': json.loads(row[1])}
        given = {'task': task, 'config': json.loads(canonical)}
        differences = _differences(stored, given)
        if differences:
            raise RunConfigMismatch(
                f'run {run_id!r} exists in {self.path} with a different configuration; '
                f'resume it with the stored one or choose a new run id:\n  - '
                + '\n  - '.join(differences))
        return False

    def run_config(self, run_id: str):
        """Return the stored config of ``run_id``, or None for an unknown run."""
        with self._lock:
            row = self._db.execute('SELECT config_json FROM runs WHERE run_id = ?',
                                   (run_id,)).fetchone()
        return None if row is None else json.loads(row[0])

    def run_task(self, run_id: str):
        """Return the task ``run_id`` was stored with, or None for an unknown run."""
        with self._lock:
            row = self._db.execute('SELECT task FROM runs WHERE run_id = ?',
                                   (run_id,)).fetchone()
        return None if row is None else row[0]

    def acquire_lease(self, run_id: str, holder: Holder, stale_after_s: float,
                      now: float = None):
        """
        Take the lease of ``run_id`` for ``holder``; return the holder taken over, or None.

        The lease is free, ``holder``'s own, or taken over when its holder's last beat is
        more than ``stale_after_s`` old or its holder is a process of this machine that has
        ended (``lease.is_dead``). Otherwise raises LeaseHeld naming the holder. Check and
        take are one transaction: of two drivers starting together, one gets the run.
        """
        now = time.time() if now is None else now

        def take():
            self._db.execute('BEGIN IMMEDIATE')   # the write lock before the check
            row = self._db.execute(f'SELECT {_LEASE_HOLDER}, beat_at FROM leases '
                                   f'WHERE run_id = ?', (run_id,)).fetchone()
            previous = None if row is None else Holder(*row[:4])
            if previous is not None and previous != holder:
                age_s = now - row[4]
                if age_s <= stale_after_s and not is_dead(previous):
                    raise LeaseHeld(
                        f'run {run_id!r} in {self.path} is held by a live driver: '
                        f'{previous.describe()}, last heartbeat {age_s:.0f} s ago (a lease '
                        f'is taken over after lease_timeout_s {stale_after_s:g} s without '
                        f'one, or at once when its process on this machine has ended)',
                        previous, age_s)
            self._db.execute(
                'INSERT OR REPLACE INTO leases VALUES (?, ?, ?, ?, ?, ?, ?)',
                (run_id, holder.host, holder.pid, holder.pid_start, holder.started_at, now,
                 now))
            return None if previous == holder else previous

        with self._lock:
            return self._write(take)

    def beat(self, run_id: str, holder: Holder, now: float = None) -> bool:
        """Renew ``holder``'s lease of ``run_id``; False when it holds it no longer."""
        now = time.time() if now is None else now
        with self._lock:
            cursor = self._write(lambda: self._db.execute(
                f'UPDATE leases SET beat_at = ? WHERE run_id = ? AND '
                f'({_LEASE_HOLDER}) = (?, ?, ?, ?)',
                (now, run_id, holder.host, holder.pid, holder.pid_start, holder.started_at)))
            return cursor.rowcount == 1

    def release_lease(self, run_id: str, holder: Holder) -> None:
        """Give up ``holder``'s lease of ``run_id``; a lease of another holder is left."""
        with self._lock:
            self._write(lambda: self._db.execute(
                f'DELETE FROM leases WHERE run_id = ? AND ({_LEASE_HOLDER}) = (?, ?, ?, ?)',
                (run_id, holder.host, holder.pid, holder.pid_start, holder.started_at)))

    def lease(self, run_id: str):
        """Return ``(holder, beat_at)`` of the lease of ``run_id``, or None when it is free."""
        with self._lock:
            row = self._db.execute(f'SELECT {_LEASE_HOLDER}, beat_at FROM leases '
                                   f'WHERE run_id = ?', (run_id,)).fetchone()
        return None if row is None else (Holder(*row[:4]), row[4])

    def save_plan(self, run_id: str, trials) -> None:
        """Commit a generation's trials (``ClanGA.plan``) before any is dispatched."""
        rows = [(run_id, t.trial_id, t.generation, t.clan, t.member, t.role, t.origin, t.note,
                 _genes_json(t.genes)) for t in trials]
        with self._lock:
            self._write(lambda: self._db.executemany(
                'INSERT OR IGNORE INTO trials VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)', rows))

    def load_plan(self, run_id: str) -> dict:
        """Return every stored trial of ``run_id`` by trial id (``ClanGA``'s ``planned``)."""
        with self._lock:
            rows = self._db.execute(
                'SELECT trial_id, generation, clan, member, origin, note, genes_json, role '
                'FROM trials WHERE run_id = ?', (run_id,)).fetchall()
        return {r[0]: Trial(r[0], r[1], r[2], r[3], json.loads(r[6]), r[4], r[5], r[7])
                for r in rows}

    def record(self, attempt: Attempt, result: AttemptResult, score: float,
               cell_id: str = '', sent_at: float = None, received_at: float = None) -> bool:
        """
        Commit one attempt; True when it is new, False for a duplicate (kept once).

        Timestamps are Unix seconds; ``received_at`` defaults to now.
        """
        trial = attempt.trial
        row = (attempt.run_id, trial.trial_id, attempt.repeat, trial.generation, trial.clan,
               trial.member, trial.role, trial.origin, _genes_json(trial.genes), attempt.seed,
               cell_id, int(result.outcome), Outcome(result.outcome).name, float(result.time_s),
               float(result.mean_force_n), float(result.peak_force_n),
               int(result.stages_completed), result.detail, float(score), sent_at,
               time.time() if received_at is None else received_at)
        with self._lock:
            cursor = self._write(lambda: self._db.execute(
                f'INSERT OR IGNORE INTO attempts ({_ATTEMPT_COLUMNS}) '
                f'VALUES ({", ".join("?" * len(row))})', row))
            return cursor.rowcount == 1

    def save_verdict(self, run_id: str, generation: int, verdict: dict) -> None:
        """Commit a verification point's verdict (``Verdict.to_dict``); it never changes."""
        text = json.dumps(verdict, allow_nan=False)
        with self._lock:
            self._write(lambda: self._db.execute(
                'INSERT OR IGNORE INTO verdicts VALUES (?, ?, ?)', (run_id, generation, text)))

    def verdicts(self, run_id: str) -> list:
        """Return the stored verdicts of ``run_id`` in generation order (plain values)."""
        with self._lock:
            rows = self._db.execute('SELECT verdict_json FROM verdicts WHERE run_id = ? '
                                    'ORDER BY generation', (run_id,)).fetchall()
        return [json.loads(r[0]) for r in rows]

    def count(self, run_id: str) -> int:
        """Count the committed attempts of ``run_id``."""
        with self._lock:
            return self._db.execute('SELECT COUNT(*) FROM attempts WHERE run_id = ?',
                                    (run_id,)).fetchone()[0]

    def origins(self, run_id: str, role: str) -> dict:
        """
        Count the planned trials of ``run_id`` in ``role`` by generation and origin.

        Returns ``{generation: {origin: count}}``, generations ascending, origins sorted;
        e.g. how many of each generation's children the model proposed.
        """
        with self._lock:
            rows = self._db.execute(
                'SELECT generation, origin, COUNT(*) FROM trials WHERE run_id = ? AND role = ? '
                'GROUP BY generation, origin', (run_id, role)).fetchall()
        counts = {}
        for generation, origin, n in rows:
            counts.setdefault(generation, {})[origin] = n
        return counts

    def attempt_table(self, run_id: str, columns) -> list:
        """
        Return the ``columns`` of every committed attempt of ``run_id`` as tuples, in plan order.

        Plan order is generation, clan, member, repeat; ``columns`` are names of the attempts
        table (``docs/store.md``): a name that is not one raises ValueError naming the allowed.
        """
        allowed = _ATTEMPT_COLUMNS.split(', ')
        unknown = [c for c in columns if c not in allowed]
        if unknown or not columns:
            raise ValueError(f'{list(columns)}: give one or more columns of the attempts table '
                             f'(not {unknown}); allowed: {allowed}')
        with self._lock:
            return self._db.execute(
                f'SELECT {", ".join(columns)} FROM attempts WHERE run_id = ? '
                'ORDER BY generation, clan, member, repeat', (run_id,)).fetchall()

    @staticmethod
    def committed_rows(path: str, run_id: str) -> dict:
        """
        Return every column of every committed attempt of ``run_id`` by key, read only.

        The key is ``(run_id, trial_id, repeat)``. Read from the file at ``path`` without
        opening a TrialStore, as every check from outside of a store another process writes
        (the fault campaign): nothing is created or written, and a file or schema not there
        yet reads as empty.
        """
        rows = _read_only(path, 'SELECT * FROM attempts WHERE run_id = ?', run_id)
        return {row[:3]: row for row in rows}

    @staticmethod
    def run_record(path: str, run_id: str) -> tuple:
        """
        Return ``(plan, attempts)`` of ``run_id``: what makes two runs the same run, read only.

        ``plan`` holds ``(trial_id, genes_json, origin)`` by trial id; ``attempts`` holds
        ``(trial_id, repeat, genes_json, seed, outcome, time_s, mean_force_n, peak_force_n,
        score)`` by key: not which cell ran an attempt, nor when.
        """
        return (_read_only(path, 'SELECT trial_id, genes_json, origin FROM trials '
                                 'WHERE run_id = ? ORDER BY trial_id', run_id),
                _read_only(path, 'SELECT trial_id, repeat, genes_json, seed, outcome, time_s, '
                                 'mean_force_n, peak_force_n, score FROM attempts '
                                 'WHERE run_id = ? ORDER BY trial_id, repeat', run_id))

    @staticmethod
    def file_problems(path: str, run_id: str) -> list:
        """Say what is wrong with the file, read only: its integrity, a key of ``run_id`` twice."""
        try:
            integrity = _read_only(path, 'PRAGMA integrity_check')
            twice = _read_only(path, 'SELECT trial_id, repeat, COUNT(*) FROM attempts WHERE '
                                     'run_id = ? GROUP BY trial_id, repeat HAVING COUNT(*) > 1',
                               run_id)
        except sqlite3.DatabaseError as error:   # too damaged for the check to read it
            return [f'integrity_check: {error}']
        problems = []
        if integrity != [('ok',)]:
            problems.append(f'integrity_check: {integrity[:3]}')
        if twice:
            problems.append(f'{len(twice)} keys stored more than once, e.g. {twice[0]}')
        return problems

    @staticmethod
    def census(path: str) -> dict:
        """Count the committed attempts by ``(run_id, cell_id)``, read only: who stored what."""
        return {(run_id, cell_id): n for run_id, cell_id, n in _read_only(
            path, 'SELECT run_id, cell_id, COUNT(*) FROM attempts GROUP BY run_id, cell_id')}

    def attempts(self, run_id: str) -> list:
        """Return every committed attempt of ``run_id`` (for resume), in commit order."""
        with self._lock:
            rows = self._db.execute(
                f'SELECT {_ATTEMPT_COLUMNS} FROM attempts WHERE run_id = ? ORDER BY rowid',
                (run_id,)).fetchall()
        return [_stored_attempt(r) for r in rows]

    def dataset(self, run_id: str = None, task: str = None) -> TrialData:
        """Return the attempts of one run, of every run of one task, or (both None) of all runs."""
        query = ('SELECT a.run_id, a.trial_id, a.repeat, a.genes_json, a.outcome, a.time_s, '
                 'a.mean_force_n, a.score FROM attempts a JOIN runs r USING (run_id)')
        clauses, args = [], []
        for column, value in (('a.run_id', run_id), ('r.task', task)):
            if value is not None:
                clauses.append(f'{column} = ?')
                args.append(value)
        if clauses:
            query += ' WHERE ' + ' AND '.join(clauses)
        with self._lock:
            rows = self._db.execute(query + ' ORDER BY a.rowid', args).fetchall()
        columns = list(zip(*rows)) if rows else [()] * 8
        genes = [json.loads(g) for g in columns[3]]
        lengths = sorted({len(g) for g in genes})
        if len(lengths) > 1:
            raise ValueError(f'the selected attempts have gene vectors of lengths {lengths}; '
                             f'select one task or run')
        return TrialData(
            run_id=np.array(columns[0], dtype=object), trial_id=np.array(columns[1], dtype=object),
            repeat=np.array(columns[2], dtype=int),
            genes=np.array(genes, dtype=float).reshape(len(genes), lengths[0] if genes else 0),
            outcome=np.array(columns[4], dtype=int), time_s=np.array(columns[5], dtype=float),
            mean_force_n=np.array(columns[6], dtype=float),
            score=np.array(columns[7], dtype=float))


def _read_only(path: str, query: str, *arguments) -> list:
    """Run ``query`` on the file at ``path`` opened read only; [] without a file or schema."""
    uri = pathlib.Path(path).absolute().as_uri() + '?mode=ro'
    try:
        with closing(sqlite3.connect(uri, uri=True)) as db:
            return db.execute(query, arguments).fetchall()
    except sqlite3.OperationalError:   # no file or no schema yet
        return []


def _stored_attempt(row):
    (run_id, trial_id, repeat, generation, clan, member, role, origin, genes_json, seed,
     cell_id, outcome, _name, time_s, mean_force_n, peak_force_n, stages, detail, score,
     sent_at, received_at) = row
    trial = Trial(trial_id, generation, clan, member, json.loads(genes_json), origin,
                  role=role)
    result = AttemptResult(Outcome(outcome), time_s, mean_force_n, peak_force_n, stages, detail)
    return StoredAttempt(Attempt(run_id, trial, repeat, seed), result, score, cell_id,
                         sent_at, received_at)
