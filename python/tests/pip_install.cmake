# The second documented way to install the package: pip into a venv, with no network and no build of
# its own (Debian's setuptools and wheel; numpy from the system site-packages). Then import it from
# another directory and replay the sample stream.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
execute_process(COMMAND ${PYTHON} -m venv --system-site-packages ${WORK}/venv RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "venv failed (${rc}): ${err}")
endif()
execute_process(COMMAND ${WORK}/venv/bin/pip install --no-build-isolation --no-index --no-cache-dir ${PACKAGE}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "Successfully installed sharc")
  message(FATAL_ERROR "pip install failed (${rc}): ${out} ${err}")
endif()
execute_process(COMMAND ${WORK}/venv/bin/python -c
                "import sharc; out = sharc.Controller(None, sharc.Model.default()).replay(sharc.read_stream(sharc.data_path('data/sample_stream.csv'))); print(sharc.__file__, out['summary']['rows'])"
                WORKING_DIRECTORY ${WORK} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "venv/lib/python3[.0-9]*/site-packages/sharc/__init__.py 2000")
  message(FATAL_ERROR "import from the venv failed (${rc}): ${out} ${err}")
endif()
file(REMOVE_RECURSE ${WORK})
