# The Python module: the package python/sjacert (pure Python) around the extension sjacert._core,
# laid out in build/python so that PYTHONPATH=build/python finds it, and installed where
# Debian's python3 finds it under the prefix.
set(SJACERT_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/sjacert)
# NO_EXTRAS: no link-time optimization of one source file against shared libraries that are not
# recompiled (the numbers are those of the command line's build).
pybind11_add_module(sjacert_python_core MODULE NO_EXTRAS module.cpp commands_analysis.cpp commands_design.cpp)
set_target_properties(sjacert_python_core PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${SJACERT_PYTHON_PACKAGE_DIR})
target_link_libraries(sjacert_python_core PRIVATE sjacert::reports fmt::fmt nlohmann_json::nlohmann_json)

set(_python_sources __init__.py _results.py _toml.py)
foreach(f IN LISTS _python_sources)
  configure_file(sjacert/${f} ${SJACERT_PYTHON_PACKAGE_DIR}/${f} COPYONLY)
endforeach()

if(SJACERT_INSTALL)
  # Debian's python3 reads <prefix>/lib/python3/dist-packages for /usr and
  # <prefix>/lib/python3.X/dist-packages for /usr/local.
  if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
    set(_python_default lib/python3/dist-packages)
  else()
    set(_python_default lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
  endif()
  set(SJACERT_PYTHON_INSTALL_DIR ${_python_default} CACHE STRING
      "Where the Python package sjacert is installed, relative to the prefix")
  # The installed module finds the installed libraries relative to itself.
  file(RELATIVE_PATH _to_libs /prefix/${SJACERT_PYTHON_INSTALL_DIR}/sjacert /prefix/${CMAKE_INSTALL_LIBDIR})
  set_target_properties(sjacert_python_core PROPERTIES INSTALL_RPATH "$ORIGIN/${_to_libs}")
  install(TARGETS sjacert_python_core LIBRARY DESTINATION ${SJACERT_PYTHON_INSTALL_DIR}/sjacert)
  list(TRANSFORM _python_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/sjacert/)
  install(FILES ${_python_sources} DESTINATION ${SJACERT_PYTHON_INSTALL_DIR}/sjacert)
endif()

if(SJACERT_BUILD_TESTS)
  # pytest: every function against the command line's --json (label "python").
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy" RESULT_VARIABLE _pytest_missing
                  OUTPUT_QUIET ERROR_QUIET)
  if(_pytest_missing)
    message(WARNING "sjacert: ${Python3_EXECUTABLE} has no pytest or NumPy (Debian: python3-pytest python3-numpy); "
                    "the test python_module will fail")
  endif()
  add_test(NAME python_module
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
           WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(python_module PROPERTIES LABELS python TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SJACERT_EXE=$<TARGET_FILE:sjacert>;SJACERT_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  # The example notebook runs headless from top to bottom; any error fails the test (Debian:
  # jupyter-nbconvert python3-ipykernel python3-matplotlib).
  find_program(SJACERT_NBCONVERT jupyter-nbconvert)
  if(NOT SJACERT_NBCONVERT)
    message(WARNING "sjacert: jupyter-nbconvert not found; the test python_notebook will fail")
    set(SJACERT_NBCONVERT jupyter-nbconvert)
  endif()
  add_test(NAME python_notebook
           COMMAND ${SJACERT_NBCONVERT} --to notebook --execute --ExecutePreprocessor.timeout=600
                   --output-dir ${CMAKE_CURRENT_BINARY_DIR}/notebook --output notebook.ipynb
                   ${PROJECT_SOURCE_DIR}/examples/notebook.ipynb
           WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  # Jupyter's runtime files, IPython's profile and matplotlib's cache in the build tree: nothing
  # of the user's home is read or written.
  set(_nb ${CMAKE_CURRENT_BINARY_DIR}/notebook)
  set_tests_properties(python_notebook PROPERTIES LABELS python TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;JUPYTER_RUNTIME_DIR=${_nb}/runtime;JUPYTER_DATA_DIR=${_nb}/data;IPYTHONDIR=${_nb}/ipython;MPLCONFIGDIR=${_nb}/matplotlib")
endif()

if(SJACERT_BUILD_TESTS AND SJACERT_INSTALL)
  # The installed package imports with nothing of the build tree on its paths (not even the
  # working directory, build/python): its module finds the installed libraries through its RPATH.
  set(_python_prefix ${CMAKE_CURRENT_BINARY_DIR}/prefix)
  add_test(NAME python_install COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${_python_prefix})
  add_test(NAME python_installed_import
           COMMAND ${CMAKE_COMMAND} -E env --unset=LD_LIBRARY_PATH PYTHONPATH=${_python_prefix}/${SJACERT_PYTHON_INSTALL_DIR}
                   ${Python3_EXECUTABLE} -c
                   "import sjacert, sys; assert sjacert.__file__.startswith(sys.argv[1]), sjacert.__file__; print(sjacert.analyze(sjacert.Scenario.preset('bantam')).certified)"
                   ${_python_prefix}
           WORKING_DIRECTORY ${_python_prefix})
  set_tests_properties(python_install PROPERTIES FIXTURES_SETUP sjacert_python_installed LABELS python TIMEOUT 300)
  set_tests_properties(python_installed_import PROPERTIES FIXTURES_REQUIRED sjacert_python_installed LABELS python)
endif()
