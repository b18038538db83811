"""The model node's memory: every logged attempt, when to refit, and the last fitted model."""

import collections
import threading
import time
from typing import Callable, NamedTuple, Optional

import numpy as np

from masl_ros.checks import check_count
from masl_ros.learning.dataset import group_repeats, TrainingSet
from masl_ros.learning.network import check_genes, PerformanceModel
from masl_ros.learning.quality import assess_quality, ModelQuality
from masl_ros.search.scoring import clip_scores, Scoring
from masl_ros.trial import AttemptResult, Outcome

EVERY_N_SEQUENCES = 'every_n_sequences'
EVERY_GENERATION = 'every_generation'
REFIT_POLICIES = (EVERY_N_SEQUENCES, EVERY_GENERATION)


def predicted_scores(model) -> Callable[[np.ndarray], np.ndarray]:
    """
    Return the model's score predictions held in Eq. (3)'s range [0, 1].

    The network extrapolates past the data (answers of 1.85 were seen); a score cannot.
    """
    return lambda genes: clip_scores(model.predict(genes))


class NotTrained(RuntimeError):
    """The model has not been fitted yet; the message says why."""


class Fit(NamedTuple):
    """A fitted model, the data it was fitted on, and the attempts of each run in it."""

    model: PerformanceModel
    data: TrainingSet
    fit_time_s: float
    run_attempts: dict


