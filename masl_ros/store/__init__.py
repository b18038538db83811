"""
The trial store: every attempt of every run in one SQLite file, the run's lease, checks.

``TrialStore`` (``trial_store``) is the store a driver writes and a model reads;
``schema`` holds the schema and the checks of a file before it is opened;
``inspection`` reads a store another process writes, read only; ``lease`` says who holds
a run and keeps a lease beating; ``rows`` are its rows as Python values. SQL lives here only.
"""

from masl_ros.store.inspection import (census, committed_columns, committed_rows,
                                       file_problems, lease_pid, run_record)
from masl_ros.store.lease import Holder, is_dead, LeaseKeeper, this_process
from masl_ros.store.rows import StoredAttempt, TrialData
from masl_ros.store.schema import APPLICATION_ID, check_store_file, SCHEMA_VERSION, StoreError
from masl_ros.store.trial_store import LeaseHeld, RunConfigMismatch, TrialStore

__all__ = ['APPLICATION_ID', 'census', 'check_store_file', 'committed_columns', 'committed_rows',
           'file_problems', 'Holder', 'is_dead', 'lease_pid', 'LeaseHeld', 'LeaseKeeper',
           'run_record', 'RunConfigMismatch', 'SCHEMA_VERSION', 'StoredAttempt', 'StoreError',
           'this_process', 'TrialData', 'TrialStore']
