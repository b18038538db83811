"""The Jazzy ``main()`` shared by every executable: init, spin, clean shutdown."""

import os
import sys

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

from masl_ros.nodes.parameters import ParameterError
from masl_ros.nodes.spinning import spin_until_shutdown

COMMAND_LINE_HINT = ('a -p value is read as YAML and must be a ROS parameter type: give a '
                     "mapping as a quoted string, e.g. -p \"task_options:='{offset_range_m: "
                     "0.002}'\"")
REPEAT_LOG_PERIOD_S = 1.0   # a refusal or a dropped message is logged at most this often


def run(node_class, args=None) -> int:
    """
    Build ``node_class`` and spin it until Ctrl-C or an external shutdown.

    Discovery defaults to this machine only: a user who wants a graph across
    hosts sets ROS_AUTOMATIC_DISCOVERY_RANGE explicitly.
    """
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    try:
        rclpy.init(args=args)
    except RuntimeError as error:   # rclpy's RCLError: rcl refused the command line
        print(f'[FATAL] the command line was refused by rcl: {error}\n  {COMMAND_LINE_HINT}',
              file=sys.stderr)
        return 2
    node = None
    try:
        node = node_class()
        # Single-threaded: rclpy's MultiThreadedExecutor delays topics (nodes/spinning.py).
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        spin_until_shutdown(executor)
    except ParameterError as error:
        print(f'[FATAL] {error}', file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return getattr(node, 'exit_code', 0)   # a node may end itself with a reason (2)
