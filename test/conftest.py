"""Fixtures for launch-free ROS graph tests: a private domain, loopback discovery, graphs."""

import os

import pytest


@pytest.fixture(scope='session')
def ros_domain():
    """Reserve a free ROS domain id for this test session; discovery stays on loopback."""
    from masl_ros.harness.graph import reserved_domain
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    with reserved_domain() as domain_id:
        os.environ['ROS_DOMAIN_ID'] = str(domain_id)
        yield domain_id


@pytest.fixture
def in_process(ros_domain):
    """Build nodes in this process, spun by an executor thread, torn down after the test."""
    from masl_ros.harness.graph import InProcessGraph
    graph = InProcessGraph(ros_domain)
    yield graph
    graph.close()


@pytest.fixture
def processes(ros_domain, tmp_path):
    """Start installed executables as OS processes; logs land in the test's tmp_path."""
    from masl_ros.harness.graph import ProcessGraph
    graph = ProcessGraph(ros_domain, log_dir=str(tmp_path))
    yield graph
    graph.close()


@pytest.fixture(scope='module')
def cell():
    """One valve-body cell with default options, shared by a module's physics tests."""
    from masl_ros.sim.cell import Cell
    cell = Cell(task='valve_body')
    yield cell
    cell.close()
