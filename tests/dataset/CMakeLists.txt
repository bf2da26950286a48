# Many-scene datasets: the manifest, the batch scheduler and Slurm scripts (no GPU), and the
# dataset job, batch runs and stats through the CLI on small synthetic scenes (GPU). The
# acceptance check with bop_toolkit's loaders and pycocotools runs in the COCO test's venv.
vklabel_add_test(vklabel_dataset_tests
  SOURCES manifest_test.cpp
  LIBS vklabel::dataset)
vklabel_add_test(vklabel_batch_tests
  SOURCES scheduler_test.cpp batch_devices_test.cpp stages_test.cpp batch_interrupt_test.cpp
  LIBS vklabel::batch)
vklabel_add_test(vklabel_dataset_cli_tests NEEDS_CLI
  SOURCES dataset_cli_test.cpp batch_cli_test.cpp
  LIBS vklabel::batch vklabel::dataset nlohmann_json::nlohmann_json)

# bop_toolkit (github.com/thodan/bop_toolkit): a checkout or a bare git directory; the check is
# skipped, saying so, when it is not there.
set(VKLABEL_BOP_TOOLKIT "/work/.mirror/thodan+bop_toolkit/repo" CACHE PATH "bop_toolkit checkout or bare git directory")
add_test(NAME dataset_bop_toolkit_pycocotools
         COMMAND ${PROJECT_BINARY_DIR}/pyvenv/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/check_dataset.py
                 $<TARGET_FILE:vklabel> ${PROJECT_SOURCE_DIR}/../shared/data ${VKLABEL_BOP_TOOLKIT}
                 ${PROJECT_BINARY_DIR}/test-output/dataset-python)
set_tests_properties(dataset_bop_toolkit_pycocotools PROPERTIES FIXTURES_REQUIRED pyvenv TIMEOUT 300)

# `vklabel batch --slurm` on a real Slurm of this machine (tools/slurm-local.sh: munged, slurmctld,
# slurmd): three scenes as a job array, one task killed, a re-run that redoes only it.
add_test(NAME dataset_batch_slurm_local
         COMMAND bash ${PROJECT_SOURCE_DIR}/tools/slurm-local.sh test $<TARGET_FILE:vklabel>
                 ${PROJECT_SOURCE_DIR}/../shared/data ${PROJECT_BINARY_DIR}/test-output/dataset-slurm)
set_tests_properties(dataset_batch_slurm_local PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
