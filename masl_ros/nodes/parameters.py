"""Declare a node's parameters once, with descriptors and ranges; read them into a snapshot."""

from dataclasses import dataclass
import math
from types import MappingProxyType
from typing import Any, Optional, Sequence

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import (InvalidParameterTypeException, InvalidParameterValueException,
                              ParameterException)
from rclpy.node import Node
from rclpy.parameter import Parameter

# Parameters rclpy itself may receive for any node.
_BUILT_IN = frozenset({'use_sim_time', 'start_type_description_service'})


class ParameterError(ValueError):
    """A node's parameters are unusable: unknown keys, wrong types or values out of range."""


@dataclass(frozen=True)
class ParamSpec:
    """One ROS parameter: its default (which fixes its type), meaning and allowed range."""

    name: str
    default: Any
    description: str
    minimum: Optional[float] = None
    maximum: Optional[float] = None
    choices: Sequence[str] = ()

    def descriptor(self) -> ParameterDescriptor:
        """Build the ROS descriptor, with a range where one applies."""
        text = self.description
        if self.choices:
            text += ' One of: ' + ', '.join(self.choices) + '.'
        descriptor = ParameterDescriptor(name=self.name, description=text)
        if self.minimum is None and self.maximum is None:
            return descriptor
        if isinstance(self.default, bool) or not isinstance(self.default, (int, float)):
            return descriptor
        if isinstance(self.default, int):
            descriptor.integer_range = [IntegerRange(
                from_value=int(self.minimum), to_value=int(self.maximum), step=0)]
        else:
            descriptor.floating_point_range = [FloatingPointRange(
                from_value=float(self.minimum), to_value=float(self.maximum), step=0.0)]
        return descriptor

    def check(self, value: Any) -> Optional[str]:
        """Say what is wrong with ``value`` beyond its type and scalar range, or None."""
        if self.choices and value not in self.choices:
            return f'{value!r} is not one of {", ".join(self.choices)}'
        if isinstance(value, float) and not math.isfinite(value):
            return f'{value!r} is not a finite number'
        if isinstance(value, (list, tuple)):
            for item in value:
                if isinstance(item, float) and not math.isfinite(item):
                    return f'{list(value)!r} holds a non-finite number'
                if self.minimum is not None and item < self.minimum or (
                        self.maximum is not None and item > self.maximum):
                    return f'element {item!r} is outside [{self.minimum}, {self.maximum}]'
        return None


def declare_parameters(node: Node, specs: Sequence[ParamSpec]) -> MappingProxyType:
    """
    Declare every spec on ``node`` and return the values read, frozen.

    Raises ParameterError naming every unknown key, wrong type and out-of-range
    value found in the node's overrides (parameter files and command line).
    """
    problems = []
    values = {}
    known = {spec.name for spec in specs}
    for spec in specs:
        try:
            value = node.declare_parameter(spec.name, spec.default, spec.descriptor()).value
        except InvalidParameterTypeException as error:
            problems.append(f'{spec.name}: wrong type ({error}); expected '
                            f'{type(spec.default).__name__}, e.g. {spec.default!r}')
            continue
        except (InvalidParameterValueException, ParameterException) as error:
            problems.append(f'{spec.name}: {error}; allowed: [{spec.minimum}, {spec.maximum}]')
            continue
        reason = spec.check(value)
        if reason:
            problems.append(f'{spec.name}: {reason}')
        values[spec.name] = value
    # rclpy keeps undeclared overrides without a word; a typo in a parameter
    # file would silently fall back to a default, so name them instead.
    unknown = sorted(set(node._parameter_overrides) - known - _BUILT_IN)
    for name in unknown:
        problems.append(f'{name}: unknown parameter for {node.get_name()}; '
                        f'known: {", ".join(sorted(known))}')
    if problems:
        raise ParameterError('invalid parameters for node {}:\n  {}'.format(
            node.get_fully_qualified_name(), '\n  '.join(problems)))
    return MappingProxyType(values)


def store_path_error(error: Exception) -> ParameterError:
    """Turn a trial store refused at start (``store.StoreError``) into a parameter error."""
    return ParameterError(f'store_path: {error}; allowed: a path to a masl trial store file '
                          f'(created if missing) in an existing, writable folder')


def as_parameters(overrides: dict) -> list:
    """Turn a plain ``{name: value}`` dict into rclpy ``Parameter`` overrides."""
    return [Parameter(name, value=value) for name, value in overrides.items()]
