"""The other optimizers over real DDS: the installed ga_driver survives kill -9 with each."""

import dataclasses
import signal

import pytest

from helpers.runs import ga_config, small_run, TASK
from masl_ros.harness.graph import wait_until
from masl_ros.nodes.ga_driver import GaDriver
from masl_ros.nodes.parameters import ParameterError
from masl_ros.runs.runner import run
from masl_ros.search.verification import VerifySettings
from masl_ros.sim.cell import Cell
from masl_ros.store import committed_rows, TrialStore

pytestmark = [pytest.mark.graph, pytest.mark.physics]

# Every column of an attempt but the cell that ran it and when (sent_at, received_at).
CELL_ID, SENT_AT, RECEIVED_AT = 10, 19, 20


def planned_and_measured(rows: dict) -> dict:
    return {key: tuple(v for i, v in enumerate(row) if i not in (CELL_ID, SENT_AT, RECEIVED_AT))
            for key, row in rows.items()}


@pytest.mark.parametrize('optimizer', ['cmaes', 'tpe', 'random'])
def test_a_driver_killed_mid_run_resumes_to_the_uninterrupted_attempts_and_verdict(
        processes, tmp_path, optimizer):
    processes.start('cell_1', 'controller', namespace='/cell_1')
    overrides = small_run(n_children=3, n_generations=3, seed=4, verify_repeats=3)
    config = dataclasses.replace(ga_config(overrides), optimizer=optimizer)
    store_path = str(tmp_path / 'trials.db')
    parameters = {'run_id': optimizer, 'store_path': store_path, 'exit_when_done': True,
                  'optimizer': optimizer, **overrides}
    processes.start('driver', 'ga_driver', parameters=parameters)
    wait_until(lambda: len(committed_rows(store_path, optimizer)) >= config.n_attempts // 3,
               180.0, 'a third of the attempts committed')
    processes.stop('driver', signal.SIGKILL)
    before_kill = committed_rows(store_path, optimizer)
    assert 0 < len(before_kill) < config.n_attempts

    resumed = processes.start('driver_resumed', 'ga_driver', parameters=parameters)
    wait_until(lambda: resumed.poll() is not None, 240.0, 'the resumed driver to exit')
    assert resumed.returncode == 0, open(processes.log_path('driver_resumed')).read()
    after = committed_rows(store_path, optimizer)
    assert {key: after[key] for key in before_kill} == before_kill   # none lost or re-run

    cell = Cell(task=TASK)
    try:
        with TrialStore(tmp_path / 'reference.db') as reference_store:
            reference = run(reference_store, optimizer, config,
                            lambda attempt: cell.run_attempt(attempt.genes, attempt.seed),
                            task=TASK, verify=VerifySettings(repeats=3)).driver
    finally:
        cell.close()
    assert planned_and_measured(after) == planned_and_measured(
        committed_rows(tmp_path / 'reference.db', optimizer))
    with TrialStore(store_path) as store:
        assert store.verdicts(optimizer)[-1] == reference.verdict.to_dict()
    assert 'complete: answer' in open(processes.log_path('driver_resumed')).read()


@pytest.mark.parametrize('overrides, words', [
    ({'optimizer': 'bayes'}, "optimizer: 'bayes' is not one of clan_ga, random, tpe, cmaes"),
    ({'optimizer': 'tpe', 'assist': 'model_ranked'},
     "assist 'model_ranked' does not apply to optimizer 'tpe'"),
    ({'optimizer': 'random', 'selection': 'lcb'}, "selection 'lcb' is a clan-GA option"),
], ids=['unknown', 'assist-tpe', 'selection-random'])
def test_the_driver_refuses_an_optimizer_it_cannot_run_as_asked(
        in_process, tmp_path, overrides, words):
    store_path = tmp_path / 'trials.db'
    with pytest.raises(ParameterError, match=words):
        in_process.add(GaDriver, parameters={'store_path': str(store_path), **overrides})
    assert not store_path.exists()
