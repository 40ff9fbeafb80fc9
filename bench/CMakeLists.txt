# sharc_bench: the Google Benchmark suite (docs/PERFORMANCE.md). Every bench/*.cpp is part of it.
# References measured in the same run: OpenCV's ANN_MLP (optional; without it those benchmarks are not
# compiled). The closed-loop and training benchmarks need the tool layers (SHARC_BUILD_TOOLS).
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "sharc: Google Benchmark not found; sharc_bench is not built")
  return()
endif()

# Debian ships OpenCV's ml and core libraries without OpenCVConfig.cmake unless libopencv-dev is
# installed, so fall back to finding the libraries and the header directly.
find_package(OpenCV QUIET COMPONENTS core ml)
if(OpenCV_FOUND)
  set(SHARC_BENCH_OPENCV_LIBS opencv_core opencv_ml)
  set(SHARC_BENCH_OPENCV_INCLUDES ${OpenCV_INCLUDE_DIRS})
else()
  find_path(SHARC_OPENCV_INCLUDE_DIR opencv2/ml.hpp PATH_SUFFIXES opencv4)
  find_library(SHARC_OPENCV_CORE_LIBRARY opencv_core)
  find_library(SHARC_OPENCV_ML_LIBRARY opencv_ml)
  if(SHARC_OPENCV_INCLUDE_DIR AND SHARC_OPENCV_CORE_LIBRARY AND SHARC_OPENCV_ML_LIBRARY)
    set(OpenCV_FOUND TRUE)
    set(SHARC_BENCH_OPENCV_LIBS ${SHARC_OPENCV_ML_LIBRARY} ${SHARC_OPENCV_CORE_LIBRARY})
    set(SHARC_BENCH_OPENCV_INCLUDES ${SHARC_OPENCV_INCLUDE_DIR})
  endif()
endif()

file(GLOB SHARC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(sharc_bench ${SHARC_BENCH_SOURCES})
target_include_directories(sharc_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(sharc_bench PRIVATE SHARC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(sharc_bench PRIVATE sharc_core benchmark::benchmark sharc_warnings)
if(TARGET sharc_sim)
  target_link_libraries(sharc_bench PRIVATE sharc_sim sharc_learn sharc_io)
  target_compile_definitions(sharc_bench PRIVATE SHARC_BENCH_HAVE_TOOLS=1)
endif()

# A fixed number of update() calls on the benchmark's closed loop, for callgrind's instruction counts
# (a deterministic figure on a loaded machine; docs/PERFORMANCE.md).
add_executable(sharc_update_cycles cycles/update_cycles.cpp)
target_include_directories(sharc_update_cycles PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(sharc_update_cycles PRIVATE SHARC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(sharc_update_cycles PRIVATE sharc_core sharc_warnings)
if(TARGET sharc_sim)
  target_link_libraries(sharc_update_cycles PRIVATE sharc_sim sharc_learn sharc_io)
  target_compile_definitions(sharc_update_cycles PRIVATE SHARC_BENCH_HAVE_TOOLS=1)
endif()
if(OpenCV_FOUND)
  message(STATUS "sharc: benchmarking against OpenCV's ANN_MLP (${SHARC_BENCH_OPENCV_LIBS})")
  target_include_directories(sharc_bench SYSTEM PRIVATE ${SHARC_BENCH_OPENCV_INCLUDES})
  target_link_libraries(sharc_bench PRIVATE ${SHARC_BENCH_OPENCV_LIBS})
  target_compile_definitions(sharc_bench PRIVATE SHARC_BENCH_HAVE_OPENCV=1)
else()
  message(STATUS "sharc: OpenCV ml not found; the OpenCV reference benchmarks are skipped")
endif()

# Side by side with the paper authors' pipeline on the same data and splits (docs/LEARNING.md).
if(OpenCV_FOUND AND TARGET sharc_learn)
  add_executable(sharc_compare_opencv compare/compare_opencv.cpp)
  target_include_directories(sharc_compare_opencv SYSTEM PRIVATE ${SHARC_BENCH_OPENCV_INCLUDES})
  target_link_libraries(sharc_compare_opencv PRIVATE sharc_learn CLI11::CLI11 ${SHARC_BENCH_OPENCV_LIBS} sharc_warnings)
endif()
