"""The GA driver over real DDS: runs on two cells, survives kill -9, refuses bad input."""

import json
import math
import signal
import subprocess
import time

import numpy as np
import pytest
from rcl_interfaces.msg import Log
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64MultiArray

from helpers.graph import Inbox, wait_for_subscriber
from helpers.runs import cells_used, ga_config, small_run, TASK
from masl_interfaces.msg import GenerationSummary, GeneSequence, TrialResult
from masl_ros.harness.graph import local_ros_environment, ProcessGraph, wait_until
from masl_ros.nodes.controller import Controller
from masl_ros.nodes.ga_driver import GaDriver
from masl_ros.nodes.parameters import ParameterError
from masl_ros.nodes.topics import LATCHED, RESULTS_TOPIC, TRIAL_QOS
from masl_ros.runs.dispatch import ResultStatus
from masl_ros.runs.runner import resume_ga, run
from masl_ros.search.gene_space import GAConfig
from masl_ros.search.verification import VerifySettings
from masl_ros.sim.cell import Cell
from masl_ros.store import committed_rows, TrialStore
from masl_ros.tasks.presets import valve_body_ga_parameters
from masl_ros.trial import AttemptResult, Outcome

pytestmark = [pytest.mark.graph, pytest.mark.physics]

ROSOUT_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def every_key(run_id: str, config: GAConfig) -> set:
    return {(run_id, f'g{g}-c{c}-m{m}', r) for g in range(config.n_generations)
            for c in range(config.n_clans) for m in range(config.n_children + 1)
            for r in range(config.n_repeats)}


def test_two_cell_processes_improve_the_best_clan_and_store_each_attempt_once(
        processes, in_process, tmp_path):
    for name in ('cell_1', 'cell_2'):
        processes.start(name, 'controller', namespace='/' + name)
    overrides = small_run()
    store_path = str(tmp_path / 'trials.db')
    driver = in_process.add(GaDriver, parameters={
        'run_id': 'two_cells', 'store_path': store_path, **overrides})
    wait_until(lambda: driver.ga.done, 240.0, 'the two-cell run to finish')

    config = ga_config(overrides)
    assert set(committed_rows(store_path, 'two_cells')) == every_key('two_cells', config)
    assert cells_used(store_path, 'two_cells') == {'cell_1', 'cell_2'}
    history = driver.ga.history
    assert len(history) == config.n_generations
    # Generation 0: every clan's parent is the grandparent (each on its own seeds).
    grandparent_time_s = np.mean([c.parent_mean_time_s for c in history[0].clans])
    assert history[-1].best_clan.best_mean_time_s < grandparent_time_s


def test_a_driver_killed_mid_run_resumes_to_the_uninterrupted_result(processes, tmp_path):
    processes.start('cell_1', 'controller', namespace='/cell_1')
    overrides = small_run(n_children=4, n_generations=4, seed=3)
    config = ga_config(overrides)
    store_path = str(tmp_path / 'trials.db')
    parameters = {'run_id': 'resumed', 'store_path': store_path, 'exit_when_done': True,
                  **overrides}
    processes.start('driver', 'ga_driver', parameters=parameters)
    wait_until(lambda: len(committed_rows(store_path, 'resumed')) >= config.n_attempts // 3,
               180.0, 'a third of the attempts committed')
    processes.stop('driver', signal.SIGKILL)
    before_kill = committed_rows(store_path, 'resumed')
    assert 0 < len(before_kill) < config.n_attempts

    resumed = processes.start('driver_resumed', 'ga_driver', parameters=parameters)
    wait_until(lambda: resumed.poll() is not None, 180.0, 'the resumed driver to exit')
    assert resumed.returncode == 0, open(processes.log_path('driver_resumed')).read()

    after = committed_rows(store_path, 'resumed')
    assert set(after) == every_key('resumed', config)        # each attempt exactly once
    assert {key: after[key] for key in before_kill} == before_kill   # none lost or re-run
    with TrialStore(store_path) as store:
        ga, _ = resume_ga(store, 'resumed', config, task=TASK)
    cell = Cell(task=TASK)
    try:
        with TrialStore(tmp_path / 'reference.db') as reference_store:
            reference = run(reference_store, 'resumed', config,
                            lambda attempt: cell.run_attempt(attempt.genes, attempt.seed),
                            task=TASK).ga
    finally:
        cell.close()
    np.testing.assert_array_equal(ga.parents, reference.parents)
    assert [s.to_dict() for s in ga.history] == [s.to_dict() for s in reference.history]


