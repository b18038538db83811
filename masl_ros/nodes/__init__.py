"""Thin rclpy nodes: translate parameters and messages, call the core."""

try:
    import masl_interfaces  # noqa: F401 (every node needs it; say how to get it)
except ModuleNotFoundError as error:
    raise ModuleNotFoundError(
        'masl_ros needs masl_interfaces, which is not built or not sourced. In a colcon '
        'workspace: colcon build --paths src/masl_ros/masl_interfaces src/masl_ros '
        '(colcon does not look for packages inside the masl_ros folder), then source '
        'install/setup.bash; in a clone of masl_ros: make install.',
        name='masl_interfaces') from error
