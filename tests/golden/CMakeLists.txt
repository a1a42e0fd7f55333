# Golden tests: every tests/golden/logic/<name>.pl is run through the strata
# CLI by run_golden.sh and compared with <name>.expected (SWI-Prolog's answers,
# made by generate_expected.sh; swipl is not needed here).
file(GLOB golden_programs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/logic/*.pl)
foreach(program ${golden_programs})
  get_filename_component(name ${program} NAME_WE)
  add_test(NAME golden.logic.${name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_golden.sh $<TARGET_FILE:strata> ${program})
  set_tests_properties(golden.logic.${name} PROPERTIES LABELS golden TIMEOUT 900)
endforeach()
