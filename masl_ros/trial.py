"""The vocabulary of the cell, the search and the model: attempts, their keys and outcomes."""

from dataclasses import dataclass
import enum
import re
from typing import NamedTuple

import numpy as np

from masl_ros import seeds


class Outcome(enum.IntEnum):
    """How an attempt ended; values match ``masl_interfaces/msg/TrialResult``."""

    SUCCESS = 0
    TIMEOUT = 1
    FORCE_LIMIT = 2
    SEARCH_EXHAUSTED = 3
    INVALID_PARAMETERS = 4
    ERROR = 5
    BUSY = 6   # not run: the cell's queue was full; the attempt is to be sent again


@dataclass(frozen=True)
class AttemptResult:
    """
    What a cell reports back for one attempt (one gene sequence, one repeat).

    ``time_s`` is simulated seconds from the start of the first stage to the
    end of the attempt; forces are contact forces along the tool axis in N.
    """

    outcome: Outcome
    time_s: float = 0.0
    mean_force_n: float = 0.0
    peak_force_n: float = 0.0
    stages_completed: int = 0
    detail: str = ''

    @property
    def succeeded(self) -> bool:
        """Whether the part reached its insertion depth."""
        return self.outcome is Outcome.SUCCESS


PARENT = 'parent'
CHILD = 'child'
_TRIAL_ID = re.compile(r'^g(\d+)-c(\d+)-m(\d+)$')


class AttemptKey(NamedTuple):
    """The stable identity of one attempt."""

    run_id: str
    trial_id: str
    repeat: int


def trial_id_of(generation: int, clan: int, member: int) -> str:
    """Return the trial id of a gene sequence; member 0 is the clan's parent."""
    return f'g{generation}-c{clan}-m{member}'


def parse_trial_id(trial_id: str) -> tuple:
    """Return ``(generation, clan, member)`` of a trial id, or raise ValueError."""
    match = _TRIAL_ID.match(trial_id)
    if match is None:
        raise ValueError(f"trial id {trial_id!r} is not of the form 'g<gen>-c<clan>-m<member>'")
    return tuple(int(x) for x in match.groups())


def attempt_seed(run_seed: int, generation: int, clan: int, member: int, repeat: int) -> int:
    """
    Return the start-uncertainty seed (uint32) of one attempt, fixed by its identity.

    With common start offsets the GA passes member 0 for every member of the clan.
    """
    return seeds.seed32(run_seed, seeds.ATTEMPT, generation, clan, member, repeat)


@dataclass(frozen=True, eq=False)
class Trial:
    """One gene sequence of a generation: the clan's parent (member 0), a child, or verified."""

    trial_id: str
    generation: int
    clan: int
    member: int
    genes: np.ndarray
    origin: str = PARENT
    note: str = ''
    role: str = ''   # 'parent' (member 0) or 'child' when left empty; 'verify' for verification

    def __post_init__(self):
        genes = np.array(self.genes, dtype=float)
        genes.setflags(write=False)
        object.__setattr__(self, 'genes', genes)
        if not self.role:
            object.__setattr__(self, 'role', PARENT if self.member == 0 else CHILD)


@dataclass(frozen=True, eq=False)
class Attempt:
    """One evaluation (repeat) of a trial, as dispatched to a cell."""

    run_id: str
    trial: Trial
    repeat: int
    seed: int

    @property
    def key(self) -> AttemptKey:
        """Return ``(run_id, trial_id, repeat)``."""
        return AttemptKey(self.run_id, self.trial.trial_id, self.repeat)

    @property
    def trial_id(self) -> str:
        """Return the trial id."""
        return self.trial.trial_id

    @property
    def genes(self) -> np.ndarray:
        """Return the gene vector to evaluate."""
        return self.trial.genes
