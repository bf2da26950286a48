# The format writers on a scene the label job rendered (GPU, validation on), and a Python check of
# the COCO output with pycocotools in a virtual environment of the build tree.
vklabel_add_test(vklabel_export_tests
  SOURCES export_test.cpp
  LIBS vklabel::render vklabel::export vklabel::synth vklabel::io vklabel::mesh vklabel::scene yaml-cpp::yaml-cpp
       nlohmann_json::nlohmann_json)

# The venv is made once (pycocotools, numpy, Pillow from PyPI); later runs only check imports.
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(FATAL_ERROR "The COCO test needs Python 3 with venv: install the Debian packages 'python3' and 'python3-venv'")
endif()
set(VKLABEL_PYVENV ${PROJECT_BINARY_DIR}/pyvenv)
add_test(NAME export_pyvenv
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/setup_pyvenv.sh ${Python3_EXECUTABLE} ${VKLABEL_PYVENV})
set_tests_properties(export_pyvenv PROPERTIES FIXTURES_SETUP pyvenv TIMEOUT 600)
add_test(NAME export_coco_pycocotools
         COMMAND ${VKLABEL_PYVENV}/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/check_coco.py $<TARGET_FILE:vklabel>
                 ${PROJECT_SOURCE_DIR}/../shared/data ${PROJECT_BINARY_DIR}/test-output/export-coco-python)
set_tests_properties(export_coco_pycocotools PROPERTIES FIXTURES_REQUIRED pyvenv TIMEOUT 300)
