add_library(vklabel_tsdf STATIC
  tsdf_config.cpp
  voxel_codec.cpp
  mc_table.cpp
  volume.cpp
  depth_frame.cpp
  allocate.cpp
  integrate.cpp
  extract.cpp
  tsdf_engine.cpp
  mesh_job.cpp
)
target_link_libraries(vklabel_tsdf PUBLIC vklabel::gpu vklabel::io PRIVATE vklabel::warnings vklabel::mesh vklabel::scene)
vklabel_add_shaders(
  TARGET vklabel_tsdf
  NAMESPACE vklabel::tsdf::shaders
  HEADER core/tsdf/shaders.h
  SHADERS
    shaders/tsdf_allocate.comp
    shaders/tsdf_assign.comp
    shaders/tsdf_dispatch_args.comp
    shaders/tsdf_integrate.comp
    shaders/mc_rows.comp
    shaders/mc_vertices.comp
    shaders/mc_triangles.comp
)
add_library(vklabel::tsdf ALIAS vklabel_tsdf)

add_subdirectory(reference)
