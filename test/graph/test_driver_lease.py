"""Run leases over real processes: a second driver refused, a frozen or killed one replaced."""

import signal
import time

import pytest

from masl_ros.harness.graph import wait_until
from masl_ros.store import lease_pid

pytestmark = [pytest.mark.graph]


def log_of(processes, name: str) -> str:
    with open(processes.log_path(name)) as stream:
        return stream.read()


def test_a_second_driver_is_refused_and_a_frozen_or_killed_holder_is_taken_over(
        processes, tmp_path):
    store_path = str(tmp_path / 'trials.db')
    parameters = {'run_id': 'leased', 'store_path': store_path, 'cells': ['nobody'],
                  'lease_timeout_s': 2.0, 'verify_repeats': 0}
    first = processes.start('first', 'ga_driver', parameters=parameters)
    wait_until(lambda: lease_pid(store_path, 'leased') == first.pid, 60.0, 'the first lease')

    second = processes.start('second', 'ga_driver', parameters=parameters)
    assert second.wait(timeout=60.0) == 2, log_of(processes, 'second')
    refusal = log_of(processes, 'second')
    assert f'pid {first.pid}' in refusal and 'lease_timeout_s' in refusal, refusal
    assert lease_pid(store_path, 'leased') == first.pid

    first.send_signal(signal.SIGSTOP)   # alive, but no longer beating
    time.sleep(3.0)
    third = processes.start('third', 'ga_driver', parameters=parameters)
    wait_until(lambda: lease_pid(store_path, 'leased') == third.pid, 60.0, 'the take-over')
    first.send_signal(signal.SIGCONT)
    assert first.wait(timeout=30.0) == 2, log_of(processes, 'first')
    assert 'lost its lease' in log_of(processes, 'first')
    assert "took over the lease of run 'leased' from " in log_of(processes, 'third')
    assert third.poll() is None

    processes.stop('third', signal.SIGKILL)   # dead on this machine: taken over at once
    fourth = processes.start('fourth', 'ga_driver', parameters=parameters)
    wait_until(lambda: lease_pid(store_path, 'leased') == fourth.pid, 30.0,
               'the take-over from a killed holder')
    wait_until(lambda: 'lease held by' in log_of(processes, 'fourth'), 60.0,
               'the fourth driver started')
    assert processes.stop('fourth') == 0
    assert lease_pid(store_path, 'leased') is None   # released on a clean stop
