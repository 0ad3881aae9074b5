# Fuzz targets (docs/fuzzing.md). Each tests/fuzz/fuzz_NAME.c is built
#  - in every build as fuzz_replay_NAME (replay.c feeds it each file of
#    corpus/NAME) and registered as ctest 85x_fuzz_replay_NAME, so the
#    corpora are regression tests under gcc and under ASan;
#  - with RETEX_FUZZ=ON (clang) also as the libFuzzer program fuzz_NAME.
set(RX_FUZZ_TARGETS scene_json garment_json truth_json png pfm ply obj oni cli form)
# The command-line target links the CLI's sources but not its main().
file(GLOB RX_FUZZ_CLI_SRC CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/cli/*.c)
list(FILTER RX_FUZZ_CLI_SRC EXCLUDE REGEX "/cli_main\\.c$")
set(num 850)
foreach(t ${RX_FUZZ_TARGETS})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${t}.c)
  set(extra "")
  if(t STREQUAL "cli")
    set(extra ${RX_FUZZ_CLI_SRC})
  endif()
  add_executable(fuzz_replay_${t} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/replay.c ${extra})
  target_link_libraries(fuzz_replay_${t} PRIVATE retexlib)
  add_test(NAME ${num}_fuzz_replay_${t}
           COMMAND fuzz_replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
  set_tests_properties(${num}_fuzz_replay_${t} PROPERTIES TIMEOUT 600
                       ENVIRONMENT "${RX_TEST_ENV}")
  if(RETEX_FUZZ)
    add_executable(fuzz_${t} ${src} ${extra})
    target_link_libraries(fuzz_${t} PRIVATE retexlib)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    set_target_properties(fuzz_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  endif()
  math(EXPR num "${num} + 1")
endforeach()
