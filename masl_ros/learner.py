"""The model node's memory: every logged attempt, when to refit, and the last fitted model."""

import threading
import time
from typing import Callable, NamedTuple, Optional

import numpy as np

from masl_ros.dataset import group_repeats, TrainingSet
from masl_ros.model import check_genes, PerformanceModel
from masl_ros.quality import assess_quality, ModelQuality
from masl_ros.scoring import Scoring
from masl_ros.trial import AttemptResult

EVERY_N_SEQUENCES = 'every_n_sequences'
EVERY_GENERATION = 'every_generation'
REFIT_POLICIES = (EVERY_N_SEQUENCES, EVERY_GENERATION)


class NotTrained(RuntimeError):
    """The model has not been fitted yet; the message says why."""


class Fit(NamedTuple):
    """A fitted model and the data it was fitted on."""

    model: PerformanceModel
    data: TrainingSet
    fit_time_s: float


class Learner:
    """
    Log attempts (scored by Eq. 3), refit a PerformanceModel on a policy, answer for it.

    Attempts are keyed by ``(run_id, trial_id, repeat)``: the same attempt from
    the trial store and from the result topic is kept once. Thread-safe:
    ``add`` and the queries may run while ``refit`` trains in another thread;
    queries use the last completed fit.
    """

    def __init__(self, lo, hi, mutable, scoring: Scoring,
                 make_model: Callable[[np.ndarray, np.ndarray], PerformanceModel],
                 refit_policy: str = EVERY_N_SEQUENCES, refit_every: int = 10,
                 min_sequences: int = 5):
        if refit_policy not in REFIT_POLICIES:
            raise ValueError(f'refit_policy {refit_policy!r} is not one of {REFIT_POLICIES}')
        for name, value in (('refit_every', refit_every), ('min_sequences', min_sequences)):
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
                raise ValueError(f'{name} must be an integer >= 1, got {value!r}')
        self.lo = np.asarray(lo, dtype=float)
        self.hi = np.asarray(hi, dtype=float)
        self.mutable = np.asarray(mutable, dtype=bool)
        self.scoring = scoring
        self.make_model = make_model
        self.refit_policy = refit_policy
        self.refit_every = refit_every
        self.min_sequences = min_sequences
        self._lock = threading.Lock()
        self._keys = set()
        self._genes = []
        self._scores = []
        self._sequences = set()
        self._generation = -1
        self._sequences_at_fit = 0
        self._generation_at_fit = -1
        self.fit: Optional[Fit] = None

    @property
    def n_attempts(self) -> int:
        """Count the attempts logged so far."""
        return len(self._scores)

    @property
    def n_sequences(self) -> int:
        """Count the distinct gene sequences logged so far."""
        return len(self._sequences)

    def add(self, key, genes, result: AttemptResult, generation: int = -1) -> bool:
        """Log one attempt; False for one already logged; ValueError for unusable genes."""
        if np.ndim(genes) != 1:
            raise ValueError(f'genes must be one gene sequence (1-D), got shape {np.shape(genes)}')
        row = check_genes(genes, self.lo, self.hi)[0]
        score = self.scoring.score(result)
        with self._lock:
            if key in self._keys:
                return False
            self._keys.add(key)
            self._genes.append(row)
            self._scores.append(score)
            self._sequences.add(row.tobytes())
            self._generation = max(self._generation, generation)
        return True

    def due(self) -> bool:
        """Whether the refit policy asks for a new fit now."""
        if self.n_sequences < self.min_sequences:
            return False
        if self.fit is None:
            return True
        if self.refit_policy == EVERY_GENERATION:
            return self._generation > self._generation_at_fit
        return self.n_sequences - self._sequences_at_fit >= self.refit_every

    def training_set(self) -> TrainingSet:
        """Per-sequence mean score and spread of every attempt logged so far."""
        return self._snapshot()[0]

    def _snapshot(self) -> tuple:
        """Return the training set with the sequence count and generation it holds."""
        with self._lock:
            genes, scores = np.array(self._genes), np.array(self._scores)
            sequences, generation = self.n_sequences, self._generation
        if len(scores) == 0:
            raise NotTrained('nothing to fit: no attempts logged')
        return group_repeats(genes, scores), sequences, generation

    def refit(self) -> Fit:
        """Fit a new model on everything logged so far and make it the one that answers."""
        data, sequences, generation = self._snapshot()
        started = time.perf_counter()
        model = self.make_model(self.lo, self.hi).fit(data.genes, data.mean)
        self.fit = Fit(model, data, time.perf_counter() - started)
        self._sequences_at_fit, self._generation_at_fit = sequences, generation
        return self.fit

    def _fitted(self) -> Fit:
        fit = self.fit
        if fit is None:
            raise NotTrained(f'not trained: {self.n_attempts} attempts on {self.n_sequences} '
                             f'sequences logged, {self.min_sequences} sequences needed')
        return fit

    def predict(self, candidates) -> np.ndarray:
        """Predict the score of each candidate gene sequence (rows)."""
        return self._fitted().model.predict(candidates)

    def quality(self, reference=None, grid_step: float = 0.1,
                half_width: int = 1) -> ModelQuality:
        """
        Compute Eqs. (4)-(11) for the last fit, on a surface through ``reference``.

        The default reference is the logged sequence with the best mean score.
        """
        fit = self._fitted()
        if reference is None or len(reference) == 0:
            reference = fit.data.genes[int(np.argmax(fit.data.mean))]
        return assess_quality(fit.model.predict, fit.data, self.lo, self.hi, self.mutable,
                              reference, grid_step=grid_step, half_width=half_width)
