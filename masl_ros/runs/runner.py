"""
The run loop: GA + trial store + dispatcher, event-driven (``Driver``) or synchronous (``run``).

``Driver`` holds every decision a ROS driver node needs, so the node only converts
messages; ``run`` drives it with one cell and a direct ``evaluate`` callable: the
direct-core baseline of the benchmarks and the reference for resume semantics.
"""

import dataclasses
from dataclasses import dataclass
import math
import time

import numpy as np

from masl_ros.runs.dispatch import Dispatcher, ResultStatus
from masl_ros.search.assist import Unassisted
from masl_ros.search.optimizers import new_optimizer, Optimizer
from masl_ros.search.verification import (candidate_set, is_verification_id, MODEL_BEST,
                                          parse_verification_id, PREVIOUS_ANSWER, Verification)
from masl_ros.store import StoreError
from masl_ros.trial import Outcome


def run_config(config, strategy, verify=None) -> dict:
    """
    Return the JSON a run is stored and recognised by: GA parameters, assist, verification.

    ``verify`` appears only when set, so a run without verification keeps its stored config.
    """
    stored = {'ga': config.to_dict(), 'assist': strategy.describe()}
    if verify is not None:
        stored['verify'] = verify.to_dict()
    return stored


def resume_ga(store, run_id: str, config, strategy=None, task: str = '',
              verify=None) -> tuple:
    """
    Open (or re-open) a run in the store and rebuild its GA from what was committed.

    Returns ``(ga, n_replayed)`` (GA attempts only; verification attempts are not the GA's).
    Raises RunConfigMismatch when ``run_id`` was stored with another config, strategy,
    verification or task.
    """
    strategy = strategy if strategy is not None else Unassisted()
    store.open_run(run_id, run_config(config, strategy, verify), task)
    ga = new_optimizer(config, run_id, strategy, planned=store.load_plan(run_id))
    return ga, ga.replay(a for a in store.attempts(run_id)
                         if not is_verification_id(a.key.trial_id))


def check_result(result) -> None:
    """Raise ValueError naming the field when a result's numbers cannot be stored."""
    for name in ('time_s', 'mean_force_n', 'peak_force_n'):
        value = getattr(result, name)
        if not (math.isfinite(value) and value >= 0.0):
            raise ValueError(f'{name} must be a finite number >= 0 for any outcome, '
                             f'got {value!r} ({result.outcome.name})')


def echo_problem(attempt, run_task: str, genes=None, seed=None, task=None) -> str:
    """Say how a result's echo (each part checked when given) differs from what was sent."""
    if genes is not None:
        echoed = np.asarray(genes, dtype=float)
        if echoed.shape != attempt.genes.shape:
            return (f'genes echoed for {tuple(attempt.key)}: {echoed.size} values, '
                    f'{attempt.genes.size} were sent')
        if not np.array_equal(echoed, attempt.genes):
            changed = np.flatnonzero(echoed != attempt.genes).tolist()
            return f'genes echoed for {tuple(attempt.key)} differ at elements {changed[:5]}'
    if seed is not None and int(seed) != attempt.seed:
        return f'seed echoed for {tuple(attempt.key)} is {seed}, {attempt.seed} was sent'
    if task is not None and task != run_task:
        return f'task echoed for {tuple(attempt.key)} is {task!r}, {run_task!r} was sent'
    return ''


@dataclass(frozen=True)
class Handled:
    """
    What became of a received result.

    ``summary`` is set when it completed a generation, ``verdict`` when it completed a
    verification point. ``held`` counts the counted results a busy store has not taken
    yet (``store_error`` says why): they are kept, in order, until ``commit_pending``
    commits them, and only then told to the GA.
    """

    status: ResultStatus = None
    summary: object = None
    verdict: object = None
    held: int = 0
    store_error: str = ''
    refused: str = ''


