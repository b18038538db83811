"""
Two sites joined by one network link, run inside ``unshare -Urn`` (no privileges needed).

This process is root of a fresh user and network namespace, the *near* site: its own
loopback and one end of a veth pair, nothing of the host's network. It makes a second
network namespace, the *far* site (the other PC), holding the other end, and runs:

- near: the ``ga_driver`` and the ``controller`` ``/near``;
- far: the ``controller`` ``/far``, started through ``nsenter`` into the far namespace.

Every process keeps LOCALHOST discovery and finds the other site through ROS_STATIC_PEERS
(the far end's veth address only), over UDP (FASTDDS_BUILTIN_TRANSPORTS: no shared
memory, which would bypass the link). Once the far cell has ``--cut-after`` results in the
store, the link goes down; the cut time is written to ``--cut-file``. The driver must then
finish the run on the near cell. Exit status: the driver's.
"""

import argparse
import os
import subprocess
import sys
import time

import yaml

from masl_ros.harness.graph import ProcessGraph, wait_until
from masl_ros.store import census

NEAR_ADDRESS, FAR_ADDRESS, PREFIX = '10.77.0.1', '10.77.0.2', 24


def ip(*args, netns=()):
    """Run ``ip`` here, or in the far namespace with ``netns`` = its nsenter prefix."""
    subprocess.run([*netns, 'ip', *args], check=True)


def far_namespace() -> subprocess.Popen:
    """Start a process that holds a new network namespace: the far site, until it ends."""
    holder = subprocess.Popen(['unshare', '--net', 'sleep', 'infinity'])
    ours = os.readlink('/proc/self/ns/net')
    wait_until(lambda: os.readlink(f'/proc/{holder.pid}/ns/net') != ours, 10.0,
               'the far network namespace')
    return holder


def link(holder_pid: int) -> tuple:
    """Join the sites by a veth pair with the addresses above; return the far nsenter prefix."""
    far = ('nsenter', '-t', str(holder_pid), '-n')
    ip('link', 'set', 'lo', 'up')
    ip('link', 'set', 'lo', 'up', netns=far)
    ip('link', 'add', 'veth_near', 'type', 'veth', 'peer', 'name', 'veth_far',
       'netns', str(holder_pid))
    ip('addr', 'add', f'{NEAR_ADDRESS}/{PREFIX}', 'dev', 'veth_near')
    ip('addr', 'add', f'{FAR_ADDRESS}/{PREFIX}', 'dev', 'veth_far', netns=far)
    ip('link', 'set', 'veth_near', 'up')
    ip('link', 'set', 'veth_far', 'up', netns=far)
    return far


def far_results(store_path: str, run_id: str) -> int:
    """Count the run's committed attempts answered by the far cell."""
    return census(store_path).get((run_id, 'far'), 0)


def main() -> int:
    """Set up the two sites, run the GA across them, cut the link mid-run."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--domain', type=int, required=True)
    parser.add_argument('--log-dir', required=True)
    parser.add_argument('--store', required=True)
    parser.add_argument('--run-id', default='two_sites')
    parser.add_argument('--cut-after', type=int, default=4)
    parser.add_argument('--cut-file', required=True)
    parser.add_argument('--driver', default='{}', help='driver parameters, YAML mapping')
    options = parser.parse_args()
    holder = far_namespace()
    try:
        far = link(holder.pid)
        udp = {'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4'}
        with ProcessGraph(options.domain, log_dir=options.log_dir) as graph:
            graph.start('far', 'controller', namespace='/far', wrapper=far,
                        env={**udp, 'ROS_STATIC_PEERS': NEAR_ADDRESS})
            near_env = {**udp, 'ROS_STATIC_PEERS': FAR_ADDRESS}
            graph.start('near', 'controller', namespace='/near', env=near_env)
            driver = graph.start('ga_driver', 'ga_driver', env=near_env, parameters={
                'run_id': options.run_id, 'store_path': options.store,
                'cells': ['near', 'far'], 'exit_when_done': True,
                **yaml.safe_load(options.driver)})
            wait_until(lambda: far_results(options.store, options.run_id) >= options.cut_after
                       or driver.poll() is not None, 240.0, 'results from the far cell')
            ip('link', 'set', 'veth_near', 'down')
            with open(options.cut_file, 'w') as stream:
                stream.write(repr(time.time()))
            return driver.wait(timeout=240.0)
    finally:
        holder.kill()
        holder.wait()


if __name__ == '__main__':
    sys.exit(main())
