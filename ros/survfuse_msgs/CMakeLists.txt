# survfuse_msgs: the repository's msg/*.msg built by rosidl (C, C++, Python, type hashes).
# The definitions stay in the top-level msg/ that survfuse's Rust code reads; they are
# passed to rosidl as "<repository>:msg/<Name>.msg" (an absolute base and a relative path),
# so the generated names are survfuse_msgs/msg/<Name>.
cmake_minimum_required(VERSION 3.16)
project(survfuse_msgs C CXX)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)

get_filename_component(SURVFUSE_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
file(GLOB _msg_files RELATIVE "${SURVFUSE_ROOT}" CONFIGURE_DEPENDS "${SURVFUSE_ROOT}/msg/*.msg")
list(SORT _msg_files)
if(NOT _msg_files)
  message(FATAL_ERROR "survfuse_msgs: no .msg files in ${SURVFUSE_ROOT}/msg")
endif()
set(_interfaces "")
foreach(_f ${_msg_files})
  list(APPEND _interfaces "${SURVFUSE_ROOT}:${_f}")
endforeach()

rosidl_generate_interfaces(${PROJECT_NAME}
  ${_interfaces}
  DEPENDENCIES builtin_interfaces std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
