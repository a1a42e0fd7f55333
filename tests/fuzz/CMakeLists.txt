# libFuzzer targets (STRATA_BUILD_FUZZ=ON, clang only).
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DSTRATA_BUILD_FUZZ=ON
#   cmake --build build-fuzz --target parser_fuzz
#   build-fuzz/bin/parser_fuzz -dict=tests/fuzz/prolog.dict -max_total_time=60 <new-corpus-dir> tests/fuzz/corpus
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "STRATA_BUILD_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++): no fuzz targets built")
  return()
endif()

set(STRATA_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

# The parser and writer sources are compiled into the target, instrumented, rather than linked
# from strata::logic (built without sanitizers).
set(STRATA_PARSER_SOURCES
  ${PROJECT_SOURCE_DIR}/src/logic/ast.cpp
  ${PROJECT_SOURCE_DIR}/src/logic/lexer.cpp
  ${PROJECT_SOURCE_DIR}/src/logic/lexer_unicode.cpp
  ${PROJECT_SOURCE_DIR}/src/logic/parser.cpp
  ${PROJECT_SOURCE_DIR}/src/logic/writer.cpp)

add_executable(parser_fuzz parser_fuzz.cpp ${STRATA_PARSER_SOURCES})
target_include_directories(parser_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/include)
target_compile_options(parser_fuzz PRIVATE ${STRATA_FUZZ_FLAGS} -g -O1)
target_link_options(parser_fuzz PRIVATE ${STRATA_FUZZ_FLAGS})
target_link_libraries(parser_fuzz PRIVATE strata_warnings)

# Targets over the other readers a user feeds (STRATA_BUILD_FUZZ also instruments the libraries:
# see the top-level CMakeLists.txt). tools/run fuzz runs every one.
foreach(t problog popper json image)
  set(layer_deps)
  if(t STREQUAL "problog")
    if(NOT TARGET strata_prob)
      continue()
    endif()
    set(layer_deps strata::prob)
  elseif(t STREQUAL "popper")
    if(NOT TARGET strata_ilp)
      continue()
    endif()
    set(layer_deps strata::ilp)
  else()
    if(NOT TARGET strata_perception)
      continue()
    endif()
    set(layer_deps strata::perception)
  endif()
  set(srcs ${t}_fuzz.cpp)
  if(t STREQUAL "image")
    list(APPEND srcs ${PROJECT_SOURCE_DIR}/tools/cli/image.cpp)
  endif()
  add_executable(${t}_fuzz ${srcs})
  target_compile_options(${t}_fuzz PRIVATE ${STRATA_FUZZ_FLAGS} -g -O1)
  target_link_options(${t}_fuzz PRIVATE ${STRATA_FUZZ_FLAGS})
  target_link_libraries(${t}_fuzz PRIVATE ${layer_deps} strata_warnings)
endforeach()
