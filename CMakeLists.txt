cmake_minimum_required(VERSION 3.25)
project(bcstation VERSION 0.1.0 LANGUAGES CXX)

# Release by default: training and rendering are the product's hot paths.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(BCSTATION_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(BCSTATION_NATIVE "Tune for this machine's CPU (-march=native)" ON)
option(BCSTATION_OPENBLAS "Float GEMMs through OpenBLAS where its kernels fit the CPU" ON)
option(BCSTATION_TESTS "Build the GoogleTest suite" ON)
option(BCSTATION_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BCSTATION_FUZZ "Build the libFuzzer targets (clang only)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports false positives inside Eigen's AVX-512 intrinsics
  # (avx512fintrin.h '__Y may be used uninitialized') when inlined into our code.
  add_compile_options(-Wno-maybe-uninitialized)
  # GCC 12 -O3 false positive on std::string concatenation (GCC PR 105329).
  add_compile_options(-Wno-restrict)
endif()
if(BCSTATION_WERROR)
  add_compile_options(-Werror)
endif()
if(BCSTATION_NATIVE)
  add_compile_options(-march=native)
endif()
# One sanitizer build of the whole suite (`./bootstrap sanitize`): any
# report is fatal, so a finding fails its test instead of scrolling by.
if(BCSTATION_SANITIZE OR BCSTATION_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(BCSTATION_SANITIZE=1)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    # File, line and function in every report, without full debug info: a
    # sixth less compile time, most of the link.
    add_compile_options(-gline-tables-only)
  endif()
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # The same Eigen AVX-512 false positive as above, reported as definite
    # under the sanitizers' instrumentation.
    add_compile_options(-Wno-uninitialized)
  endif()
endif()
if(BCSTATION_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "bcstation: BCSTATION_FUZZ needs clang (CXX=clang++; ./bootstrap fuzz)")
  endif()
  # Coverage feedback from every library the targets call, not only their own file.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

include(cmake/Dependencies.cmake)

# Code version stored with every model and trial (provenance): the commit of
# each build, written to a generated header by cmake/GitVersion.cmake.
set(BCSTATION_GIT_VERSION_HEADER ${CMAKE_BINARY_DIR}/generated/bc_git_version.hpp)
add_custom_target(bc_git_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${BCSTATION_GIT_VERSION_HEADER}
          -P ${CMAKE_SOURCE_DIR}/cmake/GitVersion.cmake
  BYPRODUCTS ${BCSTATION_GIT_VERSION_HEADER}
  COMMENT "" VERBATIM)

# Layers, lowest first. Arrows point one way: app -> reports/db/drivers/formats -> engine.
add_subdirectory(engine)
add_subdirectory(formats)
add_subdirectory(drivers)
add_subdirectory(db)
add_subdirectory(reports)
add_subdirectory(app)

if(BCSTATION_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
