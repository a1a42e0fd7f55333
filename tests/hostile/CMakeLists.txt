# Hostile-input tests: one CTest test per case of cases.tsv, run by
# run_hostile.sh; binary and huge inputs are generated into the build tree.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/cases.tsv hostile_tsv)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cases.tsv)
# Case names only: the first field of every non-comment line.
string(REGEX MATCHALL "\n[a-z0-9_]+\t" hostile_names "\n${hostile_tsv}")
foreach(entry ${hostile_names})
  string(STRIP "${entry}" name)
  add_test(NAME hostile.${name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_hostile.sh $<TARGET_FILE:strata>
            ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/inputs ${name})
  set_tests_properties(hostile.${name} PROPERTIES LABELS hostile TIMEOUT 300)
endforeach()
# The output cases (full stdout, output over an input, locked --out, --retry-errors, symlink
# loops, --max-pixels in batch, a damaged rules cache) need several commands each.
add_test(NAME hostile.output
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/output_check.sh $<TARGET_FILE:strata>
          ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/output-check)
set_tests_properties(hostile.output PROPERTIES LABELS hostile TIMEOUT 300)
