"""The task registry: every task's options are a frozen dataclass that checks itself."""

import dataclasses

import pytest

from masl_ros.tasks import get_task, task_names
from masl_ros.tasks.base import _REGISTRY


@pytest.mark.parametrize('name', task_names())
def test_a_task_built_by_name_holds_its_default_options_frozen(name):
    task = get_task(name)
    assert task.options == type(task).options_type()
    with pytest.raises(dataclasses.FrozenInstanceError):
        task.options.offset_range_m = 0.0


@pytest.mark.parametrize('name', task_names())
def test_options_refuse_a_negative_start_uncertainty_before_any_task_is_built(name):
    with pytest.raises(ValueError, match='offset_range_m=-0.001 must be >= 0'):
        _REGISTRY[name].options_type(offset_range_m=-0.001)


@pytest.mark.parametrize('name', task_names())
def test_a_list_from_a_parameter_file_stands_in_for_a_tuple_option(name):
    field = next(f for f in dataclasses.fields(_REGISTRY[name].options_type)
                 if f.name.startswith('nominal_offset_xy'))
    task = get_task(name, **{field.name: [0.0005, -0.0005]})
    assert getattr(task.options, field.name) == (0.0005, -0.0005)
    hash(task.options)   # a frozen dataclass of plain values: usable as a key
