cmake_minimum_required(VERSION 3.25)
project(vklabel VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VKLABEL_BUILD_TESTS "Build the GoogleTest suite" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Dependencies)
include(EmbedShaders)

# Warnings live on one INTERFACE target that every project target links.
add_library(vklabel_warnings INTERFACE)
target_compile_options(vklabel_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
add_library(vklabel::warnings ALIAS vklabel_warnings)

# The reliability build (tools/fuzz.sh): the file readers alone, with ASan + UBSan, and a libFuzzer
# target for each (tests/fuzz).
option(VKLABEL_FUZZ "Build only the file readers, sanitized, and their fuzz targets (needs clang)" OFF)
if(VKLABEL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VKLABEL_FUZZ needs clang (Debian: clang libclang-rt-14-dev): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(sanitizers -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_compile_options(${sanitizers} -fsanitize=fuzzer-no-link)
  add_link_options(${sanitizers})
  add_subdirectory(core)
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(core)
add_subdirectory(tools)
add_subdirectory(gui)
add_subdirectory(python)

if(VKLABEL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
