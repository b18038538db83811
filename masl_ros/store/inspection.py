"""
Read-only looks at a trial store file another process may be writing (the fault campaign).

Each function opens the file read only for one query: nothing is created or written, and a
file or schema not there yet reads as empty.
"""

from contextlib import closing
import pathlib
import sqlite3

from masl_ros.store.schema import attempt_columns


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


def committed_columns(path: str, run_id: str, columns) -> list:
    """
    Return ``columns`` of every committed attempt of ``run_id`` as tuples, in commit order.

    ``columns`` are names of the attempts table (``docs/store.md``); any other name raises
    ValueError naming the allowed ones (nothing else goes into the query).
    """
    return _read_only(path, f'SELECT {attempt_columns(columns)} FROM attempts '
                            'WHERE run_id = ? ORDER BY rowid', run_id)


def lease_pid(path: str, run_id: str):
    """Return the pid of the process holding ``run_id``'s lease, or None when it is free."""
    rows = _read_only(path, 'SELECT pid FROM leases WHERE run_id = ?', run_id)
    return rows[0][0] if rows else None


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


def census(path: str) -> dict:
    """Count the committed attempts by ``(run_id, cell_id)``, read only: who stored what."""
    return {(run_id, cell_id): n for run_id, cell_id, n in _read_only(
        path, 'SELECT run_id, cell_id, COUNT(*) FROM attempts GROUP BY run_id, cell_id')}


def _read_only(path: str, query: str, *arguments) -> list:
    """Run ``query`` on the file at ``path`` opened read only; [] without a file or schema."""
    uri = pathlib.Path(path).absolute().as_uri() + '?mode=ro'
    try:
        with closing(sqlite3.connect(uri, uri=True)) as db:
            return db.execute(query, arguments).fetchall()
    except sqlite3.OperationalError:   # no file or no schema yet
        return []
