find_package(GTest QUIET)
if(NOT GTest_FOUND)
  message(FATAL_ERROR "The tests need GoogleTest: install the Debian package 'libgtest-dev'")
endif()
include(GoogleTest)

# Shared test helpers: the data folder (VKLABEL_DATA, default ../shared/data next to the
# checkout), temporary folders, Vulkan contexts with validation.
add_library(vklabel_test_support STATIC support/test_support.cpp support/raycast.cpp)
target_link_libraries(vklabel_test_support PUBLIC vklabel::types vklabel::synth GTest::gtest)
target_compile_definitions(vklabel_test_support PUBLIC
  VKLABEL_DEFAULT_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  VKLABEL_BINARY="$<TARGET_FILE:vklabel>"
  VKLABEL_TEST_OUTPUT_DIR="${PROJECT_BINARY_DIR}/test-output")

# vklabel_add_test(name [NEEDS_CLI] SOURCES files... LIBS libs...)
function(vklabel_add_test name)
  cmake_parse_arguments(ARG "NEEDS_CLI" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE vklabel::warnings vklabel_test_support GTest::gtest_main ${ARG_LIBS})
  if(ARG_NEEDS_CLI)
    add_dependencies(${name} vklabel)
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 600)
endfunction()

# Private headers (core/<module>/detail/) are included only by their module and its tests.
add_test(NAME private_headers
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/CheckPrivateHeaders.cmake)

add_subdirectory(util)
add_subdirectory(io)
add_subdirectory(capture)
add_subdirectory(eval)
add_subdirectory(gpu)
add_subdirectory(kernels)
add_subdirectory(render)
add_subdirectory(fusion)
add_subdirectory(tsdf)
add_subdirectory(mesh)
add_subdirectory(scene)
add_subdirectory(synth)
add_subdirectory(align)
add_subdirectory(export)
add_subdirectory(dataset)
add_subdirectory(reliability)
add_subdirectory(gui)
add_subdirectory(python)
