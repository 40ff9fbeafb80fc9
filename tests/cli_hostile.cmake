# `sharc replay` on hostile files: every malformed configuration, model or stream must end
# with exit code 2, a message naming the file and the place, and no output file (nor its temporary)
# left behind; an existing output file must survive untouched.
#   cmake -DSHARC=<sharc binary> -DSRC=<source dir> -DWORK=<scratch dir> -P cli_hostile.cmake
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
set(failures "")

set(good_stream "t,x,y,z,fx,fy,fz\n0,0.5,0,0.3,0,0,0\n0.001,0.5,0,0.3,1,0,0\n0.002,0.5,0,0.3,2,0,0\n")
file(WRITE ${WORK}/good.csv "${good_stream}")
set(good_layers [=["layers": [{"activation": "tanh", "weights": [[1, 0, 0], [0, 1, 0]], "bias": [0, 0]},
                              {"activation": "linear", "weights": [[1, -1], [-1, 1]], "bias": [0, 0]}]]=])
set(good_head [=["class_names": ["coinciding", "opposite"], "feature_names": ["force_norm", "angle", "distance"],
                "input_mean": [0, 0, 0], "input_std": [1, 1, 1]]=])
file(WRITE ${WORK}/good.json "{${good_head}, ${good_layers}}\n")

