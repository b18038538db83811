"""
The clan GA of method.md section 3, ask/tell shaped for an event-driven driver.

All random draws of a generation happen when it starts (one generator per generation
and clan, derived from the run seed), and selection happens only when the generation's
complete set of results is in, so the order in which results arrive changes nothing.
"""

from dataclasses import dataclass

import numpy as np

from masl_ros.search.assist import Unassisted
from masl_ros.search.gene_space import LCB, PAPER
from masl_ros.trial import Attempt, attempt_seed, AttemptKey, parse_trial_id, Trial, trial_id_of


def _clan_rng(run_seed, generation, clan):
    return np.random.default_rng(np.random.SeedSequence(run_seed, spawn_key=(0, generation, clan)))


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


class ClanGA:
    """
    ``n_clans`` independent clans evolved from one grandparent; feed it with ``tell``.

    ``planned`` maps trial ids to stored ``Trial``s (from ``TrialStore.load_plan``): a
    generation found there is taken as stored instead of drawn again, so a resumed run
    evaluates exactly the children it had dispatched, even with a model in the loop.
    """

    def __init__(self, config, run_id: str, strategy=None, planned=None):
        self.config = config
        self.run_id = run_id
        self.strategy = strategy if strategy is not None else Unassisted()
        self.scoring = config.scoring
        self.history = []
        self._space = config.space
        self._planned = dict(planned or {})
        self._parents = np.tile(config.grandparent, (config.n_clans, 1))
        self._sigmas = np.tile(config.sigma0, (config.n_clans, 1))
        # Each parent's earlier attempts (scores, times, successes), kept when pooling.
        self._pooled = [_NO_ATTEMPTS] * config.n_clans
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

    def _start_generation(self):
        c = self.config
        self._reset_results(c.n_repeats)
        self._plan = () if self.done else tuple(
            t for clan in range(c.n_clans) for t in self._clan_trials(clan))

    def _clan_trials(self, clan):
        g = self.generation
        ids = [trial_id_of(g, clan, m) for m in range(self.config.n_children + 1)]
        if ids[0] in self._planned:
            return self._stored_trials(ids)
        parent = Trial(ids[0], g, clan, 0, self._parents[clan].copy())
        choice = self.strategy.choose(g, self._parents[clan], self._sigmas[clan],
                                      self.config.n_children, self._space,
                                      _clan_rng(self.config.seed, g, clan))
        return [parent] + [Trial(ids[m + 1], g, clan, m + 1, genes, origin, choice.note)
                           for m, (genes, origin) in enumerate(zip(choice.children,
                                                                   choice.origins))]

    def _stored_trials(self, ids):
        missing = [i for i in ids if i not in self._planned]
        if missing:
            raise ValueError(f'the stored plan lacks trials {missing}')
        trials = [self._planned[i] for i in ids]
        clan = trials[0].clan
        if not np.array_equal(trials[0].genes, self._parents[clan]):
            raise ValueError(f'stored parent {ids[0]} differs from the parent the results '
                             f'select; the store does not belong to this config and seed')
        return trials

    def _finish_generation(self):
        c = self.config
        natural_sd = natural_score_sd(self._scores)
        clans = []
        for clan in range(c.n_clans):
            trials = self._plan[clan * (c.n_children + 1):(clan + 1) * (c.n_children + 1)]
            members = [_MemberAttempts(self._scores[clan, m], self._times_s[clan, m],
                                       self._succeeded[clan, m])
                       for m in range(c.n_children + 1)]
            if c.selection != PAPER:   # the parent keeps its earlier attempts
                members[0] = self._pooled[clan].extended(members[0])
            values = [self._selection_value(m, natural_sd) for m in members]
            best_child = 1 + int(np.argmax(values[1:]))  # first of equal bests
            took_over = bool(values[best_child] > values[0])  # ties: the parent stays
            winner = best_child if took_over else 0
            sigma_used = self._sigmas[clan].copy()
            # Eq. (2): bimodal learning rate
            self._sigmas[clan] = sigma_used * (c.lambda_s if took_over else c.lambda_f)
            self._parents[clan] = trials[winner].genes
            self._pooled[clan] = members[winner]
            clans.append(ClanSummary(
                clan=clan, parent_mean_score=float(self._scores[clan, 0].mean()),
                parent_mean_time_s=float(self._times_s[clan, 0].mean()), best_member=winner,
                best_mean_score=float(members[winner].scores.mean()),
                best_mean_time_s=float(members[winner].times_s.mean()),
                best_success_rate=float(members[winner].succeeded.mean()),
                best_attempts=len(members[winner].scores),
                child_took_over=took_over, sigma_used=sigma_used,
                sigma_next=self._sigmas[clan].copy(), best_genes=trials[winner].genes.copy(),
                note=trials[-1].note))
        return GenerationSummary(self.generation, tuple(clans))

    def _selection_value(self, member, natural_sd):
        """Return what selection compares: the mean score, or its lower confidence bound."""
        mean = float(member.scores.mean())
        if self.config.selection != LCB:
            return mean
        n = len(member.scores)
        own_sd = float(member.scores.std(ddof=1)) if n > 1 else 0.0
        # A few lucky attempts can agree closely: the spread is at least the natural one.
        return mean - self.config.lcb_z * max(own_sd, natural_sd) / np.sqrt(n)


def natural_score_sd(scores) -> float:
    """
    Return the natural spread of one attempt's score in a generation (Eq. 5 in score units).

    ``scores`` has shape (clans, members, repeats): the root mean within-member variance
    (ddof 1); with one repeat, the spread of all scores (an upper bound).
    """
    scores = np.asarray(scores, dtype=float)
    if scores.shape[-1] < 2:
        return float(scores.std(ddof=1)) if scores.size > 1 else 0.0
    return float(np.sqrt(scores.var(axis=-1, ddof=1).mean()))


@dataclass(frozen=True, eq=False)
class _MemberAttempts:
    """The attempts a member is judged on: scores, times (failure = t_max), successes."""

    scores: np.ndarray
    times_s: np.ndarray
    succeeded: np.ndarray

    def extended(self, other) -> '_MemberAttempts':
        """Return these attempts followed by ``other``'s."""
        return _MemberAttempts(np.concatenate([self.scores, other.scores]),
                               np.concatenate([self.times_s, other.times_s]),
                               np.concatenate([self.succeeded, other.succeeded]))


_NO_ATTEMPTS = _MemberAttempts(np.zeros(0), np.zeros(0), np.zeros(0, dtype=bool))
