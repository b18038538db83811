"""The model node's services over real DDS: honest when untrained, scores and Q once trained."""

import math

import numpy as np
import pytest
from rcl_interfaces.msg import Log
from rclpy.qos import QoSProfile, ReliabilityPolicy

from helpers.graph import call, Inbox, wait_for_subscriber
from masl_interfaces.msg import TrialResult
from masl_interfaces.srv import GetQuality, Predict
from masl_ros.harness.graph import synthetic_results, wait_until
from masl_ros.nodes.model import Model
from masl_ros.nodes.topics import RESULTS_TOPIC, TRIAL_QOS
from masl_ros.store import TrialStore
from masl_ros.tasks.presets import random_valve_body_genes, valve_body_ga_parameters
from masl_ros.trial import Attempt, AttemptResult, Outcome, Trial

pytestmark = pytest.mark.graph

MIN_SEQUENCES = 4
REPEATS = 2
STUDY = valve_body_ga_parameters()


def predict_request(genes):
    return Predict.Request(gene_length=genes.shape[1], genes=genes.ravel().tolist())


def model_clients(node):
    return (node.create_client(Predict, '/model/predict'),
            node.create_client(GetQuality, '/model/get_quality'))


def train(node, predict):
    """Publish successful attempts of MIN_SEQUENCES sequences and wait for the first fit."""
    rng = np.random.default_rng(3)
    publisher = node.create_publisher(TrialResult, RESULTS_TOPIC, TRIAL_QOS)
    wait_for_subscriber(publisher)
    for result in synthetic_results(rng, random_valve_body_genes(rng, MIN_SEQUENCES), REPEATS,
                                    'spec', 'valve_body'):
        publisher.publish(result)
    probe = predict_request(random_valve_body_genes(rng, 1))
    wait_until(lambda: call(predict, probe).success, 60.0, 'the model to fit')


@pytest.fixture
def model(in_process):
    """One model node needing MIN_SEQUENCES sequences, and a probe node with its clients."""
    in_process.add(Model, parameters={'min_sequences': MIN_SEQUENCES})
    probe = in_process.plain_node('probe')
    return probe, *model_clients(probe)


def test_untrained_predict_says_so_and_names_the_sample_count(model):
    _, predict, _ = model
    answer = call(predict, predict_request(random_valve_body_genes(np.random.default_rng(0), 3)))
    assert not answer.success and not answer.trained
    assert list(answer.scores) == []
    assert 'not trained: 0 attempts' in answer.message
    assert f'{MIN_SEQUENCES} sequences needed' in answer.message


def test_untrained_quality_says_so_and_names_the_sample_count(model):
    _, _, get_quality = model
    answer = call(get_quality, GetQuality.Request())
    assert not answer.success and not answer.trained
    assert 'not trained: 0 attempts' in answer.message
    assert answer.quality == 0.0 and answer.n_samples == 0


@pytest.mark.parametrize('n_genes, gene_length', [(25, 20), (20, 0)])
def test_predict_with_genes_not_splitting_into_candidates_names_the_numbers_and_logs_it(
        model, n_genes, gene_length):
    probe, predict, _ = model
    logs = Inbox(probe, Log, '/rosout', QoSProfile(depth=1000,
                                                   reliability=ReliabilityPolicy.RELIABLE))
    answer = call(predict, Predict.Request(gene_length=gene_length, genes=[1.0] * n_genes))
    assert not answer.success
    assert list(answer.scores) == []
    assert f'{n_genes} genes' in answer.message
    assert f'gene_length {gene_length}' in answer.message
    (logged,) = logs.wait_for(1, 10.0, where=lambda m: m.name == 'model'
                              and 'refused' in m.msg)
    assert answer.message in logged.msg


