# The label rasteriser (label_renderer), the shaded renderer synth uses, and the label job that
# runs the rasteriser over a scene folder and feeds the format writers (core/export).
add_library(vklabel_render STATIC
  label_renderer.cpp
  label_raster.cpp
  label_batch.cpp
  label_job.cpp
  raster_clusters.cpp
  shaded_renderer.cpp
)
target_link_libraries(vklabel_render
  PUBLIC vklabel::gpu vklabel::export vklabel::util
  PRIVATE vklabel::warnings vklabel::mesh vklabel::io vklabel::scene)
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
