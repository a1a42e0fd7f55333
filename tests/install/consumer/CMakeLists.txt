# A project outside strata's tree that finds an installed strata with find_package.
cmake_minimum_required(VERSION 3.25)
project(strata_consumer CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(strata REQUIRED)
add_executable(consumer ${EXAMPLE})
target_link_libraries(consumer PRIVATE strata::logic)
# Every installed layer, through the umbrella header.
add_executable(all_layers ${ALL_LAYERS})
target_link_libraries(all_layers PRIVATE strata::logic strata::world strata::ilp strata::prob strata::plan
                      strata::domain strata::robustness strata::perception)
