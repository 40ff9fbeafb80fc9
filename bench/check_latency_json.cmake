# CTest cli_latency: `sharc latency --steps 20000 --json` prints one JSON object whose percentile keys
# exist, are positive and are ordered p50 <= p99 <= p99.9 <= max. (Only the shape: speed is measured
# by the benchmarks, never asserted, the machine being shared.)
#   cmake -DSHARC=<path to sharc> -P check_latency_json.cmake
execute_process(COMMAND ${SHARC} latency --steps 20000 --json
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "sharc latency exited with ${rc}: ${err}")
endif()
set(previous 0)
foreach(key p50_ns p99_ns p999_ns max_ns)
  string(JSON value ERROR_VARIABLE json_error GET "${out}" ${key})
  if(json_error)
    message(FATAL_ERROR "sharc latency --json: ${json_error}\noutput: ${out}")
  endif()
  if(NOT value GREATER 0)
    message(FATAL_ERROR "${key} = ${value} is not positive\noutput: ${out}")
  endif()
  if(value LESS previous)
    message(FATAL_ERROR "${key} = ${value} is below the previous percentile ${previous}\noutput: ${out}")
  endif()
  set(previous ${value})
endforeach()
message(STATUS "sharc latency --json: ${out}")
