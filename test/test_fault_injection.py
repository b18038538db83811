"""
Fault injection (short): kill -9 at random points, malformed input on every interface, bursts.

The long campaign is ``tools/fault_injection.py``; docs/reliability.md has its figures.
"""

import numpy as np
import pytest

from graph_helpers import Inbox, wait_for_subscriber
from masl_interfaces.msg import GeneSequence, TrialResult
from masl_interfaces.srv import GetQuality, Predict, RunAttempt
from masl_ros.gene_space import GAConfig
from masl_ros.genes import valve_body_reference_genes
from masl_ros.nodes import faults
from masl_ros.nodes.controller import RESULTS_TOPIC, TRIAL_QOS
from masl_ros.nodes.graph import wait_until
from masl_ros.runner import run
from masl_ros.sim.cell import Cell
from masl_ros.store import TrialStore
from masl_ros.studies import valve_body_ga_parameters

pytestmark = [pytest.mark.graph, pytest.mark.physics, pytest.mark.fault]

UNASSISTED_RUN = {'n_clans': 2, 'n_children': 3, 'n_repeats': 2, 'n_generations': 3,
                  'seed': 11, 'verify_repeats': 0, 'exit_when_done': True}


def test_kill_9_of_driver_model_and_cell_at_random_points_loses_and_changes_nothing(
        processes, tmp_path):
    graph = faults.AssistedGraph(processes, str(tmp_path / 'trials.db'))
    graph.run_to_end('uninterrupted')
    campaign = faults.kill_campaign(graph, 'killed', 'uninterrupted', n_kills=3,
                                    rng=np.random.default_rng(13), max_delay_s=3.0)
    assert campaign.problems == []
    assert campaign.kills == {'driver': 1, 'model': 1, faults.CELL: 1}
    assert campaign.identical


def direct_record(tmp_path, run_id: str) -> tuple:
    """Run the unassisted run in-process on one Cell: the reference the graph must match."""
    study = valve_body_ga_parameters()
    config = GAConfig(lo=study['lo'], hi=study['hi'], mutable=study['mutable'],
                      sigma0=study['sigma0'], grandparent=study['grandparent'],
                      **{k: UNASSISTED_RUN[k] for k in ('n_clans', 'n_children', 'n_repeats',
                                                        'n_generations', 'seed')})
    path = str(tmp_path / 'direct.db')
    cell = Cell(task='valve_body')
    try:
        with TrialStore(path) as store:
            run(store, run_id, config, lambda a: cell.run_attempt(a.genes, a.seed),
                task='valve_body')
    finally:
        cell.close()
    return faults.run_record(path, run_id)


class Fuzzer:
    """A plain node that sends malformed input to every topic and service of the graph."""

    def __init__(self, in_process):
        self.node = in_process.plain_node('fuzzer')
        self.sequences = self.node.create_publisher(
            GeneSequence, f'/{faults.CELL}/gene_sequence', TRIAL_QOS)
        self.results = self.node.create_publisher(TrialResult, RESULTS_TOPIC, TRIAL_QOS)
        self.clients = {
            'run_attempt': self.node.create_client(
                RunAttempt, f'/{faults.CELL}/run_attempt'),
            'predict': self.node.create_client(Predict, '/model/predict'),
            'get_quality': self.node.create_client(GetQuality, '/model/get_quality')}
        self.replies = Inbox(self.node, TrialResult, RESULTS_TOPIC, TRIAL_QOS)
        for client in self.clients.values():
            assert client.wait_for_service(timeout_sec=60.0), client.srv_name
        wait_for_subscriber(self.sequences, 60.0)
        wait_for_subscriber(self.results, 60.0)

    def call_all(self, service: str, requests: list, at_once: int = 10,
                 timeout_s: float = 120.0) -> list:
        """
        Send the requests ``at_once`` at a time (rclpy's default service queue holds 10).

        Return the responses, in order.
        """
        responses = []
        for start in range(0, len(requests), at_once):
            futures = [self.clients[service].call_async(r)
                       for r in requests[start:start + at_once]]
            wait_until(lambda: all(f.done() for f in futures), timeout_s,
                       f'{len(futures)} answers from {service}', poll_s=0.002)
            responses += [f.result() for f in futures]
        return responses