def test_a_driver_killed_during_verification_resumes_to_the_same_verdict_and_answer(
        processes, in_process, tmp_path):
    processes.start('cell_1', 'controller', namespace='/cell_1')
    overrides = small_run(n_children=3, n_generations=2, seed=5, verify_repeats=4)
    config = ga_config(overrides)
    verify = VerifySettings(repeats=4)
    store_path = str(tmp_path / 'trials.db')
    parameters = {'run_id': 'verified', 'store_path': store_path, 'exit_when_done': True,
                  **overrides}
    processes.start('driver', 'ga_driver', parameters=parameters)
    wait_until(lambda: len(committed_rows(store_path, 'verified')) >= config.n_attempts + 3,
               180.0, 'the verification under way')
    processes.stop('driver', signal.SIGKILL)
    probe = in_process.plain_node('probe')
    answers = Inbox(probe, Float64MultiArray, '/best_genes', LATCHED)
    # It stays up until the probe has its answer: done in about a second, an exiting driver
    # could leave before the probe's discovery of it completed, its latched answer unread.
    processes.start('driver_resumed', 'ga_driver',
                    parameters={**parameters, 'exit_when_done': False})
    wait_until(lambda: 'complete: answer' in open(processes.log_path('driver_resumed')).read(),
               180.0, 'the resumed run to complete')
    answer = answers.wait_for(1, 60.0)[-1].data
    assert processes.stop('driver_resumed') == 0, open(processes.log_path('driver_resumed')).read()

    cell = Cell(task=TASK)
    try:
        with TrialStore(tmp_path / 'reference.db') as reference_store:
            reference = run(reference_store, 'verified', config,
                            lambda attempt: cell.run_attempt(attempt.genes, attempt.seed),
                            task=TASK, verify=verify).driver
    finally:
        cell.close()
    with TrialStore(store_path) as store:
        assert store.verdicts('verified') == [reference.verdict.to_dict()]
        roles = {a.attempt.trial.role for a in store.attempts('verified')}
    assert roles == {'parent', 'child', 'verify'}
    np.testing.assert_array_equal(answer, reference.answer)
    log = open(processes.log_path('driver_resumed')).read()
    assert 'verification after generation 1 (2 of 2): ' in log and 'complete: answer' in log


def test_a_driver_started_on_a_finished_run_with_exit_when_done_exits_0(processes, tmp_path):
    overrides = small_run(n_clans=1, n_children=1, n_repeats=1, n_generations=1)
    store_path = str(tmp_path / 'trials.db')
    with TrialStore(store_path) as store:   # the whole run, already in the store
        run(store, 'finished', ga_config(overrides),
            lambda attempt: AttemptResult(Outcome.SUCCESS, time_s=2.0, mean_force_n=5.0,
                                          peak_force_n=8.0, stages_completed=1), task=TASK)
    driver = processes.start('driver', 'ga_driver', parameters={
        'run_id': 'finished', 'store_path': store_path, 'exit_when_done': True, **overrides})
    returncode = driver.wait(timeout=60)
    log = open(processes.log_path('driver')).read()
    assert returncode == 0, log
    assert "run 'finished' complete" in log and 'Traceback' not in log