class Driver:
    """
    An event-driven run: call ``poll`` on a timer and ``on_result`` per result message.

    Construction resumes ``run_id`` from ``store`` (nothing committed is re-run) and
    queues the open generation. Each counted result is committed before the GA is told;
    when it completes a generation the next one's plan is committed and queued.

    With ``verify`` (a ``VerifySettings``) the run verifies its candidates at the
    settings' points (``masl_ros.search.verification``) and ``answer`` is the last verdict's.
    ``predict_scores(genes) -> scores`` (the model), when given, adds the model's best
    predicted logged sequence to each verification set; with ``rank_by_model`` it also
    ranks the verified candidates (the model as a denoiser). A cell holds up to
    ``cell_depth`` attempts at once (``dispatch.Dispatcher``'s depth).
    """

    def __init__(self, store, run_id: str, config, strategy=None, task: str = '',
                 cell_ids=(), timeout_s: float = 60.0, clock=time.time, verify=None,
                 predict_scores=None, rank_by_model: bool = False, cell_depth: int = 1):
        self.store = store
        self.run_id = run_id
        self.task = task
        self.verify = verify
        self._predict_scores = predict_scores
        self._rank = predict_scores if rank_by_model else None
        self.ga, self.replayed = resume_ga(store, run_id, config, strategy, task, verify)
        self.dispatcher = Dispatcher(cell_ids, timeout_s, cell_depth)
        self._clock = clock
        self._sent_at = {}
        self._held = []   # counted results the store was too busy to take, oldest first
        self.verifications = {}
        self._points = verify.points(config.n_generations) if verify is not None else ()
        self._resume_verifications()
        self._queue_generation()

    @property
    def done(self) -> bool:
        """Tell whether the run is complete, its verification included."""
        return self.ga.done and len(self.verifications) == len(self._points) and all(
            v.done for v in self.verifications.values())

    @property
    def n_attempts(self) -> int:
        """Return the run's budget in attempts: the GA's and the most verification can take."""
        if self.verify is None:
            return self.ga.config.n_attempts
        candidates = self.ga.config.n_clans + 1 + (self._predict_scores is not None)
        return self.ga.config.n_attempts + self.verify.n_attempts(
            self.ga.config.n_generations, candidates)

    @property
    def verdict(self):
        """Return the latest completed verdict, or None."""
        done = [v.verdict for g, v in sorted(self.verifications.items()) if v.done]
        return done[-1] if done else None

    @property
    def answer(self):
        """Return the run's answer: the last verdict's, else (no verification) the GA's best."""
        if self.verify is None:
            return self.ga.best_genes
        verdict = self.verdict
        return verdict.answer_genes if verdict is not None else self.ga.config.grandparent.copy()

    def poll(self, now_s: float) -> list:
        """Return the sends (``dispatch.Send``) to publish now; ``now_s`` is monotonic seconds."""
        sends = self.dispatcher.assign(now_s)
        for send in sends:
            self._sent_at.setdefault(send.attempt.key, self._clock())
        return sends

    def on_result(self, key, cell_id: str, result, genes=None, seed=None,
                  task=None, now_s: float = None) -> Handled:
        """
        Handle one result for ``key = (run_id, trial_id, repeat)`` from ``cell_id``.

        A ``BUSY`` result (the cell's queue was full) hands the attempt back unrun: it is
        sent again (``Dispatcher.hand_back``; ``now_s``, monotonic s, defaults to now) and
        nothing is stored or told; ``Handled.refused`` says why.

        Raises ValueError for a malformed result (a non-finite or negative number, of any
        outcome) before anything is touched: log it and drop it. A late, duplicate or
        unknown result is returned as such and neither stored nor told. A counted result
        the store is too busy to take is held (``Handled.held``) until ``commit_pending``.

        A result counts only from a cell the attempt was sent to; ``genes``, ``seed`` and
        ``task``, the result's echo of its request (a node passes all three), must each be
        identical to what was sent when given. Anything else is refused
        (``ResultStatus.REFUSED``, ``Handled.refused`` says why), never stored nor told.
        """
        check_result(result)
        score = self.ga.scoring.score(result)
        echo = (genes, seed, task)
        check = None if all(part is None for part in echo) else (
            lambda attempt: echo_problem(attempt, self.task, *echo))
        if result.outcome is Outcome.BUSY:
            receipt = self.dispatcher.hand_back(
                key, cell_id, time.monotonic() if now_s is None else now_s,
                result.detail or f'cell {cell_id} was busy', check)
            return Handled(receipt.status, refused=receipt.reason)
        receipt = self.dispatcher.receive(key, cell_id, check)
        if not receipt.status.counts:
            return Handled(receipt.status, refused=receipt.reason)
        attempt = receipt.attempt
        self._held.append((attempt, result, score, cell_id,
                           self._sent_at.pop(attempt.key, None)))
        return self.commit_pending(receipt.status)

    @property
    def held(self) -> int:
        """Count the counted results waiting for a busy store."""
        return len(self._held)

    def commit_pending(self, status: ResultStatus = None) -> Handled:
        """
        Commit the held results oldest first, telling each to the GA once it is committed.

        Stops at the first write the store refuses as busy (``store.StoreError``, after
        its own retries) and keeps it and the rest for the next call.
        """
        handled = Handled(status)
        while self._held:
            attempt, result, score, cell_id, sent_at = self._held[0]
            try:
                self.store.record(attempt, result, score, cell_id, sent_at)
            except StoreError as error:
                return dataclasses.replace(handled, held=len(self._held),
                                           store_error=str(error))
            self._held.pop(0)
            told = self._tell(attempt, result)
            handled = dataclasses.replace(handled, summary=told.summary or handled.summary,
                                          verdict=told.verdict or handled.verdict)
        return handled

    def _tell(self, attempt, result) -> Handled:
        if is_verification_id(attempt.trial_id):
            generation, _ = parse_verification_id(attempt.trial_id)
            verdict = self.verifications[generation].tell(attempt.key, result)
            if verdict is not None:
                self.store.save_verdict(self.run_id, generation, verdict.to_dict())
                self._start_due()
            return Handled(verdict=verdict)
        summary = self.ga.tell(attempt.key, result)
        self.dispatcher.submit(self.ga.new_attempts())   # a racing round that just opened
        if summary is not None:
            if summary.generation in self._points:
                self._due.append(summary.generation)
                self._start_due()
            self._queue_generation()
        return Handled(summary=summary)

    def _queue_generation(self):
        if not self.ga.done:
            self.store.save_plan(self.run_id, self.ga.plan)
            self.dispatcher.submit(self.ga.pending_attempts())

    def _start_verification(self, generation, planned=None):
        """Set up the point after ``generation``; commit its plan unless it was stored."""
        verification = self._verification(generation, planned)
        self.verifications[generation] = verification
        if not planned:
            self.store.save_plan(self.run_id, verification.trials)
        return verification

    def _verification(self, generation, planned):
        config = self.ga.config
        common = (self.run_id, generation, config.seed, self.verify, self.ga.scoring)
        if planned:
            return Verification(*common, stored_trials=planned, rank=self._rank)
        parents = [clan.best_genes for clan in self.ga.history[generation].clans]
        labels, genes = candidate_set(config.grandparent, parents,
                                      self._previous_answer() + self._model_best())
        return Verification(*common, labels=labels, genes=genes, rank=self._rank)

    def _previous_answer(self) -> list:
        """Return ``[(PREVIOUS_ANSWER, genes)]`` when kept and recommended, else []."""
        verdict = self.verdict
        if not self.verify.keep_answer or verdict is None or not verdict.recommended:
            return []
        return [(PREVIOUS_ANSWER, verdict.answer_genes)]

    def _model_best(self) -> list:
        """Return ``[(MODEL_BEST, genes)]``: the logged sequence the model rates best, or []."""
        if self._predict_scores is None:
            return []
        logged = np.unique(np.array([t.genes for t in self.store.load_plan(self.run_id).values()
                                     if not is_verification_id(t.trial_id)]), axis=0)
        try:
            scores = np.asarray(self._predict_scores(logged), dtype=float)
        except Exception:  # no model, no model candidate: verification goes on without it
            return []
        if scores.shape != (len(logged),) or not np.all(np.isfinite(scores)):
            return []
        return [(MODEL_BEST, logged[int(np.argmax(scores))])]

    def _start_due(self, planned=None, stored=None):
        """
        Start the verification points the GA has reached, in order.

        With ``keep_answer`` a point waits for the previous point's verdict (its answer is
        a candidate). On resume, ``planned`` holds stored plans and ``stored`` stored
        attempts by point: each point is rebuilt and told its attempts before the next.
        """
        planned, stored = planned or {}, stored or {}
        while self._due:
            generation = self._due[0]
            earlier = [g for g in self.verifications if g < generation]
            if self.verify.keep_answer and earlier and not self.verifications[
                    max(earlier)].done:
                return
            self._due.pop(0)
            verification = self._start_verification(generation, planned.get(generation))
            for record in sorted(stored.get(generation, ()), key=lambda a: (
                    parse_verification_id(a.key.trial_id), a.key.repeat)):
                verification.tell(record.key, record.result)
                self.replayed += 1
            if verification.done:   # committed again in case the kill came before it was
                self.store.save_verdict(self.run_id, generation, verification.verdict.to_dict())
            self.dispatcher.submit(verification.pending_attempts())

    def _resume_verifications(self):
        """Rebuild the verification points the GA has reached, from the store."""
        self._due = []
        if self.verify is None:
            return
        planned, stored = {}, {}
        for trial_id, trial in self.store.load_plan(self.run_id).items():
            if is_verification_id(trial_id):
                planned.setdefault(trial.generation, []).append(trial)
        for record in self.store.attempts(self.run_id):
            if is_verification_id(record.key.trial_id):
                generation = parse_verification_id(record.key.trial_id)[0]
                stored.setdefault(generation, []).append(record)
        self._due = [g for g in self._points if g < len(self.ga.history)]
        self._start_due(planned, stored)


