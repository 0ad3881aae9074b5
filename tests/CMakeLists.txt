# Every tests/NNN_name.c is one test program and one ctest test (numbered as
# in VkFFT's suite). A program exits 0 on pass, 77 to skip (with a message on
# why), anything else on failure.
# An embedder's program in a sanitizer build links the sanitized library.
set(RX_EXAMPLE_CFLAGS "")
if(RETEX_SANITIZE)
  set(RX_EXAMPLE_CFLAGS "-fsanitize=address,undefined")
endif()
file(GLOB RX_TEST_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/[0-9][0-9][0-9]_*.c)
set(RX_TEST_ENV
  "POCL_CACHE_DIR=${CMAKE_BINARY_DIR}/pocl-cache"
  "RETEX_BIN=$<TARGET_FILE:retex>"
  "RETEX_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
  "RETEX_PHOTOS=${CMAKE_SOURCE_DIR}/../shared/photos"
  "RETEX_VK_VALIDATION=1"
  # 900_install: install into the build tree, build examples/ against it.
  "RETEX_BUILD_DIR=${CMAKE_BINARY_DIR}"
  "RETEX_CMAKE=${CMAKE_COMMAND}"
  "RETEX_CC=${CMAKE_C_COMPILER}"
  "RETEX_EXAMPLE_CFLAGS=${RX_EXAMPLE_CFLAGS}"
  # Only read by sanitizer builds: third-party driver leaks, see lsan.supp.
  "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
# The fuzz build (RETEX_FUZZ=ON, build-fuzz/) builds only the fuzz targets.
if(RETEX_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()
foreach(src ${RX_TEST_SRC})
  get_filename_component(name ${src} NAME_WE)
  add_executable(test_${name} ${src})
  target_link_libraries(test_${name} PRIVATE retexlib)
  add_test(NAME ${name} COMMAND test_${name})
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600
                       ENVIRONMENT "${RX_TEST_ENV}"
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
# Fuzz corpus replays, ctest 850-869 (tests/fuzz/, docs/fuzzing.md).
add_subdirectory(fuzz)
# The fault walk runs retex ~175 times under ASan: minutes of CPU, more on a
# loaded machine (docs/hardening.md).
if(TEST 800_fault_walk)
  set_tests_properties(800_fault_walk PROPERTIES TIMEOUT 1800)
endif()
