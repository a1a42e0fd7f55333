find_package(GTest REQUIRED)
include(GoogleTest)

# One GoogleTest binary per layer: tests/<layer>/*_test.cpp, linked against strata::<layer>.
foreach(layer logic world ilp prob perception domain plan)
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*_test.cpp)
  if(tests AND TARGET strata_${layer})
    add_executable(${layer}_tests ${tests})
    target_link_libraries(${layer}_tests PRIVATE strata::${layer} strata_warnings GTest::gtest GTest::gtest_main)
    target_include_directories(${layer}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${layer}_tests PRIVATE
      STRATA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" STRATA_CLI="$<TARGET_FILE:strata>")
    add_dependencies(${layer}_tests strata)
    gtest_discover_tests(${layer}_tests TEST_PREFIX "${layer}." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endforeach()

# The planner's tests read the block world's objective from its task folder (strata::world).
if(TARGET plan_tests)
  target_link_libraries(plan_tests PRIVATE strata::world)
endif()

# Extra dependencies of the perception tests (OpenCV's aruco module, when installed).
if(TARGET perception_tests AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/perception/CMakeLists.txt)
  add_subdirectory(perception)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/golden/CMakeLists.txt)
  add_subdirectory(golden)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/hostile/CMakeLists.txt)
  add_subdirectory(hostile)
endif()
if(STRATA_BUILD_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()

# The CLI's robustness sweep end to end (needs every layer it uses).
if(TARGET strata_plan AND TARGET strata_perception AND TARGET strata_domain)
  find_package(nlohmann_json REQUIRED)
  add_executable(robustness_check cli/robustness_check.cpp)
  target_link_libraries(robustness_check PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(robustness_check strata)
  add_test(NAME cli.robustness COMMAND robustness_check $<TARGET_FILE:strata> ${CMAKE_CURRENT_BINARY_DIR}/robustness-test)
  set_tests_properties(cli.robustness PROPERTIES TIMEOUT 600)
  add_executable(batch_check cli/batch_check.cpp)
  target_link_libraries(batch_check PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(batch_check strata)
  add_test(NAME cli.batch COMMAND batch_check $<TARGET_FILE:strata> ${CMAKE_CURRENT_BINARY_DIR}/batch-test)
  set_tests_properties(cli.batch PROPERTIES TIMEOUT 600)
  # strata merge of batch shards, and the refusals (docs/cluster.md)
  add_test(NAME cli.merge COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/merge_check.sh $<TARGET_FILE:strata>
           ${CMAKE_CURRENT_BINARY_DIR}/merge-test)
  set_tests_properties(cli.merge PROPERTIES TIMEOUT 600)
  # A third task folder, written from docs/tasks.md alone, through block-plan, train, experiment,
  # render, batch and robustness.
  add_test(NAME tasks.shelf COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tasks/shelf_check.sh $<TARGET_FILE:strata>
           ${CMAKE_CURRENT_BINARY_DIR}/tasks-shelf)
  set_tests_properties(tasks.shelf PROPERTIES TIMEOUT 600)
  # The second shipped world, datasets/bin_sorting, through images (render, perceive, batch, robustness).
  add_test(NAME tasks.bins COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tasks/bins_check.sh $<TARGET_FILE:strata>
           ${CMAKE_CURRENT_BINARY_DIR}/tasks-bins)
  set_tests_properties(tasks.bins PROPERTIES TIMEOUT 600)
  # strata submit slurm on a one-node Slurm cluster the test starts and stops (needs root, and
  # slurm-wlm and munge, which tools/run setup installs; fails saying why when they cannot start)
  add_test(NAME cli.slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/slurm_check.sh $<TARGET_FILE:strata>
           ${CMAKE_CURRENT_BINARY_DIR}/slurm-test)
  set_tests_properties(cli.slurm PROPERTIES TIMEOUT 900 PROCESSORS 2)
  # Split runs merged back (robustness and experiment --shard I/N, strata merge): the same files.
  add_executable(shards_check cli/shards_check.cpp)
  add_dependencies(shards_check strata)
  add_test(NAME cli.shards.robustness COMMAND shards_check $<TARGET_FILE:strata> ${CMAKE_CURRENT_BINARY_DIR}/shards-robustness-test
           robustness ${PROJECT_SOURCE_DIR}/datasets/block_assembly/calibration.json)
  add_test(NAME cli.shards.experiment COMMAND shards_check $<TARGET_FILE:strata> ${CMAKE_CURRENT_BINARY_DIR}/shards-experiment-test
           experiment)
  set_tests_properties(cli.shards.robustness cli.shards.experiment PROPERTIES TIMEOUT 300)
endif()

# Every verb's --help states its default limits, as docs/cli.md does.
add_test(NAME cli.help_limits COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/help_limits.sh $<TARGET_FILE:strata>
         ${PROJECT_SOURCE_DIR})

# The umbrella header names every public header, and compiles and links as a whole.
add_test(NAME umbrella.complete COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/umbrella/complete.sh ${PROJECT_SOURCE_DIR})
if(TARGET strata_ilp AND TARGET strata_prob AND TARGET strata_plan AND TARGET strata_domain AND TARGET strata_perception
   AND TARGET strata_robustness)
  add_executable(umbrella_all_layers umbrella/all_layers.cpp)
  target_link_libraries(umbrella_all_layers PRIVATE strata::logic strata::world strata::ilp strata::prob strata::plan
                        strata::domain strata::robustness strata::perception strata_warnings)
  add_test(NAME umbrella.all_layers COMMAND umbrella_all_layers)
endif()

# find_package(strata) works after cmake --install (not in a sanitized build: the installed
# libraries would need the consumer to link the sanitizers' runtimes too).
if(NOT STRATA_SANITIZE)
add_test(NAME install.find_package
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/run_install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/install-test)
set_tests_properties(install.find_package PROPERTIES TIMEOUT 600)
endif()
