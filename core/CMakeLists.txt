# Plain data types (header-only); every stage library links them.
add_library(vklabel_types INTERFACE)
target_include_directories(vklabel_types INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(vklabel_types INTERFACE Eigen3::Eigen)
add_library(vklabel::types ALIAS vklabel_types)

add_subdirectory(gpu)
add_subdirectory(kernels)
add_subdirectory(render)
add_subdirectory(io)
add_subdirectory(mesh)
add_subdirectory(eval)
add_subdirectory(scene)
add_subdirectory(synth)
