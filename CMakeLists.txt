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

add_subdirectory(core)
add_subdirectory(tools)
add_subdirectory(gui)

if(VKLABEL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
