cmake_minimum_required(VERSION 3.25)
project(strata VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(STRATA_BUILD_TESTS "Build strata's tests" ON)
option(STRATA_BUILD_BENCH "Build strata's benchmarks (needs Google Benchmark)" ON)
option(STRATA_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(STRATA_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer (tools/run test --sanitize)" OFF)
if(STRATA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  set(STRATA_BUILD_BENCH OFF CACHE BOOL "" FORCE)
endif()
if(STRATA_BUILD_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  # The libraries the fuzz targets call are instrumented too (coverage and sanitizers).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

include(GNUInstallDirs)

# Warnings for strata's own targets.
add_library(strata_warnings INTERFACE)
target_compile_options(strata_warnings INTERFACE -Wall -Wextra -Wpedantic)
# GCC 12 reports -Wrestrict on std::string's operator+ inlined at -O2, a known false positive
# (GCC bug 105329); it is switched off for GCC 12 alone.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
   AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(strata_warnings INTERFACE -Wno-restrict)
endif()
install(TARGETS strata_warnings EXPORT strataTargets)

# strata_add_layer(NAME DIR [DEPS ...]): one library per layer, exported as strata::NAME.
function(strata_add_layer name)
  cmake_parse_arguments(L "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(strata_${name} ${L_SOURCES})
  add_library(strata::${name} ALIAS strata_${name})
  set_target_properties(strata_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME strata_${name})
  target_include_directories(strata_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(strata_${name} PUBLIC ${L_DEPS} PRIVATE strata_warnings ${L_PRIVATE_DEPS})
  install(TARGETS strata_${name} EXPORT strataTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

if(STRATA_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(src/logic)
add_subdirectory(src/world)  # the world vocabulary (catalogue, task, plan types): every layer above logic may use it
# ilp, prob, plan and domain need nothing beyond what logic and the world vocabulary need
# (Threads, nlohmann-json) and are always built. Perception is the one optional layer: it needs
# OpenCV, Ceres and apriltag (tools/run setup installs them); without it there is no
# strata-perception, and the commands that read or draw images say so.
option(STRATA_WITH_PERCEPTION "Build the perception layer (needs OpenCV, Ceres, apriltag)" ON)
add_subdirectory(src/ilp)
add_subdirectory(prob)
if(STRATA_WITH_PERCEPTION)
  add_subdirectory(perception)
endif()
add_subdirectory(src/plan)
add_subdirectory(src/domain)  # after plan and perception: its robustness experiment uses both
add_subdirectory(tools)

# The Python package (python/, pybind11): built when pybind11 is installed (tools/run setup
# installs it; Debian python3-pybind11).
# Not with the sanitizers: an instrumented module cannot be loaded by an uninstrumented python3.
option(STRATA_BUILD_PYTHON "Build the Python module strata (needs pybind11)" ON)
if(STRATA_BUILD_PYTHON AND NOT STRATA_SANITIZE AND NOT STRATA_BUILD_FUZZ)
  # The interpreter: the system's (Debian's python3-numpy and python3-pytest are installed for
  # it), not whatever python3 comes first on PATH (a pyenv shim, a virtualenv); set
  # -DPYTHON_EXECUTABLE=... to build for another.
  if(PYTHON_EXECUTABLE)
    execute_process(COMMAND ${PYTHON_EXECUTABLE} -c "" RESULT_VARIABLE _py_rc OUTPUT_QUIET ERROR_QUIET)
    if(NOT _py_rc EQUAL 0)  # a stale entry (e.g. a pyenv shim of a Python not installed)
      unset(PYTHON_EXECUTABLE CACHE)
    endif()
  endif()
  if(NOT PYTHON_EXECUTABLE)
    find_program(PYTHON_EXECUTABLE NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
    if(NOT PYTHON_EXECUTABLE)
      find_program(PYTHON_EXECUTABLE NAMES python3)
    endif()
  endif()
  find_package(pybind11 2.6 CONFIG QUIET)
  if(pybind11_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "strata: pybind11 not found: the Python module is not built")
  endif()
endif()

if(STRATA_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(STRATA_BUILD_BENCH)
  add_subdirectory(bench)
endif()

install(DIRECTORY include/strata DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY datasets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/strata OPTIONAL)
install(EXPORT strataTargets NAMESPACE strata:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/strata)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/strataConfig.cmake.in
  ${CMAKE_BINARY_DIR}/strataConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/strata)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/strataConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/strataConfig.cmake ${CMAKE_BINARY_DIR}/strataConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/strata)