def test_malformed_input_and_bursts_are_refused_with_reasons_and_leave_the_run_unchanged(
        processes, in_process, tmp_path):
    path = str(tmp_path / 'trials.db')
    processes.start('cell', 'controller', namespace='/' + faults.CELL)
    processes.start('model', 'model', parameters={'store_path': path, 'sync_timeout_s': 0.01,
                                                  'min_sequences': 3})
    fuzzer = Fuzzer(in_process)
    memory_before = {name: faults.rss_mib(p.pid) for name, p in processes.processes.items()}
    driver = processes.start('driver', 'ga_driver', parameters={
        **UNASSISTED_RUN, 'run_id': 'fuzzed', 'store_path': path})
    rng = np.random.default_rng(5)

    # Malformed input on every topic and service, while the run goes on.
    sequences = faults.malformed_sequences(rng, 200)
    for start in range(0, len(sequences), 50):   # within the topic's depth of 100
        for msg in sequences[start:start + 50]:
            fuzzer.sequences.publish(msg)
        fuzzer.replies.wait_for(start + 50, where=lambda m: m.run_id == 'fuzz')
    fake = faults.malformed_results(rng, 400, 'fuzzed')
    for msg in fake:
        fuzzer.results.publish(msg)
    answers = fuzzer.call_all('run_attempt', faults.run_attempt_requests(
        faults.malformed_sequences(rng, 100)), at_once=1)   # one caller waits at a time
    assert all(a.result.outcome == TrialResult.INVALID_PARAMETERS and a.result.detail
               for a in answers), [a.result.detail for a in answers if not a.result.detail]
    refusals = (fuzzer.call_all('predict', faults.malformed_predicts(rng, 300))
                + fuzzer.call_all('get_quality', faults.malformed_qualities(rng, 100)))
    assert not any(r.success for r in refusals), [r.message for r in refusals if r.success]
    assert all(r.message for r in refusals)
    replies = fuzzer.replies.wait_for(len(sequences), where=lambda m: m.run_id == 'fuzz')
    assert all(m.outcome == TrialResult.INVALID_PARAMETERS and m.detail for m in replies)
    n_inputs = len(sequences) + len(fake) + len(answers) + len(refusals)
    assert n_inputs >= 1000

    # A burst: well-formed requests and results all at once.
    good = valve_body_reference_genes().ravel().tolist()
    burst = fuzzer.call_all('predict', [Predict.Request(gene_length=20, genes=good * 100)
                                        for _ in range(300)])
    assert all(r.success or r.message for r in burst)
    for i in range(3000):
        fuzzer.results.publish(TrialResult(
            run_id='burst', trial_id=f'g0-c0-m{i}', cell_id='intruder', task='valve_body',
            outcome=TrialResult.SUCCESS, time_s=1.0, mean_force_n=2.0, genes=good))

    wait_until(lambda: driver.poll() is not None, 300.0, 'the fuzzed run to end')
    assert driver.returncode == 0, open(processes.log_path('driver')).read()
    for name in ('cell', 'model'):
        process = processes.processes[name]
        assert faults.alive(process), f'{name} went down'
        assert faults.rss_mib(process.pid) < memory_before[name] + 200.0, name
    assert fuzzer.call_all('predict', [Predict.Request(gene_length=20, genes=good)])[0].success
    assert faults.store_problems(path, 'fuzzed', {}) == []
    stored_elsewhere = "SELECT COUNT(*) FROM attempts WHERE run_id != 'fuzzed' OR cell_id = ?"
    assert faults.read_store(path, stored_elsewhere, 'intruder') == [(0,)]
    assert faults.run_record(path, 'fuzzed') == direct_record(tmp_path, 'fuzzed')
