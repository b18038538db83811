"""Small helpers for graph tests: wait for a service answer, collect messages from a topic."""

from masl_ros.nodes.graph import Inbox, wait_for_subscriber, wait_until  # noqa: F401


def call(client, request, timeout_s: float = 60.0):
    """Call a service through a spinning graph and return the response."""
    assert client.wait_for_service(timeout_sec=timeout_s), f'{client.srv_name} never appeared'
    future = client.call_async(request)
    wait_until(future.done, timeout_s, f'an answer from {client.srv_name}')
    return future.result()
