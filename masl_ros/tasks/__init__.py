"""Assembly tasks as plug-ins of the simulated cell, with their fixtures and reference genes."""

from masl_ros.tasks import pentagon_puzzle  # noqa: F401  (registers the task)
from masl_ros.tasks import sun_gear  # noqa: F401  (registers the task)
from masl_ros.tasks import valve_body  # noqa: F401  (registers the task)
from masl_ros.tasks.base import get_task, register_task, Task, task_names

__all__ = ['get_task', 'register_task', 'Task', 'task_names']
