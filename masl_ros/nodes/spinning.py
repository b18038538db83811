"""
Single-threaded executors, one per node, each on a thread of its own.

rclpy's MultiThreadedExecutor delays topic delivery by tens to hundreds of ms on an idle
2-core machine (benchmarks/README.md, "ROS latency"); a SingleThreadedExecutor delivers in
about 1 ms. So every node of the project spins in a SingleThreadedExecutor, and a
callback that must wait for work done elsewhere (the controller's RunAttempt waits for the
robot thread, the model's services may wait for results still on the topic) lives on a
hidden node beside it, spun on a thread of its own (SideNode).
"""

import contextlib
import threading

from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node


def spin_until_shutdown(executor: Executor) -> None:
    """Spin ``executor`` until its context is shut down (Ctrl-C included) or it is shut down."""
    try:
        with contextlib.suppress(ExternalShutdownException):
            executor.spin()
    except _rclpy.RCLError:
        # A SIGINT's shutdown can land between the executor's check of its context and
        # its next wait set ("the given context is not valid"): that is a shutdown too.
        if executor.context.ok():
            raise


class SpinThread:
    """Spin ``executor`` on a daemon thread until closed."""

    def __init__(self, executor: Executor, name: str):
        self.executor = executor
        self._thread = threading.Thread(target=self._spin, name=f'spin {name}', daemon=True)
        self._thread.start()

    @classmethod
    def of(cls, node: Node) -> 'SpinThread':
        """Spin ``node`` alone in a SingleThreadedExecutor of its own."""
        executor = SingleThreadedExecutor(context=node.context)
        executor.add_node(node)
        return cls(executor, node.get_name())

    def _spin(self) -> None:
        spin_until_shutdown(self.executor)

    def close(self, timeout_s: float = 5.0) -> None:
        """Stop spinning once the callback under way has returned; the nodes stay their owners'."""
        self.executor.shutdown(timeout_sec=timeout_s)
        self._thread.join(timeout=timeout_s)


def hidden_node(owner: Node, purpose: str) -> Node:
    """Return a node beside ``owner`` (its namespace, context), hidden: its name starts '_'."""
    return Node(f'_{owner.get_name()}_{purpose}', namespace=owner.get_namespace(),
                context=owner.context, start_parameter_services=False)


class SideNode:
    """A hidden node beside ``owner`` spun on a thread of its own: for callbacks that wait."""

    def __init__(self, owner: Node, purpose: str):
        self.node = hidden_node(owner, purpose)
        self._spin = SpinThread.of(self.node)

    def close(self) -> None:
        """Stop spinning and destroy the node."""
        self._spin.close()
        self.node.destroy_node()
