vklabel_embed_shaders(
  TARGET vklabel_shaders
  SHADERS
    bilateral.comp
    pyramid.comp
    vertex_normal.comp
    reduce.comp
    compact.comp
    label.vert
    label.frag
    label_finish.comp
    label_canvas.comp
    shaded.vert
    shaded.frag
  INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/host_device.h
)