def test_trained_predict_scores_every_candidate(model):
    probe, predict, _ = model
    train(probe, predict)
    answer = call(predict, predict_request(random_valve_body_genes(np.random.default_rng(1), 7)))
    assert answer.success and answer.trained, answer.message
    assert len(answer.scores) == 7
    assert all(math.isfinite(score) for score in answer.scores)
    assert answer.n_sequences == MIN_SEQUENCES


def test_trained_quality_has_components_in_the_unit_interval_and_q_their_product(model):
    probe, predict, get_quality = model
    train(probe, predict)
    answer = call(get_quality, GetQuality.Request(grid_step=0.25))
    assert answer.success and answer.trained, answer.message
    assert answer.n_sequences == MIN_SEQUENCES
    # The first fit starts on the first attempt of the last sequence; later repeats may miss it.
    assert (MIN_SEQUENCES - 1) * REPEATS + 1 <= answer.n_samples <= MIN_SEQUENCES * REPEATS
    components = (answer.fitness, answer.horizontal_score, answer.frequency_score)
    assert all(0.0 <= value <= 1.0 for value in components)
    assert answer.quality == pytest.approx(math.prod(components))
    assert list(answer.mutable_axes) == np.flatnonzero(STUDY['mutable']).tolist()


def test_predict_works_across_processes(processes, in_process):
    processes.start('model', 'model', parameters={'min_sequences': MIN_SEQUENCES})
    probe = in_process.plain_node('probe')
    predict, _ = model_clients(probe)
    genes = random_valve_body_genes(np.random.default_rng(0), 1)
    untrained = call(predict, predict_request(genes))
    assert not untrained.success and 'not trained' in untrained.message
    train(probe, predict)
    answer = call(predict, predict_request(random_valve_body_genes(np.random.default_rng(1), 5)))
    assert answer.success and answer.trained, answer.message
    assert len(answer.scores) == 5
    assert all(math.isfinite(score) for score in answer.scores)


def test_attempts_missed_on_the_topic_are_read_from_the_store_when_a_request_names_them(
        in_process, tmp_path):
    store_path = str(tmp_path / 'trials.db')
    in_process.add(Model, parameters={'min_sequences': MIN_SEQUENCES, 'store_path': store_path,
                                      'sync_timeout_s': 1.0})
    predict, _ = model_clients(in_process.plain_node('probe'))
    rng = np.random.default_rng(5)
    with TrialStore(store_path) as store:  # committed by a driver, never published
        store.open_run('missed', {'k': 1}, task='valve_body')
        for member, genes in enumerate(random_valve_body_genes(rng, MIN_SEQUENCES)):
            trial = Trial(f'g0-c0-m{member}', 0, 0, member, genes)
            for repeat in range(REPEATS):
                store.record(Attempt('missed', trial, repeat, 0), AttemptResult(
                    Outcome.SUCCESS, float(rng.uniform(1.0, 8.0)), 5.0), 0.5)
    request = predict_request(random_valve_body_genes(rng, 3))
    request.run_id, request.min_attempts = 'missed', MIN_SEQUENCES * REPEATS
    answer = call(predict, request)
    assert answer.success, answer.message
    assert answer.n_sequences == MIN_SEQUENCES and len(answer.scores) == 3