def fake_cell(probe, name: str, delay_s: float = 0.0) -> None:
    """Answer every attempt sent to cell ``name`` after ``delay_s`` with a success (no physics)."""
    results = probe.create_publisher(TrialResult, RESULTS_TOPIC, TRIAL_QOS)

    def answer(msg):
        time.sleep(delay_s)
        results.publish(TrialResult(
            run_id=msg.run_id, trial_id=msg.trial_id, repeat_index=msg.repeat_index,
            stage_count=msg.stage_count, cell_id=msg.cell_id, task=msg.task, seed=msg.seed,
            outcome=TrialResult.SUCCESS, time_s=2.0, mean_force_n=5.0, peak_force_n=8.0,
            stages_completed=1, genes=msg.genes))
    probe.create_subscription(GeneSequence, f'/{name}/gene_sequence', answer, TRIAL_QOS)


@pytest.fixture
def two_generations(in_process, tmp_path, monkeypatch):
    """Run 2 generations on a fake cell, the store given relative to the driver's cwd."""
    monkeypatch.chdir(tmp_path)
    probe = in_process.plain_node('probe')
    logs = Inbox(probe, Log, '/rosout', ROSOUT_QOS)
    summaries = Inbox(probe, GenerationSummary, '/generation_summary', LATCHED)
    fake_cell(probe, 'fake')
    driver = in_process.add(GaDriver, parameters={
        'run_id': 'numbered', 'store_path': 'relative.db', 'cells': ['fake'],
        **small_run(n_clans=1, n_children=1, n_repeats=1, n_generations=2)})
    wait_until(lambda: driver.ga.done, 60.0, 'the run on the fake cell to finish')
    logs.wait_for(1, 10.0, where=lambda m: 'complete' in m.msg)
    lines = [m.msg for m in logs.messages if m.name == driver.get_logger().name]
    return driver, summaries.wait_for(2), lines


def test_generations_are_numbered_from_0_in_the_summaries_and_the_log(two_generations):
    _, summaries, lines = two_generations
    assert [(m.generation, m.generations) for m in summaries] == [(0, 2), (1, 2)]
    done = [line for line in lines if ' done: best clan' in line]
    numbered = [line.split(' done')[0] for line in done]
    assert numbered == ['generation 0 (1 of 2)', 'generation 1 (2 of 2)']


def test_a_relative_store_path_is_resolved_and_logged_as_an_absolute_path(
        two_generations, tmp_path):
    driver, _, lines = two_generations
    absolute = str(tmp_path / 'relative.db')
    assert driver.store.path == absolute and len(committed_rows(absolute, 'numbered')) == 4
    assert any(f'store {absolute}' in line for line in lines), lines


@pytest.fixture
def idle_driver(in_process, tmp_path):
    """
    Start a driver whose only cell, the probe, takes attempts and never answers them.

    Returns the first attempt sent (with the default attempts_per_cell, one more is sent
    ahead of it).
    """
    store_path = str(tmp_path / 'trials.db')
    probe = in_process.plain_node('probe')
    requests = Inbox(probe, GeneSequence, '/probe/gene_sequence', TRIAL_QOS)
    driver = in_process.add(GaDriver, parameters={
        'run_id': 'bad_input', 'store_path': store_path, 'cells': ['probe'], **small_run()})
    logs = Inbox(probe, Log, '/rosout', ROSOUT_QOS)
    publisher = probe.create_publisher(TrialResult, RESULTS_TOPIC, TRIAL_QOS)
    wait_for_subscriber(publisher)
    request = requests.wait_for(1, 30.0)[0]
    return driver, publisher, logs, store_path, request


def result(request, outcome=TrialResult.SUCCESS, time_s=1.5, **changes):
    """Answer ``request`` as the probe cell, its ids and echo as sent unless changed."""
    fields = {'run_id': request.run_id, 'trial_id': request.trial_id,
              'repeat_index': request.repeat_index, 'stage_count': request.stage_count,
              'cell_id': request.cell_id, 'task': request.task, 'seed': request.seed,
              'genes': request.genes, 'outcome': outcome, 'time_s': time_s,
              'mean_force_n': 4.0, 'peak_force_n': 6.0, 'stages_completed': 1}
    return TrialResult(**{**fields, **changes})


