file(GLOB STRATA_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
# Two executables from the same sources. Debian's OpenCV image codecs pull in some 150 shared
# libraries (GDAL, GDCM, Poppler, HDF5, ...) whose loading and relocation cost about 0.1 s per
# process, so `strata` itself links every layer but perception and hands the commands that need
# images to `strata-perception` (installed beside it), which links everything.
function(strata_cli target with_perception)
  add_executable(${target} ${STRATA_CLI_SOURCES})
  target_link_libraries(${target} PRIVATE strata::logic strata::world strata_warnings)
  foreach(layer ilp prob perception domain plan)
    if(TARGET strata_${layer} AND (with_perception OR NOT layer STREQUAL "perception"))
      target_link_libraries(${target} PRIVATE strata::${layer})
      target_compile_definitions(${target} PRIVATE STRATA_HAVE_${layer})
    endif()
  endforeach()
  if(with_perception AND TARGET strata_robustness)
    target_link_libraries(${target} PRIVATE strata::robustness)
  endif()
  target_compile_definitions(${target} PRIVATE
    STRATA_CLI_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/datasets"
    STRATA_CLI_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/strata")
  install(TARGETS ${target} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()
strata_cli(strata OFF)
if(TARGET strata_perception)
  strata_cli(strata-perception ON)
  target_compile_definitions(strata PRIVATE STRATA_FORWARD_perception)
  add_dependencies(strata strata-perception)  # building strata builds the pair
endif()

# Example programs a user can copy; each is built and run as a test.
add_executable(engine_example examples/engine_example.cpp)
target_link_libraries(engine_example PRIVATE strata::logic strata_warnings)
if(STRATA_BUILD_TESTS)
  add_test(NAME example.engine COMMAND engine_example)
endif()

if(TARGET strata_plan)
  add_executable(plan_example examples/plan_example.cpp)
  target_link_libraries(plan_example PRIVATE strata::plan strata_warnings)
  target_compile_definitions(plan_example PRIVATE STRATA_DATA_DIR="${PROJECT_SOURCE_DIR}/datasets")
  if(STRATA_BUILD_TESTS)
    add_test(NAME example.plan COMMAND plan_example)
  endif()
endif()
