"""Assembly tasks as plug-ins of the simulated cell, with their fixtures and reference genes."""

from masl_ros.tasks.registry import get_task, register_task, task_class, task_names

__all__ = ['get_task', 'register_task', 'task_class', 'task_names']
