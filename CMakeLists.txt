cmake_minimum_required(VERSION 3.22)
project(losae VERSION 0.1.0 LANGUAGES CXX)

option(LOSAE_BUILD_TESTS "Build the unit, integration and end-to-end tests" ON)
option(LOSAE_BUILD_BENCHMARKS "Build the Google Benchmark suites" OFF)
option(LOSAE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; ASan + UBSan; tools/fuzz.sh)" OFF)
if(LOSAE_FUZZ)
  # Another compiler's warnings: the gcc build is the one that holds the line.
  set(LOSAE_WERROR_DEFAULT OFF)
else()
  set(LOSAE_WERROR_DEFAULT ON)
endif()
option(LOSAE_WERROR "Treat warnings in project code as errors" ${LOSAE_WERROR_DEFAULT})
# "address,undefined" or "thread": every target (the generated protos too) built under those
# sanitizers, for tools/test.sh's second and third passes.
set(LOSAE_SANITIZE "" CACHE STRING "Sanitizers to build with: empty, address,undefined, or thread")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

if(LOSAE_SANITIZE)
  if(NOT LOSAE_SANITIZE MATCHES "^(address,undefined|thread)$")
    message(FATAL_ERROR "LOSAE_SANITIZE must be empty, address,undefined or thread, not ${LOSAE_SANITIZE}")
  endif()
  add_compile_options(-fsanitize=${LOSAE_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${LOSAE_SANITIZE})
  if(LOSAE_SANITIZE MATCHES "undefined")
    # A report fails the test instead of scrolling by.
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
endif()

if(LOSAE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "LOSAE_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  if(LOSAE_SANITIZE)
    message(FATAL_ERROR "LOSAE_FUZZ brings its own sanitizers; leave LOSAE_SANITIZE empty")
  endif()
  # Every library the targets link is instrumented for coverage; only the targets link libFuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# The instrumented builds (the sanitizer passes, the fuzzers; RelWithDebInfo, what tools/test.sh and
# tools/fuzz.sh configure) compile at -O1 with line tables only:
# under ASan + UBSan a third of the -O2 -g time (common/world/world.cc: 40 s -> 14 s), and a report
# still names each frame's function, file and line. Their tests run a little slower for it.
set(LOSAE_INSTRUMENTED_FLAGS "-O1 -g1" CACHE STRING
    "Optimisation and debug flags of RelWithDebInfo sanitizer and fuzzer builds")
if(LOSAE_SANITIZE OR LOSAE_FUZZ)
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "${LOSAE_INSTRUMENTED_FLAGS} -DNDEBUG")
endif()

# lld links the test binaries in a third of ld.bfd's time; ld.bfd when lld is not installed.
option(LOSAE_USE_LLD "Link with lld when the toolchain can" ON)
if(LOSAE_USE_LLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX "-fuse-ld=lld" LOSAE_LINKER_LLD_WORKS)
  if(LOSAE_LINKER_LLD_WORKS)
    add_link_options(-fuse-ld=lld)
  endif()
endif()

find_program(LOSAE_CCACHE ccache)
if(LOSAE_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${LOSAE_CCACHE}")
endif()

find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(absl CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(prometheus-cpp CONFIG REQUIRED)
find_package(CURL REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)

# Version and commit baked into the build-info metric.
execute_process(COMMAND git rev-parse --short HEAD
                WORKING_DIRECTORY "${CMAKE_SOURCE_DIR}"
                OUTPUT_VARIABLE LOSAE_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT LOSAE_GIT_COMMIT)
  set(LOSAE_GIT_COMMIT "unknown")
endif()

include(cmake/losae.cmake)

if(LOSAE_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
endif()
if(LOSAE_BUILD_BENCHMARKS)
  find_package(benchmark CONFIG REQUIRED)
endif()

add_subdirectory(proto)
add_subdirectory(common)
add_subdirectory(services)
add_subdirectory(tools)
if(LOSAE_BUILD_TESTS OR LOSAE_BUILD_BENCHMARKS)
  add_subdirectory(tests)
endif()
if(LOSAE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
