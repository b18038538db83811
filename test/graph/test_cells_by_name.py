"""Services and topics found by name, their types by string, as ``ros2 service``/``topic`` do."""

import importlib

import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile

from helpers.graph import call, Inbox
from masl_ros.harness.graph import wait_until
from masl_ros.nodes.ga_driver import GaDriver
from masl_ros.nodes.model import Model

pytestmark = pytest.mark.graph


def type_named(name: str):
    """Import ``pkg/srv/Name`` or ``pkg/msg/Name`` the way the command-line tools do."""
    package, kind, type_name = name.split('/')
    return getattr(importlib.import_module(f'{package}.{kind}'), type_name)


def types_of(listing, name: str, timeout_s: float = 30.0) -> list:
    """Wait until ``name`` is in a names-and-types listing; return its types."""
    found = {}
    wait_until(lambda: found.update(listing()) or name in found, timeout_s, f'{name} listed')
    return found[name]


@pytest.fixture
def graph(in_process, tmp_path):
    in_process.add(Model)
    in_process.add(GaDriver, parameters={'store_path': str(tmp_path / 'trials.db'),
                                         'cells': ['nobody']})
    return in_process.plain_node('probe')


def test_a_service_called_by_name_with_its_listed_type_answers(graph):
    (service_type,) = types_of(graph.get_service_names_and_types, '/model/get_quality')
    assert service_type == 'masl_interfaces/srv/GetQuality'
    srv = type_named(service_type)
    answer = call(graph.create_client(srv, '/model/get_quality'), srv.Request())
    assert not answer.success and 'not trained' in answer.message


def test_a_latched_topic_echoed_with_its_listed_type_arrives(graph):
    (topic_type,) = types_of(graph.get_topic_names_and_types, '/best_genes')
    assert topic_type == 'std_msgs/msg/Float64MultiArray'
    latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    (best,) = Inbox(graph, type_named(topic_type), '/best_genes', latched).wait_for(1)
    assert len(best.data) == 20
    assert '/generation_summary' in dict(graph.get_topic_names_and_types())
