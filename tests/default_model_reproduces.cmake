# scripts/train_default_model.sh must still give models/default.json: the training data go through the
# real controller and the simulated operator, so a change to either changes the shipped model's
# inputs, and the model has to be retrained (and its figures in docs/LEARNING.md re-measured) with it.
# Run by CTest as
#   cmake -DSHARC=<sharc binary> -DSRC=<source dir> -DWORK=<scratch dir> -P default_model_reproduces.cmake
cmake_minimum_required(VERSION 3.22)
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
execute_process(COMMAND ${CMAKE_COMMAND} -E env SHARC=${SHARC} WORK=${WORK} OUT=${WORK}/default.json
                        bash ${SRC}/scripts/train_default_model.sh
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "scripts/train_default_model.sh: exit ${rc}\n${out}\n${err}")
endif()
file(READ "${SRC}/models/default.json" shipped)
file(READ "${WORK}/default.json" retrained)
foreach(key class_names feature_names input_mean input_std layers)
  string(JSON a GET "${shipped}" ${key})
  string(JSON b GET "${retrained}" ${key})
  if(NOT a STREQUAL b)
    message(FATAL_ERROR "models/default.json is not what scripts/train_default_model.sh gives now ('${key}' "
                        "differs): the generator, the controller or the trainer changed. Retrain it "
                        "(scripts/train_default_model.sh) and re-measure its figures (docs/LEARNING.md, section 4).")
  endif()
endforeach()
string(JSON fa GET "${shipped}" provenance data_fnv1a64)
string(JSON fb GET "${retrained}" provenance data_fnv1a64)
if(NOT fa STREQUAL fb)
  message(FATAL_ERROR "same weights, but the training data's fingerprints differ: ${fa} against ${fb}")
endif()
message(STATUS "scripts/train_default_model.sh reproduces models/default.json (data ${fb})")
