# granmix — shear instabilities in granular mixtures (Pica Ciamarra, Coniglio & Nicodemi, PRL 2005).
# Modules are library targets with a one-way dependency graph (docs/ARCHITECTURE.md):
#   common  <-  particles, continuum  <-  interface, analysis  <-  compare  <-  app (granmix program)
cmake_minimum_required(VERSION 3.22)
project(granmix VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GRANMIX_NATIVE "Compile with -march=native (faster, not portable)" OFF)
option(GRANMIX_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(GRANMIX_TESTS "Build the test suite" ON)
option(GRANMIX_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(GRANMIX_WERROR "Treat compiler warnings as errors (scripts/build turns it on)" OFF)

include(cmake/Dependencies.cmake)
include(cmake/Module.cmake)

add_compile_options(-Wall -Wextra)
if(GRANMIX_WERROR)
  add_compile_options(-Werror)
endif()
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-O3)
endif()
if(GRANMIX_NATIVE)
  add_compile_options(-march=native)
endif()
if(GRANMIX_SANITIZE)
  # -O1 with line tables (-g1: the reports still name file and line) instead of the build type's
  # -O2 -g: the instrumented build compiles in about half the time (serial_correlation.cpp 49 s
  # → 24 s on the 2-core VM), which is most of CI's wall time.
  add_compile_options(-O1 -g1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# The git commit goes into summary.json so every report says which code made it: written at every
# build by app/CMakeLists.txt (cmake/GitCommit.cmake).

foreach(module common particles continuum interface analysis compare app)
  add_subdirectory(${module})
endforeach()
if(EXISTS ${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

if(GRANMIX_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