def test_a_cell_holds_attempts_per_cell_attempts_and_gets_the_next_when_it_answers_one(
        in_process, tmp_path):
    probe = in_process.plain_node('probe')
    requests = Inbox(probe, GeneSequence, '/probe/gene_sequence', TRIAL_QOS)
    publisher = probe.create_publisher(TrialResult, RESULTS_TOPIC, TRIAL_QOS)
    in_process.add(GaDriver, parameters={
        'run_id': 'ahead', 'store_path': str(tmp_path / 'trials.db'), 'cells': ['probe'],
        'attempts_per_cell': 3, **small_run()})
    wait_for_subscriber(publisher)
    first = requests.wait_for(3, 30.0)[0]
    time.sleep(1.0)   # 10 dispatch periods: nothing more while the cell holds three
    assert len(requests.messages) == 3
    publisher.publish(result(first))
    requests.wait_for(4, 30.0)


def test_a_cell_with_a_full_queue_hands_attempts_back_and_none_is_stored_as_a_failure(
        in_process, tmp_path):
    # The cell holds one attempt running and one waiting; the driver sends three ahead.
    in_process.add(Controller, namespace='cell_q', parameters={'max_queued_attempts': 1})
    store_path = tmp_path / 'trials.db'
    driver = in_process.add(GaDriver, parameters={
        'run_id': 'full', 'store_path': str(store_path), 'cells': ['cell_q'],
        'attempts_per_cell': 3, **small_run(n_generations=2)})
    wait_until(lambda: driver.ga.done, 120.0, 'the run to finish')
    rows = committed_rows(store_path, 'full')
    assert set(rows) == every_key('full', ga_config(small_run(n_generations=2)))
    assert not [row for row in rows.values() if 'queue full' in str(row)]
    assert driver.driver.dispatcher.counts[ResultStatus.BUSY] >= 1


def test_a_malformed_result_is_logged_and_dropped_without_touching_the_store(idle_driver):
    # Unknown outcome code; a success with a NaN time; a failure with a NaN time.
    driver, publisher, logs, store_path, request = idle_driver
    publisher.publish(result(request, outcome=99))
    publisher.publish(result(request, time_s=math.nan))
    publisher.publish(result(request, outcome=TrialResult.TIMEOUT, time_s=math.nan))
    publisher.publish(result(request))   # the same attempt, well formed: it still counts
    wait_until(lambda: len(committed_rows(store_path, 'bad_input')) == 1, 30.0,
               'the well-formed result committed')
    (row,) = committed_rows(store_path, 'bad_input').values()
    assert row[13] == 1.5   # time_s of the well-formed result, not the NaN one
    dropped = logs.wait_for(3, 10.0, where=lambda m: m.name == driver.get_logger().name
                            and 'dropped malformed result' in m.msg)
    assert '99 is not a valid Outcome' in dropped[0].msg
    assert all(f"'{request.trial_id}', 0" in m.msg and 'time_s' in m.msg for m in dropped[1:])


def test_a_result_from_the_right_cell_with_altered_genes_seed_or_task_is_refused(idle_driver):
    driver, publisher, logs, store_path, request = idle_driver
    altered = list(request.genes)
    altered[1] += 0.5
    publisher.publish(result(request, genes=altered))
    publisher.publish(result(request, seed=request.seed + 1))
    publisher.publish(result(request, task='pentagon_puzzle'))
    publisher.publish(result(request, cell_id='intruder'))
    wait_until(lambda: driver.driver.dispatcher.counts[ResultStatus.REFUSED] == 4, 30.0,
               'four refusals')
    assert committed_rows(store_path, 'bad_input') == {}
    (refused,) = logs.wait_for(1, 10.0, where=lambda m: m.name == driver.get_logger().name
                               and 'refused result' in m.msg)   # rate-limited: one line
    assert "from 'probe'" in refused.msg and 'genes echoed' in refused.msg
    publisher.publish(result(request))
    wait_until(lambda: len(committed_rows(store_path, 'bad_input')) == 1, 30.0,
               'the faithful result committed')


