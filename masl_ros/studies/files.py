"""Where the studies find the package's parameter files, and their JSON read and written."""

import json
import os

from ament_index_python.packages import get_package_share_directory, PackageNotFoundError

# A source checkout holds params/ beside the package; an installed package has it in share/.
_CHECKOUT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def params_path(name: str) -> str:
    """
    Return the path of the study parameter file ``params/<name>`` (``name`` ends in .yaml).

    From a source checkout, its ``params/`` folder (what the checkout's code is run with);
    from an installed package, the package's share directory (``ros2 run masl_ros study``).
    """
    local = os.path.join(_CHECKOUT, 'params', name)
    if os.path.isfile(local):
        return local
    try:
        share = get_package_share_directory('masl_ros')
    except PackageNotFoundError as error:
        raise FileNotFoundError(f'params/{name}: not in a source checkout and masl_ros is not '
                                f'on AMENT_PREFIX_PATH (set it to the install prefix)') from error
    return os.path.join(share, 'params', name)


def load_json(path: str):
    """Return the JSON value stored at ``path``."""
    with open(path) as f:
        return json.load(f)


def dump_json(path: str, value) -> None:
    """Write ``value`` to ``path`` as JSON, indented by one (the studies' format)."""
    with open(path, 'w') as f:
        json.dump(value, f, indent=1)
