# The sharc Python package (docs/PYTHON.md): the extension sharc._core (pybind11) and the pure-Python
# files of python/sharc, assembled in ${PROJECT_BINARY_DIR}/python/sharc, so that
#   PYTHONPATH=build/python /usr/bin/python3 -c "import sharc"
# works after the build, and `pip install --no-build-isolation build/python` installs it into a venv.
#
# The interpreter is Debian's /usr/bin/python3: pybind11, numpy and pytest come from Debian's
# python3-pybind11, python3-numpy and python3-pytest, which only that interpreter sees. A pyenv (or
# conda) interpreter first in PATH has none of them and its own ABI, and CMake would otherwise pick it;
# pass -DPython_EXECUTABLE=/path/to/python3 to choose another one on purpose.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()

set(SHARC_PYTHON_SKIP "")
find_package(Python 3.8 QUIET COMPONENTS Interpreter Development.Module)
if(NOT Python_FOUND)
  set(SHARC_PYTHON_SKIP "no Python 3 interpreter with its development headers (Debian: python3-dev)")
else()
  find_package(pybind11 2.6 CONFIG QUIET)
  if(NOT pybind11_FOUND)
    set(SHARC_PYTHON_SKIP "pybind11 not found (Debian: pybind11-dev python3-pybind11)")
  else()
    execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy" RESULT_VARIABLE numpy_rc OUTPUT_QUIET ERROR_QUIET)
    if(NOT numpy_rc EQUAL 0)
      set(SHARC_PYTHON_SKIP "numpy is not importable by ${Python_EXECUTABLE} (Debian: python3-numpy)")
    endif()
  endif()
endif()

if(SHARC_PYTHON_SKIP)
  message(STATUS "sharc: the Python package is not built: ${SHARC_PYTHON_SKIP}")
  if(SHARC_BUILD_TESTS)
    # ctest reports it as skipped, with the reason.
    add_test(NAME python COMMAND ${CMAKE_COMMAND} -E echo "SKIPPED: the Python package was not built: ${SHARC_PYTHON_SKIP}")
    set_tests_properties(python PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:")
  endif()
  return()
endif()
message(STATUS "sharc: building the Python package for ${Python_EXECUTABLE} (${Python_VERSION})")

# The static libraries become part of a shared object.
set_target_properties(sharc_io sharc_learn sharc_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(SHARC_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
# NO_EXTRAS: no link-time optimisation or stripping (a long link on a small machine; nothing to gain
# for a module that calls into the same static libraries as the CLI).
pybind11_add_module(sharc_python MODULE NO_EXTRAS
  src/module.cpp src/convert.cpp src/config.cpp src/model.cpp src/controller.cpp src/learn.cpp src/sim.cpp)
set_target_properties(sharc_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${SHARC_PYTHON_DIR}/sharc)
target_compile_definitions(sharc_python PRIVATE SHARC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SHARC_VERSION="${PROJECT_VERSION}")
target_link_libraries(sharc_python PRIVATE sharc_sim sharc_learn sharc_io sharc_warnings)

# The pure-Python files and stubs next to the extension, and the files pip needs.
file(GLOB SHARC_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sharc/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/sharc/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/sharc/py.typed)
set(SHARC_PYTHON_COPIES "")
foreach(f ${SHARC_PYTHON_FILES})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${SHARC_PYTHON_DIR}/sharc/${name} COMMAND ${CMAKE_COMMAND} -E copy ${f} ${SHARC_PYTHON_DIR}/sharc/${name}
                     DEPENDS ${f} COMMENT "python/sharc/${name}")
  list(APPEND SHARC_PYTHON_COPIES ${SHARC_PYTHON_DIR}/sharc/${name})
endforeach()
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/setup.py.in ${SHARC_PYTHON_DIR}/setup.py @ONLY)
add_custom_target(sharc_python_files ALL DEPENDS ${SHARC_PYTHON_COPIES})
add_dependencies(sharc_python sharc_python_files)

if(SHARC_BUILD_TESTS)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest" RESULT_VARIABLE pytest_rc OUTPUT_QUIET ERROR_QUIET)
  if(NOT pytest_rc EQUAL 0)
    add_test(NAME python COMMAND ${CMAKE_COMMAND} -E echo
             "SKIPPED: pytest is not importable by ${Python_EXECUTABLE} (Debian: python3-pytest)")
    set_tests_properties(python PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:")
  else()
    # -p no:cacheprovider and no bytecode: nothing is written into the source tree.
    add_test(NAME python COMMAND ${Python_EXECUTABLE} -B -m pytest -q -p no:cacheprovider -rs
             --ignore=${CMAKE_CURRENT_SOURCE_DIR}/tests/study ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(python PROPERTIES
      ENVIRONMENT "PYTHONPATH=${SHARC_PYTHON_DIR};SHARC_CLI=$<TARGET_FILE:sharc>;PYTHONDONTWRITEBYTECODE=1"
      TIMEOUT 600)
    # sharc.study on real dask clusters (docs/TUNING.md); skips without python3-distributed.
    add_test(NAME python_study COMMAND ${Python_EXECUTABLE} -B -m pytest -q -p no:cacheprovider -rs
             ${CMAKE_CURRENT_SOURCE_DIR}/tests/study)
    set_tests_properties(python_study PROPERTIES
      ENVIRONMENT "PYTHONPATH=${SHARC_PYTHON_DIR};PYTHONDONTWRITEBYTECODE=1" TIMEOUT 900 RUN_SERIAL TRUE)
  endif()
  # pip install into a venv, as docs/PYTHON.md says.
  add_test(NAME python_pip_install COMMAND ${CMAKE_COMMAND} -DPYTHON=${Python_EXECUTABLE} -DPACKAGE=${SHARC_PYTHON_DIR}
           -DWORK=${PROJECT_BINARY_DIR}/python_pip_install -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/pip_install.cmake)
  # The README's Python step: the quickstart runs (a figure with matplotlib, a table without).
  add_test(NAME python_quickstart COMMAND ${Python_EXECUTABLE} -B ${PROJECT_SOURCE_DIR}/examples/python/quickstart.py
           --out ${CMAKE_CURRENT_BINARY_DIR}/quickstart.png)
  set_tests_properties(python_quickstart PROPERTIES ENVIRONMENT "PYTHONPATH=${SHARC_PYTHON_DIR}"
                       PASS_REGULAR_EXPRESSION "replayed 2000 cycles.*reached candidate")
endif()
