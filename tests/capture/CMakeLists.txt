vklabel_add_test(vklabel_capture_tests
  SOURCES frame_mailbox_test.cpp
  LIBS vklabel::capture)
target_sources(vklabel_capture_tests PRIVATE recorder_test.cpp)

# The virtual OpenNI2 sensor: a driver plug-in that streams a log (virtual_sensor_driver.cpp).
# OpenNI2 loads every lib*.so.0 in OpenNI2/Drivers beside the libOpenNI2.so.0 it was loaded
# from, so the tests load a link to the system library from a folder of ours whose driver folder
# holds our driver and OpenNI's file driver (for .oni playback), and nothing else.
find_library(VKLABEL_OPENNI2_LIBRARY OpenNI2 REQUIRED)
get_filename_component(VKLABEL_OPENNI2_REAL "${VKLABEL_OPENNI2_LIBRARY}" REALPATH)
get_filename_component(VKLABEL_OPENNI2_SYSDIR "${VKLABEL_OPENNI2_REAL}" DIRECTORY)
set(VKLABEL_TEST_OPENNI2_DIR ${CMAKE_CURRENT_BINARY_DIR}/openni2)
file(MAKE_DIRECTORY ${VKLABEL_TEST_OPENNI2_DIR}/OpenNI2/Drivers)
file(CREATE_LINK ${VKLABEL_OPENNI2_REAL} ${VKLABEL_TEST_OPENNI2_DIR}/libOpenNI2.so.0 SYMBOLIC)
file(CREATE_LINK ${VKLABEL_OPENNI2_SYSDIR}/OpenNI2/Drivers/libOniFile.so.0
     ${VKLABEL_TEST_OPENNI2_DIR}/OpenNI2/Drivers/libOniFile.so.0 SYMBOLIC)
# The driver is a shared library that reads logs through vklabel_io.
set_property(TARGET vklabel_io PROPERTY POSITION_INDEPENDENT_CODE ON)
add_library(vklabel_virtual_sensor SHARED virtual_sensor_driver.cpp)
target_link_libraries(vklabel_virtual_sensor PRIVATE vklabel::warnings vklabel::io PkgConfig::OPENNI2)
set_target_properties(vklabel_virtual_sensor PROPERTIES SUFFIX ".so.0"
  LIBRARY_OUTPUT_DIRECTORY ${VKLABEL_TEST_OPENNI2_DIR}/OpenNI2/Drivers)
vklabel_add_test(vklabel_capture_openni2_tests NEEDS_CLI
  SOURCES openni2_stream_test.cpp
  LIBS vklabel::capture vklabel::io)
add_dependencies(vklabel_capture_openni2_tests vklabel_virtual_sensor)
# In-process, the loader takes libOpenNI2.so.0 from the RUNPATH, i.e. our folder; the vklabel
# processes the tests start get it through LD_LIBRARY_PATH.
set_target_properties(vklabel_capture_openni2_tests PROPERTIES BUILD_RPATH ${VKLABEL_TEST_OPENNI2_DIR})
target_compile_definitions(vklabel_capture_openni2_tests PRIVATE
  VKLABEL_TEST_OPENNI2_DIR="${VKLABEL_TEST_OPENNI2_DIR}")
vklabel_add_test(vklabel_capture_replay_tests
  SOURCES log_replay_test.cpp
  LIBS vklabel::capture vklabel::io)
