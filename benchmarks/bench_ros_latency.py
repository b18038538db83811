"""
Benchmark the ROS round trips of the graph: the model's services and a cell's topic loop.

Run: ``.venv/bin/python benchmarks/bench_ros_latency.py [--calls 1000] [--mode both]``
after ``make install``. One request is outstanding at a time; each latency is taken
from just before the request is sent to the moment its answer is in the client's hands.

- ``Predict`` on the model node, untrained (it answers at once) and trained on a few
  synthetic valve-body results (``--candidates`` sequences of 20 genes per request).
- ``GeneSequence`` on ``/<cell>/gene_sequence`` answered by the controller on
  ``/trial_results``: the request's ``stage_count`` does not match its genes, so the
  cell answers INVALID_PARAMETERS without running physics.

``in-process``: nodes and client share one InProcessGraph (one executor). ``processes``:
model and controller run as the installed executables; the client stays in this process.
Discovery is on loopback only, in a domain id reserved for the run.
"""

import argparse
import contextlib
import os
import tempfile
import threading
import time

import numpy as np
import rclpy

from masl_interfaces.msg import GeneSequence, TrialResult
from masl_interfaces.srv import Predict
from masl_ros.harness.graph import (InProcessGraph, ProcessGraph, reserved_domain,
                                    synthetic_results, wait_until)
from masl_ros.nodes.controller import Controller
from masl_ros.nodes.model import Model
from masl_ros.nodes.topics import RESULTS_TOPIC, TRIAL_QOS
from masl_ros.tasks.presets import random_valve_body_genes

CELL = 'bench_cell'  # the controller's namespace, /bench_cell
TRAINING_SEQUENCES = 8   # min_sequences of the benchmarked model: one fit, then none
TRAINING_REPEATS = 2
CALL_TIMEOUT_S = 30.0
WARMUP_CALLS = 20


class NoAnswer(RuntimeError):
    """A request of the benchmark went unanswered."""


def machine_facts() -> str:
    """Describe the machine and middleware the numbers were taken on."""
    cpu = 'unknown CPU'
    with open('/proc/cpuinfo') as cpuinfo:
        for line in cpuinfo:
            if line.startswith('model name'):
                cpu = line.split(':', 1)[1].strip()
                break
    return (f'nproc {os.cpu_count()}, {cpu}, rmw {rclpy.get_rmw_implementation_identifier()}, '
            f'Python rclpy, loopback discovery')


def summary_ms(latencies_s) -> dict:
    """Return median, p99, mean and max of ``latencies_s`` in ms."""
    ms = np.asarray(latencies_s) * 1e3
    return {'median': float(np.median(ms)), 'p99': float(np.percentile(ms, 99)),
            'mean': float(ms.mean()), 'max': float(ms.max())}


class ServiceRoundTrip:
    """Time ``Predict`` calls of a client node on the model node ``/<namespace>/model``."""

    def __init__(self, client_node, model_name: str):
        self.client = client_node.create_client(Predict, f'{model_name}/predict')
        if not self.client.wait_for_service(timeout_sec=CALL_TIMEOUT_S):
            raise NoAnswer(f'service {model_name}/predict did not appear')

    def call(self, request: Predict.Request) -> Predict.Response:
        """Send ``request`` and wait for its answer."""
        done = threading.Event()
        future = self.client.call_async(request)
        future.add_done_callback(lambda _: done.set())
        if not done.wait(CALL_TIMEOUT_S):
            raise NoAnswer(f'Predict unanswered after {CALL_TIMEOUT_S:.0f} s')
        return future.result()

    def time_calls(self, request: Predict.Request, calls: int, want_success: bool) -> list:
        """Return the latency of ``calls`` sequential calls, s; check each answer."""
        latencies = []
        for _ in range(calls):
            started = time.perf_counter()
            response = self.call(request)
            latencies.append(time.perf_counter() - started)
            if response.success != want_success:
                raise RuntimeError(f'Predict answered success={response.success}: '
                                   f'{response.message}')
        return latencies


