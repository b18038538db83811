"""Argument checks shared by the core's constructors, with messages that name what is allowed."""

import numbers


def count_problem(name: str, value, minimum: int, why: str = '') -> str:
    """Return why ``value`` is not an integer >= ``minimum`` (a bool is not one), or ''."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
        reason = f' ({why})' if why else ''
        return f'{name} must be an integer >= {minimum}{reason}, got {value!r}'
    return ''


def check_count(name: str, value, minimum: int, why: str = '') -> None:
    """Raise ValueError unless ``value`` is an integer >= ``minimum``; ``why`` explains it."""
    problem = count_problem(name, value, minimum, why)
    if problem:
        raise ValueError(problem)
