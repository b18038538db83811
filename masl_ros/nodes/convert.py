"""Translate between masl_interfaces messages and the core's plain Python types."""

import numpy as np
import yaml

from masl_interfaces.msg import ClanSummary, GenerationSummary, GeneSequence, TrialResult
from masl_ros.genes import stage_timeouts_s
from masl_ros.learning.quality import COUNT_FIELDS, EQUATION_FIELDS
from masl_ros.tasks import task_names
from masl_ros.trial import AttemptResult, Outcome


def genes_of(msg: GeneSequence) -> np.ndarray:
    """Return the message's genes as a float array (validation is the cell's job)."""
    return np.asarray(msg.genes, dtype=float)


def result_msg(sequence: GeneSequence, result: AttemptResult, cell_id: str, task: str,
               wall_time_s: float, stamp) -> TrialResult:
    """Answer ``sequence`` with ``result``, carrying over its ids."""
    return TrialResult(
        header=sequence.header.__class__(stamp=stamp, frame_id=cell_id),
        run_id=sequence.run_id,
        trial_id=sequence.trial_id,
        repeat_index=sequence.repeat_index,
        stage_count=sequence.stage_count,
        cell_id=cell_id,
        task=task,
        seed=sequence.seed,
        outcome=int(result.outcome),
        time_s=float(result.time_s),
        mean_force_n=float(result.mean_force_n),
        peak_force_n=float(result.peak_force_n),
        stages_completed=int(result.stages_completed),
        wall_time_s=float(wall_time_s),
        detail=result.detail,
        genes=[float(g) for g in sequence.genes],
    )


def attempt_of(msg: TrialResult) -> AttemptResult:
    """Return the core's view of a result message; an unknown outcome raises ValueError."""
    return AttemptResult(
        outcome=Outcome(msg.outcome),
        time_s=msg.time_s,
        mean_force_n=msg.mean_force_n,
        peak_force_n=msg.peak_force_n,
        stages_completed=msg.stages_completed,
        detail=msg.detail,
    )


def request_problem(msg: GeneSequence, cell_task: str, max_stages: int = None,
                    max_attempt_time_s: float = None) -> str:
    """
    Say what makes a request unanswerable by this cell before any physics, or ''.

    ``max_stages`` and ``max_attempt_time_s`` (the sum of the stage timeouts) are the
    cell's limits per attempt, named in the reason as the controller parameters they are.
    """
    if msg.task and msg.task != cell_task:
        if msg.task in task_names():
            return f"task {msg.task!r} is not this cell's: it runs {cell_task!r}"
        return f'unknown task {msg.task!r}; known tasks: {", ".join(task_names())}'
    if msg.stage_count * 20 != len(msg.genes):
        return (f'stage_count {msg.stage_count} needs {msg.stage_count * 20} genes '
                f'(20 per stage), got {len(msg.genes)}')
    if max_stages is not None and msg.stage_count > max_stages:
        return (f'stage_count {msg.stage_count} is more than max_stages {max_stages} '
                f'(a controller parameter)')
    total_s = stage_timeouts_s(msg.genes)
    if max_attempt_time_s is not None and total_s > max_attempt_time_s:
        return (f'stage timeouts add up to {total_s:g} s of simulated time, more than '
                f'max_attempt_time_s {max_attempt_time_s:g} (a controller parameter)')
    return ''


def sequence_msg(attempt, task: str, cell_id: str, stamp) -> GeneSequence:
    """Return the message that asks ``cell_id`` to run one GA attempt."""
    msg = GeneSequence(run_id=attempt.run_id, trial_id=attempt.trial_id,
                       repeat_index=attempt.repeat, stage_count=len(attempt.genes) // 20,
                       cell_id=cell_id, task=task, seed=attempt.seed,
                       genes=[float(g) for g in attempt.genes])
    msg.header.stamp = stamp
    return msg


def summary_msg(run_id: str, summary, generations: int, attempts_done: int,
                attempts_total: int, stamp) -> GenerationSummary:
    """Return the message of one completed generation (``search.ga.GenerationSummary``)."""
    msg = GenerationSummary(run_id=run_id, generation=summary.generation,
                            generations=generations, attempts_done=attempts_done,
                            attempts_total=attempts_total)
    msg.header.stamp = stamp
    for clan in summary.clans:
        msg.clans.append(ClanSummary(
            clan=clan.clan, parent_mean_score=clan.best_mean_score,
            parent_mean_time_s=clan.best_mean_time_s,
            parent_success_rate=clan.best_success_rate, child_took_over=clan.child_took_over,
            sigma=[float(s) for s in clan.sigma_next],
            parent_genes=[float(g) for g in clan.best_genes], selection=clan.note))
    return msg


# ModelQuality fields that GetQuality.Response carries under the same name.
QUALITY_FIELDS = COUNT_FIELDS + EQUATION_FIELDS + ('sampling',)


def quality_response(quality, response):
    """Copy every component of a ``learning.quality.ModelQuality`` into a GetQuality answer."""
    for name in QUALITY_FIELDS:
        setattr(response, name, getattr(quality, name))
    response.mutable_axes = list(quality.mutable_axes)
    return response


def task_options(text: str) -> dict:
    """Parse the controller's ``task_options`` parameter (a YAML mapping) into keyword options."""
    try:
        options = yaml.safe_load(text) if text.strip() else {}
    except yaml.YAMLError as error:
        raise ValueError(f'task_options {text!r} is not YAML: {error}') from error
    if not isinstance(options, dict):
        raise ValueError(f'task_options {text!r} is not a mapping like "{{name: value}}"')
    return options