def test_a_relative_store_path_is_taken_from_the_working_directory(
        in_process, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    node = in_process.add(Model, parameters={'store_path': 'relative.db'})
    assert node.store_path == str(tmp_path / 'relative.db')


def test_a_predict_batch_beyond_the_limit_is_refused_naming_the_limit_and_the_parameter(
        in_process):
    in_process.add(Model, parameters={'min_sequences': MIN_SEQUENCES,
                                      'max_predict_candidates': 10})
    predict, _ = model_clients(in_process.plain_node('probe'))
    rng = np.random.default_rng(0)
    answer = call(predict, predict_request(random_valve_body_genes(rng, 11)))
    assert not answer.success and list(answer.scores) == []
    assert '11 candidates' in answer.message and 'max_predict_candidates' in answer.message
    assert '10' in answer.message, answer.message
    within = call(predict, predict_request(random_valve_body_genes(rng, 10)))
    assert 'not trained' in within.message  # judged on its merits, not refused by size


@pytest.mark.parametrize('overrides, limit', [
    ({}, '1000000'), ({'max_quality_points': 100_000}, '100000')])
def test_a_quality_grid_beyond_the_limit_is_refused_and_the_node_stays_up(
        in_process, overrides, limit):
    in_process.add(Model, parameters={'min_sequences': MIN_SEQUENCES, **overrides})
    probe = in_process.plain_node('probe')
    predict, get_quality = model_clients(probe)
    train(probe, predict)
    answer = call(get_quality, GetQuality.Request(grid_step=0.0001))
    assert not answer.success and answer.trained
    assert 'max_quality_points' in answer.message and limit in answer.message
    assert 'grid_step 0.0001' in answer.message, answer.message
    assert call(get_quality, GetQuality.Request(grid_step=0.25)).success


def test_the_model_process_survives_a_grid_step_of_one_ten_thousandth(processes, in_process):
    model = processes.start('model', 'model', parameters={'min_sequences': MIN_SEQUENCES})
    probe = in_process.plain_node('probe')
    predict, get_quality = model_clients(probe)
    train(probe, predict)
    answer = call(get_quality, GetQuality.Request(grid_step=0.0001))
    assert not answer.success and 'max_quality_points' in answer.message
    assert model.poll() is None
    assert call(predict, predict_request(random_valve_body_genes(
        np.random.default_rng(4), 2))).success


def test_no_service_callback_takes_the_model_down(in_process, tmp_path):
    store_path = tmp_path / 'trials.db'
    TrialStore(store_path).close()
    in_process.add(Model, parameters={'min_sequences': MIN_SEQUENCES,
                                      'store_path': str(store_path), 'sync_timeout_s': 0.1})
    predict, get_quality = model_clients(in_process.plain_node('probe'))
    store_path.write_bytes(b'overwritten by someone else\n' * 10)  # the catch-up store breaks
    request = predict_request(random_valve_body_genes(np.random.default_rng(2), 2))
    request.run_id, request.min_attempts = 'missed', 4
    for client, ask in ((predict, request),
                        (get_quality, GetQuality.Request(run_id='missed', min_attempts=4))):
        answer = call(client, ask, timeout_s=30.0)
        assert not answer.success
        assert str(store_path) in answer.message and 'not an SQLite' in answer.message
    assert 'not trained' in call(predict, predict_request(
        random_valve_body_genes(np.random.default_rng(3), 1)), timeout_s=30.0).message


def test_a_trained_model_refuses_a_predict_with_no_candidates(model):
    probe, predict, _ = model
    train(probe, predict)
    answer = call(predict, Predict.Request(gene_length=20, genes=[]))
    assert not answer.success
    assert answer.message == 'no candidates: genes is empty'


def test_results_from_many_cells_at_once_all_reach_the_model(in_process):
    # 30 cells finishing together, 100 results each, published as fast as Python can: the
    # model's subscription keeps every one (10000 deep), even while its executor lags behind.
    model = in_process.add(Model, parameters={'min_sequences': 100_000})   # never fits
    probe = in_process.plain_node('cells')
    publishers = [probe.create_publisher(TrialResult, RESULTS_TOPIC, TRIAL_QOS)
                  for _ in range(30)]
    for publisher in publishers:
        wait_for_subscriber(publisher)
    rng = np.random.default_rng(5)
    results = synthetic_results(rng, random_valve_body_genes(rng, 1500), 2, 'burst',
                                'valve_body')
    for i, result in enumerate(results):
        publishers[i % len(publishers)].publish(result)
    wait_until(lambda: model.learner.n_attempts == len(results), 60.0,
               f'{len(results)} results in the model (has {model.learner.n_attempts})')
