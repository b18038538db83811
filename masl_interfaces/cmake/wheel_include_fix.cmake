# Included by this package's CMakeLists.txt; does nothing where ROS comes from a normal
# install (no include directory of the imported targets is missing).
#
# The ROS 2 Jazzy wheels export CMake targets whose include directories name the
# machine that built them (/opt/python/cp311-cp311/...). CMake's generate step
# refuses targets with missing include directories. At the end of configuring,
# rewrite those paths, where they do not exist, on every imported target to this
# build's Python and numpy include directories (MASL_PYTHON_INCLUDE_DIR and
# MASL_NUMPY_INCLUDE_DIR if given, else asked of Python3_EXECUTABLE). Nothing on disk
# is changed, so no root is needed.

function(_masl_include_dirs_of_python)
  if(DEFINED MASL_PYTHON_INCLUDE_DIR AND DEFINED MASL_NUMPY_INCLUDE_DIR)
    return()
  endif()
  if(NOT Python3_EXECUTABLE)
    find_package(Python3 REQUIRED COMPONENTS Interpreter)
  endif()
  execute_process(
    COMMAND "${Python3_EXECUTABLE}" -c
      "import sysconfig; print(sysconfig.get_paths()['include'])"
    OUTPUT_VARIABLE _python_include OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
  execute_process(
    COMMAND "${Python3_EXECUTABLE}" -c "import numpy; print(numpy.get_include())"
    OUTPUT_VARIABLE _numpy_include OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
  set(MASL_PYTHON_INCLUDE_DIR "${_python_include}" PARENT_SCOPE)
  set(MASL_NUMPY_INCLUDE_DIR "${_numpy_include}" PARENT_SCOPE)
endfunction()

function(_masl_fix_wheel_include_dirs)
  get_property(_targets DIRECTORY "${CMAKE_SOURCE_DIR}" PROPERTY IMPORTED_TARGETS)
  foreach(_target IN LISTS _targets)
    get_target_property(_dirs ${_target} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT _dirs)
      continue()
    endif()
    set(_fixed "")
    set(_changed FALSE)
    foreach(_dir IN LISTS _dirs)
      if(_dir MATCHES "^/opt/python/" AND NOT EXISTS "${_dir}")
        _masl_include_dirs_of_python()
        if(_dir MATCHES "^/opt/python/[^/]+/include/python")
          set(_dir "${MASL_PYTHON_INCLUDE_DIR}")
          set(_changed TRUE)
        elseif(_dir MATCHES "^/opt/python/.*/numpy/.*include$")
          set(_dir "${MASL_NUMPY_INCLUDE_DIR}")
          set(_changed TRUE)
        endif()
      endif()
      list(APPEND _fixed "${_dir}")
    endforeach()
    if(_changed)
      message(STATUS "masl_interfaces: include directories of ${_target} pointed at this "
                     "machine's Python (the ROS wheels name the machine that built them)")
      set_target_properties(${_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_fixed}")
    endif()
  endforeach()
endfunction()

cmake_language(DEFER DIRECTORY "${CMAKE_SOURCE_DIR}" CALL _masl_fix_wheel_include_dirs)
