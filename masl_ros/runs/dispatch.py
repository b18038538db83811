"""
Attempt bookkeeping for a driver: free/busy cells, sends, time-outs and result matching.

No ROS and no clock of its own: the caller passes monotonic seconds, so behaviour is
deterministic. A cell holds up to ``depth`` attempts: the one it runs and the ones waiting
behind it, so it starts the next without waiting for a round trip to the driver.
"""

from collections import deque
from dataclasses import dataclass
import enum

from masl_ros.checks import check_count

# A cell that hands an attempt back with nothing else of ours to run gets no new one for this
# long, unless it reports a result first (its queue is full of other callers' attempts).
BUSY_RETRY_S = 0.5
# A cell that hands one back while it holds others is sent no more than those for this long;
# then it is sent up to the full depth again (one more hand-back if it still has no room).
ROOM_RETRY_S = 10.0


class ResultStatus(enum.Enum):
    """What a received result turned out to be."""

    NEW = 'new'               # first result, from the cell currently assigned
    LATE = 'late'             # first result, from a cell whose assignment had timed out
    DUPLICATE = 'duplicate'   # the attempt already has a result: drop
    UNKNOWN = 'unknown'       # never submitted here: drop
    REFUSED = 'refused'       # open, but not from a cell it was sent to or not what was sent
    BUSY = 'busy'             # handed back unrun (the cell's queue was full): sent again

    @property
    def counts(self) -> bool:
        """Whether the result is the attempt's first and must be stored and told."""
        return self in (ResultStatus.NEW, ResultStatus.LATE)


@dataclass(frozen=True)
class Send:
    """
    An instruction to send ``attempt`` to ``cell_id`` now; ``n_sends`` counts this one.

    ``reason`` says why an attempt is sent again ('' for its first send).
    """

    cell_id: str
    attempt: object
    sent_at_s: float
    n_sends: int
    reason: str = ''


@dataclass(frozen=True)
class Receipt:
    """How a result was matched; ``attempt`` is None unless it counts, ``reason`` why refused."""

    status: ResultStatus
    attempt: object
    reason: str = ''