class TopicRoundTrip:
    """Time GeneSequence -> TrialResult loops through the cell ``/<cell>``."""

    def __init__(self, client_node, cell: str):
        self.cell = cell
        self._publisher = client_node.create_publisher(
            GeneSequence, f'/{cell}/gene_sequence', TRIAL_QOS)
        self._subscription = client_node.create_subscription(
            TrialResult, RESULTS_TOPIC, self._on_result, TRIAL_QOS)
        self._lock = threading.Lock()
        self._waiting = {}
        self._count = 0
        wait_until(lambda: (self._publisher.get_subscription_count() > 0
                            and self._subscription.get_publisher_count() > 0),
                   CALL_TIMEOUT_S, f'the controller of {cell} to match our topics')

    def _on_result(self, msg: TrialResult) -> None:
        with self._lock:
            waiting = self._waiting.pop(msg.trial_id, None)
        if waiting is not None:
            waiting[1].append(msg)
            waiting[0].set()

    def call(self, timeout_s: float = CALL_TIMEOUT_S) -> TrialResult:
        """Publish one unrunnable request and return the cell's answer."""
        self._count += 1
        trial_id = f'bench-{self._count}'
        done, answer = threading.Event(), []
        with self._lock:
            self._waiting[trial_id] = (done, answer)
        # stage_count 1 needs 20 genes: the cell rejects it before any physics.
        self._publisher.publish(GeneSequence(run_id='bench', trial_id=trial_id, stage_count=1,
                                             cell_id=self.cell, genes=[0.0]))
        if not done.wait(timeout_s):
            with self._lock:
                self._waiting.pop(trial_id, None)
            raise NoAnswer(f'no TrialResult for {trial_id} after {timeout_s:.0f} s')
        return answer[0]

    def warm_up(self) -> None:
        """Wait for the cell's robot thread: retry until a request is answered."""
        deadline = time.monotonic() + 3 * CALL_TIMEOUT_S
        while True:
            try:
                self.call(timeout_s=2.0)
                return
            except NoAnswer:
                if time.monotonic() > deadline:
                    raise

    def time_calls(self, calls: int) -> list:
        """Return the latency of ``calls`` sequential loops, s; check each answer."""
        latencies = []
        for _ in range(calls):
            started = time.perf_counter()
            result = self.call()
            latencies.append(time.perf_counter() - started)
            if result.outcome != TrialResult.INVALID_PARAMETERS:
                raise RuntimeError(f'cell answered outcome {result.outcome}: {result.detail}')
        return latencies


def predict_request(genes: np.ndarray) -> Predict.Request:
    """Return a Predict request for the rows of ``genes``."""
    return Predict.Request(gene_length=genes.shape[1], genes=genes.ravel().tolist())


def train(client_node, service: ServiceRoundTrip, rng: np.random.Generator) -> None:
    """Publish synthetic successful valve-body results until the model answers trained."""
    publisher = client_node.create_publisher(TrialResult, RESULTS_TOPIC, TRIAL_QOS)
    wait_until(lambda: publisher.get_subscription_count() > 0, CALL_TIMEOUT_S,
               'the model to subscribe to the results')
    for result in synthetic_results(rng, random_valve_body_genes(rng, TRAINING_SEQUENCES),
                                    TRAINING_REPEATS, 'bench', 'valve_body'):
        publisher.publish(result)
    probe = predict_request(random_valve_body_genes(rng, 1))
    wait_until(lambda: service.call(probe).success, 3 * CALL_TIMEOUT_S, 'the model to train')


def model_round_trips(client_node, calls: int, candidates: int, trained: bool,
                      rng: np.random.Generator):
    """Yield (round trip, latencies) of Predict, untrained and (if ``trained``) trained."""
    service = ServiceRoundTrip(client_node, '/model')
    untrained = predict_request(random_valve_body_genes(rng, 1))
    service.time_calls(untrained, WARMUP_CALLS, want_success=False)
    yield 'Predict, untrained, 1 x 20', service.time_calls(untrained, calls, False)
    if trained:
        train(client_node, service, rng)
        request = predict_request(random_valve_body_genes(rng, candidates))
        service.time_calls(request, WARMUP_CALLS, want_success=True)
        yield f'Predict, trained, {candidates} x 20', service.time_calls(request, calls, True)


def cell_round_trips(client_node, calls: int, **_):
    """Yield (round trip, latencies) of the cell's GeneSequence -> TrialResult loop."""
    topic = TopicRoundTrip(client_node, CELL)
    topic.warm_up()
    topic.time_calls(WARMUP_CALLS)
    yield 'GeneSequence -> TrialResult', topic.time_calls(calls)