# run(<name> <expected-stderr-regex> <replay arguments...>): runs replay with --out <name>.out.csv.
function(expect_refused name regex)
  set(out ${WORK}/${name}.out.csv)
  execute_process(COMMAND ${SHARC} replay ${ARGN} --out ${out}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
  string(STRIP "${stderr}" stderr)
  set(problems "")
  if(NOT rc EQUAL 2)
    list(APPEND problems "exit code ${rc}, expected 2")
  endif()
  if(NOT stderr MATCHES "^sharc: error: ${regex}")
    list(APPEND problems "message '${stderr}' does not match '${regex}'")
  endif()
  file(GLOB leftovers ${out} ${out}.tmp.*)
  if(leftovers)
    list(APPEND problems "left behind: ${leftovers}")
  endif()
  if(problems)
    set(failures "${failures}\n  ${name}: ${problems}" PARENT_SCOPE)
  endif()
endfunction()

# A good run first, so that the refusals below cannot pass because replay is broken altogether.
execute_process(COMMAND ${SHARC} replay --config ${SRC}/config/default.yaml --model ${WORK}/good.json
                        --input ${WORK}/good.csv --out ${WORK}/good.out.csv
                RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
if(NOT rc EQUAL 0 OR NOT EXISTS ${WORK}/good.out.csv)
  message(FATAL_ERROR "the good replay failed (${rc}): ${stdout} ${stderr}")
endif()

set(model_free --no-model --input ${WORK}/good.csv)
set(with_good_config --config ${SRC}/config/default.yaml)

# ---- configurations --------------------------------------------------------------------------------
file(WRITE ${WORK}/syntax.yaml "safety:\n  force_limit: [140\n")
expect_refused(config_syntax "[^ ]*syntax.yaml:[0-9]+:[0-9]+: YAML syntax" --config ${WORK}/syntax.yaml ${model_free})
file(WRITE ${WORK}/unknown_key.yaml "safety:\n  force_limt: 140\n")
expect_refused(config_unknown_key "[^ ]*unknown_key.yaml:2:3: safety.force_limt: unknown key"
               --config ${WORK}/unknown_key.yaml ${model_free})
file(WRITE ${WORK}/unknown_section.yaml "safty:\n  force_limit: 140\n")
expect_refused(config_unknown_section "[^ ]*unknown_section.yaml:1:1: safty: unknown section"
               --config ${WORK}/unknown_section.yaml ${model_free})
file(WRITE ${WORK}/wrong_type.yaml "motion:\n  omega: fast\n")
expect_refused(config_wrong_type "[^ ]*wrong_type.yaml:2:10: motion.omega: 'fast' is not a number"
               --config ${WORK}/wrong_type.yaml ${model_free})
file(WRITE ${WORK}/out_of_range.yaml "safety:\n  force_limit: -140\n")
expect_refused(config_out_of_range "[^ ]*out_of_range.yaml:2:16: safety.force_limit: must be > 0"
               --config ${WORK}/out_of_range.yaml ${model_free})
file(WRITE ${WORK}/release.yaml "safety:\n  force_limit: 140\n  release_force: 150\n")
expect_refused(config_release_above_limit "[^ ]*release.yaml:3:[0-9]+: safety.release_force: must be below"
               --config ${WORK}/release.yaml ${model_free})
file(WRITE ${WORK}/duplicate.yaml "safety:\n  force_limit: 100\n  force_limit: 1000\n")
expect_refused(config_duplicate_key "[^ ]*duplicate.yaml:3:3: safety.force_limit: duplicate key"
               --config ${WORK}/duplicate.yaml ${model_free})
file(WRITE ${WORK}/class_index.yaml
     "intention:\n  behaviours:\n    x: opposite\n    \"x[abc]\": opposite\n    \"x[abc]\": opposite\n")
expect_refused(config_class_name_with_index "[^ ]*class_index.yaml:5:[0-9]+: intention.behaviours.x\\[abc\\]: duplicate"
               --config ${WORK}/class_index.yaml ${model_free})
file(MAKE_DIRECTORY ${WORK}/a_directory)
expect_refused(config_directory "[^ ]*a_directory: is a directory" --config ${WORK}/a_directory ${model_free})
expect_refused(config_missing "[^ ]*missing.yaml: cannot open for reading" --config ${WORK}/missing.yaml ${model_free})

# ---- models ----------------------------------------------------------------------------------------
set(model_run ${with_good_config} --input ${WORK}/good.csv --model)
file(WRITE ${WORK}/bad_bias.json [=[{"class_names": ["coinciding", "opposite"], "input_mean": [0, 0, 0], "input_std": [1, 1, 1],
 "layers": [{"activation": "linear", "weights": [[1, 0, 0], [0, 1, 0]], "bias": [0, 0, 0]}]}]=])
expect_refused(model_wrong_size "[^ ]*bad_bias.json: layers\\[0\\].bias: has 3 values, expected 2" ${model_run} ${WORK}/bad_bias.json)
file(WRITE ${WORK}/four_inputs.json [=[{"class_names": ["coinciding", "opposite"], "input_mean": [0, 0, 0, 0],
 "input_std": [1, 1, 1, 1], "layers": [{"activation": "linear", "weights": [[1, 0, 0, 0], [0, 1, 0, 0]], "bias": [0, 0]}]}]=])
expect_refused(model_four_inputs "[^ ]*four_inputs.json: layers\\[0\\].weights: the model reads 4 inputs"
               ${model_run} ${WORK}/four_inputs.json)
file(WRITE ${WORK}/overflow.json "{${good_head}, \"layers\": [{\"activation\": \"linear\", \"weights\": [[1e999, 0, 0], [0, 1, 0]], \"bias\": [0, 0]}]}")
expect_refused(model_overflow "[^ ]*overflow.json" ${model_run} ${WORK}/overflow.json)
file(WRITE ${WORK}/nan.json "{${good_head}, \"layers\": [{\"activation\": \"linear\", \"weights\": [[NaN, 0, 0], [0, 1, 0]], \"bias\": [0, 0]}]}")
expect_refused(model_nan "[^ ]*nan.json:[0-9]+:[0-9]+: JSON syntax error" ${model_run} ${WORK}/nan.json)
file(WRITE ${WORK}/missing_field.json [=[{"class_names": ["coinciding", "opposite"], "input_mean": [0, 0, 0], "layers": []}]=])
expect_refused(model_missing_field "[^ ]*missing_field.json: input_std: missing" ${model_run} ${WORK}/missing_field.json)
string(REPEAT ",[0]" 999999 many_rows)
file(WRITE ${WORK}/huge.json "{\"class_names\": [\"coinciding\", \"opposite\"], \"input_mean\": [0], \"input_std\": [1], \"layers\": [{\"activation\": \"linear\", \"bias\": [0], \"weights\": [[0]${many_rows}]}]}")
expect_refused(model_million_rows "[^ ]*huge.json: layers\\[0\\].weights: expected 1 to 4096 rows" ${model_run} ${WORK}/huge.json)
file(WRITE ${WORK}/wrong_type.json "{${good_head}, \"layers\": [{\"activation\": \"linear\", \"weights\": [[\"1\", 0, 0], [0, 1, 0]], \"bias\": [0, 0]}]}")
expect_refused(model_wrong_type "[^ ]*wrong_type.json: layers\\[0\\].weights\\[0\\]\\[0\\]: expected a number"
               ${model_run} ${WORK}/wrong_type.json)
string(REPLACE "\"force_norm\", \"angle\", \"distance\"" "\"force_norm\", \"distance\", \"angle\"" swapped_head "${good_head}")
file(WRITE ${WORK}/swapped.json "{${swapped_head}, ${good_layers}}\n")
expect_refused(model_swapped_features "[^ ]*swapped.json: feature_names: \\[force_norm, distance, angle\\], but sharc models read"
               ${model_run} ${WORK}/swapped.json)
file(READ ${WORK}/good.json good_model)
string(SUBSTRING "${good_model}" 0 150 truncated)
file(WRITE ${WORK}/truncated.json "${truncated}")
expect_refused(model_truncated "[^ ]*truncated.json:[0-9]+:[0-9]+: JSON syntax error" ${model_run} ${WORK}/truncated.json)
file(WRITE ${WORK}/empty.json "")
expect_refused(model_empty "[^ ]*empty.json:1:1: JSON syntax error" ${model_run} ${WORK}/empty.json)
expect_refused(model_directory "[^ ]*a_directory: is a directory" ${model_run} ${WORK}/a_directory)

# ---- streams ---------------------------------------------------------------------------------------
set(stream_run ${with_good_config} --no-model --input)
file(WRITE ${WORK}/columns.csv "t,x,y,z,fx,fy\n0,0.5,0,0.3,0,0\n")
expect_refused(csv_missing_column "[^ ]*columns.csv:1:1: missing required column 'fz'" ${stream_run} ${WORK}/columns.csv)
file(WRITE ${WORK}/extra_column.csv "t,x,y,z,fx,fy,fz,speed\n0,0.5,0,0.3,0,0,0,1\n")
expect_refused(csv_extra_column "[^ ]*extra_column.csv:1:18: unexpected column 'speed'" ${stream_run} ${WORK}/extra_column.csv)
file(WRITE ${WORK}/short_row.csv "t,x,y,z,fx,fy,fz\n0,0.5,0,0.3,0,0\n")
expect_refused(csv_short_row "[^ ]*short_row.csv:2:1: expected 7 values, found 6" ${stream_run} ${WORK}/short_row.csv)
file(WRITE ${WORK}/nonnumber.csv "t,x,y,z,fx,fy,fz\n0,0.5,0,0.3,0,0,0\n0.001,0.5,0,0.3,zero,0,0\n")
expect_refused(csv_non_number "[^ ]*nonnumber.csv:3:17: column 'fx': 'zero' is not a number" ${stream_run} ${WORK}/nonnumber.csv)
file(WRITE ${WORK}/nonfinite.csv "t,x,y,z,fx,fy,fz\n0,0.5,0,0.3,0,0,0\n0.001,0.5,0,0.3,nan,0,0\n")
expect_refused(csv_non_finite "[^ ]*nonfinite.csv:3:17: column 'fx': value is not finite" ${stream_run} ${WORK}/nonfinite.csv)
file(WRITE ${WORK}/empty.csv "")
expect_refused(csv_empty "[^ ]*empty.csv: empty file: no header line" ${stream_run} ${WORK}/empty.csv)
file(WRITE ${WORK}/header_only.csv "t,x,y,z,fx,fy,fz\n")
expect_refused(csv_header_only "[^ ]*header_only.csv:1: no data rows after the header" ${stream_run} ${WORK}/header_only.csv)
string(REPEAT "0" 70000 zeros)
file(WRITE ${WORK}/long_line.csv "t,x,y,z,fx,fy,fz\n0,0.5,0,0.3,0,0,0\n0.001,0.5,0,0.3,0,0,${zeros}\n")
expect_refused(csv_long_line "[^ ]*long_line.csv:3:1: line longer than 65536 bytes" ${stream_run} ${WORK}/long_line.csv)
# CMake strings cannot hold a NUL byte; printf writes one.
execute_process(COMMAND printf "t,x,y,z,fx,fy,fz\\n0,0.5,0,0.3,0,0,0\\n0.001,0.5,0\\000,0.3,0,0,0\\n"
                OUTPUT_FILE ${WORK}/nul.csv)
expect_refused(csv_nul_byte "[^ ]*nul.csv:3:12: NUL byte in text" ${stream_run} ${WORK}/nul.csv)
file(WRITE ${WORK}/time.csv "t,x,y,z,fx,fy,fz\n0,0.5,0,0.3,0,0,0\n0.001,0.5,0,0.3,0,0,0\n0.001,0.5,0,0.3,0,0,0\n")
expect_refused(csv_time_not_increasing "[^ ]*time.csv:4:1: t must increase strictly" ${stream_run} ${WORK}/time.csv)
file(WRITE ${WORK}/time_back.csv "t,x,y,z,fx,fy,fz\n0,0.5,0,0.3,0,0,0\n0.002,0.5,0,0.3,0,0,0\n0.001,0.5,0,0.3,0,0,0\n")
expect_refused(csv_time_backwards "[^ ]*time_back.csv:4:1: t must increase strictly" ${stream_run} ${WORK}/time_back.csv)
expect_refused(csv_directory "[^ ]*a_directory: is a directory" ${stream_run} ${WORK}/a_directory)

# ---- an existing result survives a failed run --------------------------------------------------------
file(WRITE ${WORK}/keep.csv "previous result\n")
execute_process(COMMAND ${SHARC} replay ${stream_run} ${WORK}/nonnumber.csv --out ${WORK}/keep.csv
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
file(READ ${WORK}/keep.csv kept)
file(GLOB leftovers ${WORK}/keep.csv.tmp.*)
if(NOT rc EQUAL 2 OR NOT kept STREQUAL "previous result\n" OR leftovers)
  set(failures "${failures}\n  existing_output: exit ${rc}, content '${kept}', leftovers '${leftovers}'")
endif()

if(failures)
  message(FATAL_ERROR "sharc replay accepted or mishandled hostile input:${failures}")
endif()