def test_a_spoofing_publisher_stores_nothing_and_the_run_completes_on_the_real_cells(
        in_process, tmp_path):
    probe = in_process.plain_node('probe')
    intruder = in_process.plain_node('intruder')
    spoofs = intruder.create_publisher(TrialResult, RESULTS_TOPIC, TRIAL_QOS)
    n_spoofed = []

    def spoof(msg):   # eavesdrops every request and answers first, as a cell would not
        n_spoofed.append(msg.trial_id)
        spoofs.publish(TrialResult(
            run_id=msg.run_id, trial_id=msg.trial_id, repeat_index=msg.repeat_index,
            stage_count=msg.stage_count, cell_id='intruder', task=msg.task, seed=msg.seed,
            outcome=TrialResult.SUCCESS, time_s=0.0, genes=msg.genes))
    for name in ('fake_1', 'fake_2'):
        intruder.create_subscription(GeneSequence, f'/{name}/gene_sequence', spoof, TRIAL_QOS)
        fake_cell(probe, name, delay_s=0.1)   # the intruder answers first
    overrides = small_run(n_clans=1, n_children=2, n_repeats=2, n_generations=2)
    store_path = str(tmp_path / 'trials.db')
    driver = in_process.add(GaDriver, parameters={
        'run_id': 'spoofed', 'store_path': store_path, 'cells': ['fake_1', 'fake_2'],
        **overrides})
    wait_until(lambda: driver.ga.done, 120.0, 'the spoofed run to finish')
    rows = committed_rows(store_path, 'spoofed')
    assert set(rows) == every_key('spoofed', ga_config(overrides))
    assert cells_used(store_path, 'spoofed') <= {'fake_1', 'fake_2'}
    assert all(row[13] == 2.0 for row in rows.values())   # the fake cells' time, never 0
    refused = driver.driver.dispatcher.counts[ResultStatus.REFUSED]
    assert refused > 0 and refused + driver.driver.dispatcher.counts[
        ResultStatus.DUPLICATE] >= len(n_spoofed) > 0


def gene_vector(name: str, changes: dict) -> list:
    values = valve_body_ga_parameters()[name].tolist()
    for index, value in changes.items():
        values[index] = value
    return values


INCONSISTENT = {   # force_n (1), speed (7) and turns (8) of the study's spiral stage
    'gene_lo': gene_vector('lo', {1: 45.0}),
    'sigma0': gene_vector('sigma0', {7: 0.5}),
    'grandparent': gene_vector('grandparent', {8: 25.0}),
}
INCONSISTENT_PROBLEMS = ['bound of element 1: lo 45.0 > hi 40.0',
                         'sigma0 of mutable element 7 is 0.5, larger than its range',
                         'grandparent element 8 is 25.0, outside its bounds [0.5, 20.0]']


@pytest.mark.parametrize('overrides, problems', [
    (INCONSISTENT, INCONSISTENT_PROBLEMS),
    ({'mutable': [True] * 19}, ['mutable has 19 elements, expected 20']),
    ({'n_clans': 0}, ['n_clans']),
], ids=['bounds-sigma-grandparent', 'mask-length', 'zero-clans'])
def test_inconsistent_parameters_stop_the_driver_naming_each_problem(
        in_process, tmp_path, overrides, problems):
    store_path = tmp_path / 'trials.db'
    with pytest.raises(ParameterError) as error:
        in_process.add(GaDriver, parameters={'store_path': str(store_path), **overrides})
    for problem in problems:
        assert problem in str(error.value)
    assert not store_path.exists()


def test_the_installed_driver_exits_2_with_the_problems_on_stderr(ros_domain, tmp_path):
    params_file = tmp_path / 'bad.yaml'   # JSON is YAML
    params_file.write_text(json.dumps({'ga_driver': {'ros__parameters': {
        'store_path': str(tmp_path / 'trials.db'), **INCONSISTENT}}}))
    finished = subprocess.run(
        [ProcessGraph.executable('ga_driver'), '--ros-args', '--params-file', str(params_file)],
        env=local_ros_environment(ros_domain), capture_output=True, text=True, timeout=120)
    assert finished.returncode == 2, finished.stderr
    for problem in INCONSISTENT_PROBLEMS:
        assert problem in finished.stderr
