# The Python package `vklabel` (docs/python.md): the compiled modules vklabel._core (devices,
# scenes, the label renderer and label job, image readers) and vklabel._jobs (the fuse and mesh
# jobs: fusion and TSDF, kept apart so the renderer does not link them), pybind11, built next to
# the libraries into build/python/vklabel/ together with the package's .py files,
# so `PYTHONPATH=build/python` imports the build tree; `pip install .` (setup.py) runs this build.
# Debian's python3 first, where the Debian packages the tests use (numpy, pytest) are, rather than
# one earlier on PATH (pyenv); -DPython3_EXECUTABLE=... picks another (setup.py passes pip's).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG QUIET)
set(vklabel_python_default OFF)
if(Python3_FOUND AND pybind11_FOUND)
  set(vklabel_python_default ON)
endif()
option(VKLABEL_BUILD_PYTHON "Build the Python module vklabel._core (needs pybind11-dev, python3-dev)"
       ${vklabel_python_default})
if(NOT VKLABEL_BUILD_PYTHON)
  return()
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(FATAL_ERROR "VKLABEL_BUILD_PYTHON needs Python 3 headers and pybind11: install the Debian packages "
                      "'python3-dev' and 'pybind11-dev', or configure with -DVKLABEL_BUILD_PYTHON=OFF")
endif()

set(vklabel_core_libs vklabel::render vklabel::io vklabel::scene vklabel::mesh vklabel::export)
set(vklabel_jobs_libs vklabel::fusion vklabel::tsdf vklabel::render)

# A shared module can only take position-independent code: the static libraries it links, and
# theirs, are compiled with -fPIC (the executables link the same objects).
function(vklabel_make_pic)
  foreach(lib IN LISTS ARGN)
    if(NOT TARGET ${lib})
      continue()
    endif()
    get_target_property(real ${lib} ALIASED_TARGET)
    if(NOT real)
      set(real ${lib})
    endif()
    get_target_property(imported ${real} IMPORTED)
    get_target_property(type ${real} TYPE)
    get_property(seen GLOBAL PROPERTY vklabel_pic_seen)
    if(imported OR real IN_LIST seen)
      continue()
    endif()
    set_property(GLOBAL APPEND PROPERTY vklabel_pic_seen ${real})
    if(type STREQUAL "STATIC_LIBRARY" OR type STREQUAL "OBJECT_LIBRARY")
      set_target_properties(${real} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    endif()
    set(deps "")
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(deps ${real} LINK_LIBRARIES)
    endif()
    get_target_property(interface_deps ${real} INTERFACE_LINK_LIBRARIES)
    foreach(d IN LISTS deps interface_deps)
      if(d AND NOT d MATCHES "^\\$<")
        vklabel_make_pic(${d})
      endif()
    endforeach()
  endforeach()
endfunction()
vklabel_make_pic(${vklabel_core_libs} ${vklabel_jobs_libs})

set(vklabel_python_package ${PROJECT_BINARY_DIR}/python/vklabel)
pybind11_add_module(vklabel_python MODULE
  src/module.cpp
  src/buffers.cpp
  src/render_bindings.cpp
  src/label_job_bindings.cpp
  src/image_bindings.cpp
)
pybind11_add_module(vklabel_python_jobs MODULE src/jobs_module.cpp)
foreach(target vklabel_python vklabel_python_jobs)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${vklabel_python_package})
endforeach()
target_link_libraries(vklabel_python PRIVATE vklabel::warnings ${vklabel_core_libs})
target_link_libraries(vklabel_python_jobs PRIVATE vklabel::warnings ${vklabel_jobs_libs})
set_target_properties(vklabel_python PROPERTIES OUTPUT_NAME _core)
set_target_properties(vklabel_python_jobs PROPERTIES OUTPUT_NAME _jobs)

# The package's Python files beside the module, copied again whenever one changes.
set(vklabel_python_sources __init__.py _arrays.py scene.py renderer.py dataset.py jobs.py)
set(copied "")
foreach(f IN LISTS vklabel_python_sources)
  add_custom_command(OUTPUT ${vklabel_python_package}/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/vklabel/${f} ${vklabel_python_package}/${f}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vklabel/${f})
  list(APPEND copied ${vklabel_python_package}/${f})
endforeach()
add_custom_target(vklabel_python_files ALL DEPENDS ${copied})
add_dependencies(vklabel_python vklabel_python_files)
add_dependencies(vklabel_python_jobs vklabel_python)
