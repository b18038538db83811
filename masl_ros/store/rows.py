"""The store's rows as Python values: a committed attempt, the model's arrays, JSON forms."""

from dataclasses import dataclass
import json

import numpy as np

from masl_ros.trial import Attempt, AttemptKey, AttemptResult, Outcome, Trial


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


def canonical_json(config) -> str:
    return json.dumps(config, sort_keys=True, allow_nan=False)


def differences(stored, given, prefix=''):
    if isinstance(stored, dict) and isinstance(given, dict):
        return [d for k in sorted(set(stored) | set(given))
                for d in differences(stored.get(k), given.get(k), f'{prefix}{k}.')]
    if stored != given:
        return [f'{prefix.rstrip(".")}: stored {stored!r}, given {given!r}']
    return []


def genes_json(genes) -> str:
    return json.dumps([float(x) for x in genes])


def stored_attempt(row):
    (run_id, trial_id, repeat, generation, clan, member, role, origin, genes_json, seed,
     cell_id, outcome, _name, time_s, mean_force_n, peak_force_n, stages, detail, score,
     sent_at, received_at) = row
    trial = Trial(trial_id, generation, clan, member, json.loads(genes_json), origin,
                  role=role)
    result = AttemptResult(Outcome(outcome), time_s, mean_force_n, peak_force_n, stages, detail)
    return StoredAttempt(Attempt(run_id, trial, repeat, seed), result, score, cell_id,
                         sent_at, received_at)
