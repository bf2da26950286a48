add_library(vklabel_render STATIC
  label_renderer.cpp
  raster_clusters.cpp
  shaded_renderer.cpp
)
target_link_libraries(vklabel_render PUBLIC vklabel::gpu PRIVATE vklabel::warnings vklabel::mesh)
add_library(vklabel::render ALIAS vklabel_render)
