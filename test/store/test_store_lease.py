"""Run leases in the store: one live driver per run, a stale or dead holder taken over."""

import subprocess
import sys

import pytest

from masl_ros.store import LeaseHeld, TrialStore
from masl_ros.store.lease import Holder, this_process


@pytest.fixture
def store(tmp_path):
    with TrialStore(tmp_path / 'trials.db') as s:
        yield s


def elsewhere(pid=4242) -> Holder:
    """Return a holder on another machine: its liveness cannot be checked from here."""
    return Holder(host='cell-pc-2', pid=pid, pid_start='', started_at=1_000.0)


def dead_here() -> Holder:
    """Return a holder on this machine whose process has ended."""
    child = subprocess.run([sys.executable, '-c', 'import os; print(os.getpid())'],
                           capture_output=True, text=True, check=True)
    return Holder(host=this_process().host, pid=int(child.stdout), pid_start='1',
                  started_at=1_000.0)


def test_a_free_run_is_leased_and_its_holder_recorded(store):
    me = this_process()
    assert store.acquire_lease('run', me, stale_after_s=30.0, now=100.0) is None
    holder, beat_at = store.lease('run')
    assert holder == me and beat_at == 100.0
    assert me.host in me.describe() and f'pid {me.pid}' in me.describe()


def test_a_live_holder_is_refused_naming_it(store):
    store.acquire_lease('run', elsewhere(), stale_after_s=30.0, now=100.0)
    with pytest.raises(LeaseHeld) as error:
        store.acquire_lease('run', this_process(), stale_after_s=30.0, now=120.0)
    assert 'cell-pc-2/pid 4242' in str(error.value) and '20 s ago' in str(error.value)
    assert store.lease('run')[0] == elsewhere()


def test_a_holder_whose_beat_is_older_than_the_timeout_is_taken_over(store):
    store.acquire_lease('run', elsewhere(), stale_after_s=30.0, now=100.0)
    store.beat('run', elsewhere(), now=110.0)
    previous = store.acquire_lease('run', this_process(), stale_after_s=30.0, now=140.5)
    assert previous == elsewhere()
    assert store.lease('run') == (this_process(), 140.5)
    assert not store.beat('run', elsewhere(), now=141.0)   # the old holder has lost it
    assert store.beat('run', this_process(), now=141.0)


def test_a_dead_process_on_this_machine_is_taken_over_at_once(store):
    dead = dead_here()
    store.acquire_lease('run', dead, stale_after_s=30.0, now=100.0)
    assert store.acquire_lease('run', this_process(), stale_after_s=30.0, now=100.1) == dead


def test_the_holder_itself_renews_and_a_released_lease_is_free(store):
    me = this_process()
    store.acquire_lease('run', me, stale_after_s=30.0, now=100.0)
    assert store.acquire_lease('run', me, stale_after_s=30.0, now=101.0) is None
    store.release_lease('run', elsewhere())   # not its holder: nothing happens
    assert store.lease('run')[0] == me
    store.release_lease('run', me)
    assert store.lease('run') is None
    assert store.acquire_lease('run', elsewhere(), stale_after_s=30.0, now=102.0) is None


def test_leases_are_per_run(store):
    store.acquire_lease('a', elsewhere(), stale_after_s=30.0, now=100.0)
    assert store.acquire_lease('b', this_process(), stale_after_s=30.0, now=100.0) is None


def test_of_two_processes_taking_a_free_lease_together_exactly_one_gets_it(tmp_path):
    path = tmp_path / 'trials.db'
    TrialStore(path).close()
    script = (
        'import sys, time\n'
        'from masl_ros.store.lease import this_process\n'
        'from masl_ros.store import LeaseHeld, TrialStore\n'
        'with TrialStore(sys.argv[1]) as store:\n'
        '    time.sleep(max(0.0, float(sys.argv[2]) - time.time()))\n'
        '    try:\n'
        '        store.acquire_lease("run", this_process(), stale_after_s=30.0)\n'
        '        print("got it")\n'
        '    except LeaseHeld:\n'
        '        print("refused")\n'
        '    time.sleep(1.0)\n')
    start_at = f'{__import__("time").time() + 2.0}'
    racers = [subprocess.Popen([sys.executable, '-c', script, str(path), start_at],
                               stdout=subprocess.PIPE, text=True) for _ in range(4)]
    answers = sorted(racer.communicate(timeout=60)[0].strip() for racer in racers)
    assert answers == ['got it', 'refused', 'refused', 'refused']
