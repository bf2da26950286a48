# Kill and full-disk trials of fuse, mesh, dataset build and render on a small synthetic scene
# (tools/kill_test.sh; the documented 50-trial run is in docs/reliability.md). Two kill trials and
# one full-disk trial (root only) per command keep it to CI's budget.
add_test(NAME kill_test
         COMMAND ${PROJECT_SOURCE_DIR}/tools/kill_test.sh --trials 2 --disk-trials 1 --bin $<TARGET_FILE:vklabel>
                 --work ${PROJECT_BINARY_DIR}/test-output/kill_test)
set_tests_properties(kill_test PROPERTIES TIMEOUT 600)

vklabel_add_test(vklabel_reliability_tests NEEDS_CLI SOURCES unwritable_output_test.cpp oversized_camera_test.cpp)
