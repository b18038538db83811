"""
The run loop: GA + trial store + dispatcher, event-driven (``Driver``) or synchronous (``run``).

``Driver`` holds every decision a ROS driver node needs, so the node only converts
messages; ``run`` drives it with one cell and a direct ``evaluate`` callable: the
direct-core baseline of the benchmarks and the reference for resume semantics.
"""

from dataclasses import dataclass
import math
import time

from masl_ros.assist import Unassisted
from masl_ros.dispatch import Dispatcher, ResultStatus
from masl_ros.ga import ClanGA


def run_config(config, strategy) -> dict:
    """Return the JSON a run is stored and recognised by: GA parameters and assist strategy."""
    return {'ga': config.to_dict(), 'assist': strategy.describe()}


def resume_ga(store, run_id: str, config, strategy=None, task: str = '') -> tuple:
    """
    Open (or re-open) a run in the store and rebuild its GA from what was committed.

    Returns ``(ga, n_replayed)``. Raises RunConfigMismatch when ``run_id`` was stored with
    another config, strategy or task.
    """
    strategy = strategy if strategy is not None else Unassisted()
    store.open_run(run_id, run_config(config, strategy), task)
    ga = ClanGA(config, run_id, strategy, planned=store.load_plan(run_id))
    return ga, ga.replay(store.attempts(run_id))


def check_result(result) -> None:
    """Raise ValueError naming the field when a result's numbers cannot be stored."""
    for name in ('time_s', 'mean_force_n', 'peak_force_n'):
        value = getattr(result, name)
        if not (math.isfinite(value) and value >= 0.0):
            raise ValueError(f'{name} must be a finite number >= 0 for any outcome, '
                             f'got {value!r} ({result.outcome.name})')


@dataclass(frozen=True)
class Handled:
    """What became of a received result; ``summary`` is set when it completed a generation."""

    status: ResultStatus
    summary: object = None


class Driver:
    """
    An event-driven run: call ``poll`` on a timer and ``on_result`` per result message.

    Construction resumes ``run_id`` from ``store`` (nothing committed is re-run) and
    queues the open generation. Each counted result is committed before the GA is told;
    when it completes a generation the next one's plan is committed and queued.
    """

    def __init__(self, store, run_id: str, config, strategy=None, task: str = '',
                 cell_ids=(), timeout_s: float = 60.0, clock=time.time):
        self.store = store
        self.run_id = run_id
        self.ga, self.replayed = resume_ga(store, run_id, config, strategy, task)
        self.dispatcher = Dispatcher(cell_ids, timeout_s)
        self._clock = clock
        self._sent_at = {}
        self._queue_generation()

    @property
    def done(self) -> bool:
        """Tell whether the run is complete."""
        return self.ga.done

    def poll(self, now_s: float) -> list:
        """Return the sends (``dispatch.Send``) to publish now; ``now_s`` is monotonic seconds."""
        sends = self.dispatcher.assign(now_s)
        for send in sends:
            self._sent_at.setdefault(send.attempt.key, self._clock())
        return sends

    def on_result(self, key, cell_id: str, result) -> Handled:
        """
        Handle one result for ``key = (run_id, trial_id, repeat)`` from ``cell_id``.

        Raises ValueError for a malformed result (a non-finite or negative number, of any
        outcome) before anything is touched: log it and drop it. A late, duplicate or
        unknown result is returned as such and neither stored nor told.
        """
        check_result(result)
        score = self.ga.scoring.score(result)
        receipt = self.dispatcher.receive(key, cell_id)
        if not receipt.status.counts:
            return Handled(receipt.status)
        attempt = receipt.attempt
        self.store.record(attempt, result, score, cell_id, self._sent_at.pop(attempt.key, None))
        summary = self.ga.tell(attempt.key, result)
        if summary is not None:
            self._queue_generation()
        return Handled(receipt.status, summary)

    def _queue_generation(self):
        if not self.ga.done:
            self.store.save_plan(self.run_id, self.ga.plan)
            self.dispatcher.submit(self.ga.pending_attempts())


@dataclass(frozen=True)
class RunOutcome:
    """The finished (or stopped) GA, and how many attempts were replayed and evaluated."""

    ga: ClanGA
    replayed: int
    evaluated: int


def run(store, run_id: str, config, evaluate, strategy=None, task: str = '',
        cell_id: str = 'direct', on_generation=None) -> RunOutcome:
    """
    Run (or resume) ``run_id`` to the end, calling ``evaluate(attempt) -> AttemptResult``.

    Each result is committed to ``store`` before the GA is told; ``on_generation`` is
    called with each GenerationSummary completed by a new result.
    """
    driver = Driver(store, run_id, config, strategy, task, [cell_id], timeout_s=math.inf)
    evaluated = 0
    while not driver.done:
        for send in driver.poll(time.monotonic()):
            handled = driver.on_result(send.attempt.key, cell_id, evaluate(send.attempt))
            evaluated += 1
            if handled.summary is not None and on_generation is not None:
                on_generation(handled.summary)
    return RunOutcome(driver.ga, driver.replayed, evaluated)
