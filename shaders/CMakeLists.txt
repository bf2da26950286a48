vklabel_embed_shaders(
  TARGET vklabel_shaders
  SHADERS
    bilateral.comp
    pyramid.comp
    vertex_normal.comp
    reduce.comp
    compact.comp
    count_keys.comp
    label.vert
    label.frag
    label_finish.comp
    label_ids.frag
    label_raster.comp
    label_canvas.comp
    shaded.vert
    shaded.frag
    predict_splat.comp
    predict_gather.comp
    predict_refresh.comp
    map_subsample.comp
    intensity.comp
    intensity_gradient.comp
    track_terms.comp
    track_solve.comp
    fuse_associate.comp
    fuse_update.comp
    fuse_append.comp
    fuse_cleanup.comp
    surfel_gather.comp
    view_splat.comp
    view_resolve.vert
    view_resolve.frag
    view_mesh.vert
    view_mesh.frag
    view_marker.vert
    view_marker.frag
    view_line.vert
    view_line.frag
    surfel_node_weights.comp
    surfel_deform.comp
    surfel_reactivate.comp
    prediction_to_frame.comp
  INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/host_device.h ${CMAKE_CURRENT_SOURCE_DIR}/fusion_common.glsl
          ${CMAKE_CURRENT_SOURCE_DIR}/reduce_common.glsl
          ${CMAKE_CURRENT_SOURCE_DIR}/view_layout.h ${CMAKE_CURRENT_SOURCE_DIR}/view_common.glsl
)
