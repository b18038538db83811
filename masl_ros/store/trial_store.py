"""
The durable trial store: every attempt of every run in one SQLite file (WAL mode).

An attempt is committed before it counts towards a GA decision; inserts are idempotent
on (run_id, trial_id, repeat). The run's lease lives here too (``acquire_lease``, ``beat``).
The schema and the file checks are in ``masl_ros.store.schema`` (``docs/store.md``).
"""

import json
import logging
import os
import sqlite3
import threading
import time
from typing import Callable, Optional

import numpy as np

from masl_ros.store.lease import Holder, is_dead
from masl_ros.store.rows import (canonical_json, differences, genes_json, stored_attempt,
                                 TrialData)
from masl_ros.store.schema import (APPLICATION_ID, ATTEMPT_COLUMNS, attempt_columns,
                                   check_store_file, is_busy, LEASE_HOLDER, SCHEMA,
                                   SCHEMA_VERSION, StoreError)
from masl_ros.trial import Attempt, AttemptResult, Outcome, Trial


class LeaseHeld(Exception):
    """Another live driver holds the run's lease; the message names it and its last beat."""

    def __init__(self, message: str, holder, beat_age_s: float):
        super().__init__(message)
        self.holder = holder
        self.beat_age_s = beat_age_s


class RunConfigMismatch(ValueError):
    """A run id exists in the store with a different configuration."""


class TrialStore:
    """
    SQLite trial store; safe to share between threads of one process.

    ``synchronous='FULL'`` also survives power loss; ``'NORMAL'`` (faster) survives a
    killed process, which is all a resume needs.

    The file is checked (``check_store_file``) before anything is written: a foreign,
    corrupt or non-SQLite file raises StoreError and is left as it was. A write that
    finds the store locked by another process (SQLite waits ``timeout_s`` itself) is
    retried with backoff for up to ``busy_timeout_s``, each retry reported through
    ``on_busy(message)`` (default: the ``masl_ros.store`` logger); past that bound it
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
                SCHEMA + f'PRAGMA user_version={SCHEMA_VERSION};'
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
                if not is_busy(error):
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
        canonical = canonical_json(config)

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
        changed = differences(stored, given)
        if changed:
            raise RunConfigMismatch(
                f'run {run_id!r} exists in {self.path} with a different configuration; '
                f'resume it with the stored one or choose a new run id:\n  - '
                + '\n  - '.join(changed))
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
            row = self._db.execute(f'SELECT {LEASE_HOLDER}, beat_at FROM leases '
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
                f'({LEASE_HOLDER}) = (?, ?, ?, ?)',
                (now, run_id, holder.host, holder.pid, holder.pid_start, holder.started_at)))
            return cursor.rowcount == 1

    def release_lease(self, run_id: str, holder: Holder) -> None:
        """Give up ``holder``'s lease of ``run_id``; a lease of another holder is left."""
        with self._lock:
            self._write(lambda: self._db.execute(
                f'DELETE FROM leases WHERE run_id = ? AND ({LEASE_HOLDER}) = (?, ?, ?, ?)',
                (run_id, holder.host, holder.pid, holder.pid_start, holder.started_at)))

    def lease(self, run_id: str):
        """Return ``(holder, beat_at)`` of the lease of ``run_id``, or None when it is free."""
        with self._lock:
            row = self._db.execute(f'SELECT {LEASE_HOLDER}, beat_at FROM leases '
                                   f'WHERE run_id = ?', (run_id,)).fetchone()
        return None if row is None else (Holder(*row[:4]), row[4])

    def save_plan(self, run_id: str, trials) -> None:
        """Commit a generation's trials (``ClanGA.plan``) before any is dispatched."""
        rows = [(run_id, t.trial_id, t.generation, t.clan, t.member, t.role, t.origin, t.note,
                 genes_json(t.genes)) for t in trials]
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
               trial.member, trial.role, trial.origin, genes_json(trial.genes), attempt.seed,
               cell_id, int(result.outcome), Outcome(result.outcome).name, float(result.time_s),
               float(result.mean_force_n), float(result.peak_force_n),
               int(result.stages_completed), result.detail, float(score), sent_at,
               time.time() if received_at is None else received_at)
        with self._lock:
            cursor = self._write(lambda: self._db.execute(
                f'INSERT OR IGNORE INTO attempts ({ATTEMPT_COLUMNS}) '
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
        with self._lock:
            return self._db.execute(
                f'SELECT {attempt_columns(columns)} FROM attempts WHERE run_id = ? '
                'ORDER BY generation, clan, member, repeat', (run_id,)).fetchall()

    def attempts(self, run_id: str) -> list:
        """Return every committed attempt of ``run_id`` (for resume), in commit order."""
        with self._lock:
            rows = self._db.execute(
                f'SELECT {ATTEMPT_COLUMNS} FROM attempts WHERE run_id = ? ORDER BY rowid',
                (run_id,)).fetchall()
        return [stored_attempt(r) for r in rows]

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
