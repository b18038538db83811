# Injected with -DCMAKE_PROJECT_INCLUDE by tools/build_interfaces.sh; not part of a colcon build.
#
# The ROS 2 Jazzy wheels export CMake targets whose include directories name the
# machine that built them (/opt/python/cp311-cp311/...). CMake's generate step
# refuses targets with missing include directories. At the end of configuring,
# rewrite those paths on every imported target to this interpreter's Python and
# numpy include directories. Nothing on disk is changed, so no root is needed.

function(_masl_fix_wheel_include_dirs)
  get_property(_targets DIRECTORY "${CMAKE_SOURCE_DIR}" PROPERTY IMPORTED_TARGETS)
  foreach(_target IN LISTS _targets)
    get_target_property(_dirs ${_target} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT _dirs)
      continue()
    endif()
    set(_fixed "")
    foreach(_dir IN LISTS _dirs)
      if(_dir MATCHES "^/opt/python/[^/]+/include/python")
        set(_dir "${MASL_PYTHON_INCLUDE_DIR}")
      elseif(_dir MATCHES "^/opt/python/.*/numpy/.*include$")
        set(_dir "${MASL_NUMPY_INCLUDE_DIR}")
      endif()
      list(APPEND _fixed "${_dir}")
    endforeach()
    set_target_properties(${_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_fixed}")
  endforeach()
endfunction()

cmake_language(DEFER DIRECTORY "${CMAKE_SOURCE_DIR}" CALL _masl_fix_wheel_include_dirs)
