# Human-assisted object alignment (docs/alignment.md): scene clouds, table plane, landmark fit,
# crop, robust point-to-plane ICP, 1-click global search. CPU only.

add_library(vklabel_align STATIC
  point_index.cpp
  pick.cpp
  cloud.cpp
  model.cpp
  icp.cpp
  quality.cpp
  crop.cpp
  table.cpp
  landmarks.cpp
  rotations.cpp
  refine.cpp
  one_click.cpp
  views.cpp
  mesh_to_points.cpp
  scene_objects.cpp
  silhouette.cpp
  color_fit.cpp
  color_refine.cpp
)
target_link_libraries(vklabel_align
  PUBLIC vklabel::types vklabel::scene vklabel::mesh
  PRIVATE vklabel::warnings nanoflann::nanoflann vklabel::eval vklabel::io vklabel::util)
add_library(vklabel::align ALIAS vklabel_align)