@dataclass(frozen=True)
class RunOutcome:
    """The finished (or stopped) run, its GA, and the attempts replayed and evaluated."""

    driver: Driver
    ga: Optimizer
    replayed: int
    evaluated: int


def run(store, run_id: str, config, evaluate, strategy=None, task: str = '',
        cell_id: str = 'direct', on_generation=None, on_verdict=None,
        **driver_options) -> RunOutcome:
    """
    Run (or resume) ``run_id`` to the end, calling ``evaluate(attempt) -> AttemptResult``.

    Each result is committed to ``store`` before the GA is told; ``on_generation`` is
    called with each GenerationSummary and ``on_verdict`` with each Verdict completed by a
    new result. ``driver_options`` go to :class:`Driver` (``verify``, ``predict_scores``,
    ``rank_by_model``).
    """
    driver = Driver(store, run_id, config, strategy, task, [cell_id], timeout_s=math.inf,
                    **driver_options)
    evaluated = 0
    while not driver.done:
        for send in driver.poll(time.monotonic()):
            handled = driver.on_result(send.attempt.key, cell_id, evaluate(send.attempt))
            evaluated += 1
            if handled.summary is not None and on_generation is not None:
                on_generation(handled.summary)
            if handled.verdict is not None and on_verdict is not None:
                on_verdict(handled.verdict)
    return RunOutcome(driver, driver.ga, driver.replayed, evaluated)
