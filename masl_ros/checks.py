"""Argument checks shared by the core's constructors, with messages that name what is allowed."""

import numbers


def count_problem(name: str, value, minimum: int) -> str:
    """Return why ``value`` is not an integer >= ``minimum`` (a bool is not one), or ''."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
        return f'{name} must be an integer >= {minimum}, got {value!r}'
    return ''


def check_count(name: str, value, minimum: int, why: str = '') -> None:
    """Raise ValueError unless ``value`` is an integer >= ``minimum``; ``why`` explains it."""
    problem = count_problem(name, value, minimum)
    if problem:
        raise ValueError(problem.replace(', got', f' ({why}), got') if why else problem)
