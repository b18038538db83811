"""A launch-free node graph: nodes in this process on an executor thread, or as OS processes."""

import contextlib
import os
import signal
import subprocess
import sys
import threading
import time
from typing import Callable, Dict, List, Optional

from ament_index_python.packages import get_package_prefix
import rclpy
from rclpy.context import Context
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node

from masl_ros.nodes.parameters import as_parameters


def local_ros_environment(domain_id: int, base: Optional[dict] = None) -> Dict[str, str]:
    """Return the environment of every ROS process of the project: own domain, loopback only."""
    env = dict(os.environ if base is None else base)
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.setdefault('AMENT_PREFIX_PATH', sys.prefix)
    return env


@contextlib.contextmanager
def reserved_domain():
    """Reserve a ROS domain id no other process on this machine uses, for the block's duration."""
    import domain_coordinator
    with domain_coordinator.domain_id() as domain_id:
        yield domain_id


def wait_until(condition: Callable[[], bool], timeout_s: float, what: str) -> None:
    """Poll ``condition`` until it holds; raise TimeoutError naming ``what`` if it never does."""
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise TimeoutError(f'timed out after {timeout_s:.0f} s waiting for {what}')
        time.sleep(0.02)


class InProcessGraph:
    """Nodes sharing one private rclpy context and one executor spinning in a thread."""

    def __init__(self, domain_id: int, num_threads: int = 6, args: Optional[list] = None):
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        self.context = Context()
        rclpy.init(args=args, context=self.context, domain_id=domain_id)
        self.executor = MultiThreadedExecutor(num_threads=num_threads, context=self.context)
        self._nodes: List[Node] = []
        self._thread = threading.Thread(target=self._spin, name='graph-executor', daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        with contextlib.suppress(rclpy.executors.ExternalShutdownException):
            self.executor.spin()

    def add(self, node_class, namespace: str = '', parameters: Optional[dict] = None, **kwargs):
        """Build ``node_class`` in this graph and start spinning it."""
        node = node_class(context=self.context, namespace=namespace,
                          parameter_overrides=as_parameters(parameters or {}), **kwargs)
        self._nodes.append(node)
        self.executor.add_node(node)
        return node

    def plain_node(self, name: str) -> Node:
        """Add a bare node for talking to the graph (publishers, subscribers, clients)."""
        return self.add(Node, node_name=name)

    def close(self) -> None:
        """Stop spinning, destroy every node, shut the context down."""
        self.executor.shutdown(timeout_sec=5.0)
        for node in reversed(self._nodes):
            self.executor.remove_node(node)
            node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self._thread.join(timeout=10.0)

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

    @staticmethod
    def executable(name: str) -> str:
        """Return where ``ros2 run masl_ros <name>`` finds the executable."""
        return os.path.join(get_package_prefix('masl_ros'), 'lib', 'masl_ros', name)

    def start(self, name: str, executable: str, namespace: str = '',
              params_file: Optional[str] = None, parameters: Optional[dict] = None):
        """Start ``executable`` as process ``name``; ``parameters`` are ``-p`` overrides."""
        command = [self.executable(executable), '--ros-args']
        if namespace:
            command += ['-r', f'__ns:={namespace}']
        if params_file:
            command += ['--params-file', params_file]
        for key, value in (parameters or {}).items():
            command += ['-p', f'{key}:={_ros_arg(value)}']
        output = subprocess.DEVNULL
        if self.log_dir:
            output = self._logs[name] = open(self.log_path(name), 'wb')
        self.processes[name] = subprocess.Popen(
            command, env=self.env, stdout=output, stderr=subprocess.STDOUT)
        return self.processes[name]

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

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _ros_arg(value) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (list, tuple)):
        return '[' + ','.join(_ros_arg(v) for v in value) + ']'
    if isinstance(value, str):
        return f"'{value}'" if value == '' else value
    return repr(value)