class Learner:
    """
    Log attempts (scored by Eq. 3), refit a PerformanceModel on a policy, answer for it.

    Attempts are keyed by ``(run_id, trial_id, repeat)``: the same attempt from
    the trial store and from the result topic is kept once. Thread-safe:
    ``add`` and the queries may run while ``refit`` trains in another thread;
    queries use the last completed fit. A query pinned to a run (``run_id`` and
    ``min_attempts``) is answered from a fit on that run's attempts only, kept per
    run: whatever else is logged (other runs, attempts run by hand) does not change it.
    """

    KEPT_RUN_FITS = 8   # run-pinned fits kept for reuse, the most recently used

    def __init__(self, lo, hi, mutable, scoring: Scoring,
                 make_model: Callable[[np.ndarray, np.ndarray], PerformanceModel],
                 refit_policy: str = EVERY_N_SEQUENCES, refit_every: int = 10,
                 min_sequences: int = 5):
        if refit_policy not in REFIT_POLICIES:
            raise ValueError(f'refit_policy {refit_policy!r} is not one of {REFIT_POLICIES}')
        for name, value in (('refit_every', refit_every), ('min_sequences', min_sequences)):
            check_count(name, value, 1)
        self.lo = np.asarray(lo, dtype=float)
        self.hi = np.asarray(hi, dtype=float)
        self.mutable = np.asarray(mutable, dtype=bool)
        self.scoring = scoring
        self.make_model = make_model
        self.refit_policy = refit_policy
        self.refit_every = refit_every
        self.min_sequences = min_sequences
        self._lock = threading.Lock()
        self._fitting = threading.Lock()  # one fit at a time: background or on demand
        self._keys = set()
        self._rows = []  # (key, genes, score)
        self._run_attempts = collections.Counter()
        self._sequences = set()
        # Latest generation logged per run: each run numbers its generations from 0.
        self._generations = {}
        self._sequences_at_fit = 0
        self._generations_at_fit = {}
        self.fit: Optional[Fit] = None   # the background fit, on every attempt logged
        self._run_fits = collections.OrderedDict()   # run_id -> its run-pinned Fit
        self.n_unconverged_fits = 0  # fits stopped by the model's epoch cap

    @property
    def n_attempts(self) -> int:
        """Count the attempts logged so far."""
        return len(self._rows)

    @property
    def n_sequences(self) -> int:
        """Count the distinct gene sequences logged so far."""
        return len(self._sequences)

    def attempts_of(self, run_id: str) -> int:
        """Count the attempts of ``run_id`` logged so far."""
        return self._run_attempts[run_id]

    def add(self, key, genes, result: AttemptResult, generation: int = -1) -> bool:
        """
        Log one attempt; False for one already logged or not run; ValueError for bad genes.

        A ``BUSY`` result (the cell's queue was full) was not run: nothing to learn, and the
        attempt's real result, when it comes, is logged.
        """
        if result.outcome is Outcome.BUSY:
            return False
        if np.ndim(genes) != 1:
            raise ValueError(f'genes must be one gene sequence (1-D), got shape {np.shape(genes)}')
        row = check_genes(genes, self.lo, self.hi)[0]
        score = self.scoring.score(result)
        with self._lock:
            if key in self._keys:
                return False
            self._keys.add(key)
            self._rows.append((tuple(key), row, score))
            self._run_attempts[key[0]] += 1
            self._sequences.add(row.tobytes())
            if generation >= 0:
                self._generations[key[0]] = max(self._generations.get(key[0], -1), generation)
        return True

    def due(self) -> bool:
        """Whether the refit policy asks for a new fit now."""
        if self.n_sequences < self.min_sequences:
            return False
        if self.fit is None:
            return True
        if self.refit_policy == EVERY_GENERATION:
            with self._lock:
                latest = dict(self._generations)
            return any(generation > self._generations_at_fit.get(run_id, -1)
                       for run_id, generation in latest.items())
        return self.n_sequences - self._sequences_at_fit >= self.refit_every

    def training_set(self) -> TrainingSet:
        """Per-sequence mean score and spread of every attempt logged so far."""
        return self._snapshot()[0]

    def _snapshot(self, run_id: str = None) -> tuple:
        """
        Return the training set (of ``run_id``'s attempts only, if given) with its counts.

        Attempts are taken in key order, not arrival order, so that the same attempts
        always give the same training set (and, seeded, the same model).
        """
        with self._lock:
            rows = sorted((r for r in self._rows if run_id is None or r[0][0] == run_id),
                          key=lambda r: r[0])
            sequences, generations = self.n_sequences, dict(self._generations)
            run_attempts = dict(self._run_attempts) if run_id is None else {run_id: len(rows)}
        if not rows:
            raise NotTrained('nothing to fit: no attempts logged')
        data = group_repeats(np.array([r[1] for r in rows]), np.array([r[2] for r in rows]))
        return data, sequences, generations, run_attempts

    def refit(self) -> Fit:
        """Fit a new model on everything logged so far and make it the one that answers."""
        with self._fitting:
            data, sequences, generations, run_attempts = self._snapshot()
            self.fit = self._train(data, run_attempts)
            self._sequences_at_fit, self._generations_at_fit = sequences, generations
            return self.fit

    def fit_covering(self, run_id: str, min_attempts: int, timeout_s: float) -> Fit:
        """
        Return a fit on the attempts of ``run_id`` only, at least ``min_attempts`` of them.

        Waits up to ``timeout_s`` for attempts still on their way. A driver asking with
        the count it has committed so ranks on exactly the data it has, whatever the
        timing of results and background fits and whatever else is on the graph.
        """
        deadline = time.monotonic() + timeout_s
        while self._run_attempts[run_id] < min_attempts:
            if time.monotonic() > deadline:
                raise NotTrained(f'has {self._run_attempts[run_id]} of the {min_attempts} '
                                 f'attempts of run {run_id!r} after {timeout_s:g} s')
            time.sleep(0.005)
        with self._fitting:
            fit = self._run_fits.get(run_id)
            if fit is None or fit.run_attempts[run_id] < min_attempts:
                fit = self._fit_run(run_id)
            self._run_fits[run_id] = fit
            self._run_fits.move_to_end(run_id)
            while len(self._run_fits) > self.KEPT_RUN_FITS:
                self._run_fits.popitem(last=False)
            return fit

    def _fit_run(self, run_id: str) -> Fit:
        data, _, _, run_attempts = self._snapshot(run_id)
        if data.n_sequences < self.min_sequences:
            raise NotTrained(f'not trained for run {run_id!r}: {run_attempts[run_id]} '
                             f'attempts on {data.n_sequences} sequences logged, '
                             f'{self.min_sequences} sequences needed')
        return self._train(data, run_attempts)

    def _train(self, data: TrainingSet, run_attempts: dict) -> Fit:
        started = time.perf_counter()
        model = self.make_model(self.lo, self.hi).fit(data.genes, data.mean)
        self.n_unconverged_fits += not getattr(model, 'converged_', True)
        return Fit(model, data, time.perf_counter() - started, run_attempts)

    def run_fit(self, run_id: str) -> Optional[Fit]:
        """Return the last run-pinned fit of ``run_id``, or None."""
        return self._run_fits.get(run_id)

    def _fitted(self) -> Fit:
        fit = self.fit
        if fit is None:
            raise NotTrained(f'not trained: {self.n_attempts} attempts on {self.n_sequences} '
                             f'sequences logged, {self.min_sequences} sequences needed')
        return fit

    def fit_for(self, run_id: str = '', min_attempts: int = 0, timeout_s: float = 5.0) -> Fit:
        """Return the fit that answers: run-pinned (``fit_covering``) or the background one."""
        if min_attempts > 0:
            return self.fit_covering(run_id, min_attempts, timeout_s)
        return self._fitted()

    def predict(self, candidates, run_id: str = '', min_attempts: int = 0,
                timeout_s: float = 5.0) -> np.ndarray:
        """Predict the score of each candidate gene sequence (rows); see ``fit_covering``."""
        fit = self.fit_for(run_id, min_attempts, timeout_s)
        return predicted_scores(fit.model)(candidates)

    def quality(self, reference=None, grid_step: float = 0.1, half_width: int = 1,
                run_id: str = '', min_attempts: int = 0, timeout_s: float = 5.0,
                max_surface_points: int = None) -> ModelQuality:
        """
        Compute Eqs. (4)-(11) for the last fit, on a surface through ``reference``.

        The default reference is the logged sequence with the best mean score; see
        ``fit_covering`` for ``run_id`` and ``min_attempts``. A surface of more than
        ``max_surface_points`` points raises ``quality.SurfaceTooLarge``.
        """
        fit = self.fit_for(run_id, min_attempts, timeout_s)
        if reference is None or len(reference) == 0:
            reference = fit.data.genes[int(np.argmax(fit.data.mean))]
        return assess_quality(predicted_scores(fit.model), fit.data, self.lo, self.hi,
                              self.mutable, reference, grid_step=grid_step,
                              half_width=half_width, max_surface_points=max_surface_points)
