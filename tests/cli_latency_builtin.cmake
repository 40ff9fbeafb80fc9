# `sharc latency` where no models/default.json is found times the built-in random-weight 3-25-4 model,
# and says so.
#   cmake -DSHARC=<sharc binary> -DSRC=<source dir> -DWORK=<scratch dir> -P cli_latency_builtin.cmake
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/config)
file(COPY ${SRC}/config/default.yaml DESTINATION ${WORK}/config)
execute_process(COMMAND ${CMAKE_COMMAND} -E env SHARC_DATA_DIR=${WORK}
                        ${SHARC} latency --steps 2000 --warmup 10 --targets 3 --json
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "sharc latency without a bundled model: exit ${rc}: ${err}")
endif()
string(JSON builtin GET "${out}" model_builtin_random)
string(JSON steps GET "${out}" steps)
string(JSON model GET "${out}" model)
if(NOT builtin OR NOT steps EQUAL 2000 OR NOT model MATCHES "^built-in 3-25-4 random-weight model")
  message(FATAL_ERROR "expected 2000 steps of the built-in model, got: ${out}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E env SHARC_DATA_DIR=${WORK}
                        ${SHARC} latency --steps 2000 --warmup 10 --targets 3
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "timing is representative \\(same size\\); the controller's decisions are not")
  message(FATAL_ERROR "the table must say the model is the built-in one: exit ${rc}: ${out}${err}")
endif()
