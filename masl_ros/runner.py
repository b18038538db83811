"""
A synchronous run loop (GA + trial store + an evaluate callable), resumable from the store.

It is the direct-core baseline of the benchmarks and the reference for resume semantics:
a ROS driver does the same steps, only with results arriving as events.
"""

from dataclasses import dataclass
import time

from masl_ros.assist import Unassisted
from masl_ros.ga import ClanGA


@dataclass(frozen=True)
class RunOutcome:
    """The finished (or stopped) GA, and how many attempts were replayed and evaluated."""

    ga: ClanGA
    replayed: int
    evaluated: int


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


def run(store, run_id: str, config, evaluate, strategy=None, task: str = '',
        cell_id: str = 'direct', on_generation=None) -> RunOutcome:
    """
    Run (or resume) ``run_id`` to the end, calling ``evaluate(attempt) -> AttemptResult``.

    Each result is committed to ``store`` before the GA is told; ``on_generation`` is
    called with each GenerationSummary completed by a new result.
    """
    ga, replayed = resume_ga(store, run_id, config, strategy, task)
    evaluated = 0
    while not ga.done:
        store.save_plan(run_id, ga.plan)
        for attempt in ga.pending_attempts():
            sent_at = time.time()
            result = evaluate(attempt)
            store.record(attempt, result, ga.scoring.score(result), cell_id, sent_at)
            evaluated += 1
            summary = ga.tell(attempt.key, result)
            if summary is not None and on_generation is not None:
                on_generation(summary)
    return RunOutcome(ga, replayed, evaluated)
