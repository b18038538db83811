"""The task registry: every task's options are a frozen dataclass that checks itself."""

import dataclasses
import subprocess
import sys

import pytest

from masl_ros.tasks import get_task, register_task, task_class, task_names
from masl_ros.tasks.base import Task


@pytest.mark.parametrize('name', task_names())
def test_a_task_built_by_name_holds_its_default_options_frozen(name):
    task = get_task(name)
    assert task.options == type(task).options_type()
    with pytest.raises(dataclasses.FrozenInstanceError):
        task.options.offset_range_m = 0.0


@pytest.mark.parametrize('name', task_names())
def test_options_refuse_a_negative_start_uncertainty_before_any_task_is_built(name):
    with pytest.raises(ValueError, match='offset_range_m=-0.001 must be >= 0'):
        task_class(name).options_type(offset_range_m=-0.001)


@pytest.mark.parametrize('name', task_names())
def test_a_list_from_a_parameter_file_stands_in_for_a_tuple_option(name):
    field = next(f for f in dataclasses.fields(task_class(name).options_type)
                 if f.name.startswith('nominal_offset_xy'))
    task = get_task(name, **{field.name: [0.0005, -0.0005]})
    assert getattr(task.options, field.name) == (0.0005, -0.0005)
    hash(task.options)   # a frozen dataclass of plain values: usable as a key


@pytest.mark.parametrize('name', task_names())
def test_options_are_given_by_keyword_only_and_hold_lists_as_tuples(name):
    options_type = task_class(name).options_type
    with pytest.raises(TypeError):
        options_type(0.009)
    assert options_type(nominal_offset_xy_m=[0.0, 0.001]).nominal_offset_xy_m == (0.0, 0.001)


def test_a_task_without_frozen_options_or_with_a_taken_name_is_refused():
    class Unchecked(Task):
        name = 'unchecked'

    with pytest.raises(TypeError, match='options_type must be a frozen dataclass'):
        register_task(Unchecked)

    class Impostor(task_class('valve_body')):
        name = 'valve_body'

    with pytest.raises(TypeError, match="a task named 'valve_body' is registered already"):
        register_task(Impostor)
    assert task_class('valve_body') is not Impostor


def test_the_pc_side_nodes_never_load_the_physics_engine():
    # The driver and the model know tasks by name only (tasks.registry.TASK_MODULES).
    probe = ('import sys; import masl_ros.nodes.ga_driver, masl_ros.nodes.model; '
             "print('pybullet' in sys.modules)")
    loaded = subprocess.run([sys.executable, '-c', probe], capture_output=True, text=True,
                            check=True).stdout.strip()
    assert loaded == 'False'


def test_asking_for_a_task_by_name_loads_its_module():
    assert get_task('sun_gear').name == 'sun_gear'
    assert 'masl_ros.tasks.sun_gear' in sys.modules
