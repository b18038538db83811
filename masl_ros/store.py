"""
The durable trial store: every attempt of every run in one SQLite file (WAL mode).

An attempt is committed before it counts towards a GA decision; inserts are idempotent
on (run_id, trial_id, repeat). The schema is documented in ``docs/store.md``.
"""

from dataclasses import dataclass
import json
import sqlite3
import threading
import time

import numpy as np

from masl_ros.ga import Attempt, AttemptKey, Trial
from masl_ros.trial import AttemptResult, Outcome

SCHEMA_VERSION = 1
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
"""
_ATTEMPT_COLUMNS = ('run_id, trial_id, repeat, generation, clan, member, role, origin, '
                    'genes_json, seed, cell_id, outcome, outcome_name, time_s, mean_force_n, '
                    'peak_force_n, stages_completed, detail, score, sent_at, received_at')


class RunConfigMismatch(ValueError):
    """A run id exists in the store with a different configuration."""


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
    """

    def __init__(self, path, synchronous: str = 'FULL'):
        if synchronous not in ('FULL', 'NORMAL'):
            raise ValueError(f"synchronous must be 'FULL' or 'NORMAL', got {synchronous!r}")
        self.path = str(path)
        self._lock = threading.Lock()
        self._db = sqlite3.connect(self.path, check_same_thread=False)
        self._db.execute('PRAGMA journal_mode=WAL')
        self._db.execute(f'PRAGMA synchronous={synchronous}')
        self._db.execute('PRAGMA foreign_keys=ON')
        version = self._db.execute('PRAGMA user_version').fetchone()[0]
        if version not in (0, SCHEMA_VERSION):
            raise ValueError(f'{self.path} has store schema version {version}; this code '
                             f'reads version {SCHEMA_VERSION}')
        self._db.executescript(_SCHEMA)
        self._db.execute(f'PRAGMA user_version={SCHEMA_VERSION}')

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
        with self._lock, self._db:
            row = self._db.execute('SELECT task, config_json FROM runs WHERE run_id = ?',
                                   (run_id,)).fetchone()
            if row is None:
                self._db.execute('INSERT INTO runs VALUES (?, ?, ?, ?)',
                                 (run_id, task, canonical, time.time()))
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

    def save_plan(self, run_id: str, trials) -> None:
        """Commit a generation's trials (``ClanGA.plan``) before any is dispatched."""
        rows = [(run_id, t.trial_id, t.generation, t.clan, t.member, t.role, t.origin, t.note,
                 _genes_json(t.genes)) for t in trials]
        with self._lock, self._db:
            self._db.executemany(
                'INSERT OR IGNORE INTO trials VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)', rows)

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
        with self._lock, self._db:
            cursor = self._db.execute(
                f'INSERT OR IGNORE INTO attempts ({_ATTEMPT_COLUMNS}) '
                f'VALUES ({", ".join("?" * len(row))})', row)
            return cursor.rowcount == 1

    def save_verdict(self, run_id: str, generation: int, verdict: dict) -> None:
        """Commit a verification point's verdict (``Verdict.to_dict``); it never changes."""
        with self._lock, self._db:
            self._db.execute('INSERT OR IGNORE INTO verdicts VALUES (?, ?, ?)',
                             (run_id, generation, json.dumps(verdict, allow_nan=False)))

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


def _stored_attempt(row):
    (run_id, trial_id, repeat, generation, clan, member, role, origin, genes_json, seed,
     cell_id, outcome, _name, time_s, mean_force_n, peak_force_n, stages, detail, score,
     sent_at, received_at) = row
    trial = Trial(trial_id, generation, clan, member, json.loads(genes_json), origin,
                  role=role)
    result = AttemptResult(Outcome(outcome), time_s, mean_force_n, peak_force_n, stages, detail)
    return StoredAttempt(Attempt(run_id, trial, repeat, seed), result, score, cell_id,
                         sent_at, received_at)
