"""
Verification before any answer: the run's candidates re-run on fresh, common start offsets.

At a verification point (after a GA generation) every candidate — the grandparent, every
clan's parent and, when a model is up, the model's best predicted sequence — runs
``repeats`` attempts on the same offsets, drawn from the run seed with spawn key
``(seeds.VERIFY, generation, repeat)``: disjoint from the GA's keys ``(0, ...)`` and
``(1, ...)`` and from the held-out bank's ``(2, ...)`` (``masl_ros.studies.held_out``).

The answer is the candidate with the best verified mean Eq. (3) score, if it beats the
grandparent by a paired one-sided t-test at ``alpha`` (Bonferroni-corrected for the
number of candidates it was picked from); otherwise the grandparent stays the answer and
the verdict says why. Ask/tell shaped like ``ga.ClanGA``.
"""

import dataclasses
from dataclasses import dataclass
import math
import re

import numpy as np
from scipy import stats

from masl_ros import seeds
from masl_ros.checks import check_count
from masl_ros.trial import Attempt, AttemptKey, Trial

VERIFY = 'verify'
GRANDPARENT = 'grandparent'
MODEL_BEST = 'model best'
PREVIOUS_ANSWER = 'previous answer'
_TRIAL_ID = re.compile(r'^v(\d+)-k(\d+)$')


def verification_trial_id(generation: int, index: int) -> str:
    """Return the trial id of candidate ``index`` verified after ``generation``."""
    return f'v{generation}-k{index}'


def is_verification_id(trial_id: str) -> bool:
    """Tell whether a trial id names a verification trial."""
    return _TRIAL_ID.match(trial_id) is not None


def parse_verification_id(trial_id: str) -> tuple:
    """Return ``(generation, index)`` of a verification trial id, or raise ValueError."""
    match = _TRIAL_ID.match(trial_id)
    if match is None:
        raise ValueError(f"trial id {trial_id!r} is not of the form 'v<gen>-k<index>'")
    return tuple(int(x) for x in match.groups())


def verification_seed(run_seed: int, generation: int, repeat: int) -> int:
    """Return the start-uncertainty seed (uint32) of a verification repeat (every candidate)."""
    return seeds.seed32(run_seed, seeds.VERIFY, generation, repeat)


@dataclass(frozen=True)
class VerifySettings:
    """
    When to verify, how hard, and how sure the answer must be.

    ``keep_answer``: a point's verification set also holds the answer the last point
    recommended, so a later point replaces it only with a candidate verified better than
    the grandparent, or keeps it when it is verified again (False: each point judges the
    current parents alone, and may fall back to the grandparent).
    """

    repeats: int = 20
    every: int = 0          # also after every ``every`` generations (0: only at the end)
    alpha: float = 0.05
    keep_answer: bool = False

    def to_dict(self) -> dict:
        """Return plain values; ``keep_answer`` only when set (earlier runs' configs hold)."""
        values = dataclasses.asdict(self)
        if not self.keep_answer:
            del values['keep_answer']
        return values

    def __post_init__(self):
        for name, minimum in (('repeats', 2), ('every', 0)):
            check_count(f'verify {name}', getattr(self, name), minimum)
        if not (isinstance(self.alpha, (int, float)) and 0.0 < self.alpha < 1.0):
            raise ValueError(f'verify alpha must be in (0, 1), got {self.alpha!r}')
        if not isinstance(self.keep_answer, bool):
            raise ValueError(f'verify keep_answer must be true or false, got '
                             f'{self.keep_answer!r}')

    def points(self, n_generations: int) -> tuple:
        """Return the generations after which to verify; the last one always."""
        last = n_generations - 1
        every = range(self.every - 1, last, self.every) if self.every else ()
        return tuple(every) + (last,)

    def n_attempts(self, n_generations: int, n_candidates: int) -> int:
        """Return the most attempts the run's verification can take."""
        return len(self.points(n_generations)) * n_candidates * self.repeats


def candidate_set(grandparent, parents, extra=()) -> tuple:
    """
    Return ``(labels, genes)`` of a verification set, the grandparent first, no duplicates.

    ``parents`` are the clans' current parents; ``extra`` is ``(label, genes)`` pairs (the
    model's best predicted sequence). A sequence equal to an earlier one joins its label.
    """
    labels, genes = [GRANDPARENT], [np.asarray(grandparent, dtype=float)]
    named = [(f'clan {c} parent', p) for c, p in enumerate(parents)] + list(extra)
    for label, candidate in named:
        candidate = np.asarray(candidate, dtype=float)
        same = [i for i, g in enumerate(genes) if np.array_equal(g, candidate)]
        if same:
            labels[same[0]] += f' = {label}'
        else:
            labels.append(label)
            genes.append(candidate)
    return tuple(labels), tuple(genes)


