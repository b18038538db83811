"""Small helpers for graph tests: wait for a service answer, collect messages from a topic."""

import time

from masl_ros.harness.graph import (GraphTimeout, Inbox, wait_for_subscriber,  # noqa: F401
                                    wait_until)

RESEND_AFTER_S = 10.0   # a request unanswered this long is sent again, until the timeout


def call(client, request, timeout_s: float = 60.0):
    """
    Call a service through a spinning graph and return the response.

    A request sent just after the service was discovered can be lost (its answer finds no
    matched reader; nodes/model_client.py does the same): unanswered after
    ``RESEND_AFTER_S`` it is sent again, until ``timeout_s``.
    """
    assert client.wait_for_service(timeout_sec=timeout_s), f'{client.srv_name} never appeared'
    deadline = time.monotonic() + timeout_s
    sends = 0
    while time.monotonic() < deadline:
        future = client.call_async(request)
        sends += 1
        try:
            wait_until(future.done, min(RESEND_AFTER_S, deadline - time.monotonic()),
                       f'an answer from {client.srv_name}')
            return future.result()
        except GraphTimeout:
            client.remove_pending_request(future)
    raise GraphTimeout(f'no answer from {client.srv_name} in {timeout_s:g} s ({sends} sends)')
