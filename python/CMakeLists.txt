# The Python package `strata` (pybind11): one extension module over the C++ layers, built into
# build/python (so that `PYTHONPATH=build/python python3 -c 'import strata'` works from the
# repository root), installed into the prefix's site-packages directory, and tested by pytest
# as the ctest test python.pytest. Added by the top CMakeLists only when pybind11 is found.
set(STRATA_PY_LAYERS logic ilp prob perception plan)
foreach(layer IN LISTS STRATA_PY_LAYERS)
  if(NOT TARGET strata_${layer})
    message(STATUS "strata: the Python module needs the ${layer} layer: not built")
    return()
  endif()
endforeach()

# One binding source per layer (the largest, plan.cpp, compiles in about 8 s and 0.5 GB with
# GCC 12 at -O3; the whole module in about 50 s on one core).
pybind11_add_module(strata_python MODULE NO_EXTRAS
  src/module.cpp src/errors.cpp src/logic.cpp src/prob.cpp src/ilp.cpp src/perception.cpp src/plan.cpp
  src/robustness.cpp)
target_link_libraries(strata_python PRIVATE strata::logic strata::ilp strata::prob strata::perception
                      strata::plan strata::domain strata::robustness strata_warnings)
# NO_EXTRAS: no LTO (the C++ layers are linked in as they are built, without it; GCC's LTO of
# the binding code alone saved nothing measurable and warned on every link), stripped in Release.
if(CMAKE_BUILD_TYPE MATCHES "^(Release|MinSizeRel)$")
  pybind11_strip(strata_python)
endif()
set(STRATA_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
set_target_properties(strata_python PROPERTIES OUTPUT_NAME strata
  LIBRARY_OUTPUT_DIRECTORY ${STRATA_PYTHON_DIR})
# The type stub goes beside the module (type checkers read strata.pyi next to strata*.so).
configure_file(strata.pyi ${STRATA_PYTHON_DIR}/strata.pyi COPYONLY)

# The prefix's site-packages directory, relative to the prefix (e.g. lib/python3.11/site-packages).
if(NOT DEFINED STRATA_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${PYTHON_EXECUTABLE} -c
    "import sysconfig; print(sysconfig.get_path('platlib', 'posix_prefix', vars={'platbase': '', 'base': ''}).lstrip('/'))"
    OUTPUT_VARIABLE _site OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(STRATA_PYTHON_INSTALL_DIR ${_site} CACHE STRING "Where cmake --install puts the Python module (relative: under the prefix)")
endif()
install(TARGETS strata_python LIBRARY DESTINATION ${STRATA_PYTHON_INSTALL_DIR})
install(FILES strata.pyi DESTINATION ${STRATA_PYTHON_INSTALL_DIR})

if(STRATA_BUILD_TESTS)
  add_test(NAME python.pytest
    COMMAND ${PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
            --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest-tmp)
  set_tests_properties(python.pytest PROPERTIES TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${STRATA_PYTHON_DIR};STRATA_BUILD_DIR=${CMAKE_BINARY_DIR};STRATA_PYTHON_INSTALL_DIR=${STRATA_PYTHON_INSTALL_DIR};STRATA_CLI=$<TARGET_FILE:strata>;STRATA_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
endif()
