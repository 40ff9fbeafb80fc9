# ROS 1 adapters: sharc_node (the controller on iiwa_stack's topics) and sharc_sim_node (a simulated
# iiwa and operator behind the same topics). Plain CMake against the ROS packages' own cmake configs
# (Debian ships them under /usr); built only when they are found, so the core never needs ROS.

set(SHARC_ROS_PACKAGES roscpp std_msgs geometry_msgs std_srvs visualization_msgs dynamic_reconfigure)
set(_missing "")
foreach(pkg ${SHARC_ROS_PACKAGES})
  find_package(${pkg} QUIET)
  if(NOT ${pkg}_FOUND)
    list(APPEND _missing ${pkg})
  endif()
endforeach()
if(_missing)
  message(STATUS "sharc: ROS 1 packages not found (${_missing}): skipping the ROS nodes")
  return()
endif()
if(NOT SHARC_BUILD_TOOLS)
  message(STATUS "sharc: the ROS nodes need SHARC_BUILD_TOOLS (sharc_io, sharc_sim): skipping them")
  return()
endif()
message(STATUS "sharc: building the ROS 1 nodes (roscpp ${roscpp_VERSION})")
find_package(Threads REQUIRED)

# ROS 1's generated message headers (and ros/serialization.h) name allocators through
# `Alloc::template rebind<T>::other`, which C++20 removed from std::allocator; sharc is C++20. Later
# gencpp releases spell it `std::allocator_traits<Alloc>::template rebind_alloc<T>`: the headers that
# need it are copied with that one change into the build tree, searched before /usr/include.
set(SHARC_ROS_CXX20_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/cxx20_include)
foreach(pkg ros ${SHARC_ROS_PACKAGES} rosgraph_msgs)
  foreach(dir ${${pkg}_INCLUDE_DIRS} /usr/include)
    file(GLOB _headers ${dir}/${pkg}/*.h)
    foreach(h ${_headers})
      file(READ ${h} _text)
      string(FIND "${_text}" "ContainerAllocator::template rebind<" _at)
      if(_at EQUAL -1)
        continue()
      endif()
      string(REPLACE "typename ContainerAllocator::template rebind<"
                     "typename std::allocator_traits<ContainerAllocator>::template rebind_alloc<" _text "${_text}")
      string(REPLACE ">::other" ">" _text "${_text}")
      # Same-directory includes ("x.h") would now look in the copy's directory.
      string(REGEX REPLACE "#include \"([^\"/]+)\"" "#include <${pkg}/\\1>" _text "${_text}")
      get_filename_component(_name ${h} NAME)
      file(WRITE ${SHARC_ROS_CXX20_INCLUDE}/${pkg}/${_name} "${_text}")
    endforeach()
  endforeach()
endforeach()

# The ROS packages' include directories and libraries as one target; SYSTEM so that warnings in
# their headers do not count against -Werror for sharc's code.
add_library(sharc_ros_deps INTERFACE)
target_include_directories(sharc_ros_deps SYSTEM BEFORE INTERFACE ${SHARC_ROS_CXX20_INCLUDE})
foreach(pkg ${SHARC_ROS_PACKAGES})
  target_include_directories(sharc_ros_deps SYSTEM INTERFACE ${${pkg}_INCLUDE_DIRS})
  target_link_libraries(sharc_ros_deps INTERFACE ${${pkg}_LIBRARIES})
endforeach()

# dynamic_reconfigure for the live parameters, without catkin: sharc_ros_live_cfg writes the .cfg from
# SHARC_LIVE_PARAMETERS (so it cannot differ from the table), and the .cfg, a Python script, runs
# Debian's generator with the arguments catkin's macro would pass (templates, docs, C++ and Python
# output directories). The generated sharc/LiveConfig.h includes dynamic_reconfigure's message headers,
# which the loop above has patched like the others.
add_executable(sharc_ros_live_cfg src/live_cfg_main.cpp)
target_link_libraries(sharc_ros_live_cfg PRIVATE sharc_core sharc_warnings)
set(SHARC_ROS_RECONFIGURE_DIR ${CMAKE_CURRENT_BINARY_DIR}/reconfigure)
set(_live_cfg ${SHARC_ROS_RECONFIGURE_DIR}/Live.cfg)
set(_live_header ${SHARC_ROS_RECONFIGURE_DIR}/include/sharc/LiveConfig.h)
add_custom_command(OUTPUT ${_live_cfg}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${SHARC_ROS_RECONFIGURE_DIR}
  COMMAND sharc_ros_live_cfg ${_live_cfg}
  DEPENDS sharc_ros_live_cfg
  COMMENT "sharc: dynamic_reconfigure description of the live parameters"
  VERBATIM)
add_custom_command(OUTPUT ${_live_header}
  COMMAND /usr/bin/python3 ${_live_cfg} ${dynamic_reconfigure_BASE_DIR} ${SHARC_ROS_RECONFIGURE_DIR}/share
          ${SHARC_ROS_RECONFIGURE_DIR}/include/sharc ${SHARC_ROS_RECONFIGURE_DIR}/python
  DEPENDS ${_live_cfg} ${dynamic_reconfigure_BASE_DIR}/templates/ConfigType.h.template
  COMMENT "sharc: sharc/LiveConfig.h from the live parameters' .cfg"
  VERBATIM)
add_custom_target(sharc_ros_live_config DEPENDS ${_live_header})

# The testable pieces: message conversions, status/markers, the `ros:` config section, the live
# parameters' dynamic_reconfigure server, the guided recorder.
add_library(sharc_ros STATIC src/messages.cpp src/ros_config.cpp src/input_checks.cpp src/live_reconfigure.cpp
                             src/target_services.cpp src/recorder.cpp)
add_dependencies(sharc_ros sharc_ros_live_config)
target_include_directories(sharc_ros PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(sharc_ros SYSTEM PUBLIC ${SHARC_ROS_RECONFIGURE_DIR}/include)
target_link_libraries(sharc_ros PUBLIC sharc_io sharc_core sharc_ros_deps Threads::Threads PRIVATE sharc_warnings)
target_compile_definitions(sharc_ros PUBLIC SHARC_ROS_DEFAULT_CONFIG="${PROJECT_SOURCE_DIR}/config/default.yaml")

add_executable(sharc_node src/sharc_node.cpp)
target_link_libraries(sharc_node PRIVATE sharc_ros sharc_io sharc_core sharc_warnings)

add_executable(sharc_sim_node src/sharc_sim_node.cpp)
target_link_libraries(sharc_sim_node PRIVATE sharc_ros sharc_sim sharc_io sharc_core sharc_warnings)

# A ROS package in the build tree, so that roslaunch finds the nodes: with
#   export ROS_PACKAGE_PATH=<build>/ros_package:$ROS_PACKAGE_PATH
# `rospack find sharc` is this directory, and roslaunch looks for node executables inside it
# (following symlinks). Launch files, configuration and the rviz setup link back to the source tree.
set(SHARC_ROS_PACKAGE_DIR ${PROJECT_BINARY_DIR}/ros_package/sharc)
file(MAKE_DIRECTORY ${SHARC_ROS_PACKAGE_DIR}/config ${SHARC_ROS_PACKAGE_DIR}/bin)
configure_file(package.xml ${SHARC_ROS_PACKAGE_DIR}/package.xml COPYONLY)
foreach(dir launch rviz)
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/${dir} ${SHARC_ROS_PACKAGE_DIR}/${dir} SYMBOLIC)
endforeach()
file(GLOB _ros_configs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/config/*)
foreach(f ${_ros_configs})
  get_filename_component(name ${f} NAME)
  file(CREATE_LINK ${f} ${SHARC_ROS_PACKAGE_DIR}/config/${name} SYMBOLIC)
endforeach()
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/config/default.yaml ${SHARC_ROS_PACKAGE_DIR}/config/default.yaml SYMBOLIC)
# The shipped intention model (models/default.json): what a guided recording runs on the node.
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/models ${SHARC_ROS_PACKAGE_DIR}/models SYMBOLIC)
foreach(node sharc_node sharc_sim_node)
  add_custom_command(TARGET ${node} POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:${node}> ${SHARC_ROS_PACKAGE_DIR}/bin/${node}
    VERBATIM)
endforeach()

# Tests (sources in tests/, registered here because tests/ is configured before this directory).
if(SHARC_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB ros_unit_tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/test_ros_*.cpp)
  add_executable(sharc_ros_tests ${ros_unit_tests})
  target_link_libraries(sharc_ros_tests PRIVATE sharc_ros GTest::gtest_main sharc_warnings)
  target_compile_definitions(sharc_ros_tests PRIVATE SHARC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # RosLoop.* measure real sleeps and deadlines: run them alone, not beside a parallel CPU-heavy test
  # on a 2-core machine (the other ROS unit tests are a few milliseconds each, so serial costs nothing).
  # Prefixed "ros.", so that `ctest -R ros` runs the whole ROS suite (unit and integration tests).
  gtest_discover_tests(sharc_ros_tests TEST_PREFIX "ros." DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)

  # The whole loop on a private roscore: sharc_sim_node + sharc_node through roslaunch.
  add_test(NAME ros_integration
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/ros_integration.sh ${PROJECT_BINARY_DIR}/ros_package mujoco)
  # Alone: it measures the command rate and the watchdog latency, which other tests' load would blur.
  set_tests_properties(ros_integration PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)

  # docs/ROS.md's "Record your operators, train, deploy" as written: record a protocol against
  # sharc_sim_node, train, restart sharc_node with the model, check it on another operator's session,
  # and kill sharc_node mid-step (tests/ros_record_train_deploy.*). About 5 minutes.
  add_test(NAME ros_record_train_deploy
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/ros_record_train_deploy.sh ${PROJECT_BINARY_DIR}/ros_package
                   ${PROJECT_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
  set_tests_properties(ros_record_train_deploy PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)

  # sharc_node alone against a scripted robot: invalid first poses, frames, stamps, a NaN
  # flood, tares and holds, 10 kHz bursts; the bursts come from a small roscpp publisher.
  add_executable(sharc_ros_state_burst ${PROJECT_SOURCE_DIR}/tests/ros_state_burst.cpp)
  target_link_libraries(sharc_ros_state_burst PRIVATE sharc_ros sharc_warnings)
  add_test(NAME ros_hardening
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/ros_hardening.sh $<TARGET_FILE:sharc_node>
                   $<TARGET_FILE:sharc_ros_state_burst> ${PROJECT_SOURCE_DIR})
  set_tests_properties(ros_hardening PROPERTIES TIMEOUT 360 RUN_SERIAL TRUE)

  # Live tuning through dynamic_reconfigure and the learned targets' services, on sharc_sim_node's
  # operator (ideal plant), across a restart of both nodes.
  add_test(NAME ros_live
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/ros_live.sh $<TARGET_FILE:sharc_node>
                   $<TARGET_FILE:sharc_sim_node> ${PROJECT_SOURCE_DIR})
  set_tests_properties(ros_live PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE)
  # sharc_node + sharc_sim_node for 60 s under a steady mix of faults on relayed state topics
  # (tests/ros_soak.py); gates on envelope violations and unreleased holds only, and prints the rates,
  # latencies and memory. The 10-minute run: scripts/ros_soak.sh.
  add_test(NAME ros_soak
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/ros_soak.sh $<TARGET_FILE_DIR:sharc_node> ${PROJECT_SOURCE_DIR} 60 ideal)
  set_tests_properties(ros_soak PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
endif()