@dataclass(frozen=True, eq=False)
class VerifiedCandidate:
    """One candidate's verification: per-offset scores and times (failure = t_max)."""

    label: str
    genes: np.ndarray
    scores: np.ndarray
    times_s: np.ndarray
    succeeded: np.ndarray
    mean_force_n: float
    gain_score: float = 0.0        # mean paired score difference to the grandparent
    gain_se: float = 0.0
    p_value: float = 1.0           # one-sided: H1 the candidate scores higher

    @property
    def mean_score(self) -> float:
        """Return the verified mean Eq. (3) score."""
        return float(self.scores.mean())

    @property
    def expected_time_s(self) -> float:
        """Return the verified mean time (failure = t_max)."""
        return float(self.times_s.mean())

    @property
    def time_se_s(self) -> float:
        """Return the standard error of the verified mean time."""
        return float(self.times_s.std(ddof=1) / math.sqrt(len(self.times_s)))

    def to_dict(self) -> dict:
        """Return plain JSON-able values."""
        return {'label': self.label, 'genes': self.genes.tolist(),
                'mean_score': self.mean_score, 'expected_time_s': self.expected_time_s,
                'time_se_s': self.time_se_s, 'success_rate': float(self.succeeded.mean()),
                'mean_force_n': self.mean_force_n, 'gain_score': self.gain_score,
                'gain_se': self.gain_se, 'p_value': self.p_value,
                'times_s': self.times_s.tolist()}


@dataclass(frozen=True, eq=False)
class Verdict:
    """A verification point's result: every candidate, the best, and the answer with why."""

    generation: int
    candidates: tuple
    best: int
    answer: int
    reason: str

    @property
    def recommended(self) -> bool:
        """Tell whether a candidate other than the grandparent is recommended."""
        return self.answer != 0

    @property
    def answer_genes(self) -> np.ndarray:
        """Return the answer's gene vector."""
        return self.candidates[self.answer].genes.copy()

    def to_dict(self) -> dict:
        """Return plain JSON-able values."""
        return {'generation': self.generation, 'best': self.best, 'answer': self.answer,
                'recommended': self.recommended, 'reason': self.reason,
                'candidates': [c.to_dict() for c in self.candidates]}


def paired_gain(scores, reference) -> tuple:
    """
    Return ``(mean, se, p)``: paired score gain over ``reference`` and its one-sided p-value.

    A t-test on the per-offset differences; with no spread the p-value is 0 for a positive
    gain and 1 otherwise.
    """
    difference = np.asarray(scores, dtype=float) - np.asarray(reference, dtype=float)
    mean = float(difference.mean())
    se = float(difference.std(ddof=1) / math.sqrt(len(difference)))
    if se == 0.0:
        return mean, se, 0.0 if mean > 0.0 else 1.0
    return mean, se, float(stats.t.sf(mean / se, df=len(difference) - 1))


def judge(generation, labels, genes, scores, times_s, succeeded, forces_n, alpha,
          rank_scores=None) -> Verdict:
    """
    Return the Verdict of one point from (candidates x repeats) arrays, grandparent first.

    The best is the highest verified mean score (or, with ``rank_scores``, the highest of
    those, e.g. the model's predictions: a denoised ranking, still verified); it is the
    answer when its paired gain over the grandparent has p < alpha / (candidates - 1).
    """
    scores = np.asarray(scores, dtype=float)
    candidates = [VerifiedCandidate(labels[0], genes[0], scores[0], times_s[0], succeeded[0],
                                    float(forces_n[0]))]
    for i in range(1, len(labels)):
        gain, se, p = paired_gain(scores[i], scores[0])
        candidates.append(VerifiedCandidate(labels[i], genes[i], scores[i], times_s[i],
                                            succeeded[i], float(forces_n[i]), gain, se, p))
    ranking = scores.mean(axis=1) if rank_scores is None else np.asarray(rank_scores, float)
    best = int(np.argmax(ranking))   # the grandparent (index 0) on ties
    by = 'verified mean' if rank_scores is None else 'model prediction'
    if best == 0:
        return Verdict(generation, tuple(candidates), 0, 0,
                       f'no candidate beats the grandparent on {by}; the grandparent stays')
    threshold = alpha / (len(labels) - 1)
    chosen = candidates[best]
    summary = (f'{chosen.label}: {chosen.expected_time_s:.3f} s vs grandparent '
               f'{candidates[0].expected_time_s:.3f} s, score gain {chosen.gain_score:+.4f} '
               f'+- {chosen.gain_se:.4f}, p = {chosen.p_value:.3g}')
    if chosen.p_value < threshold:
        return Verdict(generation, tuple(candidates), best, best,
                       f'best by {by}, {summary} < {threshold:.3g}: recommended')
    return Verdict(generation, tuple(candidates), best, 0,
                   f'best by {by}, {summary} >= alpha / {len(labels) - 1} = '
                   f'{threshold:.3g}: not better than the grandparent with confidence; '
                   f'the grandparent stays')


