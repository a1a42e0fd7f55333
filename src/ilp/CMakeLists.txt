file(GLOB_RECURSE STRATA_ILP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
strata_add_layer(ilp SOURCES ${STRATA_ILP_SOURCES} DEPS strata::logic)

# The learner's example sets are bitsets: without the POPCNT instruction every popcount is a call
# into libgcc (measured: 16% of a noisy search). Every x86-64 CPU since 2008 has it; configure
# with -DSTRATA_POPCNT=OFF for an older one.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-mpopcnt STRATA_HAVE_MPOPCNT)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64" AND STRATA_HAVE_MPOPCNT)
  option(STRATA_POPCNT "Use the POPCNT instruction in the learner (x86-64)" ON)
  if(STRATA_POPCNT)
    target_compile_options(strata_ilp PRIVATE -mpopcnt)
  endif()
endif()
