"""
The registry of tasks by name, and the check of a task's options against their kinds.

The project's tasks are imported when first asked for (``TASK_MODULES``), so a process that
only needs the names (the PC side: driver and model) never loads the physics engine.
"""

import dataclasses
import importlib
import math
import numbers

TASK_MODULES = {
    'valve_body': 'masl_ros.tasks.valve_body',
    'pentagon_puzzle': 'masl_ros.tasks.pentagon_puzzle',
    'sun_gear': 'masl_ros.tasks.sun_gear',
}
_REGISTRY = {}


def register_task(cls):
    """
    Class decorator: make ``cls`` available to :func:`get_task` under ``cls.name``.

    Refused (TypeError): a task without a frozen options dataclass (``options_type``), or a
    name another task already has.
    """
    options = getattr(cls, 'options_type', None)
    if not (dataclasses.is_dataclass(options) and options.__dataclass_params__.frozen):
        raise TypeError(f'task {cls.__name__}: options_type must be a frozen dataclass of its '
                        f'options, got {options!r}')
    if _REGISTRY.get(cls.name, cls) is not cls:
        raise TypeError(f'a task named {cls.name!r} is registered already '
                        f'({_REGISTRY[cls.name].__name__})')
    _REGISTRY[cls.name] = cls
    return cls


def task_names():
    """Return the names of the tasks: the project's and any registered, sorted."""
    return sorted(set(TASK_MODULES) | set(_REGISTRY))


def task_class(name):
    """Return the class of task ``name``, importing its module first; unknown -> ValueError."""
    if name not in _REGISTRY and name in TASK_MODULES:
        importlib.import_module(TASK_MODULES[name])
    if name not in _REGISTRY:
        raise ValueError(f'unknown task {name!r}; known tasks: {", ".join(task_names())}')
    return _REGISTRY[name]


def get_task(name, **options):
    """
    Return a new task ``name`` built with ``options``; a bad name or option -> ValueError.

    Each option must be of its default's kind: a finite number for a float, an integer for
    an integer, a list of as many finite numbers for a tuple; the message names the option,
    the value and what is allowed. The task checks ranges and consistency itself.
    """
    task = task_class(name)
    defaults = {f.name: f.default for f in dataclasses.fields(task.options_type)}
    unknown = sorted(set(options) - set(defaults))
    if unknown:
        raise ValueError(f'task {name!r} has no option(s) {", ".join(unknown)}; '
                         f'its options: {", ".join(defaults)}')
    for option, value in options.items():
        problem = _kind_problem(value, defaults[option])
        if problem:
            raise ValueError(f'{option} = {value!r} is not allowed: {problem}')
    return task(task.options_type(**options))


def _is_number(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(
        value)


def _kind_problem(value, default) -> str:
    """Say what ``value`` must be to stand in for ``default``, or '' when it is of its kind."""
    if isinstance(default, bool):
        return '' if isinstance(value, bool) else f'true or false (default {default})'
    if isinstance(default, int):
        ok = isinstance(value, numbers.Integral) and not isinstance(value, bool)
        return '' if ok else f'an integer (default {default})'
    if isinstance(default, float):
        return '' if _is_number(value) else f'a finite number (default {default:g})'
    if isinstance(default, tuple):
        ok = (isinstance(value, (list, tuple)) and len(value) == len(default)
              and all(_is_number(v) for v in value))
        return '' if ok else (f'a list of {len(default)} finite numbers (default '
                              f'{list(default)})')
    return ''
