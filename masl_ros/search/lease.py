"""
Who holds a run: the identity of a driver process and whether it is still alive.

A run lease (``TrialStore.acquire_lease``) names its holder by host, pid and the
process's start; a holder on this machine whose process is gone is dead at once, one on
another machine only once its heartbeat is older than the lease timeout. No SQL here.
"""

from dataclasses import dataclass
import functools
import os
import socket
import time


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
