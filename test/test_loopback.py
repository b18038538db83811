"""DDS stays on loopback: no socket of a started node is bound to 0.0.0.0 or another address."""

import ipaddress
import os
import time

import pytest

from masl_ros.nodes.dds import apply_loopback_profile, loopback_profile, PROFILE_VARIABLES
from masl_ros.nodes.graph import local_ros_environment, wait_until

pytestmark = [pytest.mark.graph]


def _table(pid: int, name: str) -> dict:
    """Map socket inode -> local address of /proc/<pid>/net/<name> (udp, udp6, tcp, tcp6)."""
    rows = {}
    with open(f'/proc/{pid}/net/{name}') as stream:
        next(stream)
        for line in stream:
            fields = line.split()
            address, port = fields[1].split(':')
            raw = bytes.fromhex(address)
            # /proc prints each 32-bit word in host (little-endian) order.
            packed = b''.join(raw[i:i + 4][::-1] for i in range(0, len(raw), 4))
            rows[fields[9]] = (ipaddress.ip_address(packed), int(port, 16))
    return rows


def bound_addresses(pid: int) -> list:
    """Return (protocol, address, port) of every UDP and TCP socket process ``pid`` holds."""
    inodes = set()
    for fd in os.listdir(f'/proc/{pid}/fd'):
        try:
            target = os.readlink(f'/proc/{pid}/fd/{fd}')
        except OSError:   # closed meanwhile
            continue
        if target.startswith('socket:['):
            inodes.add(target[len('socket:['):-1])
    found = []
    for name in ('udp', 'udp6', 'tcp', 'tcp6'):
        for inode, (address, port) in _table(pid, name).items():
            if inode in inodes:
                found.append((name, address, port))
    return found


def not_loopback(sockets) -> list:
    return [s for s in sockets if not s[1].is_loopback]


def test_the_project_environment_loads_the_loopback_profile_unless_the_user_has_one():
    env = local_ros_environment(0, base={})
    profile = loopback_profile()
    assert profile is not None and profile.endswith('share/masl_ros/dds/fastdds_loopback.xml')
    assert all(env[name] == profile for name in PROFILE_VARIABLES)
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SYSTEM_DEFAULT'
    own = local_ros_environment(0, base={'FASTRTPS_DEFAULT_PROFILES_FILE': '/etc/mine.xml'})
    assert own['FASTRTPS_DEFAULT_PROFILES_FILE'] == '/etc/mine.xml'
    assert 'FASTDDS_DEFAULT_PROFILES_FILE' not in own
    assert own['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    opened = {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'}   # an executable's own start
    assert not apply_loopback_profile(opened) and opened == {
        'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'}


@pytest.mark.physics
def test_no_socket_of_a_started_node_is_bound_beyond_loopback(processes, in_process, tmp_path):
    processes.start('cell_1', 'controller', namespace='/cell_1')
    processes.start('model', 'model')
    processes.start('driver', 'ga_driver', parameters={
        'store_path': str(tmp_path / 'trials.db'), 'cells': ['cell_1'], 'n_clans': 1,
        'n_children': 1, 'n_repeats': 1, 'n_generations': 2, 'verify_repeats': 0})
    probe = in_process.plain_node('probe')
    expected = {('controller', '/cell_1'), ('model', '/'), ('ga_driver', '/')}
    wait_until(lambda: expected <= set(probe.get_node_names_and_namespaces()), 60.0,
               'the three nodes on the graph')
    time.sleep(2.0)   # discovery and the first attempts under way: every socket is open
    for name, process in processes.processes.items():
        sockets = bound_addresses(process.pid)
        assert sockets, name   # the check sees the process's sockets at all
        assert not_loopback(sockets) == [], (name, sockets)
    sockets = bound_addresses(os.getpid())   # this process's in-process graph
    assert sockets and not_loopback(sockets) == [], sockets
