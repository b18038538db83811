"""
Fault injection over the installed executables: kill -9 at random points, malformed input, bursts.

Used by ``test/graph/test_fault_injection.py`` (a short campaign, marker ``fault``) and by
``tools/fault_injection.py`` (the long one, sizes given on the command line). Every check
reads the trial store itself, read-only: integrity, each key once, no committed row changed,
and the run compared with an uninterrupted one attempt by attempt.
"""

from dataclasses import dataclass, field
import math
import os
import signal
import time
from typing import Callable, Dict, List

import numpy as np

from masl_interfaces.msg import GeneSequence, TrialResult
from masl_interfaces.srv import GetQuality, Predict, RunAttempt
from masl_ros.harness.graph import Inbox, ProcessGraph, wait_for_subscriber, wait_until
from masl_ros.nodes.topics import (GENE_SEQUENCE, GET_QUALITY, in_namespace, PREDICT,
                                   RESULTS_TOPIC, RUN_ATTEMPT, TRIAL_QOS)
from masl_ros.runs.runner import run
from masl_ros.search.gene_space import GAConfig
from masl_ros.sim.cell import Cell
from masl_ros.store import committed_rows, file_problems, run_record, TrialStore
from masl_ros.tasks.presets import valve_body_ga_parameters, valve_body_reference_genes

# An assisted valve-body run small enough to repeat: 2 clans x (3 children + parent) x 2
# repeats x 4 generations = 64 attempts, the model ranking from generation 1 on.
ASSISTED_RUN = {'n_clans': 2, 'n_children': 3, 'n_repeats': 2, 'n_generations': 4, 'seed': 7,
                'assist': 'model_ranked', 'warmup_generations': 1, 'candidate_pool': 50,
                'verify_repeats': 0, 'exit_when_done': True, 'attempt_timeout_s': 10.0}
MODEL = {'min_sequences': 3, 'sync_timeout_s': 0.05}   # the store fills what it missed
CELL = 'cell_1'


def direct_record(path: str, run_id: str, overrides: dict) -> tuple:
    """Run an unassisted ga_driver run in-process on one Cell; return its stored run record."""
    study = valve_body_ga_parameters()
    config = GAConfig(lo=study['lo'], hi=study['hi'], mutable=study['mutable'],
                      sigma0=study['sigma0'], grandparent=study['grandparent'],
                      **{k: overrides[k] for k in ('n_clans', 'n_children', 'n_repeats',
                                                   'n_generations', 'seed')})
    cell = Cell(task='valve_body')
    try:
        with TrialStore(path) as store:
            run(store, run_id, config, lambda a: cell.run_attempt(a.genes, a.seed),
                task='valve_body')
    finally:
        cell.close()
    return run_record(path, run_id)


def store_problems(path: str, run_id: str, before: Dict[tuple, tuple]) -> List[str]:
    """Say what is wrong with the store: integrity, a key twice, a committed row changed."""
    problems = file_problems(path, run_id)
    after = committed_rows(path, run_id)
    lost = [key for key in before if key not in after]
    changed = [key for key in before if key in after and after[key] != before[key]]
    if lost or changed:
        problems.append(f'{len(lost)} committed rows lost, {len(changed)} changed')
    return problems


@dataclass
class Campaign:
    """What a kill campaign did and found."""

    kills: Dict[str, int] = field(default_factory=dict)
    problems: List[str] = field(default_factory=list)
    identical: bool = False
    wall_s: float = 0.0

    @property
    def n_kills(self) -> int:
        """Count the kills survived."""
        return sum(self.kills.values())


