"""A launch-free node graph (nodes in this process or as OS processes), and data to feed it."""

import contextlib
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from typing import Callable, Dict, List, Optional, Sequence

from ament_index_python.packages import get_package_prefix
import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node
import yaml

from masl_interfaces.msg import TrialResult
from masl_ros.nodes.parameters import as_parameters
from masl_ros.nodes.spinning import SpinThread


def local_ros_environment(domain_id: int, base: Optional[dict] = None) -> Dict[str, str]:
    """Return the environment of every ROS process of the project: own domain, loopback only."""
    env = dict(os.environ if base is None else base)
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.setdefault('AMENT_PREFIX_PATH', sys.prefix)
    # Several processes share few cores: one BLAS thread each fits faster (model node).
    env.setdefault('OMP_NUM_THREADS', '1')
    return env


@contextlib.contextmanager
def reserved_domain():
    """Reserve a ROS domain id no other process on this machine uses, for the block's duration."""
    import domain_coordinator
    with domain_coordinator.domain_id() as domain_id:
        yield domain_id


class GraphTimeout(RuntimeError):
    """
    Something expected of the graph did not happen in time.

    Not an OSError (unlike TimeoutError), which domain_coordinator's context manager
    would swallow.
    """


def wait_until(condition: Callable[[], bool], timeout_s: float, what: str,
               poll_s: float = 0.02) -> None:
    """Poll ``condition`` until it holds; raise GraphTimeout naming ``what`` if it never does."""
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise GraphTimeout(f'timed out after {timeout_s:.0f} s waiting for {what}')
        time.sleep(poll_s)


