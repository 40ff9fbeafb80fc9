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
  test_property.cpp)
target_link_libraries(sharc_core_tests PRIVATE sharc_core GTest::gtest_main sharc_warnings)
gtest_discover_tests(sharc_core_tests DISCOVERY_TIMEOUT 60)

if(SHARC_BUILD_TOOLS)
  add_executable(sharc_io_tests test_csv.cpp test_config.cpp test_model_json.cpp)
  target_link_libraries(sharc_io_tests PRIVATE sharc_io GTest::gtest_main sharc_warnings)
  target_compile_definitions(sharc_io_tests PRIVATE SHARC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(sharc_io_tests DISCOVERY_TIMEOUT 60)

  add_test(NAME cli_replay COMMAND ${CMAKE_COMMAND} -DSHARC=$<TARGET_FILE:sharc>
           -DSRC=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_replay
           -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_replay.cmake)
endif()

if(SHARC_BUILD_EXAMPLES)
  add_test(NAME example_01_free_motion COMMAND example_01_free_motion)
endif()

add_test(NAME install_consumer COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSRC=${PROJECT_SOURCE_DIR}
         -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.cmake)
