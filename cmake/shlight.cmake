# Helpers shared by every module's CMakeLists.txt.
#
#   shl_add_library(<name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
#     A module library `shl_<name>` with alias `shlight::<name>`. Headers live
#     beside the sources and are included from the repository root
#     (`#include "ptc/ptcfile.h"`); they are installed with the same layout
#     under include/shlight/.
#
#   shl_add_tool(<exe> SOURCES ... [DEPS ...])
#     A command-line tool under tools/<exe>/, linked with shl_toolcommon.
#
#   shl_add_unit_test(<module> SOURCES ... [DEPS ...])
#     One GoogleTest executable per module, `<module>_test`, registered with
#     CTest as one test.
#
#   shl_add_benchmark(<name> SOURCES ... [DEPS ...])
#     A Google Benchmark program under tests/bench (built, not run by ctest).
#
#   shl_add_fuzz_target(<name> SOURCES ... [DEPS ...] [CORPUS dir] [SECONDS n]
#                       [RUNS n])
#     With SHL_FUZZ=ON (clang): a libFuzzer+ASan/UBSan executable whose CTest
#     test fuzzes RUNS inputs (default 1000 per second of SECONDS) with a fixed
#     seed starting from CORPUS, so every machine reaches the same verdict. Otherwise: the
#     same entry point linked with a replay driver that runs every file of
#     CORPUS once, so the harness is compiled and exercised by the normal build.

set(SHL_WARNINGS -Wall -Wextra -Wno-unused-parameter)

function(shl_add_library name)
  cmake_parse_arguments(A "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(shl_${name} ${A_SOURCES})
  add_library(shlight::${name} ALIAS shl_${name})
  target_include_directories(shl_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/shlight>)
  target_link_libraries(shl_${name} PUBLIC ${A_PUBLIC_DEPS} PRIVATE ${A_PRIVATE_DEPS})
  target_compile_options(shl_${name} PRIVATE ${SHL_WARNINGS})
  set_target_properties(shl_${name} PROPERTIES EXPORT_NAME ${name})
  install(TARGETS shl_${name} EXPORT shlightTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/
    DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shlight/${rel}
    FILES_MATCHING PATTERN "*.h")
endfunction()

function(shl_add_tool exe)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${exe} ${A_SOURCES})
  target_link_libraries(${exe} PRIVATE shl_toolcommon ${A_DEPS})
  target_compile_options(${exe} PRIVATE ${SHL_WARNINGS})
  install(TARGETS ${exe} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

function(shl_add_unit_test module)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  string(REPLACE "/" "_" tname ${module})
  add_executable(${tname}_test ${A_SOURCES})
  target_link_libraries(${tname}_test PRIVATE ${A_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_options(${tname}_test PRIVATE ${SHL_WARNINGS})
  target_compile_definitions(${tname}_test PRIVATE
    SHL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SHL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # One CTest test per executable, not per case: a test process that touches
  # an image loads OpenImageIO's ~270 shared libraries (the image module),
  # which costs more than most cases.
  # Run a single case with `<module>_test --gtest_filter=Suite.Case`.
  add_test(NAME ${tname} COMMAND ${tname}_test --gtest_brief=1
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(${tname} PROPERTIES LABELS unit TIMEOUT 600)
endfunction()

function(shl_add_benchmark name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_DEPS} benchmark::benchmark)
  target_compile_options(${name} PRIVATE ${SHL_WARNINGS})
endfunction()

function(shl_add_fuzz_target name)
  cmake_parse_arguments(A "" "CORPUS;SECONDS;RUNS" "SOURCES;DEPS" ${ARGN})
  if(NOT A_SECONDS)
    set(A_SECONDS 20)
  endif()
  if(NOT A_RUNS)
    # About SECONDS of work on the CI machine for a target of ~1000 exec/s
    # (fast targets give RUNS themselves);
    # the wall-time cap is doubled so only a pathologically slow machine
    # stops early.
    math(EXPR A_RUNS "${A_SECONDS} * 1000")
  endif()
  math(EXPR fuzz_cap "${A_SECONDS} * 2")
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_DEPS})
  if(SHL_FUZZ)
    # The libraries are instrumented by the top-level SHL_FUZZ options
    # (fuzzer-no-link, address, undefined; undefined behaviour is fatal).
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    set(workdir ${CMAKE_CURRENT_BINARY_DIR}/${name}_corpus)
    add_test(NAME fuzz_${name}
      COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1
              ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:${name}> -DWORK=${workdir}
              -DSEED=${A_CORPUS} -DSECONDS=${fuzz_cap} -DRUNS=${A_RUNS}
              -P ${PROJECT_SOURCE_DIR}/cmake/run-fuzzer.cmake)
    set_tests_properties(fuzz_${name} PROPERTIES TIMEOUT 300 LABELS fuzz)
  else()
    target_sources(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/fuzz/replay_main.cpp)
    if(A_CORPUS)
      add_test(NAME replay_${name} COMMAND ${name} ${A_CORPUS})
      set_tests_properties(replay_${name} PROPERTIES LABELS fuzz)
    endif()
  endif()
endfunction()
