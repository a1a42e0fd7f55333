# strata::world — the block world's vocabulary (catalogue, task, plan types, the data folder),
# shared by perception, the planner and the domain; depends on strata::logic alone.
find_package(nlohmann_json REQUIRED)
strata_add_layer(world SOURCES vocabulary.cpp task.cpp DEPS strata::logic
  PRIVATE_DEPS $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
target_compile_definitions(strata_world PRIVATE
  STRATA_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/datasets"
  STRATA_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/strata")
