"""The per-attempt score the GA maximises: Eq. (3) of method.md."""

from dataclasses import dataclass
import math

import numpy as np

from masl_ros.trial import AttemptResult, Outcome

SCORE_MIN, SCORE_MAX = 0.0, 1.0   # the range Eq. (3) is clipped to


def clip_scores(scores) -> np.ndarray:
    """Hold scores (e.g. a model's predictions of Eq. 3) inside Eq. (3)'s range."""
    return np.clip(np.asarray(scores, dtype=float), SCORE_MIN, SCORE_MAX)


def _is_real(value) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(
        value, bool) and math.isfinite(value)


def score_problems(beta: float, t_max_s: float, f_max_n: float) -> list:
    """Return one message per invalid Eq. (3) parameter (empty when all are valid)."""
    problems = []
    if not (_is_real(beta) and 0.0 <= beta <= 1.0):
        problems.append(f'beta must be in [0, 1], got {beta!r}')
    if not (_is_real(t_max_s) and t_max_s > 0.0):
        problems.append(f't_max_s must be a finite number > 0, got {t_max_s!r}')
    if not (_is_real(f_max_n) and f_max_n > 0.0):
        problems.append(f'f_max_n must be a finite number > 0, got {f_max_n!r}')
    return problems


@dataclass(frozen=True)
class Scoring:
    """
    Eq. (3): ``S = beta (1 - t / t_max) + (1 - beta) (1 - f / f_max)``, clipped to [0, 1].

    A failed or invalid attempt scores 0. ``beta = 1`` switches the force term off.
    """

    beta: float
    t_max_s: float
    f_max_n: float

    def __post_init__(self):
        problems = score_problems(self.beta, self.t_max_s, self.f_max_n)
        if problems:
            raise ValueError('invalid score parameters: ' + '; '.join(problems))

    def counted_time_s(self, result: AttemptResult) -> float:
        """Return the attempt's time as expected times count it: a failure counts as t_max."""
        return result.time_s if result.succeeded else self.t_max_s

    def score(self, result: AttemptResult) -> float:
        """Score one attempt result."""
        return float(self.scores([result.outcome], [result.time_s], [result.mean_force_n])[0])

    def scores(self, outcome, time_s, mean_force_n) -> np.ndarray:
        """Score arrays of attempts (outcome codes, times in s, mean forces in N) at once."""
        outcome = np.asarray(outcome, dtype=int)
        time_s = np.asarray(time_s, dtype=float)
        mean_force_n = np.asarray(mean_force_n, dtype=float)
        succeeded = outcome == Outcome.SUCCESS
        bad = succeeded & ~(np.isfinite(time_s) & np.isfinite(mean_force_n)
                            & (time_s >= 0.0) & (mean_force_n >= 0.0))
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ValueError(
                f'a successful attempt needs finite time_s >= 0 and mean_force_n >= 0, '
                f'got time_s={time_s[i]}, mean_force_n={mean_force_n[i]}')
        # Eq. (3)
        raw = (self.beta * (1.0 - time_s / self.t_max_s)
               + (1.0 - self.beta) * (1.0 - mean_force_n / self.f_max_n))
        return np.where(succeeded, clip_scores(raw), SCORE_MIN)
