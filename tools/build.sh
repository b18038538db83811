#!/usr/bin/env bash
# Build masl_interfaces and masl_ros with colcon into the virtualenv prefix VENV,
# laid out exactly as `colcon build --merge-install` lays out an install space.
set -euo pipefail
venv=${1:?usage: tools/build.sh VENV}
top=$(cd "$(dirname "$0")/.." && pwd)
python=$venv/bin/python

# masl_interfaces points the Jazzy wheels' include directories at this interpreter's
# itself (masl_interfaces/cmake/wheel_include_fix.cmake): no extra arguments here.
cd "$top"
PATH=$venv/bin:$PATH "$venv/bin/colcon" --log-base build/log build \
  --paths masl_interfaces . \
  --merge-install --install-base "$venv" --build-base build \
  --event-handlers console_direct- console_stderr- summary+ \
  --cmake-args -DBUILD_TESTING=OFF "-DPython3_EXECUTABLE=$python" \
    -UCMAKE_PROJECT_INCLUDE   # a build folder of an earlier version injected the fix this way
