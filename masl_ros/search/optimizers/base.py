"""
The one interface every optimizer implements: generations of trials, ask/tell by attempt.

A generation is ``n_clans x (n_children + 1)`` trials (ids ``g<gen>-c<clan>-m<member>``),
each run ``n_repeats`` times, drawn when the generation starts (``_start_generation``) and
learned from when all its results are in (``_finish_generation``). So the order in which
results arrive changes nothing, and a resume that replays the stored results in key order
rebuilds the optimizer exactly. The Driver, the dispatcher, the trial store, verification
and the budget see only this interface (docs/search.md).
"""

import abc
from dataclasses import dataclass

import numpy as np

from masl_ros.search.assist import Unassisted
from masl_ros.trial import Attempt, attempt_seed, AttemptKey, parse_trial_id


@dataclass(frozen=True, eq=False)
class ClanSummary:
    """
    One clan's generation: how its parent did, who won, and the next sigma.

    Mean times count a failed attempt as ``t_max_s`` (it did not assemble in time). The
    parent's numbers are of this generation's attempts; the winner's are of the attempts
    the selection judged it on (``best_attempts``: R, or more for a pooled parent).
    """

    clan: int
    parent_mean_score: float
    parent_mean_time_s: float
    best_member: int
    best_mean_score: float
    best_mean_time_s: float
    best_success_rate: float
    best_attempts: int
    child_took_over: bool
    sigma_used: np.ndarray
    sigma_next: np.ndarray
    best_genes: np.ndarray
    note: str

    def to_dict(self) -> dict:
        """Return plain JSON-able values."""
        return {k: (v.tolist() if isinstance(v, np.ndarray) else v)
                for k, v in self.__dict__.items()}


@dataclass(frozen=True)
class GenerationSummary:
    """Every clan's summary of one completed generation (a point of the learning curve)."""

    generation: int
    clans: tuple

    @property
    def best_clan(self) -> ClanSummary:
        """Return the clan whose winner has the highest mean score (lowest index on ties)."""
        return max(self.clans, key=lambda c: (c.best_mean_score, -c.clan))

    def to_dict(self) -> dict:
        """Return plain JSON-able values."""
        return {'generation': self.generation, 'clans': [c.to_dict() for c in self.clans]}


@dataclass(frozen=True, eq=False)
class MemberAttempts:
    """The attempts a member is judged on: scores, times (failure = t_max), successes."""

    scores: np.ndarray
    times_s: np.ndarray
    succeeded: np.ndarray

    def extended(self, other) -> 'MemberAttempts':
        """Return these attempts followed by ``other``'s."""
        return MemberAttempts(np.concatenate([self.scores, other.scores]),
                              np.concatenate([self.times_s, other.times_s]),
                              np.concatenate([self.succeeded, other.succeeded]))


