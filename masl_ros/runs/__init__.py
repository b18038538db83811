"""
The run machinery: an optimizer, the trial store and the cells brought together.

``runner`` holds the run loop (``Driver``, event-driven for a node; ``run``, synchronous
with one evaluate callable) and resume; ``dispatch`` sends attempts to free cells and
tells a counted result from a late, duplicate or refused one.
"""

from masl_ros._exports import lazy_exports

__all__, __getattr__ = lazy_exports(__name__, {
    'masl_ros.runs.dispatch': ('Dispatcher', 'ResultStatus'),
    'masl_ros.runs.runner': ('Driver', 'resume_ga', 'run', 'RunOutcome'),
})