class AssistedGraph:
    """One cell, the model and the driver of one assisted run, as separate OS processes."""

    def __init__(self, graph: ProcessGraph, store_path: str, **run_overrides):
        self.graph = graph
        self.store_path = store_path
        self.run = {**ASSISTED_RUN, **run_overrides}
        self.starts = {'driver': self._start_driver, 'model': self._start_model,
                       CELL: self._start_cell}
        self.run_id = ''

    def _start_cell(self):
        return self.graph.start(CELL, 'controller', namespace='/' + CELL)

    def _start_model(self):
        return self.graph.start('model', 'model',
                                parameters={**MODEL, 'store_path': self.store_path})

    def _start_driver(self):
        return self.graph.start('driver', 'ga_driver', parameters={
            **self.run, 'run_id': self.run_id, 'store_path': self.store_path})

    def start(self, run_id: str) -> None:
        """Start whichever of the three is not running, the driver on ``run_id``."""
        self.run_id = run_id
        for name, start in self.starts.items():
            if name not in self.graph.processes:
                start()

    def run_to_end(self, run_id: str, timeout_s: float = 600.0) -> None:
        """Run ``run_id`` uninterrupted; raise if the driver does not exit 0."""
        self.start(run_id)
        self.wait_for_driver(timeout_s)

    def wait_for_driver(self, timeout_s: float) -> None:
        driver = self.graph.processes['driver']
        wait_until(lambda: driver.poll() is not None, timeout_s, f'run {self.run_id} to end')
        code = self.graph.stop('driver')
        if code != 0:
            raise RuntimeError(f'driver of {self.run_id} exited {code}: see '
                               f'{self.graph.log_path("driver")}')


def kill_campaign(graph: AssistedGraph, run_id: str, reference_id: str, victims: List[str],
                  rng: np.random.Generator, max_delay_s: float = 4.0,
                  log: Callable[[str], None] = print) -> Campaign:
    """
    Run ``run_id``, killing (-9) each of ``victims`` in order while it lasts.

    Each kill comes once the run has committed another attempt, after a random delay
    (uniform up to ``max_delay_s``); the store is checked right after it and the victim
    restarted. At the end the run is compared with ``reference_id``, the same run done
    uninterrupted on the same graph.
    """
    campaign = Campaign(kills=dict.fromkeys(graph.starts, 0))
    started = time.monotonic()
    graph.start(run_id)
    committed = 0
    for victim in victims:
        driver = graph.graph.processes['driver']
        # A point of the run, not of start-up: one more attempt committed, then a delay.
        wait_until(lambda: (len(committed_rows(graph.store_path, run_id))
                            > committed or driver.poll() is not None), 600.0,
                   f'{run_id} to go on')
        time.sleep(rng.uniform(0.0, max_delay_s))
        if driver.poll() is not None:   # the run ended before this kill
            break
        before = committed_rows(graph.store_path, run_id)
        committed = len(before)
        graph.graph.stop(victim, signal.SIGKILL)
        campaign.kills[victim] += 1
        found = store_problems(graph.store_path, run_id, before)
        campaign.problems += [f'{run_id}, kill of {victim}: {p}' for p in found]
        log(f'{run_id}: kill -9 {victim} at {committed} attempts committed'
            f'{"; " + "; ".join(found) if found else ", store ok"}')
        graph.starts[victim]()
    graph.wait_for_driver(600.0)
    campaign.problems += store_problems(graph.store_path, run_id, {})
    campaign.identical = (run_record(graph.store_path, run_id)
                          == run_record(graph.store_path, reference_id))
    if not campaign.identical:
        campaign.problems.append(f'run {run_id} differs from the uninterrupted {reference_id}')
    campaign.wall_s = time.monotonic() - started
    return campaign


