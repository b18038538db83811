"""
The DDS environment of the project's processes: the loopback-bound Fast DDS profile.

Fast DDS binds its sockets on every interface by default, even with
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` (rmw then adds a metatraffic locator on the
"any" address). The profile in ``share/masl_ros/dds/fastdds_loopback.xml`` binds UDP to
127.0.0.1 only, adds shared memory and turns multicast off; with it the range is
``SYSTEM_DEFAULT``, i.e. the profile's own unicast discovery on 127.0.0.1.
"""

import os
from typing import MutableMapping, Optional

PROFILE_NAME = 'fastdds_loopback.xml'
# Fast DDS 2.x (the Jazzy wheels) reads the first, 3.x the second.
PROFILE_VARIABLES = ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE')
RANGE = 'ROS_AUTOMATIC_DISCOVERY_RANGE'


def loopback_profile() -> Optional[str]:
    """Return the installed loopback profile (else the source tree's), or None."""
    candidates = []
    try:
        from ament_index_python.packages import (get_package_share_directory,
                                                 PackageNotFoundError)
        try:
            candidates.append(os.path.join(get_package_share_directory('masl_ros'), 'dds',
                                           PROFILE_NAME))
        except PackageNotFoundError:
            pass
    except ImportError:
        pass
    source = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    candidates.append(os.path.join(source, 'dds', PROFILE_NAME))
    return next((path for path in candidates if os.path.isfile(path)), None)


def user_opened(env) -> bool:
    """Tell whether the user chose the DDS exposure: a profile file of theirs, or SUBNET."""
    return env.get(RANGE) == 'SUBNET' or any(
        env.get(name) is not None and env.get(name) != loopback_profile()
        for name in PROFILE_VARIABLES)


def apply_loopback_profile(env: MutableMapping[str, str]) -> bool:
    """
    Bind DDS to loopback in ``env`` (e.g. ``os.environ``) unless the user opened it.

    Sets both profile variables to the loopback profile and the discovery range to
    SYSTEM_DEFAULT; True when it did. Otherwise (a profile of the user's, or
    ``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``) only defaults the range to LOCALHOST.
    """
    profile = loopback_profile()
    if profile is None or user_opened(env):
        env.setdefault(RANGE, 'LOCALHOST')
        return False
    for name in PROFILE_VARIABLES:
        env[name] = profile
    env[RANGE] = 'SYSTEM_DEFAULT'
    return True