class Verification:
    """
    One verification point: every candidate on the same ``repeats`` fresh offsets.

    ``trials`` go to the store (``save_plan``) before any attempt is dispatched; a resumed
    point passes the stored trials instead of candidates. ``rank(genes) -> scores | None``,
    when given, ranks the candidates when the point completes (the model as a denoiser);
    None or a bad answer falls back to the verified means.
    """

    def __init__(self, run_id, generation, run_seed, settings, scoring, labels=(),
                 genes=(), stored_trials=None, rank=None):
        self.run_id = run_id
        self.generation = generation
        self.settings = settings
        self.scoring = scoring
        if stored_trials is not None:
            stored = sorted(stored_trials, key=lambda t: t.member)
            labels, genes = [t.origin for t in stored], [t.genes for t in stored]
        self.trials = tuple(Trial(verification_trial_id(generation, i), generation, -1, i, g,
                                  label, role=VERIFY)
                            for i, (label, g) in enumerate(zip(labels, genes)))
        if not self.trials or self.trials[0].origin.split(' = ')[0] != GRANDPARENT:
            raise ValueError('a verification set starts with the grandparent')
        self.rank = rank
        self._seeds = [verification_seed(run_seed, generation, r)
                       for r in range(settings.repeats)]
        shape = (len(self.trials), settings.repeats)
        self._scores = np.zeros(shape)
        self._times_s = np.zeros(shape)
        self._succeeded = np.zeros(shape, dtype=bool)
        self._forces_n = np.zeros(shape)
        self._told = np.zeros(shape, dtype=bool)
        self.verdict = None

    @property
    def done(self) -> bool:
        """Tell whether every attempt has a result."""
        return self.verdict is not None

    def attempts(self) -> list:
        """Return every attempt of the point, ordered by candidate and repeat."""
        return [Attempt(self.run_id, trial, r, self._seeds[r])
                for trial in self.trials for r in range(self.settings.repeats)]

    def pending_attempts(self) -> list:
        """Return the attempts that have no result yet."""
        return [a for a in self.attempts() if not self._told[a.trial.member, a.repeat]]

    def owns(self, key: AttemptKey) -> bool:
        """Tell whether ``key`` is an attempt of this point."""
        return (key.run_id == self.run_id and is_verification_id(key.trial_id)
                and parse_verification_id(key.trial_id)[0] == self.generation)

    def tell(self, key: AttemptKey, result):
        """Record one result; return the Verdict it completed, else None."""
        _, index = parse_verification_id(key.trial_id)
        if not (self.owns(key) and index < len(self.trials)
                and 0 <= key.repeat < self.settings.repeats):
            raise ValueError(f'attempt {tuple(key)} is not an attempt of the verification '
                             f'after generation {self.generation} of run {self.run_id!r}')
        if self._told[index, key.repeat]:
            raise ValueError(f'attempt {tuple(key)} was already told')
        self._scores[index, key.repeat] = self.scoring.score(result)
        self._times_s[index, key.repeat] = self.scoring.counted_time_s(result)
        self._succeeded[index, key.repeat] = result.succeeded
        self._forces_n[index, key.repeat] = result.mean_force_n
        self._told[index, key.repeat] = True
        if not self._told.all():
            return None
        self.verdict = judge(self.generation, [t.origin for t in self.trials],
                             [t.genes for t in self.trials], self._scores, self._times_s,
                             self._succeeded, self._forces_n.mean(axis=1),
                             self.settings.alpha, self._rank_scores())
        return self.verdict

    def _rank_scores(self):
        """Return the model's scores of the candidates, or None (rank by verified mean)."""
        if self.rank is None:
            return None
        try:
            scores = self.rank(np.array([t.genes for t in self.trials]))
        except Exception:  # any model failure means: rank by the verified means
            return None
        if scores is None:
            return None
        scores = np.asarray(scores, dtype=float)
        return scores if scores.shape == (len(self.trials),) and np.all(
            np.isfinite(scores)) else None
