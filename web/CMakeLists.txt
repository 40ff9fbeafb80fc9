# The WebAssembly build of sharc (scripts/build_web.sh configures it with emcmake): the core's sources
# unchanged, the model reader, the ideal plant, the simulated operator and the page's session, linked
# twice with web/bindings.cpp:
#   ${SHARC_WEB_OUT}/sharc.js + sharc.wasm   for the page (loaded over HTTP by index.html)
#   sharc_node.js                            one file with the wasm inside (SINGLE_FILE), for Node tests
# Both embed the bundle: config/default.yaml as JSON (SHARC_CONFIG_JSON, from `sharc config --json`) and
# models/default.json.
cmake_minimum_required(VERSION 3.22)
project(sharc_web LANGUAGES CXX)

if(NOT EMSCRIPTEN)
  message(FATAL_ERROR "web/ is the WebAssembly build: configure it with emcmake (scripts/build_web.sh)")
endif()

set(SHARC_CONFIG_JSON "" CACHE FILEPATH "config/default.yaml as JSON, written by `sharc config --json`")
set(SHARC_WEB_OUT "${CMAKE_BINARY_DIR}/site" CACHE PATH "where the page's static files go")
option(SHARC_WERROR "Treat warnings as errors" OFF)
if(NOT EXISTS "${SHARC_CONFIG_JSON}")
  message(FATAL_ERROR "SHARC_CONFIG_JSON='${SHARC_CONFIG_JSON}' does not exist")
endif()
get_filename_component(SHARC_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

# Header-only dependencies, from Debian's packages: Eigen has a folder of its own; nlohmann-json lives
# in /usr/include beside the host's C library headers, which must not be seen by em++, so it gets one.
set(deps ${CMAKE_BINARY_DIR}/deps/include)
file(MAKE_DIRECTORY ${deps})
if(NOT EXISTS ${deps}/nlohmann)
  file(CREATE_LINK /usr/include/nlohmann ${deps}/nlohmann SYMBOLIC)
endif()

# The whole core, as the native sharc_core has it; of the layers above, what the page uses.
file(GLOB core_sources CONFIGURE_DEPENDS ${SHARC_ROOT}/src/core/*.cpp)
add_library(sharc_web_objects STATIC
  ${core_sources}
  ${SHARC_ROOT}/src/io/atomic_file.cpp
  ${SHARC_ROOT}/src/io/config_json.cpp
  ${SHARC_ROOT}/src/io/error.cpp
  ${SHARC_ROOT}/src/io/model_json.cpp
  ${SHARC_ROOT}/src/sim/interface.cpp
  ${SHARC_ROOT}/src/sim/operator.cpp
  ${SHARC_ROOT}/src/sim/plant.cpp
  ${SHARC_ROOT}/src/web/session.cpp)
target_include_directories(sharc_web_objects PUBLIC ${SHARC_ROOT}/include ${SHARC_ROOT}/src)
target_include_directories(sharc_web_objects SYSTEM PUBLIC /usr/include/eigen3 ${deps})
# -fexceptions: the configuration and model readers throw (ConfigError, InputError) and the bindings
# catch them to show their text; emscripten's default would abort on the first throw. The control
# cycle itself is noexcept and throws nothing.
target_compile_options(sharc_web_objects PUBLIC -fexceptions -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion $<$<BOOL:${SHARC_WERROR}>:-Werror>)
set_source_files_properties(${SHARC_ROOT}/src/core/features.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)

set(bundle_flags
  "SHELL:--embed-file ${SHARC_CONFIG_JSON}@/bundle/config.json"
  "SHELL:--embed-file ${SHARC_ROOT}/models/default.json@/bundle/default.json")
set(common_link_flags --bind -fexceptions -sALLOW_MEMORY_GROWTH=1 -sMODULARIZE=1 -sEXPORT_NAME=createSharc
    ${bundle_flags})

add_executable(sharc_page ${CMAKE_CURRENT_SOURCE_DIR}/bindings.cpp)
target_link_libraries(sharc_page PRIVATE sharc_web_objects)
target_link_options(sharc_page PRIVATE ${common_link_flags} -sENVIRONMENT=web)
set_target_properties(sharc_page PROPERTIES OUTPUT_NAME sharc SUFFIX ".js"
                      RUNTIME_OUTPUT_DIRECTORY ${SHARC_WEB_OUT})
set_property(TARGET sharc_page APPEND PROPERTY LINK_DEPENDS ${SHARC_CONFIG_JSON} ${SHARC_ROOT}/models/default.json)

add_executable(sharc_node ${CMAKE_CURRENT_SOURCE_DIR}/bindings.cpp)
target_link_libraries(sharc_node PRIVATE sharc_web_objects)
target_link_options(sharc_node PRIVATE ${common_link_flags} -sENVIRONMENT=node -sSINGLE_FILE=1)
set_target_properties(sharc_node PROPERTIES SUFFIX ".js" RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
set_property(TARGET sharc_node APPEND PROPERTY LINK_DEPENDS ${SHARC_CONFIG_JSON} ${SHARC_ROOT}/models/default.json)

# The page's own files, copied beside sharc.js on every build.
set(page_files index.html app.js style.css)
set(page_outputs)
foreach(f ${page_files})
  add_custom_command(OUTPUT ${SHARC_WEB_OUT}/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/page/${f} ${SHARC_WEB_OUT}/${f}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/page/${f})
  list(APPEND page_outputs ${SHARC_WEB_OUT}/${f})
endforeach()
add_custom_target(sharc_page_files ALL DEPENDS ${page_outputs})
