"""The outcome of one attempt: the contract between the cell, the GA and the model."""

from dataclasses import dataclass
import enum


class Outcome(enum.IntEnum):
    """How an attempt ended; values match ``masl_interfaces/msg/TrialResult``."""

    SUCCESS = 0
    TIMEOUT = 1
    FORCE_LIMIT = 2
    SEARCH_EXHAUSTED = 3
    INVALID_PARAMETERS = 4
    ERROR = 5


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
