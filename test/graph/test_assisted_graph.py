"""Model assistance over ROS: the driver ranks children through the model, or says why not."""

import signal

import pytest

from helpers.graph import Inbox
from masl_interfaces.msg import GenerationSummary
from masl_ros.harness.graph import InProcessGraph, wait_until
from masl_ros.nodes.controller import Controller
from masl_ros.nodes.ga_driver import GaDriver, LATCHED
from masl_ros.nodes.model import Model
from masl_ros.search.assist import MODEL
from masl_ros.store import committed_rows, run_record

pytestmark = [pytest.mark.graph, pytest.mark.physics]

SMALL_RUN = {'n_clans': 1, 'n_children': 3, 'n_repeats': 2, 'n_generations': 3,
             'warmup_generations': 1, 'candidate_pool': 50, 'model_timeout_s': 5.0,
             'verify_repeats': 0}


def run_assisted(in_process, tmp_path, assist, with_model, cells=1):
    store = str(tmp_path / 'trials.db')
    for i in range(1, cells + 1):
        in_process.add(Controller, namespace=f'cell_{i}')
    if with_model:
        in_process.add(Model, parameters={'store_path': store, 'min_sequences': 3})
    probe = in_process.plain_node('probe')
    summaries = Inbox(probe, GenerationSummary, '/generation_summary', LATCHED)
    driver = in_process.add(GaDriver, parameters={
        **SMALL_RUN, 'store_path': store, 'run_id': assist, 'assist': assist})
    wait_until(lambda: driver.ga.done, 240.0, 'the run to finish')
    return [m.clans[0].selection for m in summaries.wait_for(3)], driver


def test_after_warm_up_the_children_are_the_models_top_ranked(in_process, tmp_path):
    selections, driver = run_assisted(in_process, tmp_path, 'model_ranked', with_model=True)
    assert selections[0] == ''  # warm-up: unassisted
    assert selections[1:] == ['top 3 of 50 candidates ranked by the model'] * 2
    plan = driver.store.load_plan('model_ranked')
    origins = {t.origin for t in plan.values() if t.generation >= 1 and t.member > 0}
    assert origins == {'model'}


def test_without_a_model_node_the_driver_falls_back_and_says_so(in_process, tmp_path):
    selections, driver = run_assisted(in_process, tmp_path, 'model_ranked', with_model=False)
    assert all('model unavailable' in s and 'unassisted' in s for s in selections[1:])
    assert driver.store.count('model_ranked') == 1 * 4 * 2 * 3  # the run still completed


def test_quality_gated_gives_the_model_a_share_that_follows_its_quality(in_process, tmp_path):
    selections, _ = run_assisted(in_process, tmp_path, 'quality_gated', with_model=True)
    assert all(s.startswith('Q=') and 'ranked by the model' in s for s in selections[1:])


def test_an_assisted_run_is_reproducible_whichever_cell_answers_first(ros_domain, tmp_path):
    plans = []
    for attempt in ('first', 'second'):
        (tmp_path / attempt).mkdir()
        with InProcessGraph(ros_domain) as graph:
            _, driver = run_assisted(graph, tmp_path / attempt, 'model_ranked',
                                     with_model=True, cells=2)
            plan = driver.store.load_plan('model_ranked')
            plans.append({trial_id: trial.genes.tolist() for trial_id, trial in plan.items()})
            assert {a.cell_id for a in driver.store.attempts('model_ranked')} == {
                'cell_1', 'cell_2'}
    assert plans[0] == plans[1]


def test_a_quality_gated_first_generation_asks_the_model_not_a_missing_ga(in_process, tmp_path):
    # With no warm-up, generation 0 is planned while the driver is being built: the quality
    # reference is then the grandparent (the GA's best before any generation).
    driver = in_process.add(GaDriver, parameters={
        **SMALL_RUN, 'store_path': str(tmp_path / 'trials.db'), 'run_id': 'gated_at_once',
        'assist': 'quality_gated', 'warmup_generations': 0, 'model_timeout_s': 0.2,
        'cells': ['nobody']})
    notes = {trial.note for trial in driver.ga.plan if trial.member > 0}
    assert len(notes) == 1
    note = notes.pop()
    assert 'AttributeError' not in note
    assert 'model quality unavailable' in note and 'is not on the graph' in note


BOUNDARY_RUN = {'n_clans': 2, 'n_children': 3, 'n_repeats': 2, 'n_generations': 3,
                'seed': 5, 'assist': 'model_ranked', 'warmup_generations': 1,
                'candidate_pool': 50, 'verify_repeats': 0, 'exit_when_done': True}
ATTEMPTS_PER_GENERATION = 2 * (3 + 1) * 2


def committed_count(path, run_id) -> int:
    return len(committed_rows(path, run_id))


def test_an_assisted_run_killed_at_each_generation_boundary_resumes_to_the_same_plan(
        processes, tmp_path):
    # One model and one store serve both runs: a run-pinned fit sees only its own run's
    # attempts, so the first run on the graph cannot change the second one's plan either.
    # The model catches up from the store on what it missed on the topic while joining.
    path = str(tmp_path / 'trials.db')
    processes.start('cell_1', 'controller', namespace='/cell_1')
    processes.start('model', 'model', parameters={'min_sequences': 3, 'store_path': path})

    def start_driver(name, run_id):
        return processes.start(name, 'ga_driver', parameters={
            **BOUNDARY_RUN, 'run_id': run_id, 'store_path': path})

    reference = start_driver('reference', 'uninterrupted')
    wait_until(lambda: reference.poll() is not None, 240.0, 'the uninterrupted run to end')
    assert reference.returncode == 0, open(processes.log_path('reference')).read()

    for boundary in (1, 2):   # after generations 0 and 1: the model plans the next one
        start_driver(f'driver_{boundary}', 'killed')
        wait_until(lambda: committed_count(path, 'killed') == boundary * ATTEMPTS_PER_GENERATION,
                   240.0, f'generation {boundary - 1} committed', poll_s=0.002)
        processes.stop(f'driver_{boundary}', signal.SIGKILL)
        assert committed_count(path, 'killed') == boundary * ATTEMPTS_PER_GENERATION, \
            'the kill came after the boundary'
    resumed = start_driver('resumed', 'killed')
    wait_until(lambda: resumed.poll() is not None, 240.0, 'the resumed run to end')
    assert resumed.returncode == 0, open(processes.log_path('resumed')).read()

    assert run_record(path, 'killed') == run_record(path, 'uninterrupted')
    plan = run_record(path, 'killed')[0]
    origins = {trial_id: origin for trial_id, _, origin in plan}
    assert {o for t, o in origins.items() if t.startswith(('g1-', 'g2-'))
            and not t.endswith('-m0')} == {MODEL}   # every child after the warm-up
