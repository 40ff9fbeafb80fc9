cmake_minimum_required(VERSION 3.22)
project(sharc VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Intention-aware shared admittance control for physical human-robot co-manipulation")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SHARC_BUILD_TOOLS "Build the I/O, learning and simulation libraries and the sharc CLI" ON)
option(SHARC_BUILD_TESTS "Build the test suite" ON)
option(SHARC_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(SHARC_BUILD_EXAMPLES "Build the examples" ON)
option(SHARC_BUILD_ROS "Build the ROS 1 nodes when roscpp is found" ON)
option(SHARC_WERROR "Treat warnings as errors" OFF)
option(SHARC_BUILD_WEB "Build the browser page (web/, WebAssembly) when emscripten is installed" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# Warnings for sharc's own targets only.
add_library(sharc_warnings INTERFACE)
# -Wno-psabi: GCC's note that passing 32-byte vectors by value changed ABI in GCC 4.6 concerns calls
# between translation units; the vector helpers of src/core/simd.hpp are always inlined.
target_compile_options(sharc_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion -Wno-restrict $<$<CXX_COMPILER_ID:GNU>:-Wno-psabi>
                       $<$<BOOL:${SHARC_WERROR}>:-Werror>)

# ---- the real-time core: Eigen only --------------------------------------------------------------
add_library(sharc_core
  src/core/admittance.cpp
  src/core/controller.cpp
  src/core/decision.cpp
  src/core/energy_tank.cpp
  src/core/features.cpp
  src/core/intention.cpp
  src/core/latch.cpp
  src/core/learned_targets.cpp
  src/core/mlp.cpp
  src/core/mode_changes.cpp
  src/core/motion.cpp
  src/core/parameters.cpp
  src/core/path.cpp
  src/core/safety.cpp
  src/core/targets.cpp
  src/core/variable_admittance.cpp
  src/core/live.cpp
  src/core/wrench.cpp)
add_library(sharc::core ALIAS sharc_core)
# The browser page's build (web/CMakeLists.txt) compiles every src/core/*.cpp: a file there that is not
# listed above would make the page run another core than the command line.
file(GLOB core_files CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src/core/*.cpp)
get_target_property(core_listed sharc_core SOURCES)
foreach(f IN LISTS core_files)
  if(NOT f IN_LIST core_listed)
    message(FATAL_ERROR "${f} is not in sharc_core's sources (CMakeLists.txt), but the WebAssembly build compiles it")
  endif()
endforeach()
# The vector kernels' square root is a loop of __builtin_sqrt (src/core/simd.hpp): without errno to set,
# the compiler turns it into one vector instruction. Nothing in sharc reads errno after a math call.
set_source_files_properties(src/core/features.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
# The tracking trail's and the belief's kernels (src/core/latch.cpp, src/core/targets.cpp) round each
# lane as the scalar code does: no multiply and add fused into an FMA, which AVX-512 code would
# otherwise get.
set_source_files_properties(src/core/latch.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
set_source_files_properties(src/core/targets.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-ffp-contract=off")
set_target_properties(sharc_core PROPERTIES EXPORT_NAME core OUTPUT_NAME sharc_core
                      POSITION_INDEPENDENT_CODE ON)
target_compile_features(sharc_core PUBLIC cxx_std_20)
target_include_directories(sharc_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(sharc_core PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:sharc_warnings>)

install(TARGETS sharc_core EXPORT sharcTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/sharc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT sharcTargets NAMESPACE sharc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sharc)
configure_package_config_file(cmake/sharcConfig.cmake.in ${PROJECT_BINARY_DIR}/sharcConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sharc)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/sharcConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/sharcConfig.cmake ${PROJECT_BINARY_DIR}/sharcConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sharc)

# ---- everything above the core ---------------------------------------------------------------------
if(SHARC_BUILD_TOOLS)
  find_package(yaml-cpp REQUIRED)
  find_package(nlohmann_json 3.10 REQUIRED)
  find_package(CLI11 REQUIRED)

  add_library(sharc_io
    src/io/config_yaml.cpp
    src/io/config_json.cpp
    src/io/csv.cpp
    src/io/model_json.cpp
    src/io/atomic_file.cpp
    src/io/error.cpp
    src/io/gnuplot.cpp
    src/io/learned_targets_file.cpp
    src/io/protocol.cpp
    src/io/recording.cpp
    src/io/recording_writer.cpp
    src/io/replay.cpp)
  add_library(sharc::io ALIAS sharc_io)
  target_include_directories(sharc_io PUBLIC ${PROJECT_SOURCE_DIR}/src)
  find_package(Threads REQUIRED)  # the recording writer's thread
  target_link_libraries(sharc_io PUBLIC sharc_core yaml-cpp nlohmann_json::nlohmann_json Threads::Threads
                        PRIVATE sharc_warnings)

  # Learning: datasets, training, metrics (src/learn).
  file(GLOB SHARC_LEARN_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/learn/*.cpp)
  add_library(sharc_learn STATIC ${SHARC_LEARN_SOURCES})
  target_link_libraries(sharc_learn PUBLIC sharc_io PRIVATE sharc_warnings)
  target_compile_definitions(sharc_learn PRIVATE SHARC_VERSION="${PROJECT_VERSION}")  # models' provenance

  # Simulation: plants, the operator model, scenarios, the case study (src/sim).
  # Debian's mujocoConfig.cmake names include paths of packages it does not depend on (libqhull_r),
  # so the library and header are found directly.
  find_library(MUJOCO_LIBRARY mujoco REQUIRED)
  find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
  add_library(sharc_mujoco INTERFACE)
  target_link_libraries(sharc_mujoco INTERFACE ${MUJOCO_LIBRARY})
  target_include_directories(sharc_mujoco SYSTEM INTERFACE ${MUJOCO_INCLUDE_DIR})
  file(GLOB SHARC_SIM_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/sim/*.cpp)
  add_library(sharc_sim STATIC ${SHARC_SIM_SOURCES})
  target_link_libraries(sharc_sim PUBLIC sharc_io sharc_mujoco PRIVATE sharc_warnings)
  target_compile_definitions(sharc_sim PUBLIC SHARC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

  # The command-line tool: every apps/cmd_*.cpp registers one sub-command.
  file(GLOB SHARC_CMD_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/cmd_*.cpp)
  add_executable(sharc apps/sharc_main.cpp apps/common.cpp ${SHARC_CMD_SOURCES})
  target_include_directories(sharc PRIVATE ${PROJECT_SOURCE_DIR}/apps)
  target_compile_definitions(sharc PRIVATE SHARC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SHARC_VERSION="${PROJECT_VERSION}")
  target_link_libraries(sharc PRIVATE sharc_sim sharc_learn sharc_io CLI11::CLI11 sharc_warnings)

  # The browser page's session (src/web): the controller on the ideal plant, driven by the mouse or the
  # simulated operator. Built natively for its tests; web/ compiles the same sources to WebAssembly.
  add_library(sharc_web STATIC src/web/session.cpp)
  target_link_libraries(sharc_web PUBLIC sharc_sim PRIVATE sharc_warnings)

  # The page itself: scripts/build_web.sh compiles web/ with Debian's emscripten into build/web/ (and
  # installs the browser test's npm packages into build/web-node/). Part of the default build when
  # emscripten is there; its own build tree makes an unchanged page a no-op.
  find_program(SHARC_EMCMAKE emcmake)
  if(SHARC_BUILD_WEB AND SHARC_EMCMAKE)
    set(web_werror)
    if(SHARC_WERROR)
      set(web_werror --werror)
    endif()
    add_custom_target(web ALL
      COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/build_web.sh --build-dir ${PROJECT_BINARY_DIR} --no-native ${web_werror}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
      COMMENT "WebAssembly build of the core and the browser page (build/web)")
    add_dependencies(web sharc)  # `sharc config --json` hands default.yaml to the page
  elseif(SHARC_BUILD_WEB)
    message(STATUS "emscripten not found: the browser page (web/) is not built; scripts/setup.sh installs it")
  endif()
endif()

# ---- the Python package (python/, docs/PYTHON.md; skipped with a message without pybind11 or numpy) ----
option(SHARC_BUILD_PYTHON "Build the sharc Python package when pybind11 and numpy are found" ON)
if(SHARC_BUILD_TOOLS AND SHARC_BUILD_PYTHON)
  if(SHARC_BUILD_TESTS)
    enable_testing()
  endif()
  add_subdirectory(python)
endif()

if(SHARC_BUILD_EXAMPLES)
  add_executable(example_01_free_motion examples/01_free_motion.cpp)
  target_link_libraries(example_01_free_motion PRIVATE sharc_core sharc_warnings)
endif()

if(SHARC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(SHARC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# ---- ROS 1 adapters (skipped when roscpp is not found) --------------------------------------------
if(SHARC_BUILD_ROS)
  add_subdirectory(ros)
endif()

option(SHARC_BUILD_FUZZERS "Build the libFuzzer targets of the file parsers (clang only; scripts/fuzz.sh)" OFF)
if(SHARC_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
