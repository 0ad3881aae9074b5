cmake_minimum_required(VERSION 3.18)
project(retex VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(RETEX_WERROR "Treat warnings as errors (CI)" OFF)
option(RETEX_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(RETEX_WERROR)
  add_compile_options(-Werror)
endif()
# libFuzzer targets in tests/fuzz/ (scripts/fuzz.sh, docs/fuzzing.md): the
# whole library is instrumented; only the fuzz programs link libFuzzer.
option(RETEX_FUZZ "Build the libFuzzer targets (needs clang; build-fuzz/)" OFF)
if(RETEX_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang" OR NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "RETEX_FUZZ needs clang and clang++ (CC=clang CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(RETEX_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# Fault injection for tests (host/core/fault.h, docs/hardening.md): the k-th
# allocation, file write, OpenCL buffer/enqueue or Vulkan allocation fails.
option(RETEX_FAULT_INJECTION "Build with fault injection (RETEX_FAULT=k)" OFF)
if(RETEX_FAULT_INJECTION)
  add_compile_definitions(RETEX_FAULT_INJECTION=1)
endif()
# POSIX for mkdtemp, clock_gettime, realpath.
add_compile_definitions(_POSIX_C_SOURCE=200809L _DEFAULT_SOURCE)

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenCL REQUIRED)
find_package(Vulkan REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
# retex serve's HTTP server (libmicrohttpd-dev).
pkg_check_modules(MHD REQUIRED IMPORTED_TARGET libmicrohttpd)
# retex worker's Redis Streams queue (libhiredis-dev; docs/scaling.md).
pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)
# PNG writing (libdeflate-dev; host/core/png.c).
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET libdeflate)
find_library(LAPACKE_LIB lapacke REQUIRED)
# CPD's subspace iteration (cblas_dsymm; Debian's libopenblas-dev provides it).
find_library(BLAS_LIB blas REQUIRED)
find_library(LBFGS_LIB lbfgs REQUIRED)
# The default method's sparse solves (libsuitesparse-dev; host/pipeline/map_lap.c).
find_library(CHOLMOD_LIB cholmod REQUIRED)
find_path(CHOLMOD_INCLUDE suitesparse/cholmod.h REQUIRED)
find_library(MATH_LIB m REQUIRED)
find_program(GLSLANG glslangValidator REQUIRED)
# OpenNI2 (libopenni2-dev) for RGB-D capture: recordings and cameras.
pkg_check_modules(OPENNI2 IMPORTED_TARGET libopenni2)
if(NOT OPENNI2_FOUND)
  message(FATAL_ERROR "OpenNI2 not found (pkg-config libopenni2): install libopenni2-dev (scripts/deps.sh)")
endif()

include(cmake/embed.cmake)

# Kernels and shaders are embedded at build time; the generated tables list
# every file so tests can build each one on each device.
file(GLOB RX_KERNELS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/kernels/*.cl)
file(GLOB RX_SHADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*.comp
     ${CMAKE_SOURCE_DIR}/shaders/*.vert ${CMAKE_SOURCE_DIR}/shaders/*.frag)
rx_embed_kernels(RX_KERNEL_C "${RX_KERNELS}")
rx_embed_shaders(RX_SHADER_C "${RX_SHADERS}")

# One folder per stage; each stage's sources are picked up by glob so a new
# file needs no edit here.
file(GLOB RX_HOST_C CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/*/*.c)
list(FILTER RX_HOST_C EXCLUDE REGEX "/host/cli/")
file(GLOB RX_HOST_CXX CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/core/*.cpp)
file(GLOB RX_BENCH_C CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.c)
# The distance tables' square roots vectorise only without errno (GCC's
# optimize pragma does not turn it off): sqrt of a sum of squares never sets it.
set_source_files_properties(${CMAKE_SOURCE_DIR}/host/tps/tps_dist.c PROPERTIES COMPILE_OPTIONS
                            -fno-math-errno)

# The library's objects are built once, position-independent, for the
# static library the command and the tests link (everything, internals
# included) and the shared library embedders link (include/retex.h only:
# every other symbol is hidden). The benchmarks serve the command only.
add_library(rx_usage INTERFACE)
target_include_directories(rx_usage INTERFACE ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR}/host
                           ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(rx_usage INTERFACE CL_TARGET_OPENCL_VERSION=120
                           RETEX_VERSION="${PROJECT_VERSION}")
target_link_libraries(rx_usage INTERFACE OpenCL::OpenCL Vulkan::Vulkan ${OpenCV_LIBS}
                      PkgConfig::CJSON PkgConfig::OPENNI2 PkgConfig::MHD PkgConfig::HIREDIS PkgConfig::DEFLATE ${LAPACKE_LIB} ${BLAS_LIB} ${LBFGS_LIB} ${CHOLMOD_LIB}
                      ${MATH_LIB} Threads::Threads)
add_library(rx_objs OBJECT ${RX_HOST_C} ${RX_HOST_CXX} ${RX_KERNEL_C} ${RX_SHADER_C})
add_library(rx_bench_objs OBJECT ${RX_BENCH_C})
foreach(t rx_objs rx_bench_objs)
  set_target_properties(${t} PROPERTIES POSITION_INDEPENDENT_CODE ON C_VISIBILITY_PRESET hidden
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_link_libraries(${t} PRIVATE rx_usage)
endforeach()
add_library(retexlib STATIC $<TARGET_OBJECTS:rx_objs> $<TARGET_OBJECTS:rx_bench_objs>)
set_target_properties(retexlib PROPERTIES OUTPUT_NAME retex)
target_link_libraries(retexlib PUBLIC rx_usage)

add_library(retex_shared SHARED $<TARGET_OBJECTS:rx_objs>)
set_target_properties(retex_shared PROPERTIES OUTPUT_NAME retex EXPORT_NAME retex
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                      PUBLIC_HEADER ${CMAKE_SOURCE_DIR}/include/retex.h)
target_link_libraries(retex_shared PRIVATE rx_usage)
target_include_directories(retex_shared INTERFACE $<INSTALL_INTERFACE:include>)
add_library(retex::retex ALIAS retex_shared)

# Sanitizer builds: every executable keeps dlopen()ed drivers mapped until
# exit, so LeakSanitizer names their frames (tests/sanitize/keep_mapped.c).
if(RETEX_SANITIZE)
  add_library(rx_keep_mapped OBJECT ${CMAKE_SOURCE_DIR}/tests/sanitize/keep_mapped.c)
  target_sources(retexlib INTERFACE $<TARGET_OBJECTS:rx_keep_mapped>)
endif()

file(GLOB RX_CLI_C CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/cli/*.c)
add_executable(retex ${RX_CLI_C})
target_link_libraries(retex PRIVATE retexlib)
set_target_properties(retex PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

include(cmake/install.cmake)

enable_testing()
add_subdirectory(tests)