class InProcessGraph:
    """
    Nodes sharing one private rclpy context, each spun on a thread of its own.

    By default every node gets a SingleThreadedExecutor of its own, as in the executables
    (nodes/spinning.py); ``num_threads`` spins them all in one MultiThreadedExecutor of
    that many threads instead (for comparing executors, benchmarks/bench_ros_latency.py).
    """

    def __init__(self, domain_id: int, num_threads: Optional[int] = None,
                 args: Optional[list] = None):
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        self.context = Context()
        rclpy.init(args=args, context=self.context, domain_id=domain_id)
        self._nodes: List[Node] = []
        self._spinners: List[SpinThread] = []
        if num_threads is not None:
            self._spinners.append(SpinThread(MultiThreadedExecutor(
                num_threads=num_threads, context=self.context), 'graph'))
        self._shared = num_threads is not None

    def add(self, node_class, namespace: str = '', parameters: Optional[dict] = None, **kwargs):
        """Build ``node_class`` in this graph and start spinning it."""
        node = node_class(context=self.context, namespace=namespace,
                          parameter_overrides=as_parameters(parameters or {}), **kwargs)
        self._nodes.append(node)
        if self._shared:
            self._spinners[0].executor.add_node(node)
        else:
            self._spinners.append(SpinThread.of(node))
        return node

    def plain_node(self, name: str) -> Node:
        """Add a bare node for talking to the graph (publishers, subscribers, clients)."""
        return self.add(Node, node_name=name)

    def close(self) -> None:
        """Stop spinning, destroy every node, shut the context down."""
        for spinner in reversed(self._spinners):
            spinner.close()
        for node in reversed(self._nodes):
            node.destroy_node()
        rclpy.try_shutdown(context=self.context)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class ProcessGraph:
    """Installed executables of masl_ros started as separate OS processes (the PC-IRC5 split)."""

    def __init__(self, domain_id: int, log_dir: Optional[str] = None):
        self.env = local_ros_environment(domain_id)
        self.log_dir = log_dir
        self.processes: Dict[str, subprocess.Popen] = {}
        self._logs = {}
        self._scratch = tempfile.TemporaryDirectory(prefix='masl_graph_')

    @staticmethod
    def executable(name: str) -> str:
        """Return where ``ros2 run masl_ros <name>`` finds the executable."""
        return os.path.join(get_package_prefix('masl_ros'), 'lib', 'masl_ros', name)

    def start(self, name: str, executable: str, namespace: str = '',
              params_file: Optional[str] = None, parameters: Optional[dict] = None,
              env: Optional[dict] = None, wrapper: Sequence[str] = ()):
        """
        Start ``executable`` as process ``name``; ``parameters`` override ``params_file``.

        The overrides go in a parameter file of their own, after ``params_file`` and keyed
        by the node's name: rcl lets a node-specific section of a file beat a later ``-p``.
        ``env`` adds to the graph's environment; ``wrapper`` goes before the command (e.g.
        ``nsenter`` into another network namespace).
        """
        command = [*wrapper, self.executable(executable), '--ros-args']
        if namespace:
            command += ['-r', '__ns:=/' + namespace.lstrip('/')]
        if params_file:
            command += ['--params-file', params_file]
        if parameters:
            command += ['--params-file', self._overrides_file(name, executable, parameters)]
        output = subprocess.DEVNULL
        if self.log_dir:
            output = self._logs[name] = open(self.log_path(name), 'wb')
        self.processes[name] = subprocess.Popen(
            command, env={**self.env, **(env or {})}, stdout=output, stderr=subprocess.STDOUT)
        return self.processes[name]

    def _overrides_file(self, name: str, node_name: str, parameters: dict) -> str:
        folder = self.log_dir or self._scratch.name
        path = os.path.join(folder, f'{name}.overrides.yaml')
        with open(path, 'w') as stream:
            yaml.safe_dump({f'/**/{node_name}': {'ros__parameters': dict(parameters)}}, stream)
        return path

    def log_path(self, name: str) -> str:
        """Return the file that process ``name`` writes its output to."""
        return os.path.join(self.log_dir, f'{name}.log')

    def stop(self, name: str, sig: int = signal.SIGINT, timeout_s: float = 15.0) -> int:
        """Signal process ``name`` (only ever one this graph started) and reap it."""
        process = self.processes.pop(name)
        if process.poll() is None:
            process.send_signal(sig)
            try:
                process.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        if name in self._logs:
            self._logs.pop(name).close()
        return process.returncode

    def close(self) -> None:
        """Stop every process still running."""
        for name in list(self.processes):
            self.stop(name)
        self._scratch.cleanup()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class Inbox:
    """Every message received on one topic, in arrival order."""

    def __init__(self, node, msg_type, topic, qos=10):
        self.messages = []
        self._lock = threading.Lock()
        self.subscription = node.create_subscription(msg_type, topic, self._store, qos)

    def _store(self, msg):
        with self._lock:
            self.messages.append(msg)

    def wait_for(self, count: int, timeout_s: float = 60.0, where=lambda m: True):
        """Wait until ``count`` messages satisfying ``where`` arrived; return them."""
        def matching():
            with self._lock:
                return [m for m in self.messages if where(m)]
        wait_until(lambda: len(matching()) >= count, timeout_s,
                   f'{count} messages on {self.subscription.topic_name}')
        return matching()


def wait_for_subscriber(publisher, timeout_s: float = 30.0):
    """Wait until ``publisher`` has been matched by at least one subscription."""
    wait_until(lambda: publisher.get_subscription_count() > 0, timeout_s,
               f'a subscriber on {publisher.topic_name}')


def synthetic_results(rng: np.random.Generator, genes: np.ndarray, repeats: int,
                      run_id: str, task: str) -> list:
    """
    Return successful TrialResults for ``repeats`` attempts of each sequence (rows).

    Times uniform in [1, 8] s and forces in [2, 20] N: data to train a model node on in
    tests and benchmarks, without running a cell.
    """
    return [TrialResult(run_id=run_id, trial_id=f'synthetic-{index}', repeat_index=repeat,
                        stage_count=len(row) // 20, task=task, outcome=TrialResult.SUCCESS,
                        time_s=float(rng.uniform(1.0, 8.0)),
                        mean_force_n=float(rng.uniform(2.0, 20.0)), genes=row.tolist())
            for index, row in enumerate(genes) for repeat in range(repeats)]
