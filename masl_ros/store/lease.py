"""
Who holds a run: the identity of a driver process, whether it is alive, and its heartbeat.

A run lease (``TrialStore.acquire_lease``) names its holder by host, pid and the
process's start; a holder on this machine whose process is gone is dead at once, one on
another machine only once its heartbeat is older than the lease timeout. ``LeaseKeeper``
keeps a driver's lease beating. No SQL here.
"""

from dataclasses import dataclass
import functools
import os
import socket
import threading
import time

from masl_ros.store.schema import StoreError


@dataclass(frozen=True)
class Holder:
    """
    A process that may hold a run lease.

    ``pid_start`` is the process's start in clock ticks since boot (``/proc/<pid>/stat``),
    which tells a live holder from a later process that got the same pid; ``''`` where it
    cannot be read. ``started_at`` is the Unix time the process identified itself.
    """

    host: str
    pid: int
    pid_start: str
    started_at: float

    def describe(self) -> str:
        """Say who this is: ``host/pid N/started <UTC time>``."""
        started = time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime(self.started_at))
        return f'{self.host}/pid {self.pid}/started {started}'


def _pid_start(pid: int) -> str:
    """Return the start of process ``pid`` in clock ticks since boot, or '' if unknown."""
    try:
        with open(f'/proc/{pid}/stat') as stream:
            stat = stream.read()
    except OSError:
        return ''
    # Field 22; the command name (field 2) is in parentheses and may hold spaces.
    return stat.rsplit(')', 1)[1].split()[19]


@functools.lru_cache(maxsize=None)
def _this_process(pid: int) -> Holder:
    return Holder(socket.gethostname(), pid, _pid_start(pid), time.time())


def this_process() -> Holder:
    """Return this process as a lease holder (the same value for its whole life)."""
    return _this_process(os.getpid())


def is_dead(holder: Holder) -> bool:
    """
    Tell whether ``holder`` surely no longer runs: a process of this machine that is gone.

    A holder on another host is never known dead here (its heartbeat decides).
    """
    if holder.host != socket.gethostname():
        return False
    if holder.pid == os.getpid():
        return holder != this_process()
    try:
        os.kill(holder.pid, 0)
    except ProcessLookupError:
        return True
    except PermissionError:   # alive, another user's
        pass
    start = _pid_start(holder.pid)
    return bool(start and holder.pid_start and start != holder.pid_start)


class LeaseKeeper:
    """
    Hold the lease of one run in a trial store: take it, beat it from a thread, give it up.

    ``start`` beats every third of ``timeout_s`` from a thread of its own (a beat must not
    wait behind whatever the caller's thread waits on). A beat the store cannot write is
    reported through ``on_error(message)`` and tried again at the next period; a beat that
    finds the lease taken over sets ``lost`` and calls ``on_lost(message)`` once, and no
    write follows.
    """

    def __init__(self, store, run_id: str, timeout_s: float, on_lost, on_error,
                 holder: Holder = None):
        self.store = store
        self.run_id = run_id
        self.timeout_s = timeout_s
        self.holder = holder if holder is not None else this_process()
        self.lost = False
        self._on_lost = on_lost
        self._on_error = on_error
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._beat_loop, name='lease heartbeat',
                                        daemon=True)

    def acquire(self):
        """Take the lease; return the holder it was taken over from, or None (``LeaseHeld``)."""
        return self.store.acquire_lease(self.run_id, self.holder, self.timeout_s)

    def start(self) -> None:
        """Start beating."""
        self._thread.start()

    def beat(self) -> bool:
        """Renew the lease once; False once it is lost."""
        if self.lost:
            return False
        try:
            held = self.store.beat(self.run_id, self.holder)
        except StoreError as error:
            self._on_error(f'lease heartbeat not written: {error}')
            return True
        if not held:
            self.lost = True
            self._on_lost(f'{self.holder.describe()} lost its lease of run {self.run_id!r}: '
                          f'another driver took it over (no heartbeat here for '
                          f'lease_timeout_s {self.timeout_s:g} s); stopping without another '
                          f'write')
        return held

    def _beat_loop(self) -> None:
        while not self._stop.wait(self.timeout_s / 3.0):
            self.beat()

    def close(self) -> None:
        """Stop beating and give the lease up (unless lost); a failed release goes stale."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join()
        if self.lost:
            return
        try:
            self.store.release_lease(self.run_id, self.holder)
        except StoreError as error:
            self._on_error(f'lease not released: {error}')
