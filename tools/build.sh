#!/usr/bin/env bash
# Build masl_interfaces and masl_ros with colcon into the virtualenv prefix VENV,
# laid out exactly as `colcon build --merge-install` lays out an install space.
set -euo pipefail
venv=${1:?usage: tools/build.sh VENV}
top=$(cd "$(dirname "$0")/.." && pwd)
python=$venv/bin/python

# The Jazzy wheels' exported CMake targets name include directories of the machine
# that built them; cmake/wheel_include_fix.cmake points them at this interpreter's.
python_include=$("$python" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')
numpy_include=$("$python" -c 'import numpy; print(numpy.get_include())')

cd "$top"
PATH=$venv/bin:$PATH "$venv/bin/colcon" --log-base build/log build \
  --paths masl_interfaces . \
  --merge-install --install-base "$venv" --build-base build \
  --event-handlers console_direct- console_stderr- summary+ \
  --cmake-args -DBUILD_TESTING=OFF \
    "-DPython3_EXECUTABLE=$python" \
    "-DCMAKE_PROJECT_INCLUDE=$top/cmake/wheel_include_fix.cmake" \
    "-DMASL_PYTHON_INCLUDE_DIR=$python_include" \
    "-DMASL_NUMPY_INCLUDE_DIR=$numpy_include"