class Optimizer(abc.ABC):
    """
    Ask/tell over generations: ``plan`` and ``pending_attempts`` ask, ``tell`` answers.

    ``planned`` maps trial ids to stored ``Trial``s (from ``TrialStore.load_plan``): a
    generation found there is taken as stored instead of drawn again, so a resumed run
    evaluates exactly the trials it had dispatched, even with a model in the loop.
    A subclass draws a generation in ``_start_generation`` (setting ``_plan``) and
    selects in ``_finish_generation`` (returning its ``GenerationSummary``).
    """

    def __init__(self, config, run_id: str, strategy=None, planned=None):
        self.config = config
        self.run_id = run_id
        self.strategy = strategy if strategy is not None else Unassisted()
        self.scoring = config.scoring
        self.history = []
        self._planned = dict(planned or {})
        self._parents = np.tile(config.grandparent, (config.n_clans, 1))
        self._sigmas = np.tile(config.sigma0, (config.n_clans, 1))
        self.generation = 0
        self._start_generation()

    @property
    def done(self) -> bool:
        """Tell whether every generation is complete."""
        return self.generation >= self.config.n_generations

    @property
    def parents(self) -> np.ndarray:
        """Return the current parent of each clan, shape (n_clans, n_genes)."""
        return self._parents.copy()

    @property
    def sigmas(self) -> np.ndarray:
        """Return the current mutation spread of each clan, shape (n_clans, n_genes)."""
        return self._sigmas.copy()

    @property
    def best_genes(self) -> np.ndarray:
        """Return the best clan's winner of the last generation (before any: grandparent)."""
        if not self.history:
            return self.config.grandparent.copy()
        return self.history[-1].best_clan.best_genes.copy()

    @property
    def plan(self) -> tuple:
        """Return the current generation's trials (empty when done); save it before dispatching."""
        return self._plan

    def attempts(self) -> list:
        """Return all attempts of the current generation, ordered by clan, member, repeat."""
        common = self.config.common_offsets  # common random numbers: the parent's offsets
        return [Attempt(self.run_id, trial, r, attempt_seed(
                    self.config.seed, trial.generation, trial.clan,
                    0 if common else trial.member, r))
                for trial in self._plan for r in range(self.config.n_repeats)]

    def pending_attempts(self) -> list:
        """Return the attempts of the current generation that have no result yet."""
        return [a for a in self.attempts() if not self._told[self._index(a.key)]]

    def tell(self, key: AttemptKey, result):
        """
        Record one attempt's result; return the GenerationSummary it completed, else None.

        Raises ValueError for an attempt that is not an open attempt of the current
        generation (unknown, already told, or of another run or generation).
        """
        index = self._index(key)
        if self._told[index]:
            raise ValueError(f'attempt {tuple(key)} was already told')
        self._scores[index] = self.scoring.score(result)
        self._times_s[index] = self.scoring.counted_time_s(result)
        self._succeeded[index] = result.succeeded
        self._told[index] = True
        if not self._told.all():
            return None
        return self._complete_generation()

    def _complete_generation(self):
        """Select, record the generation's summary, start the next; return the summary."""
        summary = self._finish_generation()
        self.history.append(summary)
        self.generation += 1
        self._start_generation()
        return summary

    def _reset_results(self, n_repeats):
        """Clear the generation's result arrays, shape (clans, members, ``n_repeats``)."""
        shape = (self.config.n_clans, self.config.n_children + 1, n_repeats)
        self._scores = np.zeros(shape)
        self._times_s = np.zeros(shape)
        self._succeeded = np.zeros(shape, dtype=bool)
        self._told = np.zeros(shape, dtype=bool)

    def replay(self, stored) -> int:
        """
        Tell stored attempts (anything with ``.key`` and ``.result``) in generation order.

        Returns how many were told. Used on resume, with the store's attempts of this run.
        """
        records = sorted(stored, key=lambda s: parse_trial_id(s.key.trial_id) + (s.key.repeat,))
        for record in records:
            self.tell(record.key, record.result)
        return len(records)

    def new_attempts(self) -> list:
        """Return attempts opened within a generation since the last call (none here)."""
        return []

    def _index(self, key):
        return self._index_of(key, self.config.n_repeats)

    def _index_of(self, key, n_repeats):
        if key.run_id != self.run_id:
            raise ValueError(f'attempt {tuple(key)} belongs to run {key.run_id!r}, '
                             f'not {self.run_id!r}')
        generation, clan, member = parse_trial_id(key.trial_id)
        if generation != self.generation:
            raise ValueError(f'attempt {tuple(key)} is of generation {generation}, but '
                             f'generation {self.generation} is open')
        c = self.config
        if not (clan < c.n_clans and member <= c.n_children and 0 <= key.repeat < n_repeats):
            raise ValueError(f'attempt {tuple(key)} is outside {c.n_clans} clans x '
                             f'{c.n_children + 1} members x {n_repeats} repeats')
        return clan, member, key.repeat

    @abc.abstractmethod
    def _start_generation(self):
        """Reset the results and draw the open generation's plan (``_plan``; () when done)."""

    @abc.abstractmethod
    def _finish_generation(self) -> GenerationSummary:
        """Learn from the complete generation; return its summary."""
