add_library(vklabel_render STATIC
  label_renderer.cpp
  raster_clusters.cpp
  shaded_renderer.cpp
)
target_link_libraries(vklabel_render PUBLIC vklabel::gpu PRIVATE vklabel::warnings vklabel::mesh vklabel::util)
vklabel_add_shaders(
  TARGET vklabel_render
  NAMESPACE vklabel::render::shaders
  HEADER core/render/shaders.h
  SHADERS
    shaders/label.frag
    shaders/label.vert
    shaders/label_canvas.comp
    shaders/label_finish.comp
    shaders/label_ids.frag
    shaders/label_raster.comp
    shaders/shaded.frag
    shaders/shaded.vert
)
add_library(vklabel::render ALIAS vklabel_render)
