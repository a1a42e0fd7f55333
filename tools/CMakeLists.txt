file(GLOB STRATA_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
# The commands that read or draw images (render, perceive, calibrate, perception-report,
# robustness; plan --atoms IMAGE and batch in plan.cpp, under STRATA_CLI_PERCEPTION), and
# submit (it checks a batch, learns its rules and counts a robustness run's cells).
set(STRATA_CLI_PERCEPTION_SOURCES cli/perception.cpp cli/image.cpp cli/robustness.cpp cli/submit.cpp)
list(TRANSFORM STRATA_CLI_PERCEPTION_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
list(REMOVE_ITEM STRATA_CLI_SOURCES ${STRATA_CLI_PERCEPTION_SOURCES})
find_package(nlohmann_json REQUIRED)
# Two executables from the same sources. The perception layer's libraries (OpenCV core, imgproc,
# calib3d, Ceres, AprilTag, libpng, libjpeg: some 40 shared libraries) cost about 10 ms per process
# to load (OpenCV's image codecs, ~120 more, cost 0.1 s: perception reads and writes images itself,
# perception/image_io.cpp), so `strata` itself links every layer but perception and hands the
# commands that need images to `strata-perception` (installed beside it), which links everything. Every other layer
# is always built (CMakeLists.txt), so that is the CLI's one build-time switch:
# STRATA_CLI_PERCEPTION, 1 in strata-perception, 0 in strata.
function(strata_cli target with_perception)
  if(with_perception)
    add_executable(${target} ${STRATA_CLI_SOURCES} ${STRATA_CLI_PERCEPTION_SOURCES})
    target_link_libraries(${target} PRIVATE strata::perception strata::robustness)
    target_compile_definitions(${target} PRIVATE STRATA_CLI_PERCEPTION=1)
  else()
    add_executable(${target} ${STRATA_CLI_SOURCES})
    target_compile_definitions(${target} PRIVATE STRATA_CLI_PERCEPTION=0)
  endif()
  target_link_libraries(${target} PRIVATE strata::logic strata::world strata::ilp strata::prob strata::domain
    strata::plan nlohmann_json::nlohmann_json strata_warnings)
  install(TARGETS ${target} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()
strata_cli(strata OFF)
if(TARGET strata_perception)
  strata_cli(strata-perception ON)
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
  target_link_libraries(plan_example PRIVATE strata::plan strata::world strata_warnings)
  target_compile_definitions(plan_example PRIVATE STRATA_DATA_DIR="${PROJECT_SOURCE_DIR}/datasets")
  if(STRATA_BUILD_TESTS)
    add_test(NAME example.plan COMMAND plan_example)
  endif()
endif()

# From an image file to a plan through the library: perception, then the planner under the block
# world's rules. Its test renders a scene with `strata render` and checks the plan against
# `strata plan` on the same image.
if(TARGET strata_plan AND TARGET strata_perception AND TARGET strata_domain)
  add_executable(image_to_plan examples/image_to_plan.cpp)
  target_link_libraries(image_to_plan PRIVATE strata::perception strata::plan strata::domain strata_warnings)
  if(STRATA_BUILD_TESTS)
    add_test(NAME example.image_to_plan
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/examples/image_to_plan_test.sh $<TARGET_FILE:strata>
              $<TARGET_FILE:image_to_plan> ${PROJECT_SOURCE_DIR}/datasets ${CMAKE_CURRENT_BINARY_DIR}/image-to-plan-test)
    set_tests_properties(example.image_to_plan PROPERTIES TIMEOUT 300)
  endif()
endif()