# Each round trip runs against its node alone: the model would otherwise log a warning
# for every unlearnable INVALID_PARAMETERS result of the cell benchmark.
SUBJECTS = (
    # (node class, executable, namespace, parameters, round trips)
    (Model, 'model', '', {'min_sequences': TRAINING_SEQUENCES, 'refit_every': 100000},
     model_round_trips),
    (Controller, 'controller', f'/{CELL}', {}, cell_round_trips),
)


@contextlib.contextmanager
def in_process(domain_id: int, threads: int, node_class, executable, namespace, parameters):
    """Run ``node_class`` and yield a client node, both in one InProcessGraph."""
    with InProcessGraph(domain_id, num_threads=threads) as graph:
        graph.add(node_class, namespace=namespace, parameters=parameters)
        yield graph.plain_node('bench_client')


@contextlib.contextmanager
def across_processes(domain_id: int, threads: int, node_class, executable, namespace,
                     parameters):
    """Start the installed ``executable`` and yield a client node in this process."""
    with tempfile.TemporaryDirectory(prefix='bench_ros_latency_') as log_dir, \
            ProcessGraph(domain_id, log_dir) as processes, \
            InProcessGraph(domain_id, num_threads=threads) as graph:
        processes.start(executable, executable, namespace=namespace, parameters=parameters)
        try:
            yield graph.plain_node('bench_client')
        except Exception:
            processes.close()
            with open(processes.log_path(executable)) as log:
                print(f'--- {executable} log ---\n{log.read()}')
            raise


GRAPHS = {'in-process': in_process, 'processes': across_processes}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--calls', type=int, default=1000,
                        help='timed calls per round trip (default 1000)')
    parser.add_argument('--mode', choices=(*GRAPHS, 'both'), default='both',
                        help='nodes in this process, as OS processes, or both (default)')
    parser.add_argument('--candidates', type=int, default=1000,
                        help='candidates per trained Predict request (default 1000)')
    parser.add_argument('--no-trained', dest='trained', action='store_false',
                        help='skip training the model and the trained Predict')
    parser.add_argument('--threads', type=int, default=0,
                        help='0 (default): every node of the graph in this process spins in a '
                        'SingleThreadedExecutor of its own, as in the node executables; N: '
                        'all in one MultiThreadedExecutor of N threads')
    parser.add_argument('--seed', type=int, default=0, help='seed of the synthetic genes')
    args = parser.parse_args(argv)
    for name in ('calls', 'candidates'):
        if getattr(args, name) < 1:
            parser.error(f'--{name} must be at least 1, got {getattr(args, name)}')
    if args.threads < 0:
        parser.error(f'--threads must be 0 or more, got {args.threads}')
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    modes = tuple(GRAPHS) if args.mode == 'both' else (args.mode,)
    print(f'machine: {machine_facts()}')
    print(f'{args.calls} sequential calls per round trip (after {WARMUP_CALLS} warm-up calls), '
          + (f'{args.threads} executor threads in this process' if args.threads else
             'a single-threaded executor per node'))
    header = f'{"round trip":<32} {"mode":<11}' + ''.join(
        f' {column + " ms":>10}' for column in ('median', 'p99', 'mean', 'max'))
    print(header)
    print('-' * len(header))
    with reserved_domain() as domain_id:
        try:
            run_modes(domain_id, modes, args)
        except TimeoutError as error:  # an OSError: domain_coordinator would swallow it
            raise NoAnswer(str(error)) from error
    return 0


def run_modes(domain_id: int, modes, args) -> None:
    """Print one table row per round trip of every mode in ``modes``."""
    for mode in modes:
        for node_class, executable, namespace, parameters, round_trips in SUBJECTS:
            rng = np.random.default_rng(args.seed)
            with GRAPHS[mode](domain_id, args.threads or None, node_class, executable, namespace,
                              parameters) as client_node:
                for label, latencies in round_trips(
                        client_node, calls=args.calls, candidates=args.candidates,
                        trained=args.trained, rng=rng):
                    print(f'{label:<32} {mode:<11}' + ''.join(
                        f' {value:>10.3f}' for value in summary_ms(latencies).values()),
                        flush=True)


if __name__ == '__main__':
    with contextlib.suppress(KeyboardInterrupt):
        raise SystemExit(main())