class Dispatcher:
    """
    Assigns submitted attempts (anything with a ``.key``) to free cells and matches results.

    A cell is free while it holds fewer than ``depth`` attempts; the least loaded free cell
    is served first, and a busy cell is sent one more only while the queue has at least
    one attempt per cell (so the last attempts of a batch wait for whichever cell frees
    first). An attempt is given ``timeout_s`` for each attempt its cell held at its send,
    itself included (it waits behind those). One not answered by then is sent again, to
    another free cell if there is one, else to the same, and every attempt its cell holds
    goes with it. The first result of an attempt counts, whichever send it answers; every
    later one is a duplicate. A cell whose send timed out is *silent* (dead, or stuck) and
    gets no new attempt while another cell still answers; any result from it makes it a
    normal cell again.

    Provenance: a result for an open attempt counts only from a cell the attempt was sent
    to (any of its sends) and only if the caller's ``check`` passes; anything else is
    refused (``ResultStatus.REFUSED``) and changes nothing but the counts.

    A cell whose queue is full hands an attempt back unrun (``hand_back``): the attempt is
    queued again first, and the cell is sent no more than it still holds for
    ``ROOM_RETRY_S`` (nothing for ``BUSY_RETRY_S`` if it holds nothing of ours).
    """

    def __init__(self, cell_ids=(), timeout_s: float = 60.0, depth: int = 1):
        if not timeout_s > 0:
            raise ValueError(f'timeout_s must be > 0, got {timeout_s!r}')
        self.timeout_s = timeout_s
        check_count('depth', depth, 1)
        self.depth = depth
        self._cells = {}          # cell id -> [(key, deadline_s)] it holds, oldest first
        self._open = {}           # key -> attempt, submitted and without a result
        self._queue = deque()     # keys to send, re-sends first
        self._avoid = {}          # key -> cell ids that timed out on it
        self._n_sends = {}        # key -> sends so far
        self._current = {}        # key -> cell id of its latest send
        self._sent_to = {}        # key -> every cell id it was sent to
        self._resend_reason = {}  # key -> why it is queued again
        self._done = set()
        self._silent = set()      # cells whose last send timed out and that have not answered
        self._room = {}           # cell id -> (most it holds, until s): it handed one back
        self.counts = dict.fromkeys(ResultStatus, 0)
        for cell_id in cell_ids:
            self.add_cell(cell_id)

    def add_cell(self, cell_id: str) -> None:
        """Make a cell known (free); a known cell is left as it is."""
        self._cells.setdefault(cell_id, [])

    def remove_cell(self, cell_id: str) -> None:
        """Forget a cell; its attempts in flight, if any, are queued to be sent again."""
        self._silent.discard(cell_id)
        self._room.pop(cell_id, None)
        self._queue_held_again(cell_id, self._cells.pop(cell_id, []),
                               f'cell {cell_id} left the graph')

    @property
    def cells(self) -> dict:
        """Map each cell id to whether it is busy."""
        return {cell_id: bool(held) for cell_id, held in self._cells.items()}

    @property
    def n_open(self) -> int:
        """Count submitted attempts still without a result."""
        return len(self._open)

    def submit(self, attempts) -> None:
        """Queue attempts to be sent; ones already submitted here are ignored."""
        for attempt in attempts:
            key = attempt.key
            if key not in self._open and key not in self._done:
                self._open[key] = attempt
                self._n_sends[key] = 0
                self._queue.append(key)

    def assign(self, now_s: float) -> list:
        """
        Pair queued attempts with free cells; return the sends.

        Sends that timed out by ``now_s`` are queued again first.
        """
        self._expire(now_s)
        sends = []
        while self._queue:
            free = self._free_cells(now_s)
            sending_ahead = bool(free) and bool(self._cells[free[0]])   # no cell is idle
            if not free or (sending_ahead and len(self._queue) < len(self._cells)):
                break
            key = self._queue.popleft()
            avoid = self._avoid.get(key, ())
            cell_id = next((c for c in free if c not in avoid), free[0])
            held = self._cells[cell_id]
            held.append((key, now_s + self.timeout_s * (len(held) + 1)))
            self._current[key] = cell_id
            self._sent_to.setdefault(key, set()).add(cell_id)
            self._n_sends[key] += 1
            sends.append(Send(cell_id, self._open[key], now_s, self._n_sends[key],
                              self._resend_reason.pop(key, '')))
        return sends

    def _free_cells(self, now_s) -> list:
        """
        Free cells to send to, least loaded first.

        Silent ones (last send timed out) only if all are silent.
        """
        free = sorted((c for c, held in self._cells.items()
                       if len(held) < self._depth_of(c, now_s)),
                      key=lambda c: len(self._cells[c]))
        answering = [c for c in free if c not in self._silent]
        if answering or len(self._silent & self._cells.keys()) < len(self._cells):
            return answering
        return free

    def _depth_of(self, cell_id, now_s) -> int:
        """Return how many attempts ``cell_id`` may hold now: ``depth``, unless it had no room."""
        # (0 while a cell that held nothing of ours when it handed one back waits BUSY_RETRY_S.)
        room, until_s = self._room.get(cell_id, (self.depth, now_s))
        return room if now_s < until_s else self.depth

    def receive(self, key, cell_id: str, check=None) -> Receipt:
        """
        Match a result by ``(run_id, trial_id, repeat)``.

        A cell that reports the attempt it was sent becomes free. For an open attempt,
        ``check(attempt) -> problem`` (``''`` when the result is what was sent), if given,
        is asked once the cell is known to have been sent it; a problem refuses the result.
        """
        key = tuple(key)
        refusal = self._refusal(key, cell_id, check)
        if refusal:
            return self._receipt(ResultStatus.REFUSED, None, refusal)
        self._silent.discard(cell_id)
        if cell_id in self._room and self._room[cell_id][0] == 0:   # waiting, and has room now
            del self._room[cell_id]
        held = self._cells.get(cell_id, [])
        held[:] = [send for send in held if send[0] != key]
        if key in self._done:
            return self._receipt(ResultStatus.DUPLICATE, None)
        attempt = self._open.pop(key, None)
        if attempt is None:
            return self._receipt(ResultStatus.UNKNOWN, None)
        status = ResultStatus.NEW if self._current.get(key) == cell_id else ResultStatus.LATE
        self._done.add(key)
        if key in self._queue:
            self._queue.remove(key)
        for name in (self._avoid, self._n_sends, self._current, self._sent_to,
                     self._resend_reason):
            name.pop(key, None)
        return self._receipt(status, attempt)

    def hand_back(self, key, cell_id: str, now_s: float, reason: str, check=None) -> Receipt:
        """
        Take back an open attempt ``cell_id`` did not run (its queue was full, ``reason``).

        The attempt is queued again first, with ``reason``; the cell keeps the attempts it
        still holds and is sent no more than those for ``ROOM_RETRY_S``, or nothing for
        ``BUSY_RETRY_S`` if it holds none. Refused as ``receive`` refuses.
        """
        key = tuple(key)
        refusal = self._refusal(key, cell_id, check)
        if refusal:
            return self._receipt(ResultStatus.REFUSED, None, refusal)
        held = self._cells.get(cell_id, [])
        sent = next((send for send in held if send[0] == key), None)
        if sent is not None:   # the cell does not hold what it did not take, whatever became of it
            held.remove(sent)
            self._silent.discard(cell_id)   # it answers
            self._room[cell_id] = (len(held), now_s + (ROOM_RETRY_S if held else BUSY_RETRY_S))
        if key in self._done:
            return self._receipt(ResultStatus.DUPLICATE, None)
        if key not in self._open:
            return self._receipt(ResultStatus.UNKNOWN, None)
        if sent is not None:   # not yet sent again elsewhere: queued again first
            self._queue_held_again(cell_id, [sent], reason)
        return self._receipt(ResultStatus.BUSY, None, reason)

    def _refusal(self, key, cell_id, check) -> str:
        """Say why a result for ``key`` from ``cell_id`` must be refused ('' if not)."""
        if key not in self._open:
            return ''
        sent_to = self._sent_to.get(key, set())
        if cell_id not in sent_to:
            return (f'{key} was never sent to cell {cell_id!r} (sent to: '
                    f'{", ".join(sorted(map(repr, sent_to))) or "no cell yet"})')
        return check(self._open[key]) if check is not None else ''

    def _receipt(self, status, attempt, reason=''):
        self.counts[status] += 1
        return Receipt(status, attempt, reason)

    def _expire(self, now_s):
        for cell_id, held in self._cells.items():
            expired = [key for key, deadline_s in held if now_s >= deadline_s]
            if not expired:
                continue
            self._cells[cell_id] = []
            self._silent.add(cell_id)
            for key in expired:
                self._avoid.setdefault(key, set()).add(cell_id)
            self._queue_held_again(cell_id, held,
                                   f'no result from cell {cell_id} in {self.timeout_s:g} s')

    def _queue_held_again(self, cell_id, held, reason):
        """Queue a cell's attempts in flight to be sent again first, in order, and keep why."""
        for key, _ in reversed(held):
            if key in self._open and self._current.get(key) == cell_id:
                del self._current[key]
                self._resend_reason[key] = reason
                self._queue.appendleft(key)
