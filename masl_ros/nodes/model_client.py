"""The GA driver's side of the model node: its predict and quality services as plain calls."""

import time
from typing import Callable

import numpy as np
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from masl_interfaces.srv import GetQuality, Predict
from masl_ros.nodes.spinning import hidden_node
from masl_ros.nodes.topics import GET_QUALITY, in_namespace, PREDICT

RESEND_PERIOD_S = 1.0   # a request unanswered this long is sent again (until the timeout)


class ModelClient:
    """
    Call the model node from inside a GA callback and wait for the answer.

    Its clients live on a hidden node of their own, spun by an executor of its own in the
    calling thread until the answer is in, so the caller's node needs only the single
    thread its executor has (nodes/spinning.py), and a call made before the caller's node
    spins (a run resumed at a generation boundary plans in its constructor) is answered
    alike. Every
    request names the run and the attempts committed so far: the model answers from a
    fit on exactly those, which makes assisted runs reproducible. Failures raise; the
    child-selection strategies then fall back to unassisted children and say why.
    """

    def __init__(self, node: Node, model_node: str, timeout_s: float, run_id: str,
                 committed: Callable[[], int], wait_for_model: bool = True):
        self.node = hidden_node(node, 'model_client')
        self._executor = SingleThreadedExecutor(context=node.context)
        self._executor.add_node(self.node)
        self._predict = self.node.create_client(Predict, in_namespace(model_node, PREDICT))
        self._quality = self.node.create_client(GetQuality, in_namespace(model_node, GET_QUALITY))
        self.timeout_s = timeout_s
        self.service_wait_s = timeout_s if wait_for_model else 0.0
        self.run_id = run_id
        self.committed = committed

    def wait_for_services(self, timeout_s: float) -> bool:
        """Wait until the model's services are on the graph; False after ``timeout_s``."""
        deadline = time.monotonic() + timeout_s
        for client in (self._predict, self._quality):
            if not client.wait_for_service(max(deadline - time.monotonic(), 0.0)):
                return False
        return True

    def predict_scores(self, candidates: np.ndarray) -> np.ndarray:
        """Return the model's predicted Eq. (3) score of each candidate (rows)."""
        response = self._call(self._predict, Predict.Request(
            gene_length=candidates.shape[1], genes=candidates.ravel().tolist(),
            run_id=self.run_id, min_attempts=self.committed()))
        return np.asarray(response.scores)

    def quality(self, reference: np.ndarray) -> float:
        """Return the model's Q (Eq. 11) on the surface through ``reference``."""
        return self._call(self._quality, GetQuality.Request(
            reference_genes=reference.tolist(), run_id=self.run_id,
            min_attempts=self.committed())).quality

    def _call(self, client, request):
        """
        Send ``request`` and return the answer, sending again every ``RESEND_PERIOD_S``.

        With ``wait_for_model`` (a driver configured with a model) it waits up to the
        timeout for the service (a model restarting after a crash); else a missing model
        is an error at once (the verification's optional model candidate).

        A request sent just after the service was discovered can be lost while the model
        has not yet discovered this client (a driver resumed at a generation boundary
        asks at once); the model's answers are pure, so a repeat is harmless.
        """
        deadline = time.monotonic() + self.timeout_s
        if not client.wait_for_service(timeout_sec=self.service_wait_s):   # e.g. restarting
            raise RuntimeError(f'{client.srv_name} is not on the graph after '
                               f'{self.service_wait_s} s')
        while True:
            future = client.call_async(request)
            self._executor.spin_until_future_complete(
                future, timeout_sec=min(RESEND_PERIOD_S, deadline - time.monotonic()))
            if future.done():
                break
            client.remove_pending_request(future)
            if time.monotonic() >= deadline:
                raise TimeoutError(f'{client.srv_name} did not answer within '
                                   f'{self.timeout_s} s')
        response = future.result()
        if not response.success:
            raise RuntimeError(response.message)
        return response

    def close(self) -> None:
        """Leave the graph: stop the client executor and destroy the client node."""
        self._executor.shutdown()
        self.node.destroy_node()
