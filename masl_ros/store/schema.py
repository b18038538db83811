"""
The trial store's file: its schema, and which files a store may be opened at.

``check_store_file`` reads a path without changing it and refuses (``StoreError``) what
is not a masl store of this schema version. The schema is documented in ``docs/store.md``.
"""

import os
import pathlib
import sqlite3
from typing import Optional

SCHEMA_VERSION = 1
# PRAGMA application_id of every masl trial store: 'MASL' in ASCII. A file with another
# id, or with id 0 and tables that are not ours, belongs to someone else.
APPLICATION_ID = 0x4D41534C
_SQLITE_HEADER = b'SQLite format 3\x00'
_SQLITE_BUSY, _SQLITE_LOCKED = 5, 6
SCHEMA = """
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
ATTEMPT_COLUMNS = ('run_id, trial_id, repeat, generation, clan, member, role, origin, '
                   'genes_json, seed, cell_id, outcome, outcome_name, time_s, mean_force_n, '
                   'peak_force_n, stages_completed, detail, score, sent_at, received_at')
LEASE_HOLDER = 'host, pid, pid_start, started_at'


def attempt_columns(columns) -> str:
    """Return ``columns`` of the attempts table as SQL, or raise ValueError naming the allowed."""
    allowed = ATTEMPT_COLUMNS.split(', ')
    unknown = [c for c in columns if c not in allowed]
    if unknown or not columns:
        raise ValueError(f'{list(columns)}: give one or more columns of the attempts table '
                         f'(not {unknown}); allowed: {allowed}')
    return ', '.join(columns)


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
        db.executescript(SCHEMA)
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


def is_busy(error: sqlite3.OperationalError) -> bool:
    code = getattr(error, 'sqlite_errorcode', None)
    if code is not None:
        return code & 0xff in (_SQLITE_BUSY, _SQLITE_LOCKED)
    return 'locked' in str(error) or 'busy' in str(error)
