# libFuzzer targets for the three file parsers and the real-time core. Built only with SHARC_BUILD_FUZZERS=ON and
# clang; scripts/fuzz.sh configures a separate build-fuzz directory and runs them.
#
# The parsers and the core are compiled again here, instrumented for coverage and the sanitizers, so
# the fuzzers see their branches; nothing outside this directory changes.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "SHARC_BUILD_FUZZERS needs clang (libFuzzer); compiler is ${CMAKE_CXX_COMPILER_ID}: fuzzers skipped")
  return()
endif()

find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

set(SHARC_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

file(GLOB sharc_fuzz_core_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/core/*.cpp)
add_library(sharc_fuzz_parsers STATIC
  ${sharc_fuzz_core_sources}
  ${PROJECT_SOURCE_DIR}/src/io/atomic_file.cpp
  ${PROJECT_SOURCE_DIR}/src/io/config_yaml.cpp
  ${PROJECT_SOURCE_DIR}/src/io/csv.cpp
  ${PROJECT_SOURCE_DIR}/src/io/error.cpp
  ${PROJECT_SOURCE_DIR}/src/io/model_json.cpp
  ${PROJECT_SOURCE_DIR}/src/io/replay.cpp)
target_compile_features(sharc_fuzz_parsers PUBLIC cxx_std_20)
target_include_directories(sharc_fuzz_parsers PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(sharc_fuzz_parsers PUBLIC Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json)
target_compile_options(sharc_fuzz_parsers PUBLIC ${SHARC_FUZZ_SANITIZERS} PRIVATE -fsanitize=fuzzer-no-link)
target_link_options(sharc_fuzz_parsers PUBLIC ${SHARC_FUZZ_SANITIZERS})

foreach(parser csv yaml model)
  add_executable(fuzz_${parser} fuzz_${parser}.cpp)
  target_compile_options(fuzz_${parser} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${parser} PRIVATE -fsanitize=fuzzer)
  target_compile_options(fuzz_${parser} PRIVATE -Wall -Wextra)
  target_link_libraries(fuzz_${parser} PRIVATE sharc_fuzz_parsers)
endforeach()

# The core: operation sequences on one Controller, checked against the envelope (tests/envelope_monitor.hpp).
add_executable(fuzz_core fuzz_core.cpp)
target_compile_options(fuzz_core PRIVATE -fsanitize=fuzzer -Wall -Wextra)
target_link_options(fuzz_core PRIVATE -fsanitize=fuzzer)
target_include_directories(fuzz_core PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(fuzz_core PRIVATE sharc_fuzz_parsers)
