"""Small helpers for graph tests: wait for a service answer, collect messages from a topic."""

import threading

from masl_ros.nodes.graph import wait_until


def call(client, request, timeout_s: float = 60.0):
    """Call a service through a spinning graph and return the response."""
    assert client.wait_for_service(timeout_sec=timeout_s), f'{client.srv_name} never appeared'
    future = client.call_async(request)
    wait_until(future.done, timeout_s, f'an answer from {client.srv_name}')
    return future.result()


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