def kill_runs(graph: AssistedGraph, n_kills: int, rng: np.random.Generator,
              max_delay_s: float = 4.0, log: Callable[[str], None] = print) -> list:
    """
    Run the assisted run uninterrupted (``reference``), then again until ``n_kills`` kills.

    The victims take turns in a shuffled order (driver, model, cell), so each is killed
    about as often; a run that ends first leaves the rest of the turns to the next run.
    Return the ``Campaign`` of each run.
    """
    graph.run_to_end('reference')
    names = list(graph.starts)
    victims = [names[j] for _ in range(-(-n_kills // len(names)))
               for j in rng.permutation(len(names))][:n_kills]
    campaigns = []
    while sum(c.n_kills for c in campaigns) < n_kills:
        done = sum(c.n_kills for c in campaigns)
        campaigns.append(kill_campaign(graph, f'killed_{len(campaigns) + 1}', 'reference',
                                       victims[done:], rng, max_delay_s, log))
    return campaigns


# ---- malformed input -------------------------------------------------------------------

N_GENES = 20


def _bad_genes(rng: np.random.Generator) -> list:
    """Return a gene vector that no cell nor model may take, of a random kind."""
    good = valve_body_reference_genes().ravel()
    kind = int(rng.integers(7))
    if kind == 0:
        return []
    if kind == 1:
        return good[:int(rng.integers(1, good.size))].tolist()   # not whole stages
    bad = good.copy()
    element = int(rng.integers(bad.size))
    bad[element] = (math.nan, math.inf, -math.inf, -1e9, 1e12)[kind - 2]
    return bad.tolist()


def malformed_sequences(rng: np.random.Generator, n: int) -> List[GeneSequence]:
    """Return ``n`` GeneSequence messages each wrong in a random way (genes or task)."""
    messages = []
    for i in range(n):
        msg = GeneSequence(run_id='fuzz', trial_id=f'fuzz-{i}', repeat_index=0,
                           cell_id=CELL, seed=int(rng.integers(2**32)))
        if i % 8 == 7:   # good genes, a task this cell does not run
            msg.genes = valve_body_reference_genes().ravel().tolist()
            msg.task = 'no_such_task'
        else:
            msg.genes = _bad_genes(rng)
        msg.stage_count = len(msg.genes) // N_GENES
        messages.append(msg)
    return messages


def malformed_results(rng: np.random.Generator, n: int, run_id: str) -> List[TrialResult]:
    """Return ``n`` TrialResults for ``run_id`` that the driver and the model must refuse."""
    messages = []
    good = valve_body_reference_genes().ravel().tolist()
    for i in range(n):
        msg = TrialResult(run_id=run_id, trial_id=f'g{i % 4}-c0-m{i % 3}', repeat_index=0,
                          cell_id='intruder', task='valve_body', outcome=TrialResult.SUCCESS,
                          time_s=0.5, mean_force_n=1.0, peak_force_n=2.0, genes=good)
        kind = i % 5
        if kind == 0:
            msg.time_s = math.nan
        elif kind == 1:
            msg.mean_force_n = -1.0
        elif kind == 2:
            msg.genes = _bad_genes(rng)
        elif kind == 3:
            msg.outcome = 200   # no such outcome
        # kind 4: well formed, from a cell the attempt was never sent to
        messages.append(msg)
    return messages


def malformed_predicts(rng: np.random.Generator, n: int) -> list:
    """Return ``n`` Predict requests the model must refuse, each with a reason."""
    requests = []
    good = valve_body_reference_genes().ravel().tolist()
    for i in range(n):
        kind = i % 4
        genes = _bad_genes(rng) if kind < 2 else good
        length = (N_GENES, 0, 7, N_GENES)[kind]
        request = Predict.Request(gene_length=length, genes=genes)
        if kind == 3:   # attempts of a run that never come
            request.run_id, request.min_attempts = 'fuzz', 10**6
        requests.append(request)
    return requests


def malformed_qualities(rng: np.random.Generator, n: int) -> list:
    """Return ``n`` GetQuality requests the model must refuse, each with a reason."""
    requests = []
    for i in range(n):
        kind = i % 4
        request = GetQuality.Request()
        if kind == 0:
            request.grid_step = 1e-5   # a grid far beyond max_quality_points
        elif kind == 1:
            request.reference_genes = _bad_genes(rng) or [1.0]
        elif kind == 2:
            request.grid_step = (math.nan, -0.1, math.inf)[i % 3]
        else:
            request.run_id, request.min_attempts = 'fuzz', 10**6
        requests.append(request)
    return requests


def rss_mib(pid: int) -> float:
    """Return the resident memory of process ``pid``, MiB (from /proc)."""
    with open(f'/proc/{pid}/status') as stream:
        for line in stream:
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) / 1024.0
    raise ValueError(f'no VmRSS for pid {pid}')


def alive(process) -> bool:
    """Tell whether a started process is still running."""
    return process.poll() is None and os.path.exists(f'/proc/{process.pid}')


class Fuzzer:
    """
    A plain node sending malformed input to every topic and service of a graph.

    The graph: the controller in namespace ``CELL``, the model node, a driver on
    ``/trial_results``. Topic messages go in chunks that the topic's depth (100) holds;
    service requests ``at_once`` at a time (rclpy's default service queue holds 10): a
    larger burst loses requests in DDS, which a caller sees as a timeout.
    """

    def __init__(self, node, timeout_s: float = 60.0):
        self.node = node
        self.sequences = node.create_publisher(GeneSequence, in_namespace(CELL, GENE_SEQUENCE),
                                               TRIAL_QOS)
        self.results = node.create_publisher(TrialResult, RESULTS_TOPIC, TRIAL_QOS)
        self.clients = {
            'run_attempt': node.create_client(RunAttempt, in_namespace(CELL, RUN_ATTEMPT)),
            'predict': node.create_client(Predict, in_namespace('model', PREDICT)),
            'get_quality': node.create_client(GetQuality, in_namespace('model', GET_QUALITY))}
        self.replies = Inbox(node, TrialResult, RESULTS_TOPIC, TRIAL_QOS)
        for client in self.clients.values():
            if not client.wait_for_service(timeout_sec=timeout_s):
                raise RuntimeError(f'{client.srv_name} is not on the graph')
        wait_for_subscriber(self.sequences, timeout_s)
        wait_for_subscriber(self.results, timeout_s)

    def call_all(self, service: str, requests: list, at_once: int = 10,
                 timeout_s: float = 120.0) -> list:
        """Send the requests ``at_once`` at a time; return the responses, in order."""
        responses = []
        for start in range(0, len(requests), at_once):
            futures = [self.clients[service].call_async(r)
                       for r in requests[start:start + at_once]]
            wait_until(lambda: all(f.done() for f in futures), timeout_s,
                       f'{len(futures)} answers from {service}', poll_s=0.002)
            responses += [f.result() for f in futures]
        return responses

    def fuzz(self, rng: np.random.Generator, run_id: str, n: int) -> tuple:
        """
        Send about ``n`` malformed inputs across every topic and service (run_id's results).

        Return ``(n_sent, problems)``: a problem is an input answered as if it were good,
        or refused without a reason. Results on ``/trial_results`` get no answer: what
        the store holds afterwards tells whether any counted.
        """
        sizes = {'topic': n // 5, 'results': 2 * n // 5, 'run_attempt': n // 10,
                 'predict': n // 5, 'get_quality': n // 10}
        problems = []
        sequences = malformed_sequences(rng, sizes['topic'])

        def is_fuzz(msg):
            return msg.run_id == 'fuzz'
        first = len(self.replies.wait_for(0, where=is_fuzz))
        for start in range(0, len(sequences), 50):   # within the topic's depth of 100
            for msg in sequences[start:start + 50]:
                self.sequences.publish(msg)
            self.replies.wait_for(first + start + len(sequences[start:start + 50]),
                                  where=is_fuzz)
        replies = self.replies.wait_for(0, where=is_fuzz)[first:]
        answers = [a.result for a in self.call_all('run_attempt', [
            RunAttempt.Request(sequence=s)
            for s in malformed_sequences(rng, sizes['run_attempt'])], at_once=1)]
        problems += [f'{m.trial_id}: outcome {m.outcome}, detail {m.detail!r}'
                     for m in replies + answers
                     if m.outcome != TrialResult.INVALID_PARAMETERS or not m.detail]
        for msg in malformed_results(rng, sizes['results'], run_id):
            self.results.publish(msg)
        refusals = (self.call_all('predict', malformed_predicts(rng, sizes['predict']))
                    + self.call_all('get_quality',
                                    malformed_qualities(rng, sizes['get_quality'])))
        problems += [f'model: success {r.success}, message {r.message!r}' for r in refusals
                     if r.success or not r.message]
        return sum(sizes.values()), problems

    def burst(self, n_predicts: int, n_results: int) -> int:
        """Send ``n_predicts`` good Predicts and ``n_results`` results at once; return n."""
        good = valve_body_reference_genes().ravel().tolist()
        for i in range(n_results):
            self.results.publish(TrialResult(
                run_id='burst', trial_id=f'g0-c0-m{i}', cell_id='intruder', task='valve_body',
                outcome=TrialResult.SUCCESS, time_s=1.0, mean_force_n=2.0, genes=good))
        self.call_all('predict', [Predict.Request(gene_length=N_GENES, genes=good * 100)
                                  for _ in range(n_predicts)])
        return n_predicts + n_results
