"""
Declare a node's parameters once, with descriptors and ranges; read them into a snapshot.

A parameter is read only at start (declared read-only: ``ros2 param set`` is refused)
unless its spec says ``live``: then a set is validated like the start-time check and,
once accepted, shows in the node's snapshot at once.
"""

from dataclasses import dataclass
import math
import os
from types import MappingProxyType
from typing import Any, Optional, Sequence

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.exceptions import (InvalidParameterTypeException, InvalidParameterValueException,
                              ParameterException)
from rclpy.logging import LoggingSeverity
from rclpy.node import Node
from rclpy.parameter import Parameter

# Parameters rclpy itself may receive for any node.
_BUILT_IN = frozenset({'use_sim_time', 'start_type_description_service'})
LOG_LEVELS = ('debug', 'info', 'warn', 'error', 'fatal')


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
    live: bool = False

    def descriptor(self) -> ParameterDescriptor:
        """Build the ROS descriptor, with a range where one applies; read-only unless live."""
        text = self.description
        if self.choices:
            text += f' One of: {_names(self.choices)}.'
        descriptor = ParameterDescriptor(
            name=self.name, description=text, read_only=not self.live,
            additional_constraints='' if self.live else
            'read at start only: give it with -p or a parameter file and restart the node')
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
            return f'{value!r} is not one of {_names(self.choices)}'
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


LOG_LEVEL = ParamSpec('log_level', 'info', "Severity threshold of this node's logger; "
                      'takes effect at once when set.', choices=LOG_LEVELS, live=True)


def declare_parameters(node: Node, specs: Sequence[ParamSpec]) -> MappingProxyType:
    """
    Declare every spec (and ``log_level``) on ``node``; return the values read, frozen.

    Raises ParameterError naming every unknown key, wrong type and out-of-range
    value found in the node's overrides (parameter files and command line). An
    integer is taken for a double parameter (``-p rate:=100``), at start and when set.
    The mapping returned is a read-only view: a live parameter set later shows in it.
    """
    specs = tuple(specs) + (LOG_LEVEL,)
    problems = []
    values = {}
    known = {spec.name for spec in specs}
    for spec in specs:
        override = node._parameter_overrides.get(spec.name)
        if override is not None:
            node._parameter_overrides[spec.name] = _as_declared(override, spec.default)
        try:
            value = node.declare_parameter(spec.name, spec.default, spec.descriptor()).value
        except InvalidParameterTypeException as error:
            problems.append(f'{spec.name}: wrong type ({error}); expected '
                            f'{type(spec.default).__name__}, e.g. {spec.default!r}')
            continue
        except (InvalidParameterValueException, ParameterException) as error:
            problems.append(f'{spec.name}: {error}; allowed: [{spec.minimum}, {spec.maximum}]')
            continue
        reason = _no_value(spec) if value is None else spec.check(value)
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
    by_name = {spec.name: spec for spec in specs}
    node.add_pre_set_parameters_callback(
        lambda parameters: [_as_declared(p, by_name[p.name].default) if p.name in by_name
                            else p for p in parameters])
    node.add_on_set_parameters_callback(lambda parameters: _check_set(by_name, parameters))
    node.add_post_set_parameters_callback(lambda parameters: _apply_set(node, values, parameters))
    if LOG_LEVEL.name in node._parameter_overrides:
        _set_log_level(node, values[LOG_LEVEL.name])
    return MappingProxyType(values)


def _no_value(spec: ParamSpec) -> str:
    """Say why a parameter given without a value (rcl's type for ``[]``) is refused."""
    return (f'no value (an empty list has no type in ROS parameters); allowed: '
            f'{type(spec.default).__name__} like {spec.default!r}')


def _names(choices: Sequence[str]) -> str:
    return ', '.join(choice or "'' (empty)" for choice in choices)


def _as_declared(parameter: Parameter, default: Any) -> Parameter:
    """Return ``parameter`` as a double (array) if it holds integers where ``default`` floats."""
    value = parameter.value
    if isinstance(default, float) and parameter.type_ == Parameter.Type.INTEGER:
        return Parameter(parameter.name, Parameter.Type.DOUBLE, float(value))
    if (isinstance(default, list) and default and isinstance(default[0], float)
            and parameter.type_ == Parameter.Type.INTEGER_ARRAY):
        return Parameter(parameter.name, Parameter.Type.DOUBLE_ARRAY, [float(v) for v in value])
    return parameter


def _check_set(by_name: dict, parameters) -> SetParametersResult:
    """Refuse a set that the start-time check would refuse (types and ranges: rclpy's)."""
    for parameter in parameters:
        spec = by_name.get(parameter.name)
        reason = spec.check(parameter.value) if spec is not None else None
        if reason:
            return SetParametersResult(successful=False, reason=f'{parameter.name}: {reason}')
    return SetParametersResult(successful=True)


def _apply_set(node: Node, values: dict, parameters) -> None:
    for parameter in parameters:
        if parameter.name in values:
            values[parameter.name] = parameter.value
        if parameter.name == LOG_LEVEL.name:
            _set_log_level(node, parameter.value)


def _set_log_level(node: Node, level: str) -> None:
    node.get_logger().set_level(getattr(LoggingSeverity, level.upper()))


def absolute_path(path: str) -> str:
    """Return ``path`` (``~`` expanded) as an absolute path, from the node's working directory."""
    return os.path.abspath(os.path.expanduser(path)) if path else ''


def store_path_error(error: Exception) -> ParameterError:
    """Turn a trial store refused at start (``store.StoreError``) into a parameter error."""
    return ParameterError(f'store_path: {error}; allowed: a path to a masl trial store file '
                          f'(created if missing) in an existing, writable folder')


def as_parameters(overrides: dict) -> list:
    """Turn a plain ``{name: value}`` dict into rclpy ``Parameter`` overrides."""
    return [Parameter(name, value=value) for name, value in overrides.items()]
