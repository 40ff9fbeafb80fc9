find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(sharc_core_tests
  test_filters.cpp
  test_admittance.cpp
  test_motion.cpp
  test_features.cpp
  test_mlp.cpp
  test_targets.cpp
  test_controller.cpp
  test_no_alloc.cpp
  test_live.cpp
  test_property.cpp)
# Further core tests are picked up by prefix.
file(GLOB core_extra_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_core_*.cpp)
target_sources(sharc_core_tests PRIVATE ${core_extra_tests})
target_link_libraries(sharc_core_tests PRIVATE sharc_core GTest::gtest_main sharc_warnings)
target_include_directories(sharc_core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
gtest_discover_tests(sharc_core_tests DISCOVERY_TIMEOUT 60)

if(SHARC_BUILD_TOOLS)
  # One test binary per layer; files are picked up by prefix: test_io_*, test_learn_*, test_sim_*,
  # test_web_*.
  foreach(layer io learn sim web)
    file(GLOB layer_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_${layer}_*.cpp)
    if(layer_tests)
      add_executable(sharc_${layer}_tests ${layer_tests})
      target_link_libraries(sharc_${layer}_tests PRIVATE sharc_${layer} GTest::gtest_main sharc_warnings)
      target_include_directories(sharc_${layer}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
      target_compile_definitions(sharc_${layer}_tests PRIVATE SHARC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                 SHARC_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
      gtest_discover_tests(sharc_${layer}_tests DISCOVERY_TIMEOUT 120)
    endif()
  endforeach()

  add_test(NAME cli_replay COMMAND ${CMAKE_COMMAND} -DSHARC=$<TARGET_FILE:sharc>
           -DSRC=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_replay
           -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_replay.cmake)
endif()

if(SHARC_BUILD_EXAMPLES)
  add_test(NAME example_01_free_motion COMMAND example_01_free_motion)
endif()

add_test(NAME install_consumer COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSRC=${PROJECT_SOURCE_DIR}
         -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.cmake)

if(SHARC_BUILD_TOOLS)
  # generate -> train -> evaluate -> cv on a tiny dataset, and the learning commands' error paths.
  add_test(NAME cli_learn COMMAND ${CMAKE_COMMAND} -DSHARC=$<TARGET_FILE:sharc>
           -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_learn -P ${CMAKE_CURRENT_SOURCE_DIR}/test_learn_cli.cmake)
endif()

if(SHARC_BUILD_TOOLS)
  # The shipped model is what its script gives from the current simulator and controller (about 3 s).
  add_test(NAME default_model_reproduces COMMAND ${CMAKE_COMMAND} -DSHARC=$<TARGET_FILE:sharc> -DSRC=${PROJECT_SOURCE_DIR}
           -DWORK=${CMAKE_CURRENT_BINARY_DIR}/default_model -P ${CMAKE_CURRENT_SOURCE_DIR}/default_model_reproduces.cmake)
endif()

if(SHARC_BUILD_TOOLS)
  # sharc latency --json: the percentile keys exist, are positive and ordered (shape only, not speed).
  add_test(NAME cli_latency COMMAND ${CMAKE_COMMAND} -DSHARC=$<TARGET_FILE:sharc>
           -P ${PROJECT_SOURCE_DIR}/bench/check_latency_json.cmake)
  # Without models/default.json: the built-in model of the same size, and the table says so.
  add_test(NAME cli_latency_builtin COMMAND ${CMAKE_COMMAND} -DSHARC=$<TARGET_FILE:sharc> -DSRC=${PROJECT_SOURCE_DIR}
           -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_latency_builtin -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_latency_builtin.cmake)
endif()

# config/default.yaml and docs/PARAMETERS.md against the parameter tables; a partial file gives the defaults.
if(SHARC_BUILD_TOOLS)
  add_test(NAME cli_config COMMAND ${CMAKE_COMMAND} -DSHARC=$<TARGET_FILE:sharc> -DSRC=${PROJECT_SOURCE_DIR}
           -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_config -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_config.cmake)
endif()

# --version, `sharc: error:` usage errors with exit 2, defaults in --help, runs with other options in their own folder.
if(SHARC_BUILD_TOOLS)
  add_test(NAME cli_conventions COMMAND ${CMAKE_COMMAND} -DSHARC=$<TARGET_FILE:sharc>
           -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_conventions -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_conventions.cmake)
endif()

# Hostile files through the CLI: exit code 2, a located message, no output left behind.
if(SHARC_BUILD_TOOLS)
  add_test(NAME cli_hostile COMMAND ${CMAKE_COMMAND} -DSHARC=$<TARGET_FILE:sharc> -DSRC=${PROJECT_SOURCE_DIR}
           -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_hostile -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_hostile.cmake)
endif()

# The browser page (web/, scripts/build_web.sh): the WebAssembly build against `sharc replay` under Node,
# and the page in headless Chromium. Both skip (exit code 77, with the reason) where emscripten or
# Chromium is not installed; both fail where emscripten is but the page was not built.
if(SHARC_BUILD_TOOLS)
  find_program(SHARC_NODE node)
  find_program(SHARC_EMXX em++)
  if(SHARC_NODE)
    add_test(NAME web_replay_equivalence
             COMMAND ${SHARC_NODE} ${PROJECT_SOURCE_DIR}/web/test/replay_equivalence.mjs
                     --wasm ${PROJECT_BINARY_DIR}/web-wasm/sharc_node.js --sharc $<TARGET_FILE:sharc>
                     --stream ${PROJECT_SOURCE_DIR}/data/sample_stream.csv
                     --config ${PROJECT_SOURCE_DIR}/config/default.yaml --model ${PROJECT_SOURCE_DIR}/models/default.json
                     --work ${CMAKE_CURRENT_BINARY_DIR}/web_replay --emscripten "${SHARC_EMXX}")
    add_test(NAME web_browser
             COMMAND ${SHARC_NODE} ${PROJECT_SOURCE_DIR}/web/test/browser_test.mjs --site ${PROJECT_BINARY_DIR}/web
                     --node-modules ${PROJECT_BINARY_DIR}/web-node/node_modules --chromium /usr/bin/chromium
                     --emscripten "${SHARC_EMXX}")
    set_tests_properties(web_replay_equivalence web_browser PROPERTIES SKIP_RETURN_CODE 77)
    # Alone: it measures frame times and drives a mouse in real time.
    set_tests_properties(web_browser PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
  else()
    foreach(t web_replay_equivalence web_browser)
      add_test(NAME ${t} COMMAND ${CMAKE_COMMAND} -E echo "SKIPPED: node not found (scripts/setup.sh installs Node.js)")
      set_tests_properties(${t} PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED")
    endforeach()
  endif()
endif()

# No function in src/ or apps/ longer than 80 lines (clang-tidy's readability-function-size, over this
# build's compile_commands.json), except those scripts/function_size_allowlist.txt names. Also a target:
# `cmake --build build --target check_function_size`. Label `lint`: it runs clang-tidy on every file
# (minutes on two cores), `ctest -LE lint` leaves it out.
find_program(SHARC_CLANG_TIDY clang-tidy-14)
if(SHARC_CLANG_TIDY)
  add_test(NAME function_size COMMAND ${CMAKE_COMMAND} -E env CLANG_TIDY=${SHARC_CLANG_TIDY}
           ${PROJECT_SOURCE_DIR}/scripts/check_function_size.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(function_size PROPERTIES LABELS lint TIMEOUT 1800)
  add_custom_target(check_function_size
    COMMAND ${CMAKE_COMMAND} -E env CLANG_TIDY=${SHARC_CLANG_TIDY}
            ${PROJECT_SOURCE_DIR}/scripts/check_function_size.sh ${PROJECT_BINARY_DIR}
    USES_TERMINAL COMMENT "clang-tidy readability-function-size over src/ and apps/")
else()
  add_test(NAME function_size COMMAND ${CMAKE_COMMAND} -E echo "SKIPPED: clang-tidy-14 not found (scripts/setup.sh installs it)")
  set_tests_properties(function_size PROPERTIES LABELS lint SKIP_REGULAR_EXPRESSION "SKIPPED")
endif()
